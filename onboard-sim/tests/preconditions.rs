//! Starting the motors is judged on valid measurements (issue 13): until the battery has
//! been measured it is unknown, and unknown refuses (reason 7), as does a low pack —
//! at once, not after the battery-low flag's 2 s debounce. The same for the sensors and
//! the heartbeat, which are never assumed at boot.

use hexa_protocol::{FlightMode, Link, Readiness, RejectReason, TokenId, push_token};
use hexa_sim::faults::Fault;
use hexa_sim::firmware::battery::VALID_READINGS;
use hexa_sim::{Vehicle, VehicleConfig};

fn vehicle(pack_volts: Option<f64>) -> Vehicle {
    let mut v = Vehicle::new(&VehicleConfig {
        seed: 3,
        ..VehicleConfig::default()
    })
    .expect("valid");
    if let Some(volts) = pack_volts {
        v.apply_fault(Fault::Battery(volts));
    }
    v
}

fn uplink(tokens: &[(TokenId, i32)]) -> Vec<u8> {
    let mut b = Vec::new();
    for (id, value) in tokens {
        push_token(&mut b, Link::Uplink, *id, *value, true).expect("in range");
    }
    b
}

/// `Hb` and `Ct` together at `at_s` after boot (heartbeats at 10 Hz before it); the
/// vehicle's answer: accepted, or the reason of the refusal.
fn take_off_at(v: &mut Vehicle, at_s: f64) -> Result<(), RejectReason> {
    let mut seq = 0;
    while v.now().as_secs_f64() < at_s - 1e-9 {
        if v.now().0.is_multiple_of(100_000) {
            seq += 1;
            v.receive(&uplink(&[(TokenId::Heartbeat, seq)]));
        }
        v.step();
    }
    let before = v.firmware().commands().clone();
    v.receive(&uplink(&[
        (TokenId::Heartbeat, seq + 1),
        (TokenId::TakeOff, 1),
    ]));
    let after = v.firmware().commands();
    if after.accepted > before.accepted {
        Ok(())
    } else {
        assert_eq!(after.rejected, before.rejected + 1);
        Err(RejectReason::from_wire(i32::from(after.last_reason)).unwrap_or(RejectReason::Unknown))
    }
}

#[test]
fn take_off_on_a_flat_pack_is_refused_from_boot_on() {
    for at in [0.0, 0.1, 1.0, 2.5, 5.0] {
        let mut v = vehicle(Some(20.4)); // 3.4 V per cell, below 3.5 V
        assert_eq!(
            take_off_at(&mut v, at),
            Err(RejectReason::Precondition),
            "take off at {at} s"
        );
        assert_eq!(v.firmware().state(), FlightMode::Ground);
        assert!(!v.firmware().readiness().contains(Readiness::BATTERY_OK));
        // Nothing spins up afterwards either.
        v.run_for(0.5);
        assert_eq!(v.firmware().state(), FlightMode::Ground, "at {at} s");
        assert!(v.pwm().iter().all(|p| *p <= 1000), "{:?}", v.pwm());
    }
}

#[test]
fn a_full_pack_is_unknown_until_measured_then_take_off_is_accepted() {
    // Before the gauge has its readings, the battery is unknown: refused.
    for at in [0.0, 0.1, 0.3] {
        let mut v = vehicle(None);
        assert_eq!(
            take_off_at(&mut v, at),
            Err(RejectReason::Precondition),
            "at {at} s"
        );
        assert!(!v.firmware().readiness().contains(Readiness::BATTERY_OK));
    }
    // The first moment the measured preconditions hold.
    let mut v = vehicle(None);
    let measured = Readiness(Readiness::BATTERY_OK.0 | Readiness::SENSORS_OK.0);
    let ready = v.run_until(2.0, |v| v.firmware().readiness().contains(measured));
    assert!(ready, "never ready: fp {:?}", v.firmware().readiness());
    let t_ready = v.now().as_secs_f64();
    // Battery readings at 10 Hz from boot: the gauge needs VALID_READINGS of them.
    let battery_wait = (VALID_READINGS - 1) as f64 * 0.1;
    assert!(
        (battery_wait - 0.002..=battery_wait + 0.01).contains(&t_ready),
        "ready at {t_ready:.3} s"
    );
    // From then on, with a heartbeat, take off is accepted and the motors spin up.
    let mut v = vehicle(None);
    assert_eq!(take_off_at(&mut v, t_ready), Ok(()));
    v.run_for(0.1);
    assert_eq!(v.firmware().state(), FlightMode::Preflight);
    let mut v = vehicle(None);
    assert_eq!(take_off_at(&mut v, 1.0), Ok(()));
}

#[test]
fn a_pack_that_sags_refuses_at_once_before_the_battery_low_flag() {
    let mut v = vehicle(None);
    // Heartbeats up to 3 s on a full pack: ready.
    let mut seq = 0;
    while v.now().as_secs_f64() < 3.0 {
        if v.now().0.is_multiple_of(100_000) {
            seq += 1;
            v.receive(&uplink(&[(TokenId::Heartbeat, seq)]));
        }
        v.step();
    }
    assert!(v.firmware().preconditions().may_start_motors());
    v.apply_fault(Fault::Battery(20.4));
    // One battery reading later (10 Hz) the take-off is refused, long before the flag.
    v.run_for(0.11);
    v.receive(&uplink(&[
        (TokenId::Heartbeat, seq + 1),
        (TokenId::TakeOff, 1),
    ]));
    assert_eq!(v.firmware().state(), FlightMode::Ground);
    assert_eq!(
        v.firmware().commands().last_reason,
        RejectReason::Precondition as u8
    );
    assert!(
        !v.firmware()
            .failsafe()
            .contains(hexa_protocol::Failsafe::BATTERY_LOW),
        "the flag is still debouncing"
    );
}

#[test]
fn the_heartbeat_and_sensors_are_not_assumed_at_boot() {
    let v = vehicle(None);
    let r = v.firmware().readiness();
    assert!(!r.contains(Readiness::HEARTBEAT), "{r:?}");
    assert!(!r.contains(Readiness::SENSORS_OK), "{r:?}");
    assert!(!r.contains(Readiness::BATTERY_OK), "{r:?}");
    assert!(!r.contains(Readiness::TARGET), "{r:?}");
    assert!(r.contains(Readiness::MOTORS_IDLE), "{r:?}");
    // Without heartbeats the sensors and battery become ready, the heartbeat does not.
    let mut v = vehicle(None);
    v.run_for(1.0);
    let r = v.firmware().readiness();
    assert!(r.contains(Readiness::SENSORS_OK) && r.contains(Readiness::BATTERY_OK));
    assert!(!r.contains(Readiness::HEARTBEAT));
    // A heartbeat more than 1 s old does not count.
    v.receive(&uplink(&[(TokenId::Heartbeat, 1)]));
    v.run_for(0.5);
    assert!(v.firmware().readiness().contains(Readiness::HEARTBEAT));
    v.run_for(0.6);
    assert!(!v.firmware().readiness().contains(Readiness::HEARTBEAT));
}
