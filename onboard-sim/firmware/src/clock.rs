//! Time as the flight controller keeps it: integer microseconds since boot, passed in
//! by whoever drives the firmware (the simulator's clock, the PIL host, or a board's
//! timer), never read from a wall clock, so a seeded run is repeatable.

use crate::real::Real;

/// Microseconds since boot.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct Micros(pub u64);

impl Micros {
    pub const ZERO: Micros = Micros(0);

    pub fn from_secs_f64(s: f64) -> Micros {
        Micros(libm::round(s.max(0.0) * 1e6) as u64)
    }

    /// Seconds since boot, in `f64`: absolute time needs more than `f32`'s 24 bits.
    pub fn as_secs_f64(self) -> f64 {
        self.0 as f64 * 1e-6
    }

    pub fn as_millis(self) -> u64 {
        self.0 / 1000
    }

    /// Seconds from `earlier` to `self` (negative if `earlier` is later). The difference
    /// is taken in integers first, so it is exact in `f32` too.
    pub fn secs_since(self, earlier: Micros) -> Real {
        let us = self.0 as i64 - earlier.0 as i64;
        us as Real * 1e-6
    }

    pub fn saturating_add_secs(self, s: f64) -> Micros {
        Micros(self.0.saturating_add(libm::round(s.max(0.0) * 1e6) as u64))
    }
}

/// Fires at `hz` off a [`Micros`] clock, without drift: the n-th event is at
/// `origin + round(n / hz)`, not at the last event plus a rounded period.
#[derive(Debug, Clone)]
pub struct Rate {
    hz: f64,
    origin: Micros,
    count: u64,
    next: Micros,
}

impl Rate {
    pub fn new(hz: f64) -> Rate {
        Rate::with_offset(hz, Micros::ZERO)
    }

    pub fn with_offset(hz: f64, origin: Micros) -> Rate {
        Rate {
            hz,
            origin,
            count: 0,
            next: origin,
        }
    }

    pub fn hz(&self) -> f64 {
        self.hz
    }

    /// True once for each period that has begun by `now` (several periods missed
    /// count as one event: a late tick runs the loop once, not in a burst).
    ///
    /// Inline, so that a tick on which nothing is due costs one comparison at the
    /// caller: the simulator's eight sensor rates ask at every 1 kHz step from across
    /// the crate line, and a call saving six registers each time was 5 % of `hexa-sim
    /// run` (docs/PERFORMANCE.md, issue 33).
    #[inline]
    pub fn due(&mut self, now: Micros) -> bool {
        if now < self.next {
            return false;
        }
        self.advance(now);
        true
    }

    /// Count the periods begun by `now` and schedule the next one.
    #[inline(never)]
    fn advance(&mut self, now: Micros) {
        while self.next <= now {
            self.count += 1;
            // f64 on the MCU too: count × 1e6 outgrows f32's mantissa within seconds.
            let offset = libm::round(self.count as f64 * 1e6 / self.hz) as u64;
            self.next = Micros(self.origin.0 + offset);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rate_fires_at_its_frequency_without_drift() {
        let mut r = Rate::new(175.0);
        let fired = (0..1_000_000u64)
            .step_by(1000)
            .filter(|&t| r.due(Micros(t)))
            .count();
        assert_eq!(fired, 175); // one second of 1 ms ticks
        let mut r = Rate::new(150.0);
        let fired = (0..60_000_000u64)
            .step_by(1000)
            .filter(|&t| r.due(Micros(t)))
            .count();
        assert_eq!(fired, 9000);
    }

    #[test]
    fn intervals_are_exact_late_in_a_long_flight() {
        let t0 = Micros(3_600_000_000); // an hour in
        assert_eq!(Micros(t0.0 + 6667).secs_since(t0), 6667.0 * 1e-6);
        assert!(t0.secs_since(Micros(t0.0 + 1000)) < 0.0);
    }
}
