//! The MAVLink bridge against a fake vehicle, on a real UDP socket with the `mavlink`
//! crate as the client: bytes from the network never panic and never command the
//! vehicle; MANUAL_CONTROL goes through the joystick's safety; modes map onto the
//! contract's inputs; refused gains answer with the value in effect.

mod common;

use common::mavlink_rig::{acks, custom, manual, rig, rig_on, texts};
use hexa_gcs::bridge::Mode;
use hexa_gcs::joystick::manual::StickState;
use std::time::Duration;

use hexa_protocol::{FlightMode, MotorState};
use mavlink::MavHeader;
use mavlink::dialects::common::{COMMAND_LONG_DATA, MavCmd, MavMessage, MavResult, PARAM_SET_DATA};
use proptest::prelude::*;

#[test]
fn the_client_is_answered_and_a_mode_request_becomes_the_contracts_input() {
    let mut r = rig(true);
    r.mode = FlightMode::Tracking;
    r.motors = MotorState::Flying;
    let got = r.run(0.3);
    assert!(
        got.is_empty(),
        "udpin: nobody to answer before a client speaks"
    );
    r.send(&MavMessage::HEARTBEAT(
        mavlink::dialects::common::HEARTBEAT_DATA::DEFAULT,
    ));
    let got = r.run(1.1);
    assert!(
        got.iter().any(|m| matches!(m, MavMessage::HEARTBEAT(_))),
        "udpin answers once a client has spoken: {got:?}"
    );
    // Tracking → Landing: the landing input, as the Land button sends it.
    r.command(
        MavCmd::MAV_CMD_DO_SET_MODE,
        1.0,
        custom(FlightMode::Landing),
    );
    let got = r.run(0.2);
    assert_eq!(
        acks(&got),
        vec![(MavCmd::MAV_CMD_DO_SET_MODE, MavResult::MAV_RESULT_ACCEPTED)]
    );
    assert_eq!(r.commands_sent().len(), 1, "{:?}", r.commands_sent());
    assert!(r.commands_sent()[0].starts_with("Cl1"));
    // Tracking → Preflight: no input leads there.
    r.command(
        MavCmd::MAV_CMD_DO_SET_MODE,
        1.0,
        custom(FlightMode::Preflight),
    );
    let got = r.run(0.2);
    assert_eq!(
        acks(&got),
        vec![(MavCmd::MAV_CMD_DO_SET_MODE, MavResult::MAV_RESULT_DENIED)]
    );
    assert!(
        texts(&got)
            .iter()
            .any(|t| t.contains("no command leads from Tracking to Preflight")),
        "{:?}",
        texts(&got)
    );
    // Manual needs the MAVLink stick stream first (the joystick's rule).
    r.command(MavCmd::MAV_CMD_DO_SET_MODE, 1.0, custom(FlightMode::Manual));
    let got = r.run(0.2);
    assert_eq!(
        acks(&got),
        vec![(
            MavCmd::MAV_CMD_DO_SET_MODE,
            MavResult::MAV_RESULT_TEMPORARILY_REJECTED
        )]
    );
    // An unsupported command is said to be so, and changes nothing.
    r.command(MavCmd::MAV_CMD_DO_SET_SERVO, 1.0, 1500.0);
    let got = r.run(0.2);
    assert_eq!(
        acks(&got),
        vec![(
            MavCmd::MAV_CMD_DO_SET_SERVO,
            MavResult::MAV_RESULT_UNSUPPORTED
        )]
    );
    assert_eq!(r.commands_sent().len(), 1);
    // The console shows the MAVLink request like the station's own.
    assert!(
        r.station
            .console
            .iter()
            .any(|l| l.raw.starts_with("MAVLink 255/190")
                && l.decoded.contains("DO_SET_MODE: accepted")),
        "console"
    );
}

