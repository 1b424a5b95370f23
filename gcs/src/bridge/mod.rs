//! The MAVLink bridge (SPEC §10): the vehicle in the MAVLink world. QGroundControl,
//! MAVProxy and pymavlink see it through the station, which already owns the link, the
//! command contract and the safety duties: the bridge only translates.
//!
//! It lives in the station core ([`crate::station_core`]) and is stepped by the core's
//! thread, window or not: telemetry goes out as it reaches the store, HEARTBEAT at
//! 1 Hz, and requests come in through [`uplink`] onto the station's own machinery.
//!
//! ```text
//! vehicle ─tokens→ link thread → store ─(downlink.rs)→ out queue → socket thread → peer
//! peer → socket thread → inbound queue ─(uplink.rs: contract, joystick safety, tuning)→ Station::send
//! ```

pub mod downlink;
pub mod endpoint;
pub mod modes;
pub mod params;
pub mod requests;
pub mod signing;
pub mod tlog;
pub mod transport;
pub mod uplink;

use std::net::SocketAddr;

use crossbeam_channel::{Receiver, bounded};
use mavlink::MavHeader;
use mavlink::dialects::common::MavMessage;

use crate::joystick::manual::StickState;
use crate::station::Station;
use crate::tuning::Tuning;
pub use endpoint::{Endpoint, EndpointError, Mode};
use transport::{EndpointStats, Inbound, Transport};

/// HEARTBEAT period, s (SPEC §10: 1 Hz).
pub const HEARTBEAT_PERIOD_S: f64 = 1.0;
/// HEARTBEAT goes out only while the vehicle was heard within this, s: a ground station
/// then shows "communication lost" exactly when the vehicle is lost.
pub const VEHICLE_HEARD_S: f64 = 2.0;
/// A MAVLink client counts as present for this long after its last message, s.
pub const CLIENT_HEARD_S: f64 = 5.0;
/// Parsed messages waiting for the core; past this they are dropped and counted.
pub const INBOUND_QUEUE: usize = 1024;
/// Messages taken from the inbound queue per core step.
pub const INBOUND_PER_STEP: usize = 64;
/// MAVLink's component id of an autopilot.
pub const COMPONENT_ID: u8 = 1;

/// What `--mavlink`, `--mavlink-commands` and `--mavlink-sysid` asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct BridgeConfig {
    pub endpoints: Vec<Endpoint>,
    pub commands: bool,
    pub sysid: u8,
    /// `--mavlink-signing-key`: the 32-byte key (SHA-256 of the file's first line).
    pub signing_key: Option<[u8; 32]>,
}

impl BridgeConfig {
    /// SPEC §10: commands from beyond this machine only with signed messages. The
    /// endpoint that would take them without a key, if any.
    pub fn unsigned_remote_commands(&self) -> Option<&Endpoint> {
        if !self.commands || self.signing_key.is_some() {
            return None;
        }
        self.endpoints.iter().find(|e| !e.addr.ip().is_loopback())
    }
}

#[derive(Debug, thiserror::Error)]
#[error("MAVLink {endpoint}: {error}")]
pub struct BridgeError {
    pub endpoint: Endpoint,
    /// Not a `#[source]`: the message already says it, and `{:#}` would say it twice.
    pub error: std::io::Error,
}

/// A client heard on some endpoint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Client {
    pub system: u32,
    pub component: u8,
    pub peer: SocketAddr,
    pub last: f64,
}

/// The bridge's counters, summed over endpoints.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Totals {
    pub messages_in: u64,
    pub messages_out: u64,
    pub garbage_in: u64,
    pub foreign_in: u64,
    pub overflow_in: u64,
    pub unsigned_in: u64,
    pub bad_signature_in: u64,
    pub dropped_out: u64,
    pub refused: u64,
}

impl Totals {
    /// Everything dropped, either way.
    pub fn dropped(&self) -> u64 {
        self.garbage_in
            + self.foreign_in
            + self.overflow_in
            + self.unsigned_in
            + self.bad_signature_in
            + self.dropped_out
    }
}

/// One MAVLink 2 frame (the crate's framing; `None`, logged, if it cannot encode).
pub fn frame(header: MavHeader, msg: &MavMessage) -> Option<Vec<u8>> {
    signed_frame(header, msg, None)
}

