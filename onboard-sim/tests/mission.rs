//! The vehicle over its link, headless: commands, acknowledgements, failsafes, a mission.

use hexa_protocol::{Decoder, Failsafe, FlightMode, Link, RejectReason, TokenId, push_token};
use hexa_sim::LinkConfig;
use hexa_sim::faults::Fault;
use hexa_sim::{Vehicle, VehicleConfig, script};

/// A vehicle with a station that sends heartbeats and reads the downlink.
struct Bench {
    v: Vehicle,
    dec: Decoder,
    /// Last value of every downlink token, by TokenId.
    last: std::collections::HashMap<TokenId, i32>,
    /// (time, token) of every decoded token.
    log: Vec<(f64, TokenId, i32)>,
    hb: i32,
    heartbeats: bool,
    buf: Vec<u8>,
}

impl Bench {
    fn new(config: VehicleConfig) -> Bench {
        Bench {
            v: Vehicle::new(&config).expect("valid"),
            dec: Decoder::downlink(),
            last: Default::default(),
            log: Vec::new(),
            hb: 0,
            heartbeats: true,
            buf: Vec::new(),
        }
    }

    fn send(&mut self, id: TokenId, value: i32) {
        let mut b = Vec::new();
        push_token(&mut b, Link::Uplink, id, value, true).expect("valid command");
        self.v.receive(&b);
    }

    fn run(&mut self, seconds: f64) {
        let steps = (seconds * 1000.0).round() as u64;
        for _ in 0..steps {
            if self.heartbeats && self.v.now().0.is_multiple_of(100_000) {
                self.hb += 1;
                self.send(TokenId::Heartbeat, self.hb);
            }
            self.v.step();
            self.v.take_transmitted(&mut self.buf);
            let t = self.v.now().as_secs_f64();
            let (last, log) = (&mut self.last, &mut self.log);
            self.dec.feed(&self.buf, |r| {
                if let Ok(tok) = r {
                    last.insert(tok.id, tok.value);
                    log.push((t, tok.id, tok.value));
                }
            });
            self.buf.clear();
        }
    }

    fn mode(&self) -> FlightMode {
        self.v.firmware().state()
    }

    /// Send `Ca1` and run 0.1 s; the mode it left the vehicle in.
    fn arm(&mut self) -> FlightMode {
        self.send(TokenId::Arm, 1);
        self.run(0.1);
        self.mode()
    }

    fn run_until(&mut self, timeout: f64, mut pred: impl FnMut(&Bench) -> bool) -> bool {
        for _ in 0..(timeout * 100.0) as u64 {
            self.run(0.01);
            if pred(self) {
                return true;
            }
        }
        false
    }
}

fn takeoff_to_tracking(b: &mut Bench) -> f64 {
    b.run(3.0);
    let t0 = b.v.now().as_secs_f64();
    b.send(TokenId::TakeOff, 1);
    assert!(b.run_until(1.0, |b| b.mode() == FlightMode::Preflight));
    assert!(
        b.run_until(10.0, |b| b.mode() == FlightMode::Tracking),
        "reached Tracking"
    );
    let t = b.v.now().as_secs_f64() - t0;
    b.run(10.0);
    assert_eq!(
        b.mode(),
        FlightMode::Tracking,
        "still tracking after the climb"
    );
    t
}

