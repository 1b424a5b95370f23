//! Link quality as the operator sees it: tokens per second, errors by class, bytes per
//! second both ways, last heard. Computed from the link's events over a sliding second.

use std::collections::VecDeque;

use hexa_protocol::{Counters, DecodeError};

#[derive(Debug, Clone, Default)]
pub struct LinkQuality {
    /// Every outcome of the downlink decoder since the link was opened.
    pub counters: Counters,
    /// Station time of the last byte received.
    pub last_heard: Option<f64>,
    rx: VecDeque<(f64, usize)>,
    tx: VecDeque<(f64, usize)>,
    tokens: VecDeque<f64>,
    pub bytes_received: u64,
    pub bytes_sent: u64,
    /// What the link's full queues turned away (a station that stopped taking events,
    /// a port that stopped taking writes).
    pub drops: super::LinkDrops,
}

const WINDOW_S: f64 = 1.0;

fn trim<T>(q: &mut VecDeque<T>, now: f64, time: impl Fn(&T) -> f64) {
    while q.front().is_some_and(|x| now - time(x) > WINDOW_S) {
        q.pop_front();
    }
}

impl LinkQuality {
    pub fn on_received(&mut self, t: f64, bytes: usize) {
        self.last_heard = Some(t);
        self.bytes_received += bytes as u64;
        self.rx.push_back((t, bytes));
        trim(&mut self.rx, t, |x| x.0);
    }

    pub fn on_sent(&mut self, t: f64, bytes: usize) {
        self.bytes_sent += bytes as u64;
        self.tx.push_back((t, bytes));
        trim(&mut self.tx, t, |x| x.0);
    }

    pub fn on_decoded(&mut self, t: f64, result: &Result<hexa_protocol::Token, DecodeError>) {
        match result {
            Ok(_) => {
                self.counters.ok += 1;
                self.tokens.push_back(t);
                trim(&mut self.tokens, t, |x| *x);
            }
            Err(DecodeError::Syntax) => self.counters.syntax += 1,
            Err(DecodeError::Overflow) => self.counters.overflow += 1,
            Err(DecodeError::Checksum | DecodeError::MissingChecksum) => {
                self.counters.checksum += 1
            }
            Err(DecodeError::Unknown { .. }) => self.counters.unknown += 1,
            Err(DecodeError::Range { .. }) => self.counters.range += 1,
        }
    }

    /// Bytes the sliding windows hold. Each event trims its window as it arrives, so
    /// this stays a second's worth however long nobody calls [`LinkQuality::expire`]
    /// (a replay applying hours of events at once).
    pub fn bytes(&self) -> usize {
        (self.rx.capacity() + self.tx.capacity()) * std::mem::size_of::<(f64, usize)>()
            + self.tokens.capacity() * std::mem::size_of::<f64>()
    }

    /// Forget the sliding windows (e.g. on reconnect); totals stay.
    pub fn expire(&mut self, now: f64) {
        trim(&mut self.rx, now, |x| x.0);
        trim(&mut self.tx, now, |x| x.0);
        trim(&mut self.tokens, now, |x| *x);
    }

    pub fn tokens_per_s(&self) -> f64 {
        self.tokens.len() as f64 / WINDOW_S
    }

    pub fn rx_bytes_per_s(&self) -> f64 {
        self.rx.iter().map(|x| x.1).sum::<usize>() as f64 / WINDOW_S
    }

    pub fn tx_bytes_per_s(&self) -> f64 {
        self.tx.iter().map(|x| x.1).sum::<usize>() as f64 / WINDOW_S
    }

    /// Seconds since the vehicle was last heard.
    pub fn silence_s(&self, now: f64) -> Option<f64> {
        self.last_heard.map(|t| (now - t).max(0.0))
    }
}
