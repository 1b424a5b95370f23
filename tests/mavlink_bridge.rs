//! The MAVLink bridge end to end: a simulated vehicle on a real pty, the station core
//! on its own thread with a `udpout` endpoint, and a client made of a UDP socket and
//! the `mavlink` crate — what QGroundControl or pymavlink would be.

mod support;

use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use hexa_gcs::bridge::{Bridge, BridgeConfig, Endpoint};
use hexa_gcs::station::{LinkTarget, Station};
use hexa_gcs::station_core::{CoreThread, SharedCore, StationCore};
use hexa_protocol::{FlightMode, TokenId};
use mavlink::MavHeader;
use mavlink::dialects::common::{
    COMMAND_LONG_DATA, MavCmd, MavMessage, MavModeFlag, MavResult, MavState,
    PARAM_REQUEST_LIST_DATA, PARAM_SET_DATA,
};
use support::{Proc, sim_pty};

/// A MAVLink ground station: one UDP socket, the `mavlink` crate for framing.
struct Gcs {
    sock: UdpSocket,
    bridge: Option<SocketAddr>,
    seq: u8,
}

impl Gcs {
    fn bind() -> Gcs {
        let sock = UdpSocket::bind("127.0.0.1:0").expect("bind");
        sock.set_read_timeout(Some(Duration::from_millis(20)))
            .expect("timeout");
        Gcs {
            sock,
            bridge: None,
            seq: 0,
        }
    }

    fn endpoint(&self) -> Endpoint {
        let addr = self.sock.local_addr().expect("addr");
        format!("udpout:{addr}").parse().expect("endpoint")
    }

    /// Messages for `secs`, stopping early when `until` is true of one (returned last).
    fn listen(&mut self, secs: f64, mut until: impl FnMut(&MavMessage) -> bool) -> Vec<MavMessage> {
        let start = Instant::now();
        let mut got = Vec::new();
        let mut buf = [0u8; 2048];
        while start.elapsed().as_secs_f64() < secs {
            let Ok((n, from)) = self.sock.recv_from(&mut buf) else {
                continue;
            };
            self.bridge = Some(from);
            for (h, m) in hexa_gcs::bridge::transport::parse_datagram(&buf[..n]).0 {
                assert_eq!(
                    (h.system_id, h.component_id),
                    (1, 1),
                    "system 1, component 1"
                );
                let stop = until(&m);
                got.push(m);
                if stop {
                    return got;
                }
            }
        }
        got
    }

    fn send_from(&mut self, sock: &UdpSocket, msg: &MavMessage) {
        let header = MavHeader {
            system_id: 255,
            component_id: 190,
            sequence: self.seq,
        };
        self.seq = self.seq.wrapping_add(1);
        let frame = hexa_gcs::bridge::frame(header, msg).expect("encode");
        sock.send_to(&frame, self.bridge.expect("heard the bridge"))
            .expect("send");
    }

    fn send(&mut self, msg: &MavMessage) {
        let sock = self.sock.try_clone().expect("clone");
        self.send_from(&sock, msg);
    }

    fn command(&mut self, command: MavCmd, param1: f32) -> MavResult {
        self.command_heard(command, param1).0
    }

    /// [`Gcs::command`], and every message heard until its ACK.
    fn command_heard(&mut self, command: MavCmd, param1: f32) -> (MavResult, Vec<MavMessage>) {
        self.send(&MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            command,
            param1,
            target_system: 1,
            target_component: 1,
            ..COMMAND_LONG_DATA::DEFAULT
        }));
        let got = self.listen(
            3.0,
            |m| matches!(m, MavMessage::COMMAND_ACK(a) if a.command == command),
        );
        match got.last() {
            Some(MavMessage::COMMAND_ACK(a)) => (a.result, got.clone()),
            _ => panic!("no COMMAND_ACK for {command:?}"),
        }
    }

    fn heartbeat_until(
        &mut self,
        secs: f64,
        pred: impl Fn(&mavlink::dialects::common::HEARTBEAT_DATA) -> bool,
    ) -> bool {
        let got = self.listen(secs, |m| matches!(m, MavMessage::HEARTBEAT(h) if pred(h)));
        matches!(got.last(), Some(MavMessage::HEARTBEAT(h)) if pred(h))
    }
}