#[test]
fn every_command_is_answered_and_counted() {
    let mut b = Bench::new(VehicleConfig::default());
    b.run(1.0);
    assert_eq!(
        b.last.get(&TokenId::HeartbeatEcho),
        Some(&b.hb),
        "kh echoes the last heartbeat"
    );
    b.send(TokenId::Land, 1); // wrong state on the ground
    b.run(0.02);
    assert_eq!(
        b.last.get(&TokenId::RejectCode),
        Some(&(RejectReason::WrongState as i32))
    );
    assert_eq!(b.last.get(&TokenId::Rejected), Some(&1));
    b.v.receive(b"M11200;"); // bare motor command outside motor test
    b.run(0.02);
    assert_eq!(b.last.get(&TokenId::Rejected), Some(&2));
    b.v.receive(b"Rx9999;"); // out of range
    b.run(0.02);
    assert_eq!(
        b.last.get(&TokenId::RejectCode),
        Some(&(RejectReason::Range as i32))
    );
    b.v.receive(b"Ct1*00;"); // bad checksum
    b.run(0.02);
    assert_eq!(
        b.last.get(&TokenId::RejectCode),
        Some(&(RejectReason::Checksum as i32))
    );
    b.v.receive(b"Zz1;"); // unknown
    b.run(0.02);
    assert_eq!(
        b.last.get(&TokenId::RejectCode),
        Some(&(RejectReason::Unknown as i32))
    );
    b.v.receive(b"hello world;"); // garbage
    b.run(0.02);
    assert_eq!(
        b.last.get(&TokenId::RejectCode),
        Some(&(RejectReason::Syntax as i32))
    );
    // Motor test: enable, the thesis's bare command works, outputs fall back after 0.5 s.
    b.v.receive(b"Xm1;M11200;");
    b.run(0.05);
    assert_eq!(b.v.pwm()[0], 1200);
    b.run(0.2);
    assert_eq!(
        b.last.get(&TokenId::MotorsArmed),
        Some(&2),
        "fa reports motor test"
    );
    b.run(0.4);
    assert_eq!(
        b.v.pwm()[0],
        1000,
        "motor test output falls back after 0.5 s"
    );
    b.v.receive(b"M31300;");
    b.run(0.05);
    assert_eq!(b.v.pwm()[2], 1300);
    b.send(TokenId::Kill, 1);
    b.run(0.01);
    assert_eq!(b.v.pwm(), [1000; 6], "kill stops motor test");
    let accepted = b.v.firmware().commands().accepted;
    assert_eq!(accepted, 4, "Xm1, M1, M3, Kk and nothing else");
    // A gain set is echoed with the value now in effect.
    b.send(TokenId::GainPRoll, 5200);
    b.run(0.02);
    assert_eq!(b.last.get(&TokenId::GainPRoll), Some(&5200));
}

#[test]
fn strict_vehicle_requires_checksums() {
    let mut b = Bench::new(VehicleConfig {
        link: LinkConfig {
            strict: true,
            ..LinkConfig::default()
        },
        ..VehicleConfig::default()
    });
    b.run(0.5);
    b.v.receive(b"Xm1;");
    b.run(0.02);
    assert_eq!(
        b.last.get(&TokenId::RejectCode),
        Some(&(RejectReason::ChecksumRequired as i32))
    );
    assert!(!b.v.firmware().motor_test().enabled);
}

#[test]
fn acknowledgements_go_out_within_20_ms() {
    let mut b = Bench::new(VehicleConfig::default());
    b.run(3.0);
    for k in 0..20 {
        b.run(0.013 * f64::from(k % 7)); // land the command anywhere in the schedule
        let t0 = b.v.now().as_secs_f64();
        let seq = 10_000 + k;
        b.send(TokenId::Heartbeat, seq);
        let before = b.log.len();
        assert!(b.run_until(0.1, |b| {
            b.log[before..]
                .iter()
                .any(|e| e.1 == TokenId::HeartbeatEcho && e.2 == seq)
        }));
        let t = b.log[before..]
            .iter()
            .find(|e| e.1 == TokenId::HeartbeatEcho && e.2 == seq)
            .map(|e| e.0)
            .unwrap_or(1.0);
        assert!(t - t0 <= 0.020, "kh after {:.1} ms", (t - t0) * 1000.0);
    }
}

