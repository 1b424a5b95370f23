//! The station's logic in one plain type: link, telemetry store, command sender,
//! console, recording. The window only draws it; tests and `monitor` drive it without
//! one.

use std::collections::VecDeque;
use std::path::PathBuf;

use hexa_protocol::{
    DecodeError, Decoder, EncodeError, Failsafe, FlightMode, Link, MotorState, Token, TokenId,
    push_token,
};
#[cfg(feature = "simulator")]
use hexa_sim::VehicleConfig;

use crate::camera::CameraFeed;
use crate::capture::VehicleCapture;
use crate::gestures::{GestureHistory, OperatorFeed};
use crate::kill::{KILL_COPIES, KillStep, PendingKill, asks_for_motion};
use crate::link::port::SerialConnector;
use crate::link::quality::LinkQuality;
#[cfg(feature = "simulator")]
use crate::link::simulator::SimulatorConnector;
use crate::link::{
    Connector, LOST_AFTER_S, LinkEvent, LinkHandle, LinkState, QueueError, StationClock,
};
use crate::recording::Recorder;
use crate::store::TelemetryStore;

/// What to connect to.
#[derive(Debug, Clone, PartialEq)]
pub enum LinkTarget {
    /// The embedded vehicle, in process, in real time. Without the `simulator` feature
    /// the variant still exists (saved settings name it) and connecting to it is refused.
    Simulator,
    /// A serial device (or a pty slave path).
    Serial { path: String, baud: u32 },
}

impl LinkTarget {
    pub fn describe(&self) -> String {
        match self {
            LinkTarget::Simulator => "Simulator".into(),
            LinkTarget::Serial { path, baud } => format!("{path} @ {baud}"),
        }
    }
}

/// Why a station built without the `simulator` feature cannot fly the embedded vehicle.
pub const NO_SIMULATOR: &str = "this station was built without the simulator (cargo feature \
     `simulator`): connect a vehicle with --port, or open a recording with --replay";

/// Heartbeat period, s (SPEC §3: 10 Hz).
pub const HEARTBEAT_PERIOD_S: f64 = 0.1;
/// Console lines kept.
pub const CONSOLE_LINES: usize = 2000;

/// One console line.
#[derive(Debug, Clone, PartialEq)]
pub struct ConsoleLine {
    pub t: f64,
    /// `true`: station → vehicle.
    pub outgoing: bool,
    /// The token as on the wire (canonical form), or the dropped bytes' description.
    pub raw: String,
    /// The token decoded: name, physical value and unit.
    pub decoded: String,
    pub error: bool,
}

pub struct Station {
    pub clock: StationClock,
    pub store: TelemetryStore,
    pub quality: LinkQuality,
    pub console: VecDeque<ConsoleLine>,
    /// Log heartbeats and routine telemetry in the console too.
    pub console_verbose: bool,
    link: Option<LinkHandle>,
    target: Option<LinkTarget>,
    port_open: bool,
    ever_open: bool,
    port_detail: String,
    hb_seq: i32,
    next_heartbeat: f64,
    /// Heartbeats in flight: (sequence, time sent).
    hb_sent: VecDeque<(i32, f64)>,
    /// Heartbeat round trips measured, s (newest last).
    pub round_trips: VecDeque<f64>,
    pub recording_dir: Option<PathBuf>,
    pub recording_path: Option<PathBuf>,
    /// The embedded vehicle's configuration (its seed, faults …).
    #[cfg(feature = "simulator")]
    pub sim_config: VehicleConfig,
    pub last_error: Option<String>,
    /// The vehicle clock of the telemetry cycle being decoded (its last `tm`), s.
    vehicle_clock: Option<f64>,
    capture: Option<VehicleCapture>,
    /// A kill being repeated until the vehicle confirms it (`kill.rs`).
    pending_kill: Option<PendingKill>,
    /// Camera frames from the embedded simulator; `None` on a real vehicle's link,
    /// whose pixels stay on board.
    pub camera: Option<CameraFeed>,
    /// The embedded simulator's operator and recogniser (skeleton, probabilities, the
    /// Gestures panel's buttons); `None` on a real vehicle's link.
    pub operator: Option<OperatorFeed>,
    /// What the gesture tokens say: the last verdict, the inputs accepted and refused.
    pub gestures: GestureHistory,
    /// Rung by the link thread when it has queued events (the core thread waits on it
    /// between its grid steps, so telemetry is taken in as it arrives).
    pub wake: crate::wake::Wake,
}

