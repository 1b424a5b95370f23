//! What the field's clients ask for when a vehicle appears and while it flies (SPEC §10,
//! issue 31), against a fake vehicle on a real UDP socket: QGroundControl's connect
//! requests, the landed state MAVSDK waits on, arming by MAV_CMD_COMPONENT_ARM_DISARM
//! through the one command contract, every COMMAND_LONG answered within 100 ms.

mod common;

use std::time::Instant;

use common::mavlink_rig::{acks, rig, texts};
use hexa_gcs::bridge::modes;
use hexa_protocol::{FlightMode, MotorState, Readiness};
use mavlink::dialects::common::{
    MISSION_REQUEST_LIST_DATA, MavCmd, MavLandedState, MavMessage, MavMissionType, MavModeFlag,
    MavResult, PARAM_REQUEST_READ_DATA,
};

const REQUEST: MavCmd = MavCmd::MAV_CMD_REQUEST_MESSAGE;
const ARM: MavCmd = MavCmd::MAV_CMD_COMPONENT_ARM_DISARM;

/// QGroundControl's requests at connect, read-only (no --mavlink-commands): each is
/// answered with an ACK and then what was asked for.
#[test]
fn a_connecting_client_gets_version_modes_missions_and_parameters() {
    let mut r = rig(false);
    r.run(0.3);
    r.command(REQUEST, 148.0, 0.0);
    let got = r.run(0.1);
    assert_eq!(acks(&got), vec![(REQUEST, MavResult::MAV_RESULT_ACCEPTED)]);
    let ack_at = got
        .iter()
        .position(|m| matches!(m, MavMessage::COMMAND_ACK(_)));
    let version_at = got
        .iter()
        .position(|m| matches!(m, MavMessage::AUTOPILOT_VERSION(_)));
    assert!(
        ack_at.is_some() && version_at > ack_at,
        "ACK, then AUTOPILOT_VERSION: {got:?}"
    );
    let Some(MavMessage::AUTOPILOT_VERSION(v)) = version_at.map(|i| &got[i]) else {
        panic!("{got:?}");
    };
    assert!(v.flight_sw_version != 0 && v.uid != 0, "{v:?}");
    #[allow(deprecated)]
    {
        r.command(REQUEST, 300.0, 0.0);
        let got = r.run(0.1);
        assert!(
            got.iter()
                .any(|m| matches!(m, MavMessage::PROTOCOL_VERSION(p) if p.max_version == 200)),
            "{got:?}"
        );
    }
    // The standard-modes microservice: one by one, then all.
    r.command(REQUEST, 435.0, 4.0);
    let got = r.run(0.1);
    let listed: Vec<(u8, u32, String)> = got
        .iter()
        .filter_map(|m| match m {
            MavMessage::AVAILABLE_MODES(a) => Some((
                a.mode_index,
                a.custom_mode,
                a.mode_name.to_str().unwrap_or("").to_owned(),
            )),
            _ => None,
        })
        .collect();
    assert_eq!(listed, vec![(4, 9, "Landing".to_owned())]);
    r.command(REQUEST, 435.0, 0.0);
    let got = r.run(0.1);
    let n = got
        .iter()
        .filter(|m| matches!(m, MavMessage::AVAILABLE_MODES(a) if a.number_modes == 6))
        .count();
    assert_eq!(n, 6);
    // What it does not have is said to be so.
    r.command(REQUEST, 397.0, 0.0);
    assert_eq!(
        acks(&r.run(0.1)),
        vec![(REQUEST, MavResult::MAV_RESULT_UNSUPPORTED)],
        "COMPONENT_METADATA"
    );
    // The mission list, for each plan type QGroundControl asks about: empty.
    for t in [
        MavMissionType::MAV_MISSION_TYPE_MISSION,
        MavMissionType::MAV_MISSION_TYPE_FENCE,
        MavMissionType::MAV_MISSION_TYPE_RALLY,
    ] {
        r.send(&MavMessage::MISSION_REQUEST_LIST(
            MISSION_REQUEST_LIST_DATA {
                target_system: 1,
                target_component: 1,
                mission_type: t,
            },
        ));
        let got = r.run(0.1);
        assert!(
            got.iter().any(|m| matches!(m, MavMessage::MISSION_COUNT(c)
                if c.count == 0 && c.mission_type == t && c.target_system == 255 && c.target_component == 190)),
            "{t:?}: {got:?}"
        );
    }
    // Parameters by index and by name, one count.
    let read = |index: i16, name: &str| {
        MavMessage::PARAM_REQUEST_READ(PARAM_REQUEST_READ_DATA {
            param_index: index,
            target_system: 1,
            target_component: 1,
            param_id: name.into(),
        })
    };
    r.send(&read(0, ""));
    r.send(&read(-1, "ATT_ROLL_D"));
    let got = r.run(0.1);
    let params: Vec<(String, u16, u16)> = got
        .iter()
        .filter_map(|m| match m {
            MavMessage::PARAM_VALUE(p) => Some((
                p.param_id.to_str().unwrap_or("").to_owned(),
                p.param_index,
                p.param_count,
            )),
            _ => None,
        })
        .collect();
    assert_eq!(
        params,
        vec![
            ("ATT_ROLL_P".to_owned(), 0, 18),
            ("ATT_ROLL_D".to_owned(), 2, 18)
        ]
    );
}