#[test]
fn takeoff_reaches_tracking_and_a_mission_lands() {
    let mut b = Bench::new(VehicleConfig {
        seed: 5,
        ..VehicleConfig::default()
    });
    let t = takeoff_to_tracking(&mut b);
    println!("Ct1 → Tracking: {t:.2} s");
    assert!(t < 4.0);
    b.send(TokenId::Proceed, 1);
    b.run(0.1);
    assert!((b.v.firmware().distance_setpoint_m() - 1.25).abs() < 1e-9);
    b.send(TokenId::Land, 1);
    assert!(b.run_until(1.0, |b| b.mode() == FlightMode::Landing));
    assert!(
        b.run_until(15.0, |b| b.mode() == FlightMode::Ground),
        "landed"
    );
    assert_eq!(b.v.pwm(), [1000; 6]);
    assert!(
        b.v.plant().max_impact_mps < 1.0,
        "touchdown at {} m/s",
        b.v.plant().max_impact_mps
    );
}

#[test]
fn link_lost_while_tracking_lands_gently() {
    let mut b = Bench::new(VehicleConfig {
        seed: 9,
        ..VehicleConfig::default()
    });
    takeoff_to_tracking(&mut b);
    b.heartbeats = false;
    assert!(
        b.run_until(1.5, |b| b.mode() == FlightMode::Landing),
        "link loss → Landing"
    );
    assert!(b.v.firmware().failsafe().contains(Failsafe::LINK_LOST));
    assert!(
        b.run_until(15.0, |b| b.mode() == FlightMode::Ground),
        "→ Ground"
    );
    assert_eq!(b.v.pwm(), [1000; 6]);
    assert!(
        b.v.plant().max_impact_mps < 1.0,
        "touchdown at {} m/s",
        b.v.plant().max_impact_mps
    );
}

#[test]
fn battery_low_refuses_take_off_and_lands_when_airborne() {
    let mut b = Bench::new(VehicleConfig::default());
    b.v.apply_fault(Fault::Battery(20.4)); // 3.4 V per cell
    b.run(3.0);
    assert!(b.v.firmware().failsafe().contains(Failsafe::BATTERY_LOW));
    b.send(TokenId::TakeOff, 1);
    b.run(0.1);
    assert_eq!(b.mode(), FlightMode::Ground);
    assert_eq!(
        b.v.firmware().commands().last_reason,
        RejectReason::Precondition as u8
    );

    let mut b = Bench::new(VehicleConfig::default());
    takeoff_to_tracking(&mut b);
    b.v.apply_fault(Fault::Battery(20.4));
    assert!(
        b.run_until(3.0, |b| b.mode() == FlightMode::Landing),
        "low battery airborne → Landing"
    );
    assert!(b.run_until(15.0, |b| b.mode() == FlightMode::Ground));
}

/// Issue 24, item 5: the battery failsafe latches. Flying on a pack that goes flat lands
/// the vehicle, the flag holding all the way down; resting, the pack recovers to 3.57 V a
/// cell and take-off is still refused (precondition), for as long as it stays; a fresh
/// pack, recognised at rest after 3 s, clears the flag and take-off is accepted.
#[test]
fn a_battery_failsafe_latches_until_a_fresh_pack() {
    let mut b = Bench::new(VehicleConfig::default());
    takeoff_to_tracking(&mut b);
    b.v.apply_fault(Fault::Battery(20.7)); // 3.45 V a cell under load
    assert!(b.run_until(3.0, |b| b.mode() == FlightMode::Landing));
    let mut flag_dropped = false;
    assert!(b.run_until(20.0, |b| {
        flag_dropped |= !b.v.firmware().failsafe().contains(Failsafe::BATTERY_LOW);
        b.mode() == FlightMode::Ground
    }));
    assert!(!flag_dropped, "the flag went off during the landing");
    // At rest the pack recovers above the threshold: the flag and the refusal stay.
    b.v.apply_fault(Fault::Battery(21.42));
    b.run(40.0);
    assert!(b.v.firmware().failsafe().contains(Failsafe::BATTERY_LOW));
    b.send(TokenId::TakeOff, 1);
    b.run(0.1);
    assert_eq!(b.mode(), FlightMode::Ground);
    assert_eq!(
        b.v.firmware().commands().last_reason,
        RejectReason::Precondition as u8
    );
    // A fresh pack: 25.0 V, 4.17 V a cell, on the floor for 3 s.
    b.v.apply_fault(Fault::Battery(25.0));
    b.run(4.0);
    assert!(!b.v.firmware().failsafe().contains(Failsafe::BATTERY_LOW));
    b.send(TokenId::TakeOff, 1);
    b.run(0.1);
    assert_eq!(b.mode(), FlightMode::Preflight);
}

