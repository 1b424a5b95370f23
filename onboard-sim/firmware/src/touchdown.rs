//! Touchdown from the ultrasonic range (SPEC §4: the PING reads nothing below 0.3 m).

use crate::real::Real;
/// A reading at or below this is the sensor's minimum, m.
const RANGE_MIN_M: Real = 0.30;
/// A lost echo after a reading below this means the floor is too close to see, m.
const LOST_ECHO_BELOW_M: Real = 0.40;
/// Consecutive floor readings that make a touchdown.
const FLOOR_READINGS: u8 = 2;

/// The range history that decides touchdown.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Touchdown {
    last_range: Option<Real>,
    low_range_count: u8,
}

impl Touchdown {
    /// An ultrasonic reading (`None`: no echo).
    pub fn observe(&mut self, range: Option<Real>) {
        let at_minimum = match range {
            Some(r) => r <= RANGE_MIN_M,
            // No echo since the take-off at all: it never rose into the sensor's
            // range (0.3 m and up), so it is still on the floor. A landing asked for
            // right after the ramp (MAVSDK's take-off, then land) ends there.
            None => self.last_range.is_none_or(|r| r < LOST_ECHO_BELOW_M),
        };
        self.low_range_count = if at_minimum {
            self.low_range_count.saturating_add(1)
        } else {
            0
        };
        if let Some(r) = range {
            self.last_range = Some(r);
        }
    }

    /// A reading at its minimum, or a lost echo after a descent through 0.4 m or with
    /// no echo since the take-off, twice in a row: the floor.
    pub fn touched_down(&self) -> bool {
        self.low_range_count >= FLOOR_READINGS
    }

    /// Forget everything (on the ground).
    pub fn reset(&mut self) {
        *self = Touchdown::default();
    }

    /// Forget the last range (taking off: the floor reading before the climb must not
    /// count as a descent).
    pub fn forget_range(&mut self) {
        self.last_range = None;
    }

    /// Count floor readings from now on (entering Landing).
    pub fn restart_count(&mut self) {
        self.low_range_count = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn after(readings: &[Option<Real>]) -> bool {
        let mut t = Touchdown::default();
        t.forget_range();
        t.restart_count();
        for r in readings {
            t.observe(*r);
        }
        t.touched_down()
    }

    #[test]
    fn the_floor_is_a_minimum_reading_or_an_echo_lost_low_or_never_had() {
        assert!(after(&[Some(0.8), Some(0.5), Some(0.3), Some(0.3)]));
        assert!(after(&[Some(0.5), Some(0.35), None, None]));
        // Never in range since the take-off: still on the floor.
        assert!(after(&[None, None]));
        // An echo lost high up (beyond the sensor's range, a soft floor) is not the floor.
        assert!(!after(&[Some(1.2), None, None, None]));
        // One reading is no touchdown.
        assert!(!after(&[Some(0.8), Some(0.3)]));
        assert!(!after(&[None]));
    }
}