/// What a replay changes in a station besides its store: kept at each of a replay's
/// checkpoints, so going back in time restores the panels as they were then.
#[derive(Debug, Clone)]
pub struct ReplayState {
    quality: LinkQuality,
    console: VecDeque<ConsoleLine>,
    vehicle_clock: Option<f64>,
    gestures: GestureHistory,
}

impl ReplayState {
    /// Bytes held (the console's lines are most of it).
    pub fn bytes(&self) -> usize {
        std::mem::size_of::<ReplayState>()
            + self.quality.bytes()
            + self
                .console
                .iter()
                .map(|l| {
                    std::mem::size_of::<ConsoleLine>() + l.raw.capacity() + l.decoded.capacity()
                })
                .sum::<usize>()
            + self.gestures.events.len() * std::mem::size_of::<crate::gestures::GestureEvent>()
    }
}

impl Station {
    pub fn new() -> Station {
        Station::with_clock(StationClock::new())
    }

    /// A station on `clock` (tests pass a manual one).
    pub fn with_clock(clock: StationClock) -> Station {
        Station {
            clock,
            store: TelemetryStore::default(),
            quality: LinkQuality::default(),
            console: VecDeque::with_capacity(CONSOLE_LINES),
            console_verbose: false,
            link: None,
            target: None,
            port_open: false,
            ever_open: false,
            port_detail: String::new(),
            hb_seq: 0,
            next_heartbeat: 0.0,
            hb_sent: VecDeque::new(),
            round_trips: VecDeque::new(),
            recording_dir: None,
            recording_path: None,
            #[cfg(feature = "simulator")]
            sim_config: VehicleConfig::default(),
            last_error: None,
            vehicle_clock: None,
            capture: None,
            pending_kill: None,
            camera: None,
            operator: None,
            gestures: GestureHistory::default(),
            wake: crate::wake::Wake::default(),
        }
    }

    pub fn target(&self) -> Option<&LinkTarget> {
        self.target.as_ref()
    }

    /// Connect (after disconnecting whatever was connected). A station built without
    /// the simulator refuses [`LinkTarget::Simulator`] with [`NO_SIMULATOR`] in
    /// `last_error` and keeps what it had.
    pub fn connect(&mut self, target: LinkTarget) {
        // Only the embedded simulator has pixels to show.
        #[cfg(feature = "simulator")]
        let camera = matches!(target, LinkTarget::Simulator).then(CameraFeed::new);
        #[cfg(not(feature = "simulator"))]
        let camera: Option<CameraFeed> = None;
        #[cfg(feature = "simulator")]
        let operator = matches!(target, LinkTarget::Simulator).then(OperatorFeed::new);
        #[cfg(not(feature = "simulator"))]
        let operator: Option<OperatorFeed> = None;
        let connector: Box<dyn Connector> = match &target {
            #[cfg(feature = "simulator")]
            LinkTarget::Simulator => Box::new(
                SimulatorConnector::with_camera(
                    self.sim_config.clone(),
                    camera.clone().unwrap_or_default(),
                )
                .with_operator(operator.clone().unwrap_or_default()),
            ),
            #[cfg(not(feature = "simulator"))]
            LinkTarget::Simulator => {
                self.last_error = Some(NO_SIMULATOR.into());
                return;
            }
            LinkTarget::Serial { path, baud } => Box::new(SerialConnector {
                path: path.clone(),
                baud: *baud,
            }),
        };
        self.connect_with(connector, target);
        self.camera = camera;
        self.operator = operator;
    }