#[test]
fn vision_lost_holds_then_lands() {
    let mut b = Bench::new(VehicleConfig {
        seed: 2,
        ..VehicleConfig::default()
    });
    takeoff_to_tracking(&mut b);
    b.v.apply_fault(Fault::VisionDrop(30.0));
    b.run(2.0);
    assert_eq!(b.mode(), FlightMode::Tracking, "holds first");
    assert!(b.v.firmware().failsafe().contains(Failsafe::VISION_LOST));
    assert!(b.v.truth().position.z < -0.8, "height held");
    assert!(
        b.run_until(2.0, |b| b.mode() == FlightMode::Landing),
        "then lands"
    );
    assert!(b.run_until(15.0, |b| b.mode() == FlightMode::Ground));
}

#[test]
fn kill_in_flight_stops_the_motors_in_the_same_tick() {
    let mut b = Bench::new(VehicleConfig::default());
    takeoff_to_tracking(&mut b);
    assert!(b.v.pwm().iter().all(|&p| p > 1100));
    b.send(TokenId::Kill, 1);
    b.v.step();
    assert_eq!(b.v.pwm(), [1000; 6]);
    assert_eq!(b.mode(), FlightMode::Ground);
    b.run(0.01);
    assert!(b.v.firmware().failsafe().contains(Failsafe::KILLED));
}

#[test]
fn manual_without_fresh_references_levels_then_lands() {
    let mut b = Bench::new(VehicleConfig::default());
    takeoff_to_tracking(&mut b);
    b.send(TokenId::Manual, 1);
    b.send(TokenId::ManualPitch, 500);
    b.run(0.1);
    assert_eq!(b.mode(), FlightMode::Manual);
    b.run(1.0);
    assert!(
        b.v.firmware().status().reference_deg[1].abs() < 1e-9,
        "stale references → level"
    );
    assert!(b.run_until(2.0, |b| b.mode() == FlightMode::Landing));
}

#[test]
fn scripted_mission_in_the_csv() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../assets/scenarios/mission.txt"
    ))
    .expect("asset");
    let lines = script::parse("mission.txt", &text).expect("valid script");
    let mut v = Vehicle::new(&VehicleConfig {
        seed: 1,
        ..VehicleConfig::default()
    })
    .expect("valid");
    let mut out = Vec::new();
    let summary = script::run(&mut v, &lines, &mut out).expect("runs");
    assert!(summary.max_impact_mps < 1.0);
    let text = String::from_utf8(out).expect("utf-8");
    let mut modes = Vec::new();
    let mut distances = Vec::new();
    for row in text.lines().skip(1) {
        let f: Vec<&str> = row.split(',').collect();
        let mode: u8 = f[1].parse().expect("mode");
        if modes.last() != Some(&mode) {
            modes.push(mode);
        }
        let d: f64 = f[22].parse().expect("distance");
        if mode == 2 && distances.last() != Some(&d) {
            distances.push(d);
        }
    }
    assert_eq!(
        modes,
        vec![0, 1, 2, 3, 0],
        "Ground → Preflight → Tracking → Landing → Ground"
    );
    assert_eq!(distances, vec![1.5, 1.25, 1.0, 1.25], "proceed ×2, retreat");
}

