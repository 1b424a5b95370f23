//! A position nobody measured is reported as unknown (`pv` 0) and held, not integrated
//! from the accelerometer; with the target in view again it is valid within a second.

use hexa_protocol::{Decoder, TokenId};
use hexa_sim::{Vehicle, VehicleConfig};
use nalgebra::Vector3;

/// The downlink as decoded: every (time, token, value).
struct Listener {
    v: Vehicle,
    dec: Decoder,
    buf: Vec<u8>,
    log: Vec<(f64, TokenId, i32)>,
}

impl Listener {
    fn new(seed: u64) -> Listener {
        let config = VehicleConfig {
            seed,
            ..VehicleConfig::default()
        };
        Listener {
            v: Vehicle::new(&config).expect("valid"),
            dec: Decoder::downlink(),
            buf: Vec::new(),
            log: Vec::new(),
        }
    }

    fn run(&mut self, seconds: f64) {
        for _ in 0..(seconds * 1000.0).round() as u64 {
            self.v.step();
            self.v.take_transmitted(&mut self.buf);
            let t = self.v.now().as_secs_f64();
            let log = &mut self.log;
            self.dec.feed(&self.buf, |r| {
                if let Ok(tok) = r {
                    log.push((t, tok.id, tok.value));
                }
            });
            self.buf.clear();
        }
    }

    fn values(&self, id: TokenId) -> Vec<i32> {
        self.log
            .iter()
            .filter(|(_, i, _)| *i == id)
            .map(|(_, _, v)| *v)
            .collect()
    }
}

#[test]
fn on_the_ground_without_the_target_for_30_minutes_the_position_stays_unknown_and_still() {
    // The default target stands 1 m above the floor, 1.5 m ahead: 34° up, outside the
    // camera's ±24.5° on the ground. Before the fix px had drifted 2.3 m and pz 6.8 m
    // after 6 minutes, and reached the ±10 m clamp within half an hour.
    let mut l = Listener::new(7);
    l.run(30.0 * 60.0);
    assert!(
        l.values(TokenId::VisionDetected).iter().all(|v| *v == 0),
        "the premise: the target is never in view"
    );
    let valid = l.values(TokenId::PosValid);
    assert!(
        valid.len() > 30 * 60 * 4,
        "{} validity reports in 30 min",
        valid.len()
    );
    assert!(valid.iter().all(|v| *v == 0), "flagged unknown throughout");
    for id in [TokenId::PosX, TokenId::PosY, TokenId::PosZ] {
        let v = l.values(id);
        let first = v.first().copied();
        assert!(first.is_some(), "{id:?} reported");
        let drift = v
            .iter()
            .map(|x| (x - first.unwrap_or(0)).abs())
            .max()
            .unwrap_or(0);
        // Held exactly: nothing integrates an unmeasured position.
        assert_eq!(drift, 0, "{id:?} moved {drift} mm");
    }
    assert!(!l.v.firmware().status().vision_valid);
}

#[test]
fn with_the_target_back_in_view_the_position_is_valid_again_within_a_second() {
    let mut l = Listener::new(8);
    l.run(60.0);
    assert!(!l.v.firmware().status().vision_valid);
    // Into view: 1.5 m ahead, 0.1 m above the floor.
    l.v.set_target(Vector3::new(1.5, 0.0, -0.1), Vector3::zeros());
    let back = l.v.now().as_secs_f64();
    l.log.clear();
    l.run(1.0);
    let first_valid = l
        .log
        .iter()
        .find(|(_, id, v)| *id == TokenId::PosValid && *v == 1)
        .map(|(t, _, _)| t - back);
    // Measured 0.23 s: 60 ms latency, the next frame, the next `pv` at 5 Hz.
    assert!(
        first_valid.is_some_and(|dt| dt <= 1.0),
        "valid again after {first_valid:?} s"
    );
    let s = l.v.firmware().status();
    assert!(s.vision_valid);
    // The vehicle is 1.5 m behind the target (north −1.5 m), within the model's noise.
    assert!(
        (s.relative_m[0] + 1.5).abs() < 0.1,
        "px {:.3} m",
        s.relative_m[0]
    );
    let area = l.values(TokenId::VisionArea);
    let depth = l.values(TokenId::VisionDepth);
    // A 0.20 m sphere at 1.5 m is a disc of ≈ 35 px radius: ≈ 3900 px.
    assert!(
        area.last().is_some_and(|a| (3000..5000).contains(a)),
        "area {area:?}"
    );
    assert!(
        depth.last().is_some_and(|d| (1400..1600).contains(d)),
        "depth {depth:?} mm"
    );
}