    /// Connect through any connector (tests use fakes).
    pub fn connect_with(&mut self, connector: Box<dyn Connector>, target: LinkTarget) {
        self.disconnect();
        let recorder = self
            .recording_dir
            .as_ref()
            .and_then(|dir| match Recorder::in_dir(dir) {
                Ok(r) => Some(r),
                Err(e) => {
                    self.last_error = Some(format!("not recording: {e}"));
                    log::error!("not recording: {e}");
                    None
                }
            });
        self.recording_path = recorder.as_ref().map(|r| r.path().to_owned());
        match LinkHandle::spawn_waking(connector, self.clock.clone(), recorder, self.wake.clone()) {
            Ok(h) => {
                self.link = Some(h);
                self.target = Some(target);
                self.quality = LinkQuality::default();
                self.last_error = None;
            }
            Err(e) => self.last_error = Some(format!("cannot start the link: {e}")),
        }
    }

    pub fn disconnect(&mut self) {
        if let Some(l) = self.link.take() {
            // What arrived before the close is in the recording: keep it in the store too.
            for e in l.close() {
                self.apply(e);
            }
        }
        self.target = None;
        self.port_open = false;
        self.ever_open = false;
        self.hb_sent.clear();
        // The next vehicle has its own clock.
        self.vehicle_clock = None;
        self.capture = None;
        self.pending_kill = None;
        self.camera = None;
        self.operator = None;
        // The next vehicle counts its gesture inputs from its own boot.
        self.gestures.link_changed();
    }

    /// The vehicle clock of the newest telemetry cycle, s.
    pub fn vehicle_clock(&self) -> Option<f64> {
        self.vehicle_clock
    }

    /// Record `ids` against the vehicle's clock from now on (replacing any capture),
    /// seeded with their newest values so the capture knows where they started.
    pub fn start_capture(&mut self, ids: &[TokenId]) {
        let mut c = VehicleCapture::new(ids);
        if let Some(t) = self.vehicle_clock {
            for id in ids {
                if let Some(v) = self.store.latest_physical(*id) {
                    c.push(t, *id, v);
                }
            }
        }
        self.capture = Some(c);
    }

    pub fn capture(&self) -> Option<&VehicleCapture> {
        self.capture.as_ref()
    }

    pub fn stop_capture(&mut self) -> Option<VehicleCapture> {
        self.capture.take()
    }

    pub fn is_connected(&self) -> bool {
        self.link.is_some()
    }

    /// The link state at `now`.
    pub fn link_state_at(&self, now: f64) -> LinkState {
        if self.link.is_none() {
            return LinkState::Disconnected;
        }
        if !self.port_open {
            return if self.ever_open {
                LinkState::Reconnecting
            } else {
                LinkState::Connecting
            };
        }
        match self.quality.silence_s(now) {
            Some(s) if s <= LOST_AFTER_S => LinkState::Connected,
            _ => LinkState::Lost,
        }
    }

    pub fn link_state(&self) -> LinkState {
        self.link_state_at(self.clock.now())
    }

    pub fn port_detail(&self) -> &str {
        &self.port_detail
    }

    /// Take in what the link reported and send what is due. The station core
    /// (`station_core.rs`) calls this on its own thread every few milliseconds, whether or not
    /// a window draws; a stalled core stops the heartbeats, so the vehicle's link-loss
    /// failsafe acts.
    pub fn tick(&mut self) {
        let now = self.clock.now();
        self.tick_at(now);
    }

    pub fn tick_at(&mut self, now: f64) {
        let events: Vec<LinkEvent> = match &self.link {
            Some(l) => {
                self.quality.drops = l.drops();
                l.events.try_iter().collect()
            }
            None => Vec::new(),
        };
        for e in events {
            self.apply(e);
        }
        self.quality.expire(now);
        self.repeat_kill(now);
        if self.port_open && now >= self.next_heartbeat {
            self.next_heartbeat = next_on_grid(self.next_heartbeat, HEARTBEAT_PERIOD_S, now);
            self.hb_seq = self.hb_seq.wrapping_add(1).max(0);
            let seq = self.hb_seq;
            if self.send(TokenId::Heartbeat, seq).is_ok() {
                self.hb_sent.push_back((seq, now));
                while self.hb_sent.len() > 50 {
                    self.hb_sent.pop_front();
                }
            }
        }
    }

