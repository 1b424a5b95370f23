//! Replaying a recording: its received bytes go through the same downlink decoder as
//! live, so a replayed store holds what the live one held.
//!
//! A session streams its file (issue 33): opening it reads the file once, start to
//! end, into the station, keeping a [`Checkpoint`] every five minutes of recording —
//! where the file was, the decoder, a [`StoreMark`] and the rest of what a replay
//! changes in a station ([`ReplayState`]). Going back in time rewinds the store to the
//! last checkpoint before the new position and reads on from there: a few minutes of
//! the file, not all of it, and no record is held in memory beyond the one being
//! applied. An eight-hour file then costs its telemetry's store (some 21 MB an hour)
//! and a few kilobytes a checkpoint.

use std::fs::File;
use std::io::BufReader;
use std::path::Path;

use hexa_protocol::{DecodeError, Decoder, Token, TokenId};

use crate::link::LinkEvent;
use crate::recording::{
    Direction, Record, RecordReader, RecordSource, Recording, RecordingError, Tail,
};
use crate::station::{ReplayState, Station};
use crate::store::{StoreMark, TelemetryStore};

/// Feed every record of `rec` into `station` as the link thread would have.
pub fn replay_all(station: &mut Station, rec: &Recording) {
    let mut player = Player::new(rec);
    player.advance_to(station, f64::INFINITY);
}

/// Recorded bytes into station events: the one place a replay, an export to `.tlog`
/// and a test turn a record into what the link thread would have sent.
#[derive(Debug, Clone)]
pub struct Feeder {
    decoder: Decoder,
    /// Reused between records (a record holds a handful of tokens).
    decoded: Vec<Result<Token, DecodeError>>,
}

impl Default for Feeder {
    fn default() -> Feeder {
        Feeder {
            decoder: Decoder::downlink(),
            decoded: Vec::new(),
        }
    }
}

impl Feeder {
    pub fn apply(&mut self, station: &mut Station, r: &Record) {
        match r.dir {
            Direction::Rx => {
                station.apply(LinkEvent::Received {
                    t: r.t,
                    bytes: r.bytes.len(),
                });
                let decoded = &mut self.decoded;
                decoded.clear();
                self.decoder.feed(&r.bytes, |result| decoded.push(result));
                for result in decoded.drain(..) {
                    station.apply(LinkEvent::Decoded { t: r.t, result });
                }
            }
            Direction::Tx => {
                station.apply(LinkEvent::Sent {
                    t: r.t,
                    bytes: r.bytes.clone(),
                });
                let mut up = Decoder::uplink();
                up.feed(&r.bytes, |result| {
                    if let Ok(tok) = result
                        && tok.id != TokenId::Heartbeat
                    {
                        station.store.record_command(r.t, tok.id, tok.value);
                    }
                });
            }
        }
    }
}

/// Plays a recording held in memory forward in time, on demand.
pub struct Player<'a> {
    rec: &'a Recording,
    next: usize,
    feeder: Feeder,
}

impl<'a> Player<'a> {
    pub fn new(rec: &'a Recording) -> Player<'a> {
        Player {
            rec,
            next: 0,
            feeder: Feeder::default(),
        }
    }

    /// Apply every record with a time ≤ `t`.
    pub fn advance_to(&mut self, station: &mut Station, t: f64) {
        while let Some(r) = self.rec.records.get(self.next).filter(|r| r.t <= t) {
            self.feeder.apply(station, r);
            self.next += 1;
        }
    }

    pub fn finished(&self) -> bool {
        self.next >= self.rec.records.len()
    }
}

/// Recording time between checkpoints, s: a seek back reads at most this much of the
/// file again (five minutes of telemetry: some 4 MB, a few tens of milliseconds).
pub const CHECKPOINT_EVERY_S: f64 = 300.0;

/// Samples a replay keeps per quantity: 24 hours at 100 Hz, more than any downlink
/// token's rate, so a whole day's recording is on the plots (a live station keeps
/// [`crate::store::DEFAULT_CAP_SAMPLES`]). A longer file drops its oldest samples, and
/// a seek back to them reads the file from its start.
pub const REPLAY_CAP_SAMPLES: usize = 24 * 3600 * 100;

/// Where a replay can start reading again: everything before `offset` applied.
#[derive(Debug, Clone)]
struct Checkpoint {
    /// The latest record time applied before it (records are in time order, but a
    /// station clock that stepped back must not make a checkpoint skip a record).
    applied_max: f64,
    offset: u64,
    feeder: Feeder,
    store: StoreMark,
    station: ReplayState,
}

impl Checkpoint {
    fn bytes(&self) -> usize {
        std::mem::size_of::<Checkpoint>() + self.store.bytes() + self.station.bytes()
    }
}

/// A recording being viewed: play, pause, seek, speed; it feeds a station of its own
/// through the same decoder as live.
pub struct ReplaySession {
    pub name: String,
    /// Playback position, station time of the recording, s.
    pub position: f64,
    pub playing: bool,
    pub speed: f64,
    span: (f64, f64),
    tail: Tail,
    reader: RecordReader<BufReader<File>>,
    /// The next record, read but later than the position.
    pending: Option<Record>,
    applied_max: f64,
    feeder: Feeder,
    checkpoints: Vec<Checkpoint>,
    /// Recording time of the next checkpoint, s (set by the first record).
    next_checkpoint: f64,
    /// How far into the file any pass has read: checkpoints are kept beyond it only.
    read_end: u64,
    /// Why reading stopped early after the file was opened (an I/O error midway).
    pub read_error: Option<String>,
}

/// Playback speeds offered.
pub const SPEEDS: [f64; 6] = [0.5, 1.0, 2.0, 4.0, 8.0, 16.0];

impl ReplaySession {
    /// Open `path` and read it all into `station` (whose store is replaced by one
    /// sized for a replay): the session starts at the recording's end, every plot
    /// filled. A file that is not a recording is an error; one cut short or damaged
    /// replays up to the damage (logged, and in [`ReplaySession::tail`]).
    pub fn open(path: &Path, station: &mut Station) -> Result<ReplaySession, RecordingError> {
        let reader = RecordReader::open(path)?;
        station.store = TelemetryStore::with_cap(REPLAY_CAP_SAMPLES);
        let mut session = ReplaySession {
            name: path.display().to_string(),
            position: f64::NEG_INFINITY,
            playing: false,
            speed: 1.0,
            span: (0.0, 0.0),
            tail: Tail::Clean,
            reader,
            pending: None,
            applied_max: f64::NEG_INFINITY,
            feeder: Feeder::default(),
            checkpoints: Vec::new(),
            next_checkpoint: f64::INFINITY,
            read_end: 0,
            read_error: None,
        };
        session.checkpoint(station);
        let mut span: Option<(f64, f64)> = None;
        session.apply_until(station, f64::INFINITY, |r| {
            span = Some(span.map_or((r.t, r.t), |(a, _)| (a, r.t)));
        });
        if let Some(e) = &session.read_error {
            log::warn!("{}: {e}; replaying what was read", path.display());
        }
        session.reader.warn_tail(path);
        session.tail = session.reader.tail().cloned().unwrap_or(Tail::Clean);
        session.span = span.unwrap_or((0.0, 0.0));
        session.position = session.span.1;
        Ok(session)
    }

