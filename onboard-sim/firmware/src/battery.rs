//! The battery as a take-off precondition: judged on a valid measurement, never assumed.
//!
//! The battery-low *flag* (SPEC §4) needs a cell below 3.5 V for 2 s; that debounce keeps
//! a sag under load from landing the vehicle. Starting the motors is stricter: until the
//! pack has been measured it is unknown, and unknown refuses, as does any recent reading
//! below the threshold — at once, without waiting for the flag.

use crate::clock::Micros;
use crate::real::Real;

use super::failsafe::CELL_LOW_V;

/// Readings that must all be valid and at or above [`CELL_LOW_V`] (0.5 s at 10 Hz).
pub const VALID_READINGS: usize = 5;
/// The newest reading must be this recent, s (three periods at 10 Hz: one late sample
/// is tolerated, a stopped gauge is not).
pub const READING_STALE_S: Real = 0.3;

/// The lowest cell of the last few battery readings.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BatteryGauge {
    lowest_cells: [Real; VALID_READINGS],
    /// Consecutive valid readings, up to [`VALID_READINGS`].
    valid: usize,
    next: usize,
    last: Option<Micros>,
}

impl BatteryGauge {
    /// A reading of every cell. A reading with a cell at or below 0 V, or not finite, is
    /// no measurement (an open divider, a broken wire): the count starts again.
    pub fn on_reading(&mut self, t: Micros, cells: &[Real]) {
        self.last = Some(t);
        let measured = !cells.is_empty() && cells.iter().all(|v| v.is_finite() && *v > 0.0);
        if measured {
            let lowest = cells.iter().copied().fold(Real::INFINITY, Real::min);
            self.lowest_cells[self.next] = lowest;
            self.next = (self.next + 1) % VALID_READINGS;
            self.valid = (self.valid + 1).min(VALID_READINGS);
        } else {
            self.valid = 0;
        }
    }

    /// The lowest cell over the last [`VALID_READINGS`] readings, V, once that many
    /// valid readings have arrived and the newest is fresh at `now`.
    pub fn lowest_cell_v(&self, now: Micros) -> Option<Real> {
        let fresh = self
            .last
            .is_some_and(|t| now.secs_since(t) <= READING_STALE_S);
        (fresh && self.valid == VALID_READINGS).then(|| {
            self.lowest_cells
                .iter()
                .copied()
                .fold(Real::INFINITY, Real::min)
        })
    }

    /// The battery may start the motors: measured, and every recent cell reading at or
    /// above the low threshold.
    pub fn ok_to_start(&self, now: Micros) -> bool {
        self.lowest_cell_v(now).is_some_and(|v| v >= CELL_LOW_V)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(ms: u64) -> Micros {
        Micros(ms * 1000)
    }

    #[test]
    fn unknown_until_enough_readings_then_ok_on_a_full_pack() {
        let mut g = BatteryGauge::default();
        assert!(!g.ok_to_start(at(0)));
        for k in 0..VALID_READINGS as u64 {
            assert!(!g.ok_to_start(at(k * 100)), "after {k} readings");
            g.on_reading(at(k * 100), &[4.2; 6]);
        }
        assert!(g.ok_to_start(at(450)));
        // A gauge that stops reporting is unknown again.
        assert!(!g.ok_to_start(at(1000)));
    }

    #[test]
    fn one_low_cell_refuses_at_once_and_for_the_whole_window() {
        let mut g = BatteryGauge::default();
        for k in 0..10 {
            g.on_reading(at(k * 100), &[4.0; 6]);
        }
        assert!(g.ok_to_start(at(950)));
        g.on_reading(at(1000), &[4.0, 4.0, 3.49, 4.0, 4.0, 4.0]);
        assert!(!g.ok_to_start(at(1000)));
        for k in 11..(10 + VALID_READINGS as u64) {
            g.on_reading(at(k * 100), &[4.0; 6]);
            assert!(
                !g.ok_to_start(at(k * 100)),
                "low reading still in the window"
            );
        }
        g.on_reading(at(1500), &[4.0; 6]);
        assert!(g.ok_to_start(at(1500)));
    }

    #[test]
    fn an_invalid_reading_starts_the_count_again() {
        let mut g = BatteryGauge::default();
        for k in 0..10 {
            g.on_reading(at(k * 100), &[4.0; 6]);
        }
        g.on_reading(at(1000), &[4.0, 0.0, 4.0, 4.0, 4.0, 4.0]);
        assert!(!g.ok_to_start(at(1000)));
        g.on_reading(at(1100), &[4.0, Real::NAN, 4.0, 4.0, 4.0, 4.0]);
        assert!(!g.ok_to_start(at(1100)));
        g.on_reading(at(1200), &[]);
        assert!(g.lowest_cell_v(at(1200)).is_none());
    }
}
