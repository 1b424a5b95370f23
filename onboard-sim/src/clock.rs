//! Simulated time. Everything that happens in the vehicle is scheduled off a clock that
//! is passed in, never off the wall clock, so a seeded run is repeatable.

/// Time since boot in microseconds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
pub struct Micros(pub u64);

impl Micros {
    pub const ZERO: Micros = Micros(0);

    pub fn from_secs_f64(s: f64) -> Micros {
        Micros((s.max(0.0) * 1e6).round() as u64)
    }

    pub fn as_secs_f64(self) -> f64 {
        self.0 as f64 * 1e-6
    }

    pub fn as_millis(self) -> u64 {
        self.0 / 1000
    }

    /// Seconds from `earlier` to `self` (negative if `earlier` is later).
    pub fn secs_since(self, earlier: Micros) -> f64 {
        (self.0 as f64 - earlier.0 as f64) * 1e-6
    }

    pub fn saturating_add_secs(self, s: f64) -> Micros {
        Micros(self.0.saturating_add((s.max(0.0) * 1e6).round() as u64))
    }
}

/// The simulation clock: advanced only by its owner.
#[derive(Debug, Clone, Default)]
pub struct SimClock {
    now: Micros,
}

impl SimClock {
    pub fn new() -> SimClock {
        SimClock::default()
    }

    pub fn now(&self) -> Micros {
        self.now
    }

    pub fn advance(&mut self, us: u64) {
        self.now = Micros(self.now.0 + us);
    }
}

/// A fixed-rate schedule: due at `origin + k / hz` for k = 0, 1, 2, … (computed from k,
/// so 175 Hz does not drift by rounding each period).
#[derive(Debug, Clone)]
pub struct Rate {
    hz: f64,
    origin: Micros,
    count: u64,
    next: Micros,
}

impl Rate {
    /// `hz` must be positive and finite (the parameter validation checks it).
    pub fn new(hz: f64) -> Rate {
        Rate::with_offset(hz, Micros::ZERO)
    }

    /// First due at `origin` (to spread loops over ticks).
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

    /// True once per period; call at every tick. Missed periods are skipped, not
    /// replayed in a burst.
    pub fn due(&mut self, now: Micros) -> bool {
        if now < self.next {
            return false;
        }
        while self.next <= now {
            self.count += 1;
            let offset = (self.count as f64 * 1e6 / self.hz).round() as u64;
            self.next = Micros(self.origin.0 + offset);
        }
        true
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
}
