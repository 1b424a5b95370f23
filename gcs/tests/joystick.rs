//! Joystick mapping (proptest) and stick safety with a fake device and a fake clock.

use hexa_gcs::joystick::gamepad::*;
use hexa_gcs::joystick::manual::{ManualControl, StickState, VehicleView};
use hexa_gcs::joystick::mapping::{AxisMapping, deadband, expo};
use hexa_gcs::joystick::{InputEvent, Mapping};
use hexa_protocol::{FlightMode, TokenId};
use proptest::prelude::*;

proptest! {
    #[test]
    fn deadband_and_expo_keep_sign_and_range(x in -1.0f32..=1.0, band in 0.0f32..0.5, e in 0.0f32..=1.0) {
        let d = deadband(x, band);
        prop_assert!((-1.0..=1.0).contains(&d));
        prop_assert!(d == 0.0 || d.signum() == x.signum());
        let y = expo(x, e);
        prop_assert!((-1.0..=1.0).contains(&y));
        prop_assert!(y == 0.0 || y.signum() == x.signum());
    }

    #[test]
    fn the_chain_is_monotonic_and_centre_maps_to_zero(
        a in -1.0f32..=1.0, b in -1.0f32..=1.0,
        band in 0.0f32..0.4, e in 0.0f32..=1.0, invert in any::<bool>(),
        centre in -0.2f32..0.2,
    ) {
        let m = AxisMapping { min: -1.0, centre, max: 1.0, invert, deadband: band, expo: e };
        prop_assert_eq!(m.apply(centre), 0.0);
        let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
        let (ylo, yhi) = (m.apply(lo), m.apply(hi));
        if invert { prop_assert!(ylo >= yhi); } else { prop_assert!(ylo <= yhi); }
        prop_assert!((-1.0..=1.0).contains(&ylo));
        // Full travel still reaches full output.
        prop_assert!((m.apply(1.0).abs() - 1.0).abs() < 1e-5);
        prop_assert!((m.apply(-1.0).abs() - 1.0).abs() < 1e-5);
    }
}

#[test]
fn calibration_uses_each_side_of_the_centre() {
    let m = AxisMapping {
        min: 0.1,
        centre: 0.5,
        max: 0.7,
        invert: false,
        deadband: 0.0,
        expo: 0.0,
    };
    assert_eq!(m.apply(0.5), 0.0);
    assert!((m.apply(0.7) - 1.0).abs() < 1e-6);
    assert!((m.apply(0.1) + 1.0).abs() < 1e-6);
    assert!((m.apply(0.6) - 0.5).abs() < 1e-6);
    assert_eq!(m.apply(f32::NAN), 0.0);
}

const DEV: usize = 3;

fn ev_axes(roll: f32, pitch: f32, yaw: f32, throttle: f32) -> Vec<InputEvent> {
    vec![
        InputEvent::Axis {
            device: DEV,
            axis: AXIS_RIGHT_X,
            value: roll,
        },
        InputEvent::Axis {
            device: DEV,
            axis: AXIS_RIGHT_Y,
            value: pitch,
        },
        InputEvent::Axis {
            device: DEV,
            axis: AXIS_LEFT_X,
            value: yaw,
        },
        InputEvent::Axis {
            device: DEV,
            axis: AXIS_LEFT_Y,
            value: throttle,
        },
    ]
}

fn manual_at(collective: f64) -> VehicleView {
    VehicleView {
        mode: Some(FlightMode::Manual),
        collective_us: Some(collective),
    }
}

fn live_control() -> ManualControl {
    let mut m = ManualControl::new(Mapping::default());
    let mut ev = vec![InputEvent::Connected {
        device: DEV,
        name: "pad".into(),
    }];
    ev.extend(ev_axes(0.0, 0.0, 0.0, -1.0)); // centred, throttle low
    m.update(0.0, &ev, &VehicleView::default());
    assert_eq!(m.state(), StickState::Live);
    m
}

fn ids(out: &[(TokenId, i32)]) -> Vec<TokenId> {
    out.iter().map(|c| c.0).collect()
}

#[test]
fn in_manual_sends_rx_ry_rz_tc_at_25_hz_and_only_there() {
    let mut m = live_control();
    let v = manual_at(1500.0);
    let mut sent = 0;
    for k in 0..100 {
        let out = m.update(f64::from(k) * 0.01, &ev_axes(0.5, 0.0, 0.0, 0.25), &v);
        if !out.is_empty() {
            assert_eq!(
                ids(&out),
                vec![
                    TokenId::ManualRoll,
                    TokenId::ManualPitch,
                    TokenId::ManualYawRate,
                    TokenId::ManualThrottle
                ]
            );
            sent += 1;
        }
    }
    assert!((24..=26).contains(&sent), "{sent} sends in 1 s");
    let tracking = VehicleView {
        mode: Some(FlightMode::Tracking),
        collective_us: Some(1500.0),
    };
    assert!(
        m.update(5.0, &ev_axes(0.5, 0.0, 0.0, 0.25), &tracking)
            .is_empty(),
        "nothing outside Manual"
    );
}