/// A vehicle on a pty (`sim_args` for `hexa-sim pty`) and the station core with the
/// bridge, on its own thread as in the window.
fn station(sim_args: &[&str], commands: bool) -> (Proc, CoreThread, Gcs) {
    let (sim, path) = sim_pty(sim_args);
    let gcs = Gcs::bind();
    let mut station = Station::new();
    station.connect(LinkTarget::Serial {
        path,
        baud: 115_200,
    });
    let mut core = StationCore::new(station);
    core.bridge = Some(
        Bridge::open(BridgeConfig {
            endpoints: vec![gcs.endpoint()],
            commands,
            sysid: 1,
            signing_key: None,
        })
        .expect("bridge"),
    );
    let core = CoreThread::spawn(SharedCore::new(core), None).expect("core thread");
    (sim, core, gcs)
}

/// The wire value `id` had in the vehicle's telemetry cycle `tm` (ms), read from the
/// station's store while it still keeps that cycle; `None` once it has moved on.
fn as_of_cycle(core: &CoreThread, id: TokenId, tm: u32) -> Option<i32> {
    let c = core.shared().lock();
    let tm = i32::try_from(tm).ok()?;
    // The clock's own slots hold the cycle while every token's do.
    (c.station.store.value_as_of_cycle(TokenId::Clock, tm) == Some(tm))
        .then(|| c.station.store.value_as_of_cycle(id, tm))
        .flatten()
}

fn physical(id: TokenId, wire: i32) -> f64 {
    id.entry().to_physical(wire)
}

/// While flying: every ATTITUDE is the vehicle's estimate of its cycle (exactly, as the
/// bridge converts it), and the vehicle is not level, so a bridge sending zeros fails;
/// every DISTANCE_SENSOR reads the ultrasonic of its cycle, and Tracking begins low in
/// the climb (under the sonar's 0.3 m at first: "unknown"), so the readings climb past
/// the 1 m hold's range (1 m plus the sensor's 0.27 m mount, less the hold test's 0.16 m
/// worst error).
fn flying_telemetry_is_the_vehicles(core: &CoreThread, gcs: &mut Gcs) {
    let (mut compared, mut largest_deg, mut ranges, mut sonar) = (0, 0f64, Vec::new(), 0);
    gcs.listen(3.0, |m| {
        match m {
            MavMessage::ATTITUDE(a) => {
                let cycle = |id| as_of_cycle(core, id, a.time_boot_ms);
                if let (Some(r), Some(p), Some(y)) = (
                    cycle(TokenId::EstRoll),
                    cycle(TokenId::EstPitch),
                    cycle(TokenId::EstYaw),
                ) {
                    let rad = |id, w| physical(id, w).to_radians() as f32;
                    assert_eq!(
                        [a.roll, a.pitch, a.yaw],
                        [
                            rad(TokenId::EstRoll, r),
                            rad(TokenId::EstPitch, p),
                            rad(TokenId::EstYaw, y)
                        ],
                        "ATTITUDE of cycle {} ms",
                        a.time_boot_ms
                    );
                    compared += 1;
                    largest_deg =
                        largest_deg.max(f64::from(a.roll.abs().max(a.pitch.abs())).to_degrees());
                }
            }
            MavMessage::DISTANCE_SENSOR(d) => {
                if let Some(mm) = as_of_cycle(core, TokenId::Ultrasonic, d.time_boot_ms) {
                    // 0 on the wire is no echo: "unknown" to MAVLink.
                    let cm = if mm > 0 { mm / 10 } else { i32::from(u16::MAX) };
                    assert_eq!(i32::from(d.current_distance), cm, "{d:?}");
                    sonar += 1;
                }
                ranges.push(f64::from(d.current_distance) / 100.0);
            }
            _ => {}
        }
        false
    });
    println!(
        "flying: {compared} ATTITUDEs against their cycle's estimate, largest roll or \
         pitch {largest_deg:.2}°; ranges {:.2?} m",
        ranges
    );
    assert!(compared >= 5, "{compared} ATTITUDEs compared");
    assert!(
        largest_deg > 0.05,
        "the vehicle flies level to 0.05°: {largest_deg}°"
    );
    assert!(
        sonar >= 10,
        "{sonar} DISTANCE_SENSORs against their cycle's range"
    );
    let last = ranges.last().copied().unwrap_or(0.0);
    assert!(
        (1.27 - 0.16..3.0).contains(&last),
        "climbed to {last} m: {ranges:?}"
    );
}

