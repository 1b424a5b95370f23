//! Replaying a recording: its received bytes go through the same downlink decoder as
//! live, so a replayed store holds what the live one held.

use hexa_protocol::{Decoder, TokenId};

use crate::link::LinkEvent;
use crate::recording::{Direction, Recording};
use crate::station::Station;

/// Feed every record of `rec` into `station` as the link thread would have.
pub fn replay_all(station: &mut Station, rec: &Recording) {
    let mut player = Player::new(rec);
    player.advance_to(station, f64::INFINITY);
}

/// Plays a recording forward in time, on demand.
pub struct Player<'a> {
    rec: &'a Recording,
    next: usize,
    decoder: Decoder,
}

impl<'a> Player<'a> {
    pub fn new(rec: &'a Recording) -> Player<'a> {
        Player {
            rec,
            next: 0,
            decoder: Decoder::downlink(),
        }
    }

    /// Apply every record with a time ≤ `t`.
    pub fn advance_to(&mut self, station: &mut Station, t: f64) {
        while let Some(r) = self.rec.records.get(self.next).filter(|r| r.t <= t) {
            apply_record(station, &mut self.decoder, r);
            self.next += 1;
        }
    }

    pub fn finished(&self) -> bool {
        self.next >= self.rec.records.len()
    }
}

/// A recording being viewed: play, pause, seek, speed; it feeds a station of its own
/// through the same decoder as live.
pub struct ReplaySession {
    pub recording: Recording,
    pub name: String,
    /// Playback position, station time of the recording, s.
    pub position: f64,
    pub playing: bool,
    pub speed: f64,
    next: usize,
    decoder: Decoder,
}

/// Playback speeds offered.
pub const SPEEDS: [f64; 6] = [0.5, 1.0, 2.0, 4.0, 8.0, 16.0];

impl ReplaySession {
    pub fn new(recording: Recording, name: String) -> ReplaySession {
        let start = recording.span().map_or(0.0, |s| s.0);
        ReplaySession {
            recording,
            name,
            position: start,
            playing: false,
            speed: 1.0,
            next: 0,
            decoder: Decoder::downlink(),
        }
    }

    pub fn span(&self) -> (f64, f64) {
        self.recording.span().unwrap_or((0.0, 0.0))
    }

    /// Move to `t`: forward by applying records, backward by starting over.
    pub fn seek(&mut self, station: &mut Station, t: f64) {
        let (a, b) = self.span();
        let t = t.clamp(a, b);
        if t < self.position {
            station.store.clear();
            station.quality = Default::default();
            station.console.clear();
            self.next = 0;
            self.decoder = Decoder::downlink();
        }
        self.position = t;
        self.apply_until(station, t);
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

    fn apply_until(&mut self, station: &mut Station, t: f64) {
        while let Some(r) = self.recording.records.get(self.next).filter(|r| r.t <= t) {
            apply_record(station, &mut self.decoder, r);
            self.next += 1;
        }
    }
}

fn apply_record(station: &mut Station, decoder: &mut Decoder, r: &crate::recording::Record) {
    match r.dir {
        Direction::Rx => {
            station.apply(LinkEvent::Received {
                t: r.t,
                bytes: r.bytes.len(),
            });
            let mut decoded = Vec::new();
            decoder.feed(&r.bytes, |result| decoded.push(result));
            for result in decoded {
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