/// The 1 Hz round carries the landed state and the current mode; a mode change sends
/// them at once.
#[test]
fn the_landed_state_follows_the_mode_at_once() {
    let mut r = rig(false);
    // udpin answers whoever spoke: a ground station's hello.
    r.send(&MavMessage::HEARTBEAT(
        mavlink::dialects::common::HEARTBEAT_DATA::DEFAULT,
    ));
    let got = r.run(1.2);
    let landed = |got: &[MavMessage]| -> Vec<MavLandedState> {
        got.iter()
            .filter_map(|m| match m {
                MavMessage::EXTENDED_SYS_STATE(e) => Some(e.landed_state),
                _ => None,
            })
            .collect()
    };
    assert!(landed(&got).contains(&MavLandedState::MAV_LANDED_STATE_ON_GROUND));
    assert!(got.iter().any(|m| matches!(m, MavMessage::CURRENT_MODE(c)
        if c.custom_mode == modes::of(FlightMode::Ground).custom_mode)));
    r.mode = FlightMode::Tracking;
    r.motors = MotorState::Flying;
    let t0 = Instant::now();
    let mut seen = None;
    while t0.elapsed().as_secs_f64() < 0.5 && seen.is_none() {
        if landed(&r.run(0.02)).contains(&MavLandedState::MAV_LANDED_STATE_IN_AIR) {
            seen = Some(t0.elapsed().as_secs_f64());
        }
    }
    assert!(
        seen.is_some_and(|t| t < 0.2),
        "in air within the vehicle's next report, not the next second: {seen:?}"
    );
}