/// SPEC §4's Armed state (issue 31): motors at idle on the floor, no controller; a
/// take-off from there; 10 s without one disarms by itself.
#[test]
fn armed_idles_on_the_floor_takes_off_and_disarms_by_itself() {
    let mut b = Bench::new(VehicleConfig::default());
    b.run(3.0);
    b.send(TokenId::Arm, 1);
    b.run(0.2);
    assert_eq!(b.mode(), FlightMode::Armed);
    let idle = hexa_sim::params::FirmwareParams::default().pwm_min_flying as u16;
    assert_eq!(b.v.pwm(), [idle; 6], "every motor at idle");
    assert_eq!(
        b.last.get(&TokenId::FlightMode),
        Some(&5),
        "fm 5 on the wire"
    );
    assert_eq!(b.last.get(&TokenId::MotorsArmed), Some(&1), "fa: motors on");
    b.run(2.0);
    assert!(
        b.v.truth().position.z > -0.02,
        "idle does not lift it: z {}",
        b.v.truth().position.z
    );
    // Take-off from Armed goes the usual way.
    b.send(TokenId::TakeOff, 1);
    assert!(b.run_until(0.5, |b| b.mode() == FlightMode::Preflight));
    assert!(b.run_until(5.0, |b| b.mode() == FlightMode::Tracking));
    // Disarming in the air is refused (the kill is the way to stop motors there).
    let rejected = b.v.firmware().commands().rejected;
    b.send(TokenId::Arm, 0);
    b.run(0.05);
    assert_eq!(b.mode(), FlightMode::Tracking);
    assert_eq!(b.v.firmware().commands().rejected, rejected + 1);
    assert_eq!(
        b.v.firmware().commands().last_reason,
        RejectReason::WrongState as u8
    );

    // Armed and left alone: Ground after 10 s, not before.
    let mut b = Bench::new(VehicleConfig::default());
    b.run(3.0);
    b.send(TokenId::Arm, 1);
    b.run(0.01);
    let armed_at = b.v.now().as_secs_f64();
    assert_eq!(b.mode(), FlightMode::Armed);
    b.run(9.8);
    assert_eq!(b.mode(), FlightMode::Armed, "still armed after 9.8 s");
    assert!(b.run_until(0.5, |b| b.mode() == FlightMode::Ground));
    let after = b.v.now().as_secs_f64() - armed_at;
    assert!((9.95..10.2).contains(&after), "disarmed after {after:.2} s");
    assert_eq!(b.v.pwm(), [1000; 6]);
    // Disarm: motors off at once.
    assert_eq!(b.arm(), FlightMode::Armed);
    b.send(TokenId::Arm, 0);
    b.v.step();
    assert_eq!((b.mode(), b.v.pwm()), (FlightMode::Ground, [1000; 6]));
}

/// Every safety rule of take-off holds for arm: refused on a flat pack with its
/// reason, killed from Armed, disarmed on link loss and on a battery that goes flat.
#[test]
fn arming_keeps_every_rule_of_take_off() {
    let mut b = Bench::new(VehicleConfig::default());
    b.v.apply_fault(Fault::Battery(20.4)); // 3.4 V a cell
    b.run(3.0);
    assert_eq!(b.arm(), FlightMode::Ground);
    assert_eq!(b.v.pwm(), [1000; 6]);
    assert_eq!(
        b.last.get(&TokenId::RejectCode),
        Some(&(RejectReason::Precondition as i32)),
        "refused with its reason on the wire"
    );

    // No heartbeat, no arming.
    let mut b = Bench::new(VehicleConfig::default());
    b.heartbeats = false;
    b.run(3.0);
    assert_eq!(b.arm(), FlightMode::Ground);

    // Kill from Armed: Ground in the same tick, the flag raised.
    let mut b = Bench::new(VehicleConfig::default());
    b.run(3.0);
    assert_eq!(b.arm(), FlightMode::Armed);
    b.send(TokenId::Kill, 1);
    b.v.step();
    assert_eq!((b.mode(), b.v.pwm()), (FlightMode::Ground, [1000; 6]));
    b.run(0.01);
    assert!(b.v.firmware().failsafe().contains(Failsafe::KILLED));
    // Arming again clears the kill flag, as a take-off does.
    assert_eq!(b.arm(), FlightMode::Armed);
    assert!(!b.v.firmware().failsafe().contains(Failsafe::KILLED));

    // Link lost while armed: disarmed within the link timeout.
    b.heartbeats = false;
    assert!(b.run_until(1.5, |b| b.mode() == FlightMode::Ground));
    assert!(b.v.firmware().failsafe().contains(Failsafe::LINK_LOST));

    // The pack goes flat while armed: disarmed, and the latch refuses a new arm.
    let mut b = Bench::new(VehicleConfig::default());
    b.run(3.0);
    b.send(TokenId::Arm, 1);
    b.run(0.1);
    b.v.apply_fault(Fault::Battery(20.4));
    assert!(b.run_until(3.0, |b| b.mode() == FlightMode::Ground));
    assert!(b.v.firmware().failsafe().contains(Failsafe::BATTERY_LOW));
    b.v.apply_fault(Fault::Battery(21.42)); // recovers at rest: still a flat pack
    b.run(5.0);
    assert_eq!(b.arm(), FlightMode::Ground);
    assert_eq!(
        b.v.firmware().commands().last_reason,
        RejectReason::Precondition as u8
    );
}