#[test]
fn manual_control_goes_through_the_joysticks_safety() {
    let mut r = rig(true);
    r.mode = FlightMode::Manual;
    r.motors = MotorState::Flying;
    r.run(0.2);
    // Full right roll before the sticks were ever centred: nothing goes out.
    for _ in 0..10 {
        r.send(&manual(0, 1000, 500, 0));
        r.run(0.04);
    }
    assert!(
        !r.commands_sent()
            .iter()
            .any(|c| c.starts_with('R') || c.starts_with('T')),
        "a stream that never showed centred sticks and low throttle sends nothing: {:?}",
        r.commands_sent()
    );
    // Centred, throttle low: live. Then a small roll within the deadband is zero.
    for _ in 0..5 {
        r.send(&manual(0, 0, 0, 0));
        r.run(0.04);
    }
    for _ in 0..10 {
        r.send(&manual(0, 30, 500, 0));
        r.run(0.04);
    }
    let sent = r.commands_sent();
    assert!(sent.iter().any(|c| c.starts_with("Rx0")), "{sent:?}");
    assert!(
        sent.iter().any(|c| c.starts_with("Tc1400")),
        "z 500 = mid throttle: {sent:?}"
    );
    // Full right roll now reaches the vehicle as 25°.
    for _ in 0..5 {
        r.send(&manual(0, 1000, 500, 0));
        r.run(0.04);
    }
    assert!(r.commands_sent().iter().any(|c| c.starts_with("Rx2500")));
    // The client goes quiet: its last sticks hold until 0.5 s after its last message
    // (as a joystick's do), then neutral attitude holding the collective, then nothing.
    r.run(0.8);
    let sent = r.commands_sent();
    let tail: Vec<&str> = sent[sent.len() - 4..]
        .iter()
        .map(|c| &c[..c.find('*').unwrap_or(c.len())])
        .collect();
    assert_eq!(tail, ["Rx0", "Ry0", "Rz0", "Tc1400"], "{sent:?}");
    let n = sent.len();
    r.run(0.3);
    assert_eq!(r.commands_sent().len(), n, "nothing after neutral");
}

#[test]
fn manual_by_mavlink_needs_its_stream_at_the_collective_and_no_live_station_joystick() {
    let mut r = rig(true);
    r.mode = FlightMode::Tracking;
    r.motors = MotorState::Flying;
    r.run(0.2);
    // The stream goes live (centred, low), then its throttle meets the collective (1400).
    for z in [0, 0, 0, 500, 500, 500] {
        r.send(&manual(0, 0, z, 0));
        r.run(0.04);
    }
    r.stick = StickState::Live;
    r.send(&manual(0, 0, 500, 0));
    r.command(MavCmd::MAV_CMD_DO_SET_MODE, 1.0, custom(FlightMode::Manual));
    let got = r.run(0.1);
    assert_eq!(
        acks(&got),
        vec![(MavCmd::MAV_CMD_DO_SET_MODE, MavResult::MAV_RESULT_DENIED)]
    );
    assert!(
        texts(&got)[0].contains("the station's joystick is live"),
        "{:?}",
        texts(&got)
    );
    r.stick = StickState::Absent;
    r.send(&manual(0, 0, 500, 0));
    r.command(MavCmd::MAV_CMD_DO_SET_MODE, 1.0, custom(FlightMode::Manual));
    let got = r.run(0.1);
    assert_eq!(
        acks(&got),
        vec![(MavCmd::MAV_CMD_DO_SET_MODE, MavResult::MAV_RESULT_ACCEPTED)]
    );
    assert!(
        r.commands_sent().iter().any(|c| c.starts_with("Cm1")),
        "{:?}",
        r.commands_sent()
    );
}

#[test]
fn without_a_vehicle_link_commands_are_denied_not_postponed() {
    let mut r = rig(true);
    r.run(0.2);
    // As in a replay: the store has telemetry, the station has no link.
    r.station.disconnect();
    for cmd in [
        MavCmd::MAV_CMD_NAV_TAKEOFF,
        MavCmd::MAV_CMD_DO_FLIGHTTERMINATION,
    ] {
        r.command(cmd, 1.0, 0.0);
    }
    let got = r.run(0.2);
    assert_eq!(
        acks(&got),
        vec![
            (MavCmd::MAV_CMD_NAV_TAKEOFF, MavResult::MAV_RESULT_DENIED),
            (
                MavCmd::MAV_CMD_DO_FLIGHTTERMINATION,
                MavResult::MAV_RESULT_DENIED
            ),
        ]
    );
    assert!(
        texts(&got)[0].contains("no vehicle link"),
        "{:?}",
        texts(&got)
    );
}