    /// What a replay has changed here besides the store ([`ReplayState`]).
    pub fn replay_state(&self) -> ReplayState {
        ReplayState {
            quality: self.quality.clone(),
            console: self.console.clone(),
            vehicle_clock: self.vehicle_clock,
            gestures: self.gestures.clone(),
        }
    }

    /// Back to a [`Station::replay_state`] taken earlier.
    pub fn restore_replay_state(&mut self, state: &ReplayState) {
        self.quality.clone_from(&state.quality);
        self.console.clone_from(&state.console);
        self.vehicle_clock = state.vehicle_clock;
        self.gestures.clone_from(&state.gestures);
    }

    /// Apply one link event (also used by replay, with recorded events).
    pub fn apply(&mut self, e: LinkEvent) {
        match e {
            LinkEvent::Port { open, detail, .. } => {
                self.port_open = open;
                self.ever_open |= open;
                self.port_detail = detail;
            }
            LinkEvent::Received { t, bytes } => self.quality.on_received(t, bytes),
            LinkEvent::Decoded { t, result } => {
                self.quality.on_decoded(t, &result);
                self.on_decoded(t, result);
            }
            LinkEvent::Sent { t, bytes } => self.quality.on_sent(t, bytes.len()),
            LinkEvent::Noise { bytes, .. } => self.quality.counters.noise += bytes,
        }
    }

    fn on_decoded(&mut self, t: f64, result: Result<Token, DecodeError>) {
        match result {
            Ok(tok) => {
                if tok.id == TokenId::HeartbeatEcho
                    && let Some(pos) = self.hb_sent.iter().position(|(s, _)| *s == tok.value)
                {
                    let sent = self.hb_sent[pos].1;
                    self.round_trips.push_back(t - sent);
                    if self.round_trips.len() > 10_000 {
                        self.round_trips.pop_front();
                    }
                    self.hb_sent.drain(..=pos);
                }
                let changed = self.store.latest_value(tok.id) != Some(tok.value);
                if self.console_verbose || (is_event(tok.id) && changed) {
                    self.log(ConsoleLine {
                        t,
                        outgoing: false,
                        raw: wire_text(Link::Downlink, &tok),
                        decoded: describe(&tok),
                        error: false,
                    });
                }
                if tok.id == TokenId::Clock {
                    self.vehicle_clock = Some(tok.id.entry().to_physical(tok.value));
                }
                if let Some(g) = self.gestures.on_token(t, &tok) {
                    // A gesture's command, on the console and the plots' time axis like
                    // the station's own.
                    self.store
                        .record_gesture_command(t, g.command(), g.input.refused);
                    self.log(ConsoleLine {
                        t,
                        outgoing: false,
                        raw: wire_text(Link::Downlink, &tok),
                        decoded: g.describe(),
                        error: false,
                    });
                }
                if let (Some(c), Some(vt)) = (&mut self.capture, self.vehicle_clock) {
                    c.push(vt, tok.id, tok.id.entry().to_physical(tok.value));
                }
                self.store.record(t, tok.id, tok.value);
            }
            Err(e) => self.log(ConsoleLine {
                t,
                outgoing: false,
                raw: String::new(),
                decoded: format!("dropped: {e}"),
                error: true,
            }),
        }
    }

    /// Add a console line (the station's own, and the MAVLink bridge's).
    pub fn log(&mut self, line: ConsoleLine) {
        if self.console.len() >= CONSOLE_LINES {
            self.console.pop_front();
        }
        self.console.push_back(line);
    }

