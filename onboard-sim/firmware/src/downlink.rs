//! The downlink's queues: acknowledgements ahead of telemetry, the schedule's cycle, and
//! the measured load (`tl`).

use hexa_protocol::TokenId;

use super::telemetry::{self, Plan};
use crate::clock::{Micros, Rate};
use crate::hal::Frame;
use crate::link_config::LinkConfig;
use crate::uart::{TelemetryQueue, UrgentQueue};

/// Slots of the load window (100 ms each: one second).
const LOAD_SLOTS: usize = 10;
const LOAD_SLOT_US: u64 = 100_000;

#[derive(Debug, Clone)]
pub struct Downlink {
    plan: Plan,
    cycle_rate: Rate,
    cycle: u64,
    baud: u32,
    checksum: bool,
    /// Frames for the UART: acknowledgements first, then telemetry.
    pub urgent: UrgentQueue,
    pub telemetry: TelemetryQueue,
    /// Frames that found their queue full (the oldest was dropped to make room).
    pub overflowed: u64,
    /// Bytes queued per 100 ms slot over the last second, for `tl`.
    load_window: [usize; LOAD_SLOTS],
    load_slot: u64,
}

impl Downlink {
    pub fn new(link: LinkConfig) -> Downlink {
        let plan = telemetry::plan(link.baud, link.checksum);
        Downlink {
            cycle_rate: Rate::with_offset(plan.cycle_hz, Micros(250)),
            plan,
            cycle: 0,
            baud: link.baud,
            checksum: link.checksum,
            urgent: UrgentQueue::new(),
            telemetry: TelemetryQueue::new(),
            overflowed: 0,
            load_window: [0; LOAD_SLOTS],
            load_slot: 0,
        }
    }

    pub fn plan(&self) -> &Plan {
        &self.plan
    }

    /// The index of the telemetry cycle due at `now`, if one is.
    pub fn cycle_due(&mut self, now: Micros) -> Option<u64> {
        if !self.cycle_rate.due(now) {
            return None;
        }
        let cycle = self.cycle;
        self.cycle += 1;
        Some(cycle)
    }

    /// Queue an acknowledgement ahead of the telemetry. Queued telemetry of the same
    /// token carries an older value and would arrive after it: it is dropped.
    pub fn ack(&mut self, id: TokenId, value: i32, now: Micros) {
        for _ in 0..self.telemetry.len() {
            if let Some(f) = self.telemetry.pop_front()
                && !f.carries(id)
            {
                // Popped one, so there is room for it again.
                let _ = self.telemetry.push_back(f);
            }
        }
        if let Some(f) = Frame::downlink(id, value, self.checksum) {
            self.count_load(f.as_bytes().len(), now);
            if self.urgent.is_full() {
                self.urgent.pop_front();
                self.overflowed += 1;
            }
            let _ = self.urgent.push_back(f);
        }
    }

    /// Queue a telemetry value, clamped into the dictionary's range.
    pub fn push_telemetry(&mut self, id: TokenId, value: i32, now: Micros) {
        let e = id.entry();
        if let Some(f) = Frame::downlink(id, value.clamp(e.min, e.max), self.checksum) {
            self.count_load(f.as_bytes().len(), now);
            if self.telemetry.is_full() {
                self.telemetry.pop_front();
                self.overflowed += 1;
            }
            let _ = self.telemetry.push_back(f);
        }
    }

    fn count_load(&mut self, bytes: usize, now: Micros) {
        let slot = now.0 / LOAD_SLOT_US;
        while self.load_slot < slot {
            self.load_slot += 1;
            self.load_window[(self.load_slot % LOAD_SLOTS as u64) as usize] = 0;
        }
        self.load_window[(slot % LOAD_SLOTS as u64) as usize] += bytes;
    }

    /// Measured downlink load over the last second, percent of capacity.
    pub fn load_pct(&self) -> f64 {
        let bytes: usize = self.load_window.iter().sum();
        bytes as f64 / telemetry::capacity_bps(self.baud) * 100.0
    }
}