#[test]
fn a_refused_gain_is_answered_with_the_value_in_effect() {
    let mut r = rig(true);
    r.run(0.2);
    r.send(&MavMessage::PARAM_SET(PARAM_SET_DATA {
        param_value: 0.0,
        target_system: 1,
        target_component: 1,
        param_id: "ATT_ROLL_P".into(),
        ..PARAM_SET_DATA::DEFAULT
    }));
    let got = r.run(0.2);
    let values: Vec<f32> = got
        .iter()
        .filter_map(|m| match m {
            MavMessage::PARAM_VALUE(p) => Some(p.param_value),
            _ => None,
        })
        .collect();
    assert_eq!(values, vec![4.0], "P = 0 refused: the vehicle's 4.0 stays");
    assert!(
        texts(&got)
            .iter()
            .any(|t| t.contains("refused") && t.contains("P = 0")),
        "{:?}",
        texts(&got)
    );
    assert!(r.commands_sent().is_empty(), "{:?}", r.commands_sent());
}

#[test]
fn without_mavlink_commands_nothing_reaches_the_vehicle() {
    let mut r = rig(false);
    r.run(0.2);
    r.command(MavCmd::MAV_CMD_NAV_TAKEOFF, 0.0, 0.0);
    r.command(MavCmd::MAV_CMD_DO_FLIGHTTERMINATION, 1.0, 0.0);
    r.send(&MavMessage::PARAM_SET(PARAM_SET_DATA {
        param_value: 5.0,
        target_system: 1,
        target_component: 1,
        param_id: "ATT_ROLL_P".into(),
        ..PARAM_SET_DATA::DEFAULT
    }));
    let mut got = Vec::new();
    for _ in 0..5 {
        r.send(&manual(0, 0, 0, 0));
        got.extend(r.run(0.02));
    }
    got.extend(r.run(0.3));
    assert_eq!(
        acks(&got),
        vec![
            (MavCmd::MAV_CMD_NAV_TAKEOFF, MavResult::MAV_RESULT_DENIED),
            (
                MavCmd::MAV_CMD_DO_FLIGHTTERMINATION,
                MavResult::MAV_RESULT_DENIED
            ),
        ]
    );
    assert!(r.commands_sent().is_empty(), "{:?}", r.commands_sent());
    assert!(texts(&got).iter().any(|t| t.contains("--mavlink-commands")));
}

#[test]
fn a_tcp_client_gets_the_telemetry_and_is_heard() {
    use std::io::{Read, Write};
    let mut r = rig_on(Mode::TcpIn, true);
    r.mode = FlightMode::Tracking;
    r.motors = MotorState::Flying;
    let mut tcp = std::net::TcpStream::connect(r.to).expect("connect");
    tcp.set_read_timeout(Some(Duration::from_millis(20)))
        .expect("timeout");
    r.run(1.2);
    let mut bytes = Vec::new();
    let mut buf = [0u8; 4096];
    while let Ok(n) = tcp.read(&mut buf) {
        if n == 0 {
            break;
        }
        bytes.extend_from_slice(&buf[..n]);
    }
    let (got, _) = hexa_gcs::bridge::transport::parse_datagram(&bytes);
    assert!(
        got.iter()
            .any(|(_, m)| matches!(m, MavMessage::HEARTBEAT(h) if h.custom_mode == custom(FlightMode::Tracking) as u32)),
        "a TCP client gets the heartbeat: {} messages",
        got.len()
    );
    // A request over TCP, split in two writes with garbage before it.
    let mut frame = b"garbage".to_vec();
    mavlink::write_v2_msg(
        &mut frame,
        MavHeader {
            system_id: 255,
            component_id: 190,
            sequence: 0,
        },
        &MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            command: MavCmd::MAV_CMD_NAV_LAND,
            target_system: 1,
            ..COMMAND_LONG_DATA::DEFAULT
        }),
    )
    .expect("encode");
    let (a, b) = frame.split_at(12);
    tcp.write_all(a).expect("write");
    r.run(0.1);
    tcp.write_all(b).expect("write");
    r.run(0.3);
    assert_eq!(r.commands_sent().len(), 1, "{:?}", r.commands_sent());
    assert!(r.commands_sent()[0].starts_with("Cl1"));
    assert_eq!(r.bridge.clients(r.station.clock.now()).count(), 1);
}

