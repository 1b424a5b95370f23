//! The link: a thread that owns the port, decodes what arrives, writes what the
//! command sender queued, records both directions, and reconnects when the port comes
//! back. It talks to the station only through two bounded crossbeam channels: a station
//! that stops taking events (a stalled core) costs a known amount of memory, not all of
//! it, and what a full queue turned away is counted and shown (`LinkDrops`). The
//! recording is written on this thread, so it keeps every byte either way.

#[cfg(feature = "simulator")]
pub mod camera_bridge;
pub mod port;
pub mod quality;
#[cfg(feature = "simulator")]
pub mod simulator;

use std::io;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use crossbeam_channel::{Receiver, Sender, TrySendError};
use hexa_protocol::{DecodeError, Decoder, Token};

use crate::recording::{Direction, Recorder};
pub use port::{Connector, StationPort};

/// What the station knows about its link.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum LinkState {
    #[default]
    Disconnected,
    /// Opening the port for the first time.
    Connecting,
    /// Port open and the vehicle heard within the last second.
    Connected,
    /// Port open, but nothing heard for more than a second.
    Lost,
    /// The port failed (unplugged); trying to open it again.
    Reconnecting,
}

impl LinkState {
    pub fn label(self) -> &'static str {
        match self {
            LinkState::Disconnected => "disconnected",
            LinkState::Connecting => "connecting",
            LinkState::Connected => "connected",
            LinkState::Lost => "link lost",
            LinkState::Reconnecting => "reconnecting",
        }
    }
}

/// Silence after which an open link counts as lost, s. The operator must see "link lost"
/// within 1 s of the link dropping; the vehicle's own failsafe acts after 1.0 s (SPEC §4),
/// so the station says it first. Full telemetry leaves no gap near this long even at
/// 9600 baud (a token every few milliseconds), so a healthy link never shows lost.
pub const LOST_AFTER_S: f64 = 0.75;
/// How often a failed port is tried again, s.
pub const RETRY_EVERY_S: f64 = 0.25;

/// Events the link thread holds for the station at most: some 20 s of a full 115 200
/// baud downlink (about 2 500 events a second), a few MB. Past it, data events are
/// dropped and counted; the port's own events keep a reserve of their own.
pub const EVENT_QUEUE: usize = 65_536;
/// Room kept in the event queue for the port's events (opened, failed), which data
/// never crowds out: a station that catches up must learn the port's state.
const PORT_EVENT_RESERVE: usize = 64;
/// Writes the station may queue for the port at most: seconds of commands at any rate
/// the station sends them. A port that takes no writes makes `send` fail, counted.
pub const COMMAND_QUEUE: usize = 1024;
/// Room kept in the write queue for kills ([`LinkHandle::send_urgent`]): a queue full of
/// stale commands never refuses the kill.
pub const KILL_RESERVE: usize = 16;

/// What the link's full queues turned away since the link was opened.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LinkDrops {
    /// Events the station was not taking (the recording still has their bytes).
    pub events: u64,
    /// Writes the port was not taking (each one's `send` failed).
    pub commands: u64,
}

impl LinkDrops {
    pub fn total(&self) -> u64 {
        self.events + self.commands
    }
}

#[derive(Debug, Default)]
struct DropCounters {
    events: AtomicU64,
    commands: AtomicU64,
}

/// The link thread's end of the event queue.
struct EventQueue {
    tx: Sender<LinkEvent>,
    capacity: usize,
    drops: Arc<DropCounters>,
    /// Rung once a read's (or a port change's) events are queued: the core takes them
    /// now, not at its next grid step.
    wake: crate::wake::Wake,
}

impl EventQueue {
    /// Queue `e` unless the queue is full (data events leave the port's reserve free);
    /// a dropped event is counted, never waited for: this thread also writes the kill.
    fn offer(&self, e: LinkEvent) {
        let is_port = matches!(e, LinkEvent::Port { .. });
        self.queue(e, is_port);
        if is_port {
            self.wake.notify();
        }
    }

    fn queue(&self, e: LinkEvent, is_port: bool) {
        let room = if is_port {
            self.capacity
        } else {
            self.capacity.saturating_sub(PORT_EVENT_RESERVE)
        };
        if self.tx.len() >= room {
            self.drops.events.fetch_add(1, Ordering::Relaxed);
            return;
        }
        match self.tx.try_send(e) {
            Ok(()) | Err(TrySendError::Disconnected(_)) => {}
            Err(TrySendError::Full(_)) => {
                self.drops.events.fetch_add(1, Ordering::Relaxed);
            }
        }
    }
}

/// What the link thread tells the station. Times are seconds on the station clock.
#[derive(Debug, Clone, PartialEq)]
pub enum LinkEvent {
    /// The port opened (`true`) or failed and is being retried (`false`).
    Port { t: f64, open: bool, detail: String },
    /// Bytes read from the port.
    Received { t: f64, bytes: usize },
    /// A decoded token or a dropped one.
    Decoded {
        t: f64,
        result: Result<Token, DecodeError>,
    },
    /// Bytes written to the port.
    Sent { t: f64, bytes: Vec<u8> },
    /// Bytes the decoder found outside any token.
    Noise { t: f64, bytes: u64 },
}

