//! Step tests over the link and gain upload, in the seeded simulator.

mod step_response;

use hexa_protocol::{Decoder, FlightMode, Link, LoopAxis, RejectReason, TokenId, push_token};
use hexa_sim::{Vehicle, VehicleConfig};
use step_response::from_samples;

struct Bench {
    v: Vehicle,
    dec: Decoder,
    last: std::collections::HashMap<TokenId, i32>,
    buf: Vec<u8>,
    hb: i32,
}

impl Bench {
    fn send(&mut self, id: TokenId, value: i32) {
        let mut b = Vec::new();
        push_token(&mut b, Link::Uplink, id, value, true).expect("encode");
        self.v.receive(&b);
    }

    fn run(&mut self, seconds: f64, mut each: impl FnMut(&Vehicle)) {
        for _ in 0..(seconds * 1000.0).round() as u64 {
            if self.v.now().0.is_multiple_of(100_000) {
                self.hb += 1;
                self.send(TokenId::Heartbeat, self.hb);
            }
            self.v.step();
            each(&self.v);
            self.v.take_transmitted(&mut self.buf);
            let last = &mut self.last;
            self.dec.feed(&self.buf, |r| {
                if let Ok(t) = r {
                    last.insert(t.id, t.value);
                }
            });
            self.buf.clear();
        }
    }
}

#[test]
fn step_test_refused_on_the_ground_run_in_tracking_and_gains_echoed() {
    let mut b = Bench {
        v: Vehicle::new(&VehicleConfig {
            seed: 21,
            ..VehicleConfig::default()
        })
        .expect("valid"),
        dec: Decoder::downlink(),
        last: Default::default(),
        buf: Vec::new(),
        hb: 0,
    };
    b.run(3.0, |_| {});
    b.send(TokenId::StepPitch, 500);
    b.run(0.05, |_| {});
    assert_eq!(
        b.last.get(&TokenId::RejectCode),
        Some(&(RejectReason::WrongState as i32)),
        "refused in Ground"
    );
    b.send(TokenId::TakeOff, 1);
    b.run(15.0, |_| {});
    assert_eq!(b.v.firmware().state(), FlightMode::Tracking);
    // A 5° pitch step for 1.5 s.
    b.send(TokenId::StepDuration, 1500);
    let (mut t, mut est, mut reference) = (Vec::new(), Vec::new(), Vec::new());
    b.run(0.3, |v| {
        t.push(v.now().as_secs_f64());
        est.push(v.truth().attitude_deg[1]);
        reference.push(v.firmware().status().reference_deg[1]);
    });
    let t0 = b.v.now().as_secs_f64();
    b.send(TokenId::StepPitch, 500);
    b.run(1.45, |v| {
        t.push(v.now().as_secs_f64());
        est.push(v.truth().attitude_deg[1]);
        reference.push(v.firmware().status().reference_deg[1]);
    });
    assert!(
        b.v.firmware().controller().step().is_some(),
        "step still on at 1.45 s"
    );
    assert_eq!(
        b.last.get(&TokenId::StepRunning),
        Some(&LoopAxis::Pitch.code()),
        "telemetry says a pitch step runs"
    );
    b.run(0.1, |_| {});
    assert!(
        b.v.firmware().controller().step().is_none(),
        "step over after its duration"
    );
    assert_eq!(
        b.last.get(&TokenId::StepRunning),
        Some(&0),
        "and that it is over"
    );
    // Measure over the first second (the position loop slowly pulls the reference back).
    let end = t.partition_point(|&x| x < t0 + 1.0);
    let info = from_samples(&t[..end], &est[..end], t0).expect("metrics");
    println!("sim pitch step 5°: {}", info.lines().replace('\n', ", "));
    assert!(
        info.rise_time > 0.05 && info.rise_time < 0.4,
        "rise {}",
        info.rise_time
    );
    assert!(
        info.overshoot_pct < 40.0,
        "overshoot {}",
        info.overshoot_pct
    );
    assert!(
        (info.steady_state - 5.0).abs() < 2.5,
        "final {}",
        info.steady_state
    );
    // Upload a gain: the vehicle echoes the value in effect.
    b.send(TokenId::GainPPitch, 5000);
    b.run(0.05, |_| {});
    assert_eq!(b.last.get(&TokenId::GainPPitch), Some(&5000));
    assert!((b.v.firmware_mut().controller_mut().gains()[1].p - 5.0).abs() < 1e-9);
    // Position steps are refused outside Tracking; x steps move the setpoint.
    b.send(TokenId::StepX, 300);
    b.run(0.2, |_| {});
    assert!(
        (b.v.firmware().status().setpoint_m[0] - (-1.2)).abs() < 1e-6,
        "qx moved by the step"
    );
}