/// Issue 31: MAVSDK's flow — take off, wait for "in air", land — asks for the landing
/// the moment Tracking begins, while the vehicle may still sit on the floor below the
/// ultrasonic sensor's range. Before the fix seed 2 stayed in Landing with its motors
/// on for 40 s and more, its height estimate drifting up; now it is on the ground at once.
#[test]
fn a_landing_asked_as_tracking_begins_ends_on_the_floor() {
    for seed in [1, 2, 8] {
        let mut b = Bench::new(VehicleConfig {
            seed,
            ..VehicleConfig::default()
        });
        b.run(3.0);
        b.send(TokenId::Arm, 1);
        b.run(1.0);
        b.send(TokenId::TakeOff, 1);
        assert!(b.run_until(5.0, |b| b.mode() == FlightMode::Tracking));
        b.send(TokenId::Land, 1);
        assert!(b.run_until(0.2, |b| b.mode() == FlightMode::Landing));
        assert!(
            b.run_until(10.0, |b| b.mode() == FlightMode::Ground),
            "seed {seed}: still {:?}, truth z {:.2} m",
            b.mode(),
            b.v.truth().position.z
        );
        assert_eq!(b.v.pwm(), [1000; 6]);
        let up = -b.v.truth().position.z;
        assert!(
            up < 0.05,
            "seed {seed}: motors off {up:.2} m above the floor"
        );
    }
}

/// The other side of the rule above: an ultrasonic sensor that never answers (dead,
/// unplugged) is not taken for the floor while the vehicle flies. It takes off on
/// its other estimates, lands, and its motors stop only near the floor, never at
/// flight height.
#[test]
fn a_silent_sonar_is_not_taken_for_the_floor_in_the_air() {
    let mut config = VehicleConfig {
        seed: 3,
        ..VehicleConfig::default()
    };
    // Nothing in range, ever: every reading is "no echo".
    config.sensors.ultrasonic_min_m = 50.0;
    config.sensors.ultrasonic_max_m = 60.0;
    let mut b = Bench::new(config);
    b.run(3.0);
    b.send(TokenId::TakeOff, 1);
    assert!(b.run_until(5.0, |b| b.mode() == FlightMode::Tracking));
    b.run(6.0);
    let flying = -b.v.truth().position.z;
    b.send(TokenId::Land, 1);
    let mut lowest_cut = None;
    b.run_until(30.0, |b| {
        if b.mode() == FlightMode::Ground && lowest_cut.is_none() {
            lowest_cut = Some(-b.v.truth().position.z);
        }
        b.mode() == FlightMode::Ground
    });
    println!("flying at {flying:.2} m; motors stopped at {lowest_cut:?} m");
    if let Some(up) = lowest_cut {
        assert!(up < 0.1, "motors stopped {up:.2} m above the floor");
    }
}
