//! A station with its MAVLink bridge on a real UDP socket, a fake vehicle behind it
//! reporting a chosen mode, and a `mavlink`-crate client in front.

use std::net::{SocketAddr, UdpSocket};
use std::time::{Duration, Instant};

use super::Fake;
use hexa_gcs::bridge::{Bridge, BridgeConfig, Endpoint, Mode};
use hexa_gcs::joystick::manual::StickState;
use hexa_gcs::station::Station;
use hexa_gcs::tuning::Tuning;
use hexa_protocol::{FlightMode, Link, MotorState, Readiness, TokenId, push_token};
use mavlink::MavHeader;
use mavlink::dialects::common::{
    COMMAND_LONG_DATA, MANUAL_CONTROL_DATA, MavCmd, MavMessage, MavResult,
};

pub struct Rig {
    pub fake: Fake,
    pub station: Station,
    pub tuning: Tuning,
    pub bridge: Bridge,
    pub client: UdpSocket,
    pub to: SocketAddr,
    pub seq: u8,
    /// What the fake vehicle reports every cycle.
    pub mode: FlightMode,
    pub motors: MotorState,
    pub readiness: Readiness,
    /// The station's own gamepad.
    pub stick: StickState,
}

pub fn rig(commands: bool) -> Rig {
    rig_on(Mode::UdpIn, commands)
}

pub fn rig_on(mode: Mode, commands: bool) -> Rig {
    rig_with(mode, commands, None)
}

/// A rig whose bridge signs with `signing_key` (`--mavlink-signing-key`).
pub fn rig_with(mode: Mode, commands: bool, signing_key: Option<[u8; 32]>) -> Rig {
    let (fake, station) = Fake::connected_station();
    let bridge = Bridge::open(BridgeConfig {
        endpoints: vec![Endpoint {
            mode,
            addr: "127.0.0.1:0".parse().expect("addr"),
        }],
        commands,
        sysid: 1,
        signing_key,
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
    pub fn report(&self) {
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
    pub fn run(&mut self, secs: f64) -> Vec<MavMessage> {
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

    pub fn send(&mut self, msg: &MavMessage) {
        let header = MavHeader {
            system_id: 255,
            component_id: 190,
            sequence: self.seq,
        };
        self.seq = self.seq.wrapping_add(1);
        let frame = hexa_gcs::bridge::frame(header, msg).expect("encode");
        self.client.send_to(&frame, self.to).expect("send");
    }

    pub fn command(&mut self, command: MavCmd, p1: f32, p2: f32) {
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
    pub fn commands_sent(&self) -> Vec<String> {
        let text = self.fake.sent_text();
        text.split(';')
            .map(str::trim)
            .filter(|t| !t.is_empty() && !t.starts_with("Hb"))
            .map(str::to_owned)
            .collect()
    }
}

/// The bridge's custom_mode number of a mode, as DO_SET_MODE's param2 carries it.
pub fn custom(mode: FlightMode) -> f32 {
    hexa_gcs::bridge::modes::of(mode).custom_mode as f32
}

pub fn acks(got: &[MavMessage]) -> Vec<(MavCmd, MavResult)> {
    got.iter()
        .filter_map(|m| match m {
            MavMessage::COMMAND_ACK(a) => Some((a.command, a.result)),
            _ => None,
        })
        .collect()
}

/// STATUSTEXTs, the pieces of a long one joined.
/// Every STATUSTEXT, chunks joined back as a client joins them (same non-zero id).
pub fn texts(got: &[MavMessage]) -> Vec<String> {
    let mut out: Vec<(u16, String)> = Vec::new();
    for m in got {
        let MavMessage::STATUSTEXT(s) = m else {
            continue;
        };
        let text = s.text.to_str().unwrap_or("");
        match out.last_mut() {
            Some((id, t)) if s.id != 0 && *id == s.id => t.push_str(text),
            _ => out.push((s.id, text.to_owned())),
        }
    }
    vec![
        out.into_iter()
            .map(|(_, t)| t)
            .collect::<Vec<_>>()
            .join(" | "),
    ]
}

pub fn manual(x: i16, y: i16, z: i16, r: i16) -> MavMessage {
    MavMessage::MANUAL_CONTROL(MANUAL_CONTROL_DATA {
        x,
        y,
        z,
        r,
        target: 1,
        ..MANUAL_CONTROL_DATA::DEFAULT
    })
}
