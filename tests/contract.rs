//! The command contract, both sides: the station offers a flight command exactly when
//! the vehicle accepts it.
//!
//! 1. Every flight mode × every combination of the reported facts (`fp`, 32 values) ×
//!    every input: the firmware's decision (its readiness through `Preconditions::judge`
//!    and the table) against the station's buttons as drawn, fed the vehicle's bytes for
//!    the same `fm` and `fp`.
//! 2. A seeded flight through the reachable cases (boot, no heartbeat, motor test,
//!    arm, take-off from Armed, Tracking, Manual with and without the target, landing, a flat pack):
//!    whenever the station's telemetry shows the firmware's current mode and readiness,
//!    each input is sent to a copy of the vehicle, and it must be accepted exactly when
//!    the station enables it.
//! 3. A firmware whose IMU never reports, which no simulated vehicle can reach.

use std::collections::BTreeSet;

use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT as _, Queryable as _};
use hexa_gcs::commands::enabled;
use hexa_gcs::link::LinkState;
use hexa_gcs::store::TelemetryStore;
use hexa_gcs::ui::commands::{flight_buttons_ui, kill_button_ui};
use hexa_protocol::fsm::{Input, Preconditions, transition};
use hexa_protocol::{Decoder, FlightMode, Link, Readiness, TokenId, push_token};
use hexa_sim::clock::Micros;
use hexa_sim::faults::Fault;
use hexa_sim::firmware::Firmware;
use hexa_sim::hal::Sample;
use hexa_sim::params::FirmwareParams;
use hexa_sim::{LinkConfig, Vehicle, VehicleConfig};

/// The station's telemetry after the vehicle's downlink bytes for `fm` and `fp`, as the
/// firmware's encoder writes them, went through the station's decoder.
fn store_from_the_wire(mode: FlightMode, fp: Readiness) -> TelemetryStore {
    let mut wire = Vec::new();
    for (id, value) in [
        (TokenId::FlightMode, mode as i32),
        (TokenId::Readiness, i32::from(fp.0)),
    ] {
        push_token(&mut wire, Link::Downlink, id, value, true).expect("in range");
    }
    let mut store = TelemetryStore::with_cap(64);
    let mut dec = Decoder::downlink();
    dec.feed(&wire, |r| {
        let tok = r.expect("the vehicle's own bytes decode");
        store.record(0.0, tok.id, tok.value);
    });
    store
}

/// The label of the station's button for `input`.
fn label_of(input: Input) -> &'static str {
    if input == Input::Kill {
        return "KILL";
    }
    hexa_gcs::commands::BUTTONS
        .iter()
        .find(|b| b.input == input)
        .map(|b| b.label)
        .expect("every flight input has a button")
}