/// A valid MAVLink 2 COMMAND_LONG (take-off, for us) to corrupt.
fn takeoff_frame() -> Vec<u8> {
    let mut frame = Vec::new();
    let header = MavHeader {
        system_id: 255,
        component_id: 190,
        sequence: 0,
    };
    let msg = MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
        command: MavCmd::MAV_CMD_NAV_TAKEOFF,
        target_system: 1,
        ..COMMAND_LONG_DATA::DEFAULT
    });
    mavlink::write_v2_msg(&mut frame, header, &msg).expect("encode");
    frame
}

/// How long the bridge's reader thread may take to count a datagram.
const COUNTED_WITHIN: Duration = Duration::from_secs(2);

/// Send `datagram` and wait for the bridge to have counted it as garbage (stepping the
/// station meanwhile); whether it was, and the messages it parsed from it.
fn send_and_count(r: &mut common::mavlink_rig::Rig, datagram: &[u8]) -> (bool, u64) {
    let before = r.bridge.totals();
    r.client.send_to(datagram, r.to).expect("send");
    let start = std::time::Instant::now();
    loop {
        r.run(0.005);
        let now = r.bridge.totals();
        let counted = now.garbage_in > before.garbage_in;
        if counted || start.elapsed() > COUNTED_WITHIN {
            return (counted, now.messages_in - before.messages_in);
        }
    }
}

/// The control for the property below: the take-off frame as it is, sent the same way
/// to the same rig, is a message and commands the vehicle — so a corrupted one that does
/// not is stopped by its corruption, not by a rig that would never take off.
#[test]
fn the_unmodified_take_off_frame_commands_the_rig() {
    let mut r = rig(true);
    r.run(0.05);
    r.client.send_to(&takeoff_frame(), r.to).expect("send");
    r.run(0.3);
    let sent = r.commands_sent();
    assert_eq!(sent.len(), 1, "{sent:?}");
    assert!(sent[0].starts_with("Ct1"), "{sent:?}");
    assert_eq!(r.bridge.totals().garbage_in, 0);
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Commands on and a vehicle that would take off (the control above): bytes that
    /// are not a valid message — random, or a real take-off with one byte changed —
    /// never panic the station and never send the vehicle a command; each datagram, one
    /// at a time, is counted as garbage and parses to no message.
    #[test]
    fn bytes_from_the_network_never_command_the_vehicle(
        datagrams in prop::collection::vec(
            prop_oneof![
                prop::collection::vec(any::<u8>(), 0..300),
                (any::<prop::sample::Index>(), 1u8..=255).prop_map(|(i, x)| {
                    let mut f = takeoff_frame();
                    let k = i.index(f.len());
                    f[k] ^= x;
                    f
                }),
            ],
            1..8,
        )
    ) {
        let mut r = rig(true);
        r.run(0.05);
        for (k, d) in datagrams.iter().enumerate() {
            let (counted, messages) = send_and_count(&mut r, d);
            prop_assert!(counted, "datagram {} of {} not counted: {:02x?}", k + 1, datagrams.len(), d);
            prop_assert_eq!(messages, 0, "datagram {} parsed to a message: {:02x?}", k + 1, d);
        }
        r.run(0.05);
        let sent = r.commands_sent();
        prop_assert!(sent.is_empty(), "{:?}", sent);
    }
}