    /// The one command sender: encode with a checksum, queue for the link, keep it on
    /// the telemetry's time axis.
    pub fn send(&mut self, id: TokenId, value: i32) -> Result<(), SendError> {
        if id == TokenId::Kill {
            // Every way to kill (button, Space, joystick, typed) gets the same treatment.
            return self.kill();
        }
        self.send_copies(id, value, 1)
    }

    /// `copies` of one token in one write (logged and recorded once).
    fn send_copies(&mut self, id: TokenId, value: i32, copies: usize) -> Result<(), SendError> {
        let link = self.link.as_ref().ok_or(SendError::NotConnected)?;
        let mut bytes = Vec::new();
        for _ in 0..copies {
            push_token(&mut bytes, Link::Uplink, id, value, true)?;
        }
        let queued = if id == TokenId::Kill {
            link.send_urgent(bytes)
        } else {
            link.send(bytes)
        };
        queued.map_err(|e| match e {
            QueueError::Full => SendError::QueueFull,
            QueueError::Closed => SendError::NotConnected,
        })?;
        if asks_for_motion(id) {
            self.pending_kill = None;
        }
        let t = self.clock.now();
        self.store.record_command(t, id, value);
        if id != TokenId::Heartbeat || self.console_verbose {
            let tok = Token::new(id, value);
            let raw = wire_text(Link::Uplink, &tok);
            self.log(ConsoleLine {
                t,
                outgoing: true,
                raw: if copies > 1 {
                    format!("{raw} ×{copies}")
                } else {
                    raw
                },
                decoded: describe(&tok),
                error: false,
            });
        }
        Ok(())
    }

    /// Kill: the one command that goes out whatever the station believes. Sent three
    /// times at once, then repeated until the vehicle reports Ground with motors off
    /// (see `kill.rs`).
    pub fn kill(&mut self) -> Result<(), SendError> {
        let sent = self.send_copies(TokenId::Kill, 1, KILL_COPIES);
        // Refused even in the kill's places of a full write queue (a port that takes no
        // writes), it is still repeated until the vehicle confirms or the repeats give up.
        if matches!(sent, Ok(()) | Err(SendError::QueueFull)) {
            self.pending_kill = Some(PendingKill::new(self.clock.now()));
        }
        sent
    }

    /// A kill is being repeated, waiting for the vehicle's confirmation.
    pub fn kill_pending(&self) -> bool {
        self.pending_kill.is_some()
    }

    fn repeat_kill(&mut self, now: f64) {
        let Some(mut k) = self.pending_kill else {
            return;
        };
        self.pending_kill = match k.step(now, &self.store) {
            KillStep::Wait => Some(k),
            KillStep::Repeat => {
                // A failed send (port away) is retried at the next repeat.
                let _ = self.send_copies(TokenId::Kill, 1, 1);
                Some(k)
            }
            KillStep::Confirmed => None,
            KillStep::Unconfirmed => {
                let msg = format!(
                    "kill not confirmed by the vehicle after {:.0} s: check it",
                    crate::kill::KILL_REPEAT_FOR_S
                );
                log::error!("{msg}");
                self.last_error = Some(msg);
                None
            }
        };
    }

    /// Send what a person typed in the console: one or more uplink tokens, `;`
    /// optional at the end. Nothing is sent unless every token is valid.
    pub fn send_typed(&mut self, text: &str) -> Result<usize, SendError> {
        let mut line = text.trim().to_owned();
        if line.is_empty() {
            return Ok(0);
        }
        if !line.ends_with(';') {
            line.push(';');
        }
        let mut dec = Decoder::uplink().with_policy(hexa_protocol::ChecksumPolicy::Optional);
        let mut tokens = Vec::new();
        let mut error = None;
        dec.feed(line.as_bytes(), |r| match r {
            Ok(t) => tokens.push(t),
            Err(e) => error = error.or(Some(e)),
        });
        if let Some(e) = error {
            let t = self.clock.now();
            self.log(ConsoleLine {
                t,
                outgoing: true,
                raw: text.to_owned(),
                decoded: format!("not sent: {e}"),
                error: true,
            });
            return Err(SendError::Typed(e));
        }
        for tok in &tokens {
            self.send(tok.id, tok.value)?;
        }
        Ok(tokens.len())
    }

