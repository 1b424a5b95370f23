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
            match r.dir {
                Direction::Rx => {
                    station.apply(LinkEvent::Received {
                        t: r.t,
                        bytes: r.bytes.len(),
                    });
                    let mut decoded = Vec::new();
                    self.decoder.feed(&r.bytes, |result| decoded.push(result));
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
            self.next += 1;
        }
    }

    pub fn finished(&self) -> bool {
        self.next >= self.rec.records.len()
    }
}
