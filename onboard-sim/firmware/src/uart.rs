//! The vehicle's serial port: sends queued frames at the configured baud (8N1, ten bits
//! a byte), acknowledgements before telemetry, never splitting or interleaving a token.
//! On the flight controller this is the transmit side of the ground link's driver; in
//! the simulator it is the same code, fed simulated line time.

use crate::hal::Frame;
use crate::real::Real;

/// Acknowledgements the queue holds: two or three a command, and a noisy uplink can
/// decode a rejection from every few bytes. Full, the oldest is dropped and counted.
pub const URGENT_QUEUE: usize = 256;
/// Telemetry frames the queue has room for: a second of backlog at 115 200 baud plus
/// two cycles. At higher bauds the backlog is shorter than a second.
pub const TELEMETRY_QUEUE: usize = 1280;

/// Acknowledgements waiting for the line.
pub type UrgentQueue = heapless::Deque<Frame, URGENT_QUEUE>;
/// Telemetry waiting for the line.
pub type TelemetryQueue = heapless::Deque<Frame, TELEMETRY_QUEUE>;

/// Most telemetry a queue may hold, in seconds of link time…
const MAX_BACKLOG_S: Real = 1.0;
/// …but never fewer frames than two full cycles (every downlink token twice).
const MIN_BACKLOG_FRAMES: usize = 2 * hexa_protocol::COUNT;

#[derive(Debug, Clone)]
pub struct Uart {
    bytes_per_s: Real,
    /// Telemetry frames the queue may hold (worked out once, not at every step).
    max_frames: usize,
    credit: Real,
    current: Option<(Frame, usize)>,
    /// Telemetry frames dropped because the queue held more than it can send in
    /// `MAX_BACKLOG_S` (stale telemetry is worse than none), or had no room.
    pub dropped_frames: u64,
}

impl Uart {
    pub fn new(baud: u32) -> Uart {
        let bytes_per_s = baud as Real / 10.0;
        let backlog = ((bytes_per_s * MAX_BACKLOG_S / 10.0) as usize).max(MIN_BACKLOG_FRAMES);
        Uart {
            bytes_per_s,
            // Room for one more cycle on top, so a cycle never meets a full queue.
            max_frames: backlog.min(TELEMETRY_QUEUE - hexa_protocol::COUNT),
            credit: 0.0,
            current: None,
            dropped_frames: 0,
        }
    }

    /// Let `dt` seconds of line time pass, handing the bytes sent to `wire`. Inline: it
    /// runs every 1 kHz tick from one place, and once the plant became its own crate LLVM
    /// stopped inlining it there, 17 M instructions of a 600 s `run` (PERFORMANCE.md).
    #[inline]
    pub fn step(
        &mut self,
        dt: Real,
        urgent: &mut UrgentQueue,
        telemetry: &mut TelemetryQueue,
        wire: &mut impl FnMut(&[u8]),
    ) {
        while telemetry.len() > self.max_frames {
            telemetry.pop_front();
            self.dropped_frames += 1;
        }
        // Credit does not pile up while idle: a byte cannot be sent before its time.
        self.credit = (self.credit + self.bytes_per_s * dt).min(self.bytes_per_s * dt + 1.0);
        while self.credit >= 1.0 {
            if self.current.is_none() {
                self.current = urgent
                    .pop_front()
                    .or_else(|| telemetry.pop_front())
                    .map(|f| (f, 0));
            }
            let Some((frame, pos)) = self.current.as_mut() else {
                self.credit = self.credit.min(1.0);
                break;
            };
            let bytes = frame.as_bytes();
            let rest = bytes.get(*pos..).unwrap_or_default();
            let n = rest.len().min(self.credit as usize);
            wire(&rest[..n]);
            *pos += n;
            self.credit -= n as Real;
            if *pos >= bytes.len() {
                self.current = None;
            }
        }
    }
}
