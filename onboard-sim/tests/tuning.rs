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

impl Bench {
    fn new(seed: u64) -> Bench {
        Bench {
            v: Vehicle::new(&VehicleConfig {
                seed,
                ..VehicleConfig::default()
            })
            .expect("valid"),
            dec: Decoder::downlink(),
            last: Default::default(),
            buf: Vec::new(),
            hb: 0,
        }
    }

    /// Send a step and say whether the vehicle refused it for the state it is in: the
    /// rejection counter (acknowledged at once) moved and the reason is "wrong state".
    fn step_refused(&mut self, id: TokenId, value: i32) -> bool {
        let before = self.last.get(&TokenId::Rejected).copied().unwrap_or(0);
        self.send(id, value);
        self.run(0.05, |_| {});
        let after = self.last.get(&TokenId::Rejected).copied().unwrap_or(0);
        after == before + 1
            && self.last.get(&TokenId::RejectCode) == Some(&(RejectReason::WrongState as i32))
            && self.v.firmware().controller().step().is_none()
    }

    /// Take off and let the hold settle into Tracking.
    fn tracking(&mut self) {
        self.send(TokenId::TakeOff, 1);
        self.run(15.0, |_| {});
        assert_eq!(self.v.firmware().state(), FlightMode::Tracking);
    }
}

/// Pitch over time: true attitude and the controller's reference, °.
#[derive(Default)]
struct Trace {
    t: Vec<f64>,
    /// True pitch, °.
    truth: Vec<f64>,
    /// The firmware's estimate of it, °.
    estimate: Vec<f64>,
    reference: Vec<f64>,
}

impl Trace {
    fn sample(&mut self, v: &Vehicle) {
        self.t.push(v.now().as_secs_f64());
        self.truth.push(v.truth().attitude_deg[1]);
        self.estimate.push(v.firmware().status().attitude_deg[1]);
        self.reference.push(v.firmware().status().reference_deg[1]);
    }
}