fn wire(core: &CoreThread, id: TokenId) -> Vec<f32> {
    core.shared()
        .lock()
        .station
        .store
        .series(id)
        .iter()
        .map(|(_, v)| v)
        .collect()
}

#[test]
fn a_mavlink_client_watches_takes_off_tunes_and_terminates_the_flight() {
    let (_sim, core, mut gcs) = station(&["--seed", "5"], true);
    // Heartbeat: a hexarotor, generic autopilot, custom mode = Ground's (100), on standby.
    assert!(
        gcs.heartbeat_until(8.0, |h| h.system_status == MavState::MAV_STATE_STANDBY),
        "a standby heartbeat"
    );
    let got = gcs.listen(1.5, |_| false);
    let hb = got.iter().find_map(|m| match m {
        MavMessage::HEARTBEAT(h) => Some(h.clone()),
        _ => None,
    });
    let hb = hb.expect("HEARTBEAT at 1 Hz");
    assert_eq!(hb.mavtype as u32, 13, "MAV_TYPE_HEXAROTOR");
    assert_eq!(hb.autopilot as u32, 0, "MAV_AUTOPILOT_GENERIC");
    assert_eq!(
        hb.custom_mode,
        hexa_gcs::bridge::modes::of(FlightMode::Ground).custom_mode
    );
    assert!(
        !hb.base_mode
            .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED)
    );
    // Telemetry equals the station's store (the bridge decodes nothing itself); what
    // it says at rest: ATTITUDE is checked in flight below, where it is not zero.
    assert!(
        got.iter().any(|m| matches!(m, MavMessage::ATTITUDE(_))),
        "ATTITUDE"
    );
    let cells = wire(&core, TokenId::Cell1);
    let bat = got
        .iter()
        .find_map(|m| match m {
            MavMessage::BATTERY_STATUS(b) => Some(b.clone()),
            _ => None,
        })
        .expect("BATTERY_STATUS");
    assert!(
        cells
            .iter()
            .any(|v| ((f64::from(*v) * 1000.0).round() as u16) == bat.voltages[0]),
        "cell 1 {} mV is in the store",
        bat.voltages[0]
    );
    assert_eq!(bat.voltages[6], u16::MAX, "no seventh cell");
    // SYS_STATUS: the pack's voltage, the six cells' sum within the 20 mV a cell's
    // reading rounds and sags by between two cycles (the fresh 6S pack: 3.3–4.25 V a cell).
    let pack_mv = got
        .iter()
        .find_map(|m| match m {
            MavMessage::SYS_STATUS(s) => Some(s.voltage_battery),
            _ => None,
        })
        .expect("SYS_STATUS");
    let cells_mv: u32 = bat.voltages[..6].iter().map(|&v| u32::from(v)).sum();
    assert!(
        (19_800..=25_500).contains(&pack_mv)
            && (i64::from(pack_mv) - i64::from(cells_mv)).abs() <= 6 * 20,
        "SYS_STATUS pack {pack_mv} mV, the cells {cells_mv} mV"
    );
    // SCALED_IMU at rest, level on the floor: 1 g up (−1000 mg on body z), nothing
    // across, within 50 mg (the accelerometer's bias and noise are a few mg).
    let imu: Vec<_> = got
        .iter()
        .filter_map(|m| match m {
            MavMessage::SCALED_IMU(i) => Some(i.clone()),
            _ => None,
        })
        .collect();
    assert!(!imu.is_empty(), "SCALED_IMU");
    for i in &imu {
        assert!(
            (i32::from(i.zacc) + 1000).abs() <= 50 && i.xacc.abs() <= 50 && i.yacc.abs() <= 50,
            "SCALED_IMU at rest: {i:?}"
        );
    }
    // DISTANCE_SENSOR at rest: the ultrasonic sits 0.27 m above the floor, under its
    // 0.30 m minimum, so no echo: "unknown".
    let distances: Vec<u16> = got
        .iter()
        .filter_map(|m| match m {
            MavMessage::DISTANCE_SENSOR(d) => Some(d.current_distance),
            _ => None,
        })
        .collect();
    assert!(!distances.is_empty(), "DISTANCE_SENSOR");
    assert!(
        distances.iter().all(|&d| d == u16::MAX || d <= 35),
        "on the floor: {distances:?}"
    );
    assert!(
        got.iter()
            .any(|m| matches!(m, MavMessage::SERVO_OUTPUT_RAW(_))),
        "SERVO_OUTPUT_RAW arrives"
    );
    // Take-off: accepted, and the custom mode follows with the motors armed.
    assert_eq!(
        gcs.command(MavCmd::MAV_CMD_NAV_TAKEOFF, 0.0),
        MavResult::MAV_RESULT_ACCEPTED
    );
    assert!(
        gcs.heartbeat_until(6.0, |h| h.custom_mode
            == hexa_gcs::bridge::modes::of(FlightMode::Tracking).custom_mode
            && h.base_mode
                .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED)
            && h.system_status == MavState::MAV_STATE_ACTIVE),
        "Tracking, armed, active"
    );
    flying_telemetry_is_the_vehicles(&core, &mut gcs);
    // Parameters: the list, then a set that the vehicle confirms.
    gcs.send(&MavMessage::PARAM_REQUEST_LIST(PARAM_REQUEST_LIST_DATA {
        target_system: 1,
        target_component: 1,
    }));
    let mut names = Vec::new();
    let mut roll_p = None;
    gcs.listen(3.0, |m| {
        if let MavMessage::PARAM_VALUE(p) = m {
            let name = p.param_id.to_str().unwrap_or("").to_owned();
            assert_eq!(p.param_count, 18);
            if name == "ATT_ROLL_P" {
                roll_p = Some(p.param_value);
            }
            names.push(name);
        }
        names.len() == 18
    });
    assert_eq!(names.len(), 18, "{names:?}");
    let roll_p = roll_p.expect("ATT_ROLL_P listed");
    let new = ((roll_p + 0.25) * 1000.0).round() / 1000.0;
    gcs.send(&MavMessage::PARAM_SET(PARAM_SET_DATA {
        param_value: new,
        target_system: 1,
        target_component: 1,
        param_id: "ATT_ROLL_P".into(),
        ..PARAM_SET_DATA::DEFAULT
    }));
    let got = gcs.listen(4.0, |m| matches!(m, MavMessage::PARAM_VALUE(_)));
    match got.last() {
        Some(MavMessage::PARAM_VALUE(p)) => {
            assert!(
                (p.param_value - new).abs() < 1e-4,
                "{} answered for {new}",
                p.param_value
            );
        }
        other => panic!("no PARAM_VALUE after PARAM_SET: {other:?}"),
    }
    let echoed = core
        .shared()
        .lock()
        .station
        .store
        .latest_physical(TokenId::GainPRoll);
    assert!(
        echoed.is_some_and(|g| (g - f64::from(new)).abs() < 1e-4),
        "the vehicle's gain is {echoed:?}"
    );
    // Flight termination: the KILL button's path, and the motors stop.
    assert_eq!(
        gcs.command(MavCmd::MAV_CMD_DO_FLIGHTTERMINATION, 1.0),
        MavResult::MAV_RESULT_ACCEPTED
    );
    assert!(
        gcs.heartbeat_until(3.0, |h| h.custom_mode
            == hexa_gcs::bridge::modes::of(FlightMode::Ground).custom_mode
            && !h
                .base_mode
                .contains(MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED)
            && h.system_status == MavState::MAV_STATE_EMERGENCY),
        "Ground, disarmed, emergency after the kill"
    );
    let got = gcs.listen(1.0, |m| matches!(m, MavMessage::SERVO_OUTPUT_RAW(_)));
    match got.last() {
        Some(MavMessage::SERVO_OUTPUT_RAW(s)) => {
            for us in [
                s.servo1_raw,
                s.servo2_raw,
                s.servo3_raw,
                s.servo4_raw,
                s.servo5_raw,
                s.servo6_raw,
            ] {
                assert!(us <= 1000, "motor at {us} µs after the kill");
            }
        }
        other => panic!("no SERVO_OUTPUT_RAW: {other:?}"),
    }
    let kills = core
        .shared()
        .lock()
        .station
        .store
        .commands()
        .iter()
        .filter(|c| c.id == TokenId::Kill)
        .count();
    assert!(kills >= 1, "the kill went out through the station's sender");
}