#[test]
fn unplug_in_manual_sends_neutral_at_once_and_lands_after_2_s() {
    let mut m = live_control();
    let v = manual_at(1540.0);
    m.update(0.0, &ev_axes(0.8, -0.6, 0.3, 0.3), &v);
    let out = m.update(0.02, &[InputEvent::Disconnected { device: DEV }], &v);
    assert_eq!(
        out,
        vec![
            (TokenId::ManualRoll, 0),
            (TokenId::ManualPitch, 0),
            (TokenId::ManualYawRate, 0),
            (TokenId::ManualThrottle, 1540)
        ],
        "neutral within the same update, collective held"
    );
    let mut landed_at = None;
    for k in 1..300 {
        let t = 0.02 + f64::from(k) * 0.01;
        let out = m.update(t, &[], &v);
        assert!(
            !out.iter().any(|c| matches!(
                c.0,
                TokenId::ManualRoll
                    | TokenId::ManualPitch
                    | TokenId::ManualYawRate
                    | TokenId::ManualThrottle
            )),
            "no stale value after unplug"
        );
        if out.contains(&(TokenId::Land, 1)) {
            landed_at = Some(t);
        }
    }
    let t = landed_at.expect("landing sent");
    assert!((2.0..2.05).contains(&(t - 0.02)), "land after {t} s");
}

#[test]
fn replug_with_a_stick_deflected_sends_nothing_until_centred() {
    let mut m = live_control();
    let v = manual_at(1500.0);
    m.update(0.0, &[InputEvent::Disconnected { device: DEV }], &v);
    let mut ev = vec![InputEvent::Connected {
        device: DEV,
        name: "pad".into(),
    }];
    ev.extend(ev_axes(1.0, 0.0, 0.0, 0.9)); // full roll, throttle high
    for k in 0..200 {
        let out = m.update(
            1.0 + f64::from(k) * 0.01,
            if k == 0 { &ev } else { &[] },
            &v,
        );
        assert!(
            out.iter().all(|c| c.0 == TokenId::Land),
            "nothing but the unplug landing: {out:?}"
        );
    }
    assert_eq!(m.state(), StickState::WaitingForCentre);
    m.update(3.5, &ev_axes(0.0, 0.0, 0.0, 0.9), &v);
    assert_eq!(
        m.state(),
        StickState::WaitingForCentre,
        "throttle still high"
    );
    m.update(3.6, &ev_axes(0.0, 0.0, 0.0, -1.0), &v);
    assert_eq!(m.state(), StickState::Live);
    let out = m.update(3.7, &[], &v);
    assert_eq!(out.len(), 4, "sends again once centred: {out:?}");
}

#[test]
fn entering_manual_needs_the_throttle_near_the_collective() {
    let mut m = live_control();
    let tracking = |c| VehicleView {
        mode: Some(FlightMode::Tracking),
        collective_us: Some(c),
    };
    // Throttle stick at −1 → 1000 µs: far from a 1555 µs hover.
    let out = m.update(
        0.1,
        &[InputEvent::Button {
            device: DEV,
            button: BUTTON_SELECT,
            pressed: true,
        }],
        &tracking(1555.0),
    );
    assert!(out.is_empty(), "refused: throttle far from collective");
    m.update(
        0.2,
        &[InputEvent::Button {
            device: DEV,
            button: BUTTON_SELECT,
            pressed: false,
        }],
        &tracking(1555.0),
    );
    // 1555 µs ↔ fraction 0.694 ↔ stick 0.3875 (no expo/deadband on throttle).
    m.update(0.3, &ev_axes(0.0, 0.0, 0.0, 0.3875), &tracking(1555.0));
    let mut ev = vec![InputEvent::Button {
        device: DEV,
        button: BUTTON_SELECT,
        pressed: true,
    }];
    ev.extend(ev_axes(0.0, 0.0, 0.0, 0.3875));
    let out = m.update(0.4, &ev, &tracking(1555.0));
    assert_eq!(out, vec![(TokenId::Manual, 1)]);
}

#[test]
fn kill_needs_both_buttons_together() {
    let mut m = live_control();
    let v = manual_at(1500.0);
    let b = |button, pressed| InputEvent::Button {
        device: DEV,
        button,
        pressed,
    };
    assert!(
        m.update(0.1, &[b(BUTTON_LEFT_TRIGGER, true)], &v)
            .iter()
            .all(|c| c.0 != TokenId::Kill)
    );
    let out = m.update(0.2, &[b(BUTTON_RIGHT_TRIGGER, true)], &v);
    assert!(out.contains(&(TokenId::Kill, 1)));
    let out = m.update(0.3, &[], &v);
    assert!(!out.contains(&(TokenId::Kill, 1)), "once per press");
}