/// One MAVLink 2 frame, signed with `signing` when given.
pub fn signed_frame(
    header: MavHeader,
    msg: &MavMessage,
    signing: Option<&mavlink::SigningData>,
) -> Option<Vec<u8>> {
    let mut frame = Vec::with_capacity(80);
    match mavlink::write_v2_msg_signed(&mut frame, header, msg, signing) {
        Ok(_) => Some(frame),
        Err(e) => {
            log::error!("MAVLink: cannot encode {msg:?}: {e}");
            None
        }
    }
}

/// The telemetry side of the bridge, without sockets: what the vehicle's telemetry in
/// the store becomes, message by message, and the 1 Hz round while the vehicle is
/// heard. The live bridge and `hexa-gcs export REC OUT.tlog` both run it, so a log
/// and a live session never disagree.
#[derive(Debug, Default)]
pub struct Telemetry {
    downlink: downlink::Downlink,
    next_heartbeat: f64,
    store_seen: Option<f64>,
    vehicle_heard_at: Option<f64>,
}

impl Telemetry {
    /// The messages due at `now` (station time), appended to `out`.
    pub fn step(&mut self, now: f64, station: &Station, out: &mut Vec<MavMessage>) {
        let last = station.store.last_time();
        if last.is_some() && last != self.store_seen {
            self.store_seen = last;
            self.vehicle_heard_at = Some(now);
        }
        out.extend(self.downlink.collect(&station.store, &station.quality));
        if now >= self.next_heartbeat {
            self.next_heartbeat =
                crate::station::next_on_grid(self.next_heartbeat, HEARTBEAT_PERIOD_S, now);
            if self
                .vehicle_heard_at
                .is_some_and(|t| now - t <= VEHICLE_HEARD_S)
            {
                out.extend(downlink::heartbeat_round(&station.store));
            }
        }
    }

    /// When the next 1 Hz round is due (station time).
    pub fn next_round(&self) -> f64 {
        self.next_heartbeat
    }
}

pub struct Bridge {
    pub config: BridgeConfig,
    transports: Vec<Transport>,
    inbound: Receiver<Inbound>,
    telemetry: Telemetry,
    pub uplink: uplink::Uplink,
    sequence: u8,
    clients: Vec<Client>,
    out: Vec<MavMessage>,
    signing: Option<std::sync::Arc<mavlink::SigningData>>,
    wake: std::sync::Arc<std::sync::Mutex<Option<crate::wake::Wake>>>,
}

impl Bridge {
    /// Bind every endpoint; the first that cannot be bound is the error.
    pub fn open(config: BridgeConfig) -> Result<Bridge, BridgeError> {
        let (tx, inbound) = bounded(INBOUND_QUEUE);
        let signing = config.signing_key.map(signing::signing_data);
        let wake = std::sync::Arc::new(std::sync::Mutex::new(None));
        let intake = transport::Intake {
            signing: signing.clone(),
            wake: wake.clone(),
            own: Some((u32::from(config.sysid), COMPONENT_ID)),
        };
        let mut transports = Vec::new();
        for (i, e) in config.endpoints.iter().enumerate() {
            let t = Transport::open(i, e.clone(), tx.clone(), intake.clone()).map_err(|error| {
                BridgeError {
                    endpoint: e.clone(),
                    error,
                }
            })?;
            log::info!("MAVLink {} (bound to {})", t.endpoint, t.local);
            transports.push(t);
        }
        Ok(Bridge {
            uplink: uplink::Uplink::new(config.commands, config.sysid),
            config,
            transports,
            inbound,
            telemetry: Telemetry::default(),
            sequence: 0,
            clients: Vec::new(),
            out: Vec::new(),
            signing,
            wake,
        })
    }

    /// Ring `wake` when a client's message arrives: the station core's doorbell, which
    /// changes when the window replaces its station.
    pub fn wake_with(&self, wake: &crate::wake::Wake) {
        let mut slot = self.wake.lock().unwrap_or_else(|p| p.into_inner());
        if !slot.as_ref().is_some_and(|w| w.same(wake)) {
            *slot = Some(wake.clone());
        }
    }

    /// Where each endpoint is bound (for tests and the log: udpout's port is the OS's).
    pub fn local_addrs(&self) -> Vec<SocketAddr> {
        self.transports.iter().map(|t| t.local).collect()
    }