#[test]
fn a_flat_battery_refuses_take_off_with_the_reason_and_strangers_are_ignored() {
    let (_sim, core, mut gcs) = station(&["--seed", "6", "--fault", "battery=19.8"], true);
    assert!(gcs.heartbeat_until(8.0, |_| true), "heartbeat");
    gcs.listen(1.5, |_| false);
    // A datagram from another socket in udpout mode: ignored, counted.
    let stranger = UdpSocket::bind("127.0.0.1:0").expect("bind");
    gcs.send_from(
        &stranger,
        &MavMessage::COMMAND_LONG(COMMAND_LONG_DATA {
            command: MavCmd::MAV_CMD_DO_FLIGHTTERMINATION,
            param1: 1.0,
            target_system: 1,
            ..COMMAND_LONG_DATA::DEFAULT
        }),
    );
    // Garbage: counted and dropped.
    let to = gcs.bridge.expect("bridge");
    gcs.sock
        .send_to(b"[gx30]Ct1;not mavlink", to)
        .expect("send");
    gcs.sock
        .send_to(&[0xFD, 9, 0, 0, 0, 255, 190, 76, 0, 0], to)
        .expect("send");
    let (result, mut got) = gcs.command_heard(MavCmd::MAV_CMD_NAV_TAKEOFF, 0.0);
    assert_eq!(result, MavResult::MAV_RESULT_DENIED);
    // The reason may come before the ACK or after it: the client hears it either way.
    got.extend(gcs.listen(1.0, |_| false));
    let text: String = got
        .iter()
        .filter_map(|m| match m {
            MavMessage::STATUSTEXT(s) => Some(s.text.to_str().unwrap_or("").to_owned()),
            _ => None,
        })
        .collect();
    // A long text comes in chunks; joined, they say it.
    assert!(
        text.contains("refused: battery not measured or low"),
        "the client heard the reason: {text:?}"
    );
    let c = core.shared().lock();
    let totals = c.bridge.as_ref().expect("bridge").totals();
    assert_eq!(totals.foreign_in, 1, "the stranger's datagram");
    assert_eq!(totals.garbage_in, 2, "two garbage datagrams");
    assert!(
        !c.station
            .store
            .commands()
            .iter()
            .any(|s| s.id == TokenId::Kill || s.id == TokenId::TakeOff),
        "nothing from the stranger or the refused take-off reached the vehicle"
    );
    assert_eq!(c.station.mode(), Some(FlightMode::Ground));
}

#[test]
fn without_mavlink_commands_no_command_reaches_the_vehicle() {
    let (_sim, core, mut gcs) = station(&["--seed", "7"], false);
    assert!(gcs.heartbeat_until(8.0, |_| true), "heartbeat");
    for cmd in [
        MavCmd::MAV_CMD_NAV_TAKEOFF,
        MavCmd::MAV_CMD_DO_FLIGHTTERMINATION,
    ] {
        assert_eq!(
            gcs.command(cmd, 1.0),
            MavResult::MAV_RESULT_DENIED,
            "{cmd:?}"
        );
    }
    gcs.listen(1.0, |_| false);
    let c = core.shared().lock();
    let sent: Vec<TokenId> = c
        .station
        .store
        .commands()
        .iter()
        .map(|s| s.id)
        .filter(|id| *id != TokenId::Heartbeat)
        .collect();
    assert!(
        sent.is_empty(),
        "only heartbeats went to the vehicle: {sent:?}"
    );
    assert_eq!(c.station.mode(), Some(FlightMode::Ground));
}