    pub fn span(&self) -> (f64, f64) {
        self.span
    }

    /// How the file ended.
    pub fn tail(&self) -> &Tail {
        &self.tail
    }

    /// Bytes the session holds besides the station: its checkpoints and one record.
    pub fn bytes(&self) -> usize {
        self.checkpoints
            .iter()
            .map(Checkpoint::bytes)
            .sum::<usize>()
            + self.pending.as_ref().map_or(0, |r| r.bytes.capacity())
    }

    /// Checkpoints kept (one at the start, then one per [`CHECKPOINT_EVERY_S`]).
    pub fn checkpoints(&self) -> usize {
        self.checkpoints.len()
    }

    /// Move to `t`: forward by applying records, backward by rewinding to the last
    /// checkpoint before `t` and applying from there.
    pub fn seek(&mut self, station: &mut Station, t: f64) {
        let (a, b) = self.span();
        let t = t.clamp(a, b);
        if t < self.position {
            self.rewind(station, t);
        }
        self.position = t;
        self.apply_until(station, t, |_| {});
    }

    /// Advance by `wall_dt` seconds of wall time at the playback speed.
    pub fn tick(&mut self, station: &mut Station, wall_dt: f64) {
        if !self.playing {
            return;
        }
        let (_, end) = self.span();
        let t = (self.position + wall_dt * self.speed).min(end);
        self.seek(station, t);
        if t >= end {
            self.playing = false;
        }
    }

    fn rewind(&mut self, station: &mut Station, t: f64) {
        let k = self
            .checkpoints
            .iter()
            .rposition(|c| c.applied_max <= t)
            .unwrap_or(0);
        let Some(mut cp) = self.checkpoints.get(k) else {
            return;
        };
        if !station.store.rewind(&cp.store) {
            // The store dropped what the checkpoint still holds (past its cap): it is
            // empty now, as at the start; read the file from there.
            let Some(first) = self.checkpoints.first() else {
                return;
            };
            cp = first;
        }
        station.restore_replay_state(&cp.station);
        self.feeder.clone_from(&cp.feeder);
        self.applied_max = cp.applied_max;
        self.pending = None;
        if let Err(e) = self.reader.seek_to(cp.offset) {
            self.read_error = Some(e.to_string());
        }
    }

    fn checkpoint(&mut self, station: &Station) {
        self.checkpoints.push(Checkpoint {
            applied_max: self.applied_max,
            offset: self.reader.offset(),
            feeder: self.feeder.clone(),
            store: station.store.mark(),
            station: station.replay_state(),
        });
    }

    /// Apply records up to the first later than `t`, keeping checkpoints on the way
    /// where the file is read for the first time; `seen` sees each record applied.
    fn apply_until(&mut self, station: &mut Station, t: f64, mut seen: impl FnMut(&Record)) {
        if let Some(r) = self.pending.take() {
            if r.t > t {
                self.pending = Some(r);
                return;
            }
            self.feeder.apply(station, &r);
            self.applied_max = self.applied_max.max(r.t);
            seen(&r);
        }
        loop {
            let offset = self.reader.offset();
            if offset >= self.read_end {
                self.read_end = offset;
                if self.applied_max >= self.next_checkpoint {
                    self.checkpoint(station);
                    self.next_checkpoint = self.applied_max + CHECKPOINT_EVERY_S;
                }
            }
            let r = match self.reader.next_record() {
                Ok(Some(r)) => r,
                Ok(None) => return,
                Err(e) => {
                    self.read_error = Some(e.to_string());
                    return;
                }
            };
            if r.t > t {
                self.pending = Some(r.clone());
                return;
            }
            self.feeder.apply(station, r);
            if self.applied_max == f64::NEG_INFINITY {
                self.next_checkpoint = r.t + CHECKPOINT_EVERY_S;
            }
            self.applied_max = self.applied_max.max(r.t);
            seen(r);
        }
    }
}