#[test]
fn step_test_refused_on_the_ground_run_in_tracking_and_gains_echoed() {
    let mut b = Bench::new(21);
    b.run(3.0, |_| {});
    assert!(b.step_refused(TokenId::StepPitch, 500), "refused in Ground");
    b.tracking();
    // A 5° pitch step for 1.5 s.
    b.send(TokenId::StepDuration, 1500);
    let mut pitch = Trace::default();
    b.run(0.3, |v| pitch.sample(v));
    let t0 = b.v.now().as_secs_f64();
    let held = *pitch.reference.last().expect("samples before the step");
    b.send(TokenId::StepPitch, 500);
    b.run(1.45, |v| pitch.sample(v));
    assert!(
        b.v.firmware().controller().step().is_some(),
        "step still on at 1.45 s"
    );
    assert_eq!(
        b.last.get(&TokenId::StepRunning),
        Some(&LoopAxis::Pitch.code()),
        "telemetry says a pitch step runs"
    );
    b.run(0.1, |v| pitch.sample(v));
    let Trace {
        t,
        truth,
        estimate,
        reference,
    } = pitch;
    assert!(
        b.v.firmware().controller().step().is_none(),
        "step over after its duration"
    );
    assert_eq!(
        b.last.get(&TokenId::StepRunning),
        Some(&0),
        "and that it is over"
    );
    // The reference is the held one plus 5° from the first attitude-loop tick after the
    // command (150 Hz) to the step's end, then the position loop takes it back.
    let on = |x: f64| x >= t0 + 1.0 / 150.0 && x < t0 + 1.5;
    let stepped: Vec<f64> = t
        .iter()
        .zip(&reference)
        .filter(|(x, _)| on(**x))
        .map(|(_, r)| r - held)
        .collect();
    assert!(
        stepped.len() > 1400,
        "{} samples in the step",
        stepped.len()
    );
    let (lo, hi) = stepped
        .iter()
        .fold((f64::MAX, f64::MIN), |(lo, hi), r| (lo.min(*r), hi.max(*r)));
    println!("reference during the step: held + {lo:.4}° … {hi:.4}°");
    assert!(
        (lo - 5.0).abs() < 1e-6 && (hi - 5.0).abs() < 1e-6,
        "reference during the step: held + {lo}° … {hi}°"
    );
    // After the step the position loop runs again and pulls back what 1.5 s at 5° built
    // up (measured: held − 13.1° 0.05 s after the end, seed 21): the reference is its
    // output again, neither the held value nor the step.
    let after = reference.last().expect("samples after the step") - held;
    println!("reference 0.05 s after the step: held + {after:.3}°");
    assert!(
        (after - 5.0).abs() > 1.0 && after.abs() > 1.0,
        "the position loop runs again after the step: held + {after}°"
    );
    // Measure over the first second (the position loop slowly pulls the reference back).
    let end = t.partition_point(|&x| x < t0 + 1.0);
    let info = from_samples(&t[..end], &truth[..end], t0).expect("metrics");
    println!("sim pitch step 5°: {}", info.lines().replace('\n', ", "));
    let est_info = from_samples(&t[..end], &estimate[..end], t0).expect("metrics");
    println!(
        "estimated pitch step: {}",
        est_info.lines().replace('\n', ", ")
    );
    let worst_error = truth
        .iter()
        .zip(&estimate)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!("largest pitch estimate error through the step: {worst_error:.3}°");
    // Measured (seed 21, inertial attitude filter, rendered camera): true pitch rise
    // 0.258 s, settling 0.801 s, no overshoot; the estimate: rise 0.207 s, its 0.2 s
    // mean at the end held + 5.21°; the largest |truth − estimate| 1.096°. Time bounds
    // at about 1.5× those, so a slower or ringing loop fails. The truth ends higher than
    // the estimate by the estimate's tilt in a sustained 0.09 g acceleration (≈ 0.4°
    // after 1 s, as the accelerometer's 3 s low-pass in the inertial frame lets it;
    // docs/IMU.md), bounded on its own.
    assert!(
        info.rise_time > 0.15 && info.rise_time < 0.40,
        "rise {}",
        info.rise_time
    );
    assert!(info.settling_time < 1.13, "settling {}", info.settling_time);
    assert!(info.overshoot_pct < 2.0, "overshoot {}", info.overshoot_pct);
    // The loop holds the estimate to the stepped reference (held + 5°): its mean over
    // the last 0.2 s of the measured second, against that. Not the estimate's rise from
    // its value at the step's start, which carries the vibration's ±0.5° and whatever
    // the position loop was doing when it was held (the reference moves before a step).
    let v: Vec<f64> = t
        .iter()
        .zip(&estimate)
        .filter(|(x, _)| **x >= t0 + 0.8 && **x < t0 + 1.0)
        .map(|(_, e)| *e)
        .collect();
    let est_end = v.iter().sum::<f64>() / v.len().max(1) as f64;
    println!(
        "estimate at the end, 0.2 s mean: held + {:.3}°",
        est_end - held
    );
    assert!(
        (est_end - held - 5.0).abs() < 0.32,
        "estimate at the end: held + {}°",
        est_end - held
    );
    // The bounds from before the rendered camera, kept: with it the seeded step
    // measures 0.56° between the finals and 1.096° at worst, inside both.
    assert!(
        (info.steady_state - est_info.steady_state).abs() < 0.6 && worst_error < 1.1,
        "true final {} against estimated {}, largest error {worst_error}°",
        info.steady_state,
        est_info.steady_state
    );
    // Upload a gain: the vehicle echoes the value in effect.
    b.send(TokenId::GainPPitch, 5000);
    b.run(0.05, |_| {});
    assert_eq!(b.last.get(&TokenId::GainPPitch), Some(&5000));
    assert!((b.v.firmware_mut().controller_mut().gains()[1].p - 5.0).abs() < 1e-9);
}

#[test]
fn position_steps_run_only_in_tracking_and_move_the_setpoint() {
    let mut b = Bench::new(22);
    b.run(3.0, |_| {});
    for id in [TokenId::StepX, TokenId::StepY, TokenId::StepZ] {
        assert!(b.step_refused(id, 300), "{id:?} refused in Ground");
    }
    b.tracking();
    let before = b.v.firmware().status().setpoint_m;
    b.send(TokenId::StepX, 300);
    b.run(0.2, |_| {});
    let during = b.v.firmware().status().setpoint_m;
    assert!(
        (during[0] - before[0] - 0.3).abs() < 1e-6,
        "qx moved by the step: {before:?} → {during:?}"
    );
    assert_eq!(b.last.get(&TokenId::StepRunning), Some(&LoopAxis::X.code()));
    // Manual has no position loop: position steps are refused there, attitude steps run.
    b.run(2.0, |_| {});
    assert!(b.v.firmware().controller().step().is_none(), "x step over");
    b.send(TokenId::Manual, 1);
    b.run(0.05, |_| {});
    assert_eq!(b.v.firmware().state(), FlightMode::Manual);
    for id in [TokenId::StepX, TokenId::StepY, TokenId::StepZ] {
        assert!(b.step_refused(id, 300), "{id:?} refused in Manual");
    }
    b.send(TokenId::StepRoll, 300);
    b.run(0.05, |_| {});
    assert_eq!(
        b.v.firmware().controller().step().map(|(axis, _)| axis),
        Some(LoopAxis::Roll),
        "an attitude step runs in Manual"
    );
}