    /// One core step at `now`: requests in, telemetry and answers out.
    pub fn step(
        &mut self,
        now: f64,
        station: &mut Station,
        tuning: &mut Tuning,
        station_stick: StickState,
    ) {
        let mut out = std::mem::take(&mut self.out);
        out.clear();
        self.uplink.station_stick = station_stick;
        // At most so many per step, the rest at the next: a flood of requests must not
        // hold the core (and the vehicle's heartbeat) for long; past the queue's size
        // messages are dropped and counted.
        for _ in 0..INBOUND_PER_STEP {
            let Ok(m) = self.inbound.try_recv() else {
                break;
            };
            self.heard(now, &m);
            let from = uplink::Sender {
                system: m.header.system_id,
                component: m.header.component_id,
            };
            self.uplink
                .handle(now, from, &m.msg, station, tuning, &mut out);
        }
        self.uplink.step(now, station, station_stick, &mut out);
        // Telemetry after the requests: an answer's effect shows in the same step.
        self.telemetry.step(now, station, &mut out);
        for m in &out {
            self.send(m);
        }
        self.out = out;
    }

    fn heard(&mut self, now: f64, m: &Inbound) {
        let (s, c) = (m.header.system_id, m.header.component_id);
        match self
            .clients
            .iter_mut()
            .find(|k| k.system == s && k.component == c && k.peer == m.peer)
        {
            Some(k) => k.last = now,
            None => self.clients.push(Client {
                system: s,
                component: c,
                peer: m.peer,
                last: now,
            }),
        }
        self.clients.retain(|k| now - k.last <= CLIENT_HEARD_S);
    }

    fn send(&mut self, msg: &MavMessage) {
        let header = MavHeader {
            system_id: u32::from(self.config.sysid),
            component_id: COMPONENT_ID,
            sequence: self.sequence,
        };
        self.sequence = self.sequence.wrapping_add(1);
        let Some(frame) = signed_frame(header, msg, self.signing.as_deref()) else {
            return;
        };
        for t in &self.transports {
            t.send(frame.clone());
        }
    }

    /// Clients heard within [`CLIENT_HEARD_S`] of `now`.
    pub fn clients(&self, now: f64) -> impl Iterator<Item = &Client> {
        self.clients
            .iter()
            .filter(move |k| now - k.last <= CLIENT_HEARD_S)
    }

    pub fn totals(&self) -> Totals {
        let mut t = Totals {
            refused: self.uplink.refused,
            ..Totals::default()
        };
        for s in self.transports.iter().map(|t| &t.stats) {
            t.messages_in += EndpointStats::get(&s.messages_in);
            t.messages_out += EndpointStats::get(&s.messages_out);
            t.garbage_in += EndpointStats::get(&s.garbage_in);
            t.foreign_in += EndpointStats::get(&s.foreign_in);
            t.overflow_in += EndpointStats::get(&s.overflow_in);
            t.unsigned_in += EndpointStats::get(&s.unsigned_in);
            t.bad_signature_in += EndpointStats::get(&s.bad_signature_in);
            t.dropped_out += EndpointStats::get(&s.dropped_out);
        }
        t
    }

    /// One line for the connection bar and `monitor`.
    pub fn status_line(&self, now: f64) -> String {
        let eps: Vec<String> = self
            .transports
            .iter()
            .map(|t| t.endpoint.to_string())
            .collect();
        let t = self.totals();
        let clients = self.clients(now).count();
        let signing = if self.signing.is_some() {
            format!(
                ", unsigned {}, bad signature {}",
                t.unsigned_in, t.bad_signature_in
            )
        } else {
            String::new()
        };
        format!(
            "MAVLink {} · {}{} · {clients} client{} · in {} · out {} · dropped {} (garbage {}, other sender {}, queue {}{signing})",
            eps.join(", "),
            if self.config.commands {
                "commands on"
            } else {
                "read-only"
            },
            if self.signing.is_some() {
                ", signed"
            } else {
                ""
            },
            if clients == 1 { "" } else { "s" },
            t.messages_in,
            t.messages_out,
            t.dropped(),
            t.garbage_in,
            t.foreign_in,
            t.overflow_in + t.dropped_out,
        )
    }
}