    // ---- what telemetry says -----------------------------------------------------------

    pub fn mode(&self) -> Option<FlightMode> {
        crate::commands::mode(&self.store)
    }

    pub fn motor_state(&self) -> Option<MotorState> {
        self.store
            .latest_value(TokenId::MotorsArmed)
            .and_then(MotorState::from_wire)
    }

    pub fn failsafe(&self) -> Option<Failsafe> {
        self.store
            .latest_value(TokenId::FailsafeFlags)
            .map(|v| Failsafe(v as u8))
    }

    /// Pack voltage, V.
    pub fn battery_volts(&self) -> Option<f64> {
        self.store.latest_physical(TokenId::PackVoltage)
    }

    /// Lowest cell voltage, V.
    pub fn min_cell_volts(&self) -> Option<f64> {
        (0..6)
            .filter_map(TokenId::cell)
            .filter_map(|c| self.store.latest_physical(c))
            .reduce(f64::min)
    }
}

impl Default for Station {
    fn default() -> Self {
        Station::new()
    }
}

impl Drop for Station {
    fn drop(&mut self) {
        self.disconnect();
    }
}

#[derive(Debug, thiserror::Error)]
pub enum SendError {
    #[error("not connected")]
    NotConnected,
    #[error("not sent: the link's write queue is full (the port is not taking writes)")]
    QueueFull,
    #[error(transparent)]
    Encode(#[from] EncodeError),
    #[error("{0}")]
    Typed(DecodeError),
}

/// The next slot of a fixed grid of `period` after `now`, keeping the grid's phase
/// (`due + period`, not `now + period`, so the rate does not drift with the caller's
/// timing). Slots missed while the caller stalled are skipped, not sent in a burst.
pub fn next_on_grid(due: f64, period: f64, now: f64) -> f64 {
    let mut next = due + period;
    if next <= now {
        // Stalled past one or more slots: the first slot after `now`, on the same grid.
        next += ((now - next) / period).floor() * period;
        while next <= now {
            next += period;
        }
    }
    next
}

/// Tokens that report events (answers, mode, flags, gains): the console shows them
/// when they change. Everything else only with "show all telemetry".
fn is_event(id: TokenId) -> bool {
    matches!(
        id.entry().group,
        hexa_protocol::Group::Counters | hexa_protocol::Group::Mode | hexa_protocol::Group::Gains
    ) && id != TokenId::TelemetryLoad
}

/// The canonical wire text of a token (with checksum).
pub fn wire_text(link: Link, tok: &Token) -> String {
    let mut b = Vec::new();
    match push_token(&mut b, link, tok.id, tok.value, true) {
        Ok(_) => String::from_utf8_lossy(&b).into_owned(),
        Err(_) => tok.to_string(),
    }
}

/// `name = value unit`, from the dictionary.
pub fn describe(tok: &Token) -> String {
    let e = tok.id.entry();
    let unit = e.unit.symbol();
    match tok.id {
        TokenId::FlightMode => format!(
            "{} = {}",
            e.name,
            FlightMode::from_wire(tok.value).map_or("?", |m| m.name())
        ),
        TokenId::RejectCode => format!(
            "{} = {}",
            e.name,
            hexa_protocol::RejectReason::from_wire(tok.value).map_or("none", |r| r.describe())
        ),
        TokenId::FailsafeFlags => {
            let names: Vec<&str> = Failsafe(tok.value as u8).names().collect();
            format!(
                "{} = {}",
                e.name,
                if names.is_empty() {
                    "none".into()
                } else {
                    names.join(", ")
                }
            )
        }
        _ if unit.is_empty() => format!("{} = {}", e.name, trim_float(tok.physical())),
        _ => format!("{} = {} {unit}", e.name, trim_float(tok.physical())),
    }
}

fn trim_float(v: f64) -> String {
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.to_owned() }
}
