//! The vehicle's serial port: sends queued frames at the configured baud (8N1, ten bits
//! a byte), acknowledgements before telemetry, never splitting or interleaving a token.

use std::collections::VecDeque;

use crate::hal::Frame;

#[derive(Debug, Clone)]
pub struct Uart {
    bytes_per_s: f64,
    /// Telemetry frames the queue may hold (worked out once, not at every step).
    max_frames: usize,
    credit: f64,
    current: Option<(Frame, usize)>,
    /// Telemetry frames dropped because the queue held more than it can send in
    /// `MAX_BACKLOG_S` (stale telemetry is worse than none).
    pub dropped_frames: u64,
}

/// Most telemetry a queue may hold, in seconds of link time…
const MAX_BACKLOG_S: f64 = 1.0;
/// …but never fewer frames than two full cycles (every downlink token twice).
const MIN_BACKLOG_FRAMES: usize = 2 * hexa_protocol::COUNT;

impl Uart {
    pub fn new(baud: u32) -> Uart {
        let bytes_per_s = f64::from(baud) / 10.0;
        Uart {
            bytes_per_s,
            max_frames: ((bytes_per_s * MAX_BACKLOG_S / 10.0) as usize).max(MIN_BACKLOG_FRAMES),
            credit: 0.0,
            current: None,
            dropped_frames: 0,
        }
    }

    /// Let `dt` seconds of line time pass, moving bytes onto `wire`.
    pub fn step(
        &mut self,
        dt: f64,
        urgent: &mut VecDeque<Frame>,
        telemetry: &mut VecDeque<Frame>,
        wire: &mut Vec<u8>,
    ) {
        while telemetry.len() > self.max_frames {
            telemetry.pop_front();
            self.dropped_frames += 1;
        }
        self.credit = (self.credit + self.bytes_per_s * dt).min(self.bytes_per_s * dt + 1.0);
        while self.credit >= 1.0 {
            if self.current.is_none() {
                self.current = urgent
                    .pop_front()
                    .or_else(|| telemetry.pop_front())
                    .map(|f| (f, 0));
            }
            let Some((frame, pos)) = self.current.as_mut() else {
                // Idle line: credit does not accumulate into a burst.
                self.credit = self.credit.min(1.0);
                break;
            };
            // As many whole bytes of the frame as the credit pays for, in one copy.
            // `credit − n` is exact (an integer off a float ≥ n), so this is the same
            // as sending them one at a time.
            let bytes = frame.as_bytes();
            let rest = bytes.get(*pos..).unwrap_or_default();
            let n = rest.len().min(self.credit as usize);
            wire.extend_from_slice(&rest[..n]);
            *pos += n;
            self.credit -= n as f64;
            if *pos >= bytes.len() {
                self.current = None;
            }
        }
    }
}