/// The station's clock: seconds since it started. Shared by the link thread, the
/// station core and the window so that every event is on one time axis. Tests can use
/// a manual clock that only moves when they advance it.
#[derive(Debug, Clone)]
pub struct StationClock {
    source: ClockSource,
}

#[derive(Debug, Clone)]
enum ClockSource {
    Wall(Instant),
    /// Microseconds, moved by [`StationClock::advance`].
    Manual(Arc<AtomicU64>),
}

impl StationClock {
    /// The wall clock, from now.
    pub fn new() -> StationClock {
        StationClock {
            source: ClockSource::Wall(Instant::now()),
        }
    }

    /// A clock at 0 s that moves only when [`advance`](Self::advance) is called (every
    /// clone shares it).
    pub fn manual() -> StationClock {
        StationClock {
            source: ClockSource::Manual(Arc::new(AtomicU64::new(0))),
        }
    }

    pub fn now(&self) -> f64 {
        match &self.source {
            ClockSource::Wall(epoch) => epoch.elapsed().as_secs_f64(),
            ClockSource::Manual(us) => us.load(Ordering::Acquire) as f64 * 1e-6,
        }
    }

    pub fn is_manual(&self) -> bool {
        matches!(self.source, ClockSource::Manual(_))
    }

    /// Move a manual clock on by `secs` (a wall clock ignores it).
    pub fn advance(&self, secs: f64) {
        if let ClockSource::Manual(us) = &self.source {
            us.fetch_add((secs.max(0.0) * 1e6).round() as u64, Ordering::AcqRel);
        }
    }
}

impl Default for StationClock {
    fn default() -> Self {
        StationClock::new()
    }
}

/// Why a write was not queued for the port.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum QueueError {
    #[error("the link's write queue is full: the port is not taking writes")]
    Full,
    #[error("the link thread has stopped")]
    Closed,
}

/// A running link thread.
pub struct LinkHandle {
    pub events: Receiver<LinkEvent>,
    commands: Sender<Vec<u8>>,
    command_capacity: usize,
    drops: Arc<DropCounters>,
    stop: Arc<AtomicBool>,
    thread: Option<JoinHandle<()>>,
    pub description: String,
}

impl LinkHandle {
    /// Start the link thread on `connector`, recording to `recorder` if given.
    pub fn spawn(
        connector: Box<dyn Connector>,
        clock: StationClock,
        recorder: Option<Recorder>,
    ) -> io::Result<LinkHandle> {
        LinkHandle::spawn_waking(connector, clock, recorder, crate::wake::Wake::default())
    }

    /// [`spawn`](Self::spawn), ringing `wake` whenever events are queued.
    pub fn spawn_waking(
        connector: Box<dyn Connector>,
        clock: StationClock,
        recorder: Option<Recorder>,
        wake: crate::wake::Wake,
    ) -> io::Result<LinkHandle> {
        LinkHandle::spawn_inner(connector, clock, recorder, EVENT_QUEUE, COMMAND_QUEUE, wake)
    }

    /// [`spawn`](Self::spawn) with queues of the given sizes (tests fill small ones).
    pub fn spawn_with_queues(
        connector: Box<dyn Connector>,
        clock: StationClock,
        recorder: Option<Recorder>,
        event_queue: usize,
        command_queue: usize,
    ) -> io::Result<LinkHandle> {
        let wake = crate::wake::Wake::default();
        LinkHandle::spawn_inner(connector, clock, recorder, event_queue, command_queue, wake)
    }

    fn spawn_inner(
        connector: Box<dyn Connector>,
        clock: StationClock,
        recorder: Option<Recorder>,
        event_queue: usize,
        command_queue: usize,
        wake: crate::wake::Wake,
    ) -> io::Result<LinkHandle> {
        let event_queue = event_queue.max(PORT_EVENT_RESERVE + 1);
        let (ev_tx, ev_rx) = crossbeam_channel::bounded(event_queue);
        let command_capacity = command_queue.max(KILL_RESERVE + 1);
        let (cmd_tx, cmd_rx) = crossbeam_channel::bounded(command_capacity);
        let drops = Arc::new(DropCounters::default());
        let events = EventQueue {
            tx: ev_tx,
            capacity: event_queue,
            drops: drops.clone(),
            wake,
        };
        let stop = Arc::new(AtomicBool::new(false));
        let description = connector.describe();
        let s = stop.clone();
        let thread = std::thread::Builder::new()
            .name("hexa-link".into())
            .spawn(move || link_thread(connector, clock, recorder, events, cmd_rx, s))?;
        Ok(LinkHandle {
            events: ev_rx,
            commands: cmd_tx,
            command_capacity,
            drops,
            stop,
            thread: Some(thread),
            description,
        })
    }