/// Arming is the contract's Arm: sent as `Ca1` where the vehicle would accept it,
/// refused with the reason where not; a disarm in the air is refused unless forced,
/// and forced it is the kill.
#[test]
fn arm_and_disarm_go_through_the_contract() {
    let mut r = rig(true);
    r.readiness = Readiness::all().with(Readiness::BATTERY_OK, false);
    r.run(0.3);
    r.command(ARM, 1.0, 0.0);
    let got = r.run(0.1);
    assert_eq!(acks(&got), vec![(ARM, MavResult::MAV_RESULT_DENIED)]);
    assert!(
        texts(&got).iter().any(|t| t.contains("battery")),
        "the reason: {:?}",
        texts(&got)
    );
    assert!(r.commands_sent().is_empty(), "{:?}", r.commands_sent());

    r.readiness = Readiness::all();
    r.run(0.2);
    r.command(ARM, 1.0, 0.0);
    assert_eq!(
        acks(&r.run(0.1)),
        vec![(ARM, MavResult::MAV_RESULT_ACCEPTED)]
    );
    assert!(
        r.commands_sent()[0].starts_with("Ca1"),
        "{:?}",
        r.commands_sent()
    );
    // The vehicle reports Armed: the heartbeat says armed, the landed state on ground.
    r.mode = FlightMode::Armed;
    r.motors = MotorState::Flying;
    let got = r.run(1.1);
    assert!(got.iter().any(|m| matches!(m, MavMessage::HEARTBEAT(h)
        if h.base_mode.contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED)
            && h.custom_mode == modes::of(FlightMode::Armed).custom_mode)));
    // Arming again is answered and sends nothing; disarming sends `Ca0`.
    r.command(ARM, 1.0, 0.0);
    assert_eq!(
        acks(&r.run(0.1)),
        vec![(ARM, MavResult::MAV_RESULT_ACCEPTED)]
    );
    assert_eq!(r.commands_sent().len(), 1);
    r.command(ARM, 0.0, 0.0);
    assert_eq!(
        acks(&r.run(0.1)),
        vec![(ARM, MavResult::MAV_RESULT_ACCEPTED)]
    );
    assert!(
        r.commands_sent()[1].starts_with("Ca0"),
        "{:?}",
        r.commands_sent()
    );

    // In the air: a plain disarm is refused and sends nothing; the forced one kills.
    r.mode = FlightMode::Tracking;
    r.run(0.2);
    r.command(ARM, 0.0, 0.0);
    let got = r.run(0.1);
    assert_eq!(acks(&got), vec![(ARM, MavResult::MAV_RESULT_DENIED)]);
    assert!(texts(&got).iter().any(|t| t.contains("in the air")));
    assert_eq!(r.commands_sent().len(), 2);
    // MAVProxy's `land`: DO_LAND_START to component 0 is the landing input.
    r.send(&MavMessage::COMMAND_LONG(
        mavlink::dialects::common::COMMAND_LONG_DATA {
            command: MavCmd::MAV_CMD_DO_LAND_START,
            target_system: 1,
            target_component: 0,
            ..mavlink::dialects::common::COMMAND_LONG_DATA::DEFAULT
        },
    ));
    assert_eq!(
        acks(&r.run(0.1)),
        vec![(
            MavCmd::MAV_CMD_DO_LAND_START,
            MavResult::MAV_RESULT_ACCEPTED
        )]
    );
    assert!(
        r.commands_sent()[2].starts_with("Cl1"),
        "{:?}",
        r.commands_sent()
    );
    r.command(ARM, 0.0, 21196.0);
    assert_eq!(
        acks(&r.run(0.1)),
        vec![(ARM, MavResult::MAV_RESULT_ACCEPTED)]
    );
    assert!(
        r.commands_sent()[3].starts_with("Kk1"),
        "{:?}",
        r.commands_sent()
    );

    // On the ground a disarm is answered: MAVSDK disarms after a landing the vehicle
    // already ended.
    r.mode = FlightMode::Ground;
    r.motors = MotorState::Off;
    r.run(0.2);
    let before = r
        .commands_sent()
        .iter()
        .filter(|c| !c.starts_with("Kk"))
        .count();
    r.command(ARM, 0.0, 0.0);
    assert_eq!(
        acks(&r.run(0.1)),
        vec![(ARM, MavResult::MAV_RESULT_ACCEPTED)]
    );
    let after = r
        .commands_sent()
        .iter()
        .filter(|c| !c.starts_with("Kk"))
        .count();
    assert_eq!(before, after);
}

/// Every COMMAND_LONG, known or not, allowed or not, is answered within 100 ms.
#[test]
fn every_command_long_is_answered_within_100_ms() {
    let mut r = rig(false);
    r.run(0.3);
    let commands = [
        (REQUEST, 148.0, 0.0),
        (REQUEST, 999.0, 0.0),
        (ARM, 1.0, 0.0),
        (MavCmd::MAV_CMD_NAV_TAKEOFF, 0.0, 0.0),
        (MavCmd::MAV_CMD_DO_SET_MODE, 1.0, 9.0),
        (MavCmd::MAV_CMD_SET_MESSAGE_INTERVAL, 30.0, 1e5),
        (MavCmd::MAV_CMD_PREFLIGHT_CALIBRATION, 1.0, 0.0),
        (MavCmd::MAV_CMD_DO_SET_SERVO, 1.0, 1500.0),
    ];
    let mut worst: f64 = 0.0;
    for (cmd, p1, p2) in commands {
        let t0 = Instant::now();
        r.command(cmd, p1, p2);
        let mut answered = false;
        while !answered && t0.elapsed().as_secs_f64() < 0.5 {
            answered = acks(&r.run(0.005)).iter().any(|(c, _)| *c == cmd);
        }
        let dt = t0.elapsed().as_secs_f64();
        assert!(
            answered && dt < 0.1,
            "{cmd:?}: answered {answered} after {dt:.3} s"
        );
        worst = worst.max(dt);
    }
    println!("slowest answer {:.1} ms", worst * 1000.0);
}
