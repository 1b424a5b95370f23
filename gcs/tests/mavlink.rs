//! The MAVLink bridge against a fake vehicle, on a real UDP socket with the `mavlink`
//! crate as the client: bytes from the network never panic and never command the
//! vehicle; MANUAL_CONTROL goes through the joystick's safety; modes map onto the
//! contract's inputs; refused gains answer with the value in effect.

mod common;

use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use common::Fake;
use hexa_gcs::bridge::{Bridge, BridgeConfig, Endpoint, Mode};
use hexa_gcs::joystick::manual::StickState;
use hexa_gcs::station::Station;
use hexa_gcs::tuning::Tuning;
use hexa_protocol::{FlightMode, Link, MotorState, Readiness, TokenId, push_token};
use mavlink::MavHeader;
use mavlink::dialects::common::{
    COMMAND_LONG_DATA, MANUAL_CONTROL_DATA, MavCmd, MavMessage, MavResult, PARAM_SET_DATA,
};
use proptest::prelude::*;

struct Rig {
    fake: Fake,
    station: Station,
    tuning: Tuning,
    bridge: Bridge,
    client: UdpSocket,
    to: SocketAddr,
    seq: u8,
    /// What the fake vehicle reports every cycle.
    mode: FlightMode,
    motors: MotorState,
    readiness: Readiness,
    /// The station's own gamepad.
    stick: StickState,
}

fn rig(commands: bool) -> Rig {
    rig_on(Mode::UdpIn, commands)
}

fn rig_on(mode: Mode, commands: bool) -> Rig {
    let (fake, station) = Fake::connected_station();
    let bridge = Bridge::open(BridgeConfig {
        endpoints: vec![Endpoint {
            mode,
            addr: "127.0.0.1:0".parse().expect("addr"),
        }],
        commands,
        sysid: 1,
    })
    .expect("bridge binds");
    let to = bridge.local_addrs()[0];
    let client = UdpSocket::bind("127.0.0.1:0").expect("client");
    client
        .set_read_timeout(Some(Duration::from_millis(5)))
        .expect("timeout");
    Rig {
        fake,
        station,
        tuning: Tuning::default(),
        bridge,
        client,
        to,
        seq: 0,
        mode: FlightMode::Ground,
        motors: MotorState::Off,
        readiness: Readiness::all(),
        stick: StickState::Absent,
    }
}

impl Rig {
    fn report(&self) {
        let mut b = Vec::new();
        let mut put = |id, v| push_token(&mut b, Link::Downlink, id, v, true).expect("token");
        put(TokenId::FlightMode, self.mode as i32);
        put(TokenId::MotorsArmed, self.motors as i32);
        put(TokenId::Readiness, i32::from(self.readiness.0));
        put(TokenId::Collective, 1400);
        put(TokenId::GainPRoll, 4000);
        put(TokenId::GainIRoll, 100);
        put(TokenId::GainDRoll, 300);
        self.fake.with(|l| l.to_station.extend(b));
    }

    /// Step the station and the bridge for `secs` of wall time, the vehicle reporting at
    /// 20 Hz; what the bridge sent back.
    fn run(&mut self, secs: f64) -> Vec<MavMessage> {
        let start = Instant::now();
        let mut next_report = 0.0;
        let mut got = Vec::new();
        while start.elapsed().as_secs_f64() < secs {
            if start.elapsed().as_secs_f64() >= next_report {
                self.report();
                next_report += 0.05;
            }
            let now = self.station.clock.now();
            self.station.tick_at(now);
            self.bridge
                .step(now, &mut self.station, &mut self.tuning, self.stick);
            let mut buf = [0u8; 2048];
            while let Ok(n) = self.client.recv(&mut buf) {
                got.extend(
                    hexa_gcs::bridge::transport::parse_datagram(&buf[..n])
                        .0
                        .into_iter()
                        .map(|(_, m)| m),
                );
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        got
    }

    fn send(&mut self, msg: &MavMessage) {
        let header = MavHeader {
            system_id: 255,
            component_id: 190,
            sequence: self.seq,
        };
        self.seq = self.seq.wrapping_add(1);
        let frame = hexa_gcs::bridge::frame(header, msg).expect("encode");
        self.client.send_to(&frame, self.to).expect("send");
    }

    fn command(&mut self, command: MavCmd, p1: f32, p2: f32) {
        self.send(&MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            command,
            param1: p1,
            param2: p2,
            target_system: 1,
            target_component: 1,
            ..COMMAND_LONG_DATA::DEFAULT
        }));
    }

    /// Uplink commands the station sent, heartbeats left out.
    fn commands_sent(&self) -> Vec<String> {
        let text = self.fake.sent_text();
        text.split(';')
            .map(str::trim)
            .filter(|t| !t.is_empty() && !t.starts_with("Hb"))
            .map(str::to_owned)
            .collect()
    }
}

fn acks(got: &[MavMessage]) -> Vec<(MavCmd, MavResult)> {
    got.iter()
        .filter_map(|m| match m {
            MavMessage::COMMAND_ACK(a) => Some((a.command, a.result)),
            _ => None,
        })
        .collect()
}

/// STATUSTEXTs, the pieces of a long one joined.
fn texts(got: &[MavMessage]) -> Vec<String> {
    let pieces: Vec<String> = got
        .iter()
        .filter_map(|m| match m {
            MavMessage::STATUSTEXT(s) => Some(s.text.to_str().unwrap_or("").to_owned()),
            _ => None,
        })
        .collect();
    vec![pieces.join(" ")]
}

fn manual(x: i16, y: i16, z: i16, r: i16) -> MavMessage {
    MavMessage::MANUAL_CONTROL(MANUAL_CONTROL_DATA {
        x,
        y,
        z,
        r,
        target: 1,
        ..MANUAL_CONTROL_DATA::DEFAULT
    })
}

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
        FlightMode::Landing as i32 as f32,
    );
    let got = r.run(0.2);
    assert_eq!(
        acks(&got),
        vec![(MavCmd::MAV_CMD_DO_SET_MODE, MavResult::MAV_RESULT_ACCEPTED)]
    );
    assert_eq!(r.commands_sent().len(), 1, "{:?}", r.commands_sent());
    assert!(r.commands_sent()[0].starts_with("Cl1"));
    // Tracking → Preflight: no input leads there.
    r.command(MavCmd::MAV_CMD_DO_SET_MODE, 1.0, 1.0);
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
    r.command(MavCmd::MAV_CMD_DO_SET_MODE, 1.0, 4.0);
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
    r.command(MavCmd::MAV_CMD_DO_SET_MODE, 1.0, 4.0);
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
    r.command(MavCmd::MAV_CMD_DO_SET_MODE, 1.0, 4.0);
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
            .any(|(_, m)| matches!(m, MavMessage::HEARTBEAT(h) if h.custom_mode == 2)),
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

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Commands on and a vehicle that would take off: bytes that are not a valid
    /// message — random, or a real take-off with one byte changed — never panic the
    /// station and never send the vehicle a command; each is counted.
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
        let garbage_before = r.bridge.totals().garbage_in;
        for d in &datagrams {
            r.client.send_to(d, r.to).expect("send");
        }
        r.run(0.05);
        let sent = r.commands_sent();
        prop_assert!(sent.is_empty(), "{:?}", sent);
        prop_assert!(
            r.bridge.totals().garbage_in >= garbage_before + datagrams.len() as u64,
            "every datagram counted"
        );
    }
}