    /// Queue bytes for the port (the command sender's only way out). Fails, counted,
    /// when the queue is full (the port has stopped taking writes) or the thread ended.
    /// The last few places are the kill's ([`send_urgent`](Self::send_urgent)).
    pub fn send(&self, bytes: Vec<u8>) -> Result<(), QueueError> {
        if self.commands.len() + KILL_RESERVE >= self.command_capacity {
            self.drops.commands.fetch_add(1, Ordering::Relaxed);
            return Err(QueueError::Full);
        }
        self.send_urgent(bytes)
    }

    /// [`send`](Self::send) for a kill: it may take the places kept for it.
    pub fn send_urgent(&self, bytes: Vec<u8>) -> Result<(), QueueError> {
        match self.commands.try_send(bytes) {
            Ok(()) => Ok(()),
            Err(TrySendError::Full(_)) => {
                self.drops.commands.fetch_add(1, Ordering::Relaxed);
                Err(QueueError::Full)
            }
            Err(TrySendError::Disconnected(_)) => Err(QueueError::Closed),
        }
    }

    /// Writes queued for the port and not yet taken by the link thread.
    pub fn queued_writes(&self) -> usize {
        self.commands.len()
    }

    /// What the full queues turned away so far.
    pub fn drops(&self) -> LinkDrops {
        LinkDrops {
            events: self.drops.events.load(Ordering::Relaxed),
            commands: self.drops.commands.load(Ordering::Relaxed),
        }
    }

    /// Stop the thread and wait for it (the recording is flushed and closed); returns
    /// the events it sent that were not taken yet.
    pub fn close(mut self) -> Vec<LinkEvent> {
        self.shutdown();
        self.events.try_iter().collect()
    }

    fn shutdown(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}

impl Drop for LinkHandle {
    fn drop(&mut self) {
        self.shutdown();
    }
}

fn link_thread(
    mut connector: Box<dyn Connector>,
    clock: StationClock,
    mut recorder: Option<Recorder>,
    events: EventQueue,
    commands: Receiver<Vec<u8>>,
    stop: Arc<AtomicBool>,
) {
    let mut decoder = Decoder::downlink();
    let mut buf = vec![0u8; 4096];
    let mut last_error = String::new();
    while !stop.load(Ordering::Relaxed) {
        let mut port = match connector.open() {
            Ok(p) => p,
            Err(e) => {
                let detail = e.to_string();
                if detail != last_error {
                    log::warn!("link: {}: {detail}", connector.describe());
                    events.offer(LinkEvent::Port {
                        t: clock.now(),
                        open: false,
                        detail: detail.clone(),
                    });
                    last_error = detail;
                }
                // Commands queued while the port is away are stale: drop them.
                while commands.try_recv().is_ok() {}
                std::thread::sleep(Duration::from_secs_f64(RETRY_EVERY_S));
                continue;
            }
        };
        last_error.clear();
        decoder.reset_stream();
        log::info!("link: {} open", connector.describe());
        events.offer(LinkEvent::Port {
            t: clock.now(),
            open: true,
            detail: connector.describe(),
        });
        let failure = loop {
            if stop.load(Ordering::Relaxed) {
                // Commands queued before the close still go out (e.g. `Xm0`, `Kk1`).
                while let Ok(bytes) = commands.try_recv() {
                    if port.write_all(&bytes).is_err() {
                        break;
                    }
                    if let Some(r) = recorder.as_mut() {
                        r.write(Direction::Tx, clock.now(), &bytes);
                    }
                    events.offer(LinkEvent::Sent {
                        t: clock.now(),
                        bytes,
                    });
                }
                break None;
            }
            match port.read_timeout(&mut buf, Duration::from_millis(5)) {
                Ok(0) => {}
                Ok(n) => {
                    let t = clock.now();
                    if let Some(r) = recorder.as_mut() {
                        r.write(Direction::Rx, t, &buf[..n]);
                    }
                    events.offer(LinkEvent::Received { t, bytes: n });
                    let noise_before = decoder.counters().noise;
                    decoder.feed(&buf[..n], |result| {
                        events.offer(LinkEvent::Decoded { t, result });
                    });
                    let noise = decoder.counters().noise - noise_before;
                    if noise > 0 {
                        events.offer(LinkEvent::Noise { t, bytes: noise });
                    }
                    events.wake.notify();
                }
                Err(e) => break Some(e),
            }
            let mut write_err = None;
            while let Ok(bytes) = commands.try_recv() {
                let t = clock.now();
                if let Err(e) = port.write_all(&bytes) {
                    write_err = Some(e);
                    break;
                }
                if let Some(r) = recorder.as_mut() {
                    r.write(Direction::Tx, t, &bytes);
                }
                events.offer(LinkEvent::Sent { t, bytes });
            }
            if let Some(e) = write_err {
                break Some(e);
            }
            if let Some(r) = recorder.as_mut() {
                r.flush_if_due();
            }
        };
        if let Some(e) = failure {
            log::warn!("link: {} failed: {e}", connector.describe());
            events.offer(LinkEvent::Port {
                t: clock.now(),
                open: false,
                detail: e.to_string(),
            });
            last_error = e.to_string();
            std::thread::sleep(Duration::from_secs_f64(RETRY_EVERY_S));
        }
    }
    if let Some(mut r) = recorder {
        r.finish();
    }
}