/// Every flight mode × every value of the reported facts (`fp`) × every input: the
/// station's buttons as drawn (egui, read back through the accessibility tree), fed the
/// bytes the vehicle sends, against the vehicle's table judged on the same facts.
#[test]
fn every_mode_fact_combination_and_input_agrees() {
    let mut checked = 0;
    for mode in FlightMode::ALL {
        for bits in 0..=Readiness::all().0 {
            let fp = Readiness(bits);
            let store = store_from_the_wire(mode, fp);
            let mut h = Harness::builder()
                .with_size(egui::vec2(900.0, 120.0))
                .build_ui_state(
                    |ui, store: &mut TelemetryStore| {
                        ui.horizontal_wrapped(|ui| {
                            kill_button_ui(ui);
                            flight_buttons_ui(ui, store, LinkState::Connected);
                        });
                    },
                    store,
                );
            h.run();
            for input in Input::ALL {
                // The firmware: `Firmware::preconditions` is exactly this call on its
                // own readiness (the seeded test below checks it end to end).
                let vehicle = transition(mode, input, &Preconditions::judge(Some(fp), true));
                let label = label_of(input);
                let drawn_enabled = !h.get_by_label(label).accesskit_node().is_disabled();
                assert_eq!(
                    vehicle.is_ok(),
                    drawn_enabled,
                    "{mode:?} fp {bits:#07b} {input:?} ('{label}'): vehicle {vehicle:?}"
                );
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 6 * 32 * 9);
}

fn uplink(id: TokenId, value: i32) -> Vec<u8> {
    let mut b = Vec::new();
    push_token(&mut b, Link::Uplink, id, value, true).expect("in range");
    b
}

/// Whether a copy of the firmware accepts `input` at `now`.
fn firmware_accepts(fw: &Firmware, now: Micros, input: Input) -> bool {
    let mut copy = fw.clone();
    let before = copy.commands().accepted;
    let (id, value) = input.token();
    copy.on_uplink(&uplink(id, value), now);
    copy.commands().accepted > before
}

/// If the station's telemetry shows the firmware's current mode and readiness, check
/// every input both ways; returns whether it did.
fn compare(fw: &Firmware, now: Micros, store: &TelemetryStore) -> bool {
    let shown_mode = hexa_gcs::commands::mode(store);
    let shown_fp = hexa_gcs::commands::readiness(store);
    if shown_mode != Some(fw.state()) || shown_fp != Some(fw.readiness()) {
        return false; // telemetry not caught up with a change yet
    }
    for input in Input::ALL {
        assert_eq!(
            firmware_accepts(fw, now, input),
            enabled(store, LinkState::Connected, input),
            "t {:.3} s: {:?} fp {:#07b} {input:?}",
            now.as_secs_f64(),
            fw.state(),
            fw.readiness().0
        );
    }
    true
}

/// A firmware whose IMU never reports (no vehicle can be put in that state): battery
/// and heartbeat fine, sensors not; starting the motors is neither offered nor accepted.
#[test]
fn a_firmware_without_sensors_is_not_offered_take_off() {
    let mut fw = Firmware::new(&FirmwareParams::default(), LinkConfig::default());
    let mut store = TelemetryStore::with_cap(10_000);
    let mut compared = 0;
    for ms in 1..=3000u64 {
        let now = Micros(ms * 1000);
        if ms % 100 == 1 {
            fw.on_sample(&Sample::Battery {
                t: now,
                cells: [4.1; 6],
            });
            fw.on_uplink(&uplink(TokenId::Heartbeat, ms as i32), now);
        }
        fw.tick(now);
        // A second of line time each millisecond: every queued frame goes out now.
        let mut wire = Vec::new();
        fw.transmit(1.0, &mut |b| wire.extend_from_slice(b));
        let mut dec = Decoder::downlink();
        dec.feed(&wire, |r| {
            if let Ok(tok) = r {
                store.record(now.as_secs_f64(), tok.id, tok.value);
            }
        });
        if ms >= 500 && compare(&fw, now, &store) {
            compared += 1;
        }
    }
    let r = fw.readiness();
    assert!(r.contains(Readiness::BATTERY_OK) && r.contains(Readiness::HEARTBEAT));
    assert!(!r.contains(Readiness::SENSORS_OK));
    assert!(!enabled(&store, LinkState::Connected, Input::TakeOff));
    assert!(compared > 2000, "{compared} comparisons");
}

#[test]
fn a_seeded_flight_never_offers_what_the_vehicle_refuses() {
    let mut v = Vehicle::new(&VehicleConfig {
        seed: 12,
        ..VehicleConfig::default()
    })
    .expect("valid");
    let mut dec = Decoder::downlink();
    let mut store = TelemetryStore::with_cap(100_000);
    let mut wire = Vec::new();
    let mut seen: BTreeSet<(u8, u8)> = BTreeSet::new();
    let mut agreed = 0usize;
    let mut take_off = (0usize, 0usize); // (offered, not offered)
    let mut seq = 0;
    for ms in 0..40_000u64 {
        let t = ms as f64 / 1000.0;
        // Heartbeats from 1.5 s (before: the vehicle has none), except 24–26 s.
        if ms >= 1500 && ms % 100 == 0 && !(24_000..26_000).contains(&ms) {
            seq += 1;
            v.receive(&uplink(TokenId::Heartbeat, seq));
        }
        let script: &[(u64, TokenId, i32)] = &[
            (3000, TokenId::MotorTest, 1),
            (4000, TokenId::MotorTest, 0),
            // Armed for half a second, then the take-off from there.
            (4500, TokenId::Arm, 1),
            (5000, TokenId::TakeOff, 1),
            (14_000, TokenId::Manual, 1),
            (17_000, TokenId::Manual, 0),
            (21_000, TokenId::Land, 1),
        ];
        for (at, id, value) in script {
            if *at == ms {
                v.receive(&uplink(*id, *value));
            }
        }
        // Fresh Manual references while in Manual (the vehicle levels after 0.5 s).
        if v.firmware().state() == FlightMode::Manual && ms % 50 == 0 {
            for id in [
                TokenId::ManualRoll,
                TokenId::ManualPitch,
                TokenId::ManualYawRate,
            ] {
                v.receive(&uplink(id, 0));
            }
        }
        // The camera goes blind for a while in Manual: leaving Manual then lands.
        if ms == 15_000 {
            v.apply_fault(Fault::VisionDrop(1.5));
        }
        if ms == 30_000 {
            v.apply_fault(Fault::Battery(20.4));
        }
        v.step();
        v.take_transmitted(&mut wire);
        dec.feed(&wire, |r| {
            if let Ok(tok) = r {
                store.record(t, tok.id, tok.value);
            }
        });
        wire.clear();
        // Every tick while the sensors come up, then every 20 ms.
        if ms >= 200 && ms % 20 != 0 {
            continue;
        }
        let fw = v.firmware();
        if !compare(fw, v.now(), &store) {
            continue;
        }
        seen.insert((fw.state() as u8, fw.readiness().0));
        agreed += 1;
        if fw.state() == FlightMode::Ground {
            if enabled(&store, LinkState::Connected, Input::TakeOff) {
                take_off.0 += 1;
            } else {
                take_off.1 += 1;
            }
        }
    }
    let modes: BTreeSet<u8> = seen.iter().map(|(m, _)| *m).collect();
    assert_eq!(modes.len(), 6, "every mode visited: {seen:?}");
    assert!(
        take_off.0 > 0 && take_off.1 > 0,
        "take off offered and refused: {take_off:?}"
    );
    let has = |m: FlightMode, f: Readiness, on: bool| {
        seen.iter()
            .any(|(sm, fp)| *sm == m as u8 && Readiness(*fp).contains(f) == on)
    };
    // On the floor the camera cannot see the target: the target bit is walked in Manual.
    // The sensors are ready from the first millisecond: their absence is the test above.
    for (f, name) in [
        (Readiness::BATTERY_OK, "battery ok"),
        (Readiness::HEARTBEAT, "heartbeat"),
        (Readiness::MOTORS_IDLE, "motors idle"),
    ] {
        assert!(
            has(FlightMode::Ground, f, false),
            "Ground without {name}: {seen:?}"
        );
        assert!(
            has(FlightMode::Ground, f, true),
            "Ground with {name}: {seen:?}"
        );
    }
    assert!(has(FlightMode::Manual, Readiness::TARGET, true), "{seen:?}");
    assert!(
        has(FlightMode::Manual, Readiness::TARGET, false),
        "{seen:?}"
    );
    assert!(agreed > 1500, "{agreed} moments compared");
}
