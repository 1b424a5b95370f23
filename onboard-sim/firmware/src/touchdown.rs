//! Touchdown from the ultrasonic range (SPEC §4: the PING reads nothing below 0.3 m).

use crate::real::Real;
/// A reading at or below this is the sensor's minimum, m.
const RANGE_MIN_M: Real = 0.30;
/// A lost echo after a reading below this means the floor is too close to see, m.
const LOST_ECHO_BELOW_M: Real = 0.40;
/// Consecutive floor readings that make a touchdown.
const FLOOR_READINGS: u8 = 2;
/// A landing asked for within this long of Tracking's start, s, with no echo at all
/// since the take-off, takes silence for the floor (below).
pub const FRESH_TRACKING_S: Real = 1.0;

/// The range history that decides touchdown.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Touchdown {
    last_range: Option<Real>,
    low_range_count: u8,
    /// Consecutive readings without an echo while none has come since the take-off.
    silent_count: u8,
    /// This landing began right after a take-off ([`FRESH_TRACKING_S`]).
    fresh_takeoff: bool,
}

impl Touchdown {
    /// An ultrasonic reading (`None`: no echo).
    pub fn observe(&mut self, range: Option<Real>) {
        let at_minimum = match range {
            Some(r) => r <= RANGE_MIN_M,
            None => self.last_range.is_some_and(|r| r < LOST_ECHO_BELOW_M),
        };
        self.low_range_count = if at_minimum {
            self.low_range_count.saturating_add(1)
        } else {
            0
        };
        self.silent_count = if range.is_none() && self.last_range.is_none() {
            self.silent_count.saturating_add(1)
        } else {
            0
        };
        if let Some(r) = range {
            self.last_range = Some(r);
        }
    }

    /// The floor, twice in a row: a reading at its minimum, or a lost echo after a
    /// descent through 0.4 m — or silence, in a landing begun right after the take-off
    /// with no echo since: the vehicle never rose the 3 cm into the sensor's range
    /// (MAVSDK's take-off, "in air" at once, land). Later, silence is a dead sensor as
    /// likely as the floor, and the height estimate without it drifts: the landing
    /// goes on (motors on) rather than stopping them at an unknown height.
    pub fn touched_down(&self) -> bool {
        self.low_range_count >= FLOOR_READINGS
            || (self.fresh_takeoff && self.silent_count >= FLOOR_READINGS)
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

    /// Count floor readings from now on (entering Landing); `fresh_takeoff`: the
    /// landing begins within [`FRESH_TRACKING_S`] of Tracking's start.
    pub fn restart_count(&mut self, fresh_takeoff: bool) {
        self.low_range_count = 0;
        self.silent_count = 0;
        self.fresh_takeoff = fresh_takeoff;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn after(readings: &[Option<Real>], fresh_takeoff: bool) -> bool {
        let mut t = Touchdown::default();
        t.forget_range();
        t.restart_count(fresh_takeoff);
        for r in readings {
            t.observe(*r);
        }
        t.touched_down()
    }

    #[test]
    fn the_floor_is_a_minimum_reading_an_echo_lost_low_or_silence_right_after_take_off() {
        for fresh in [false, true] {
            assert!(after(&[Some(0.8), Some(0.5), Some(0.3), Some(0.3)], fresh));
            assert!(after(&[Some(0.5), Some(0.35), None, None], fresh));
            // An echo lost high up (beyond range, a soft floor) is not the floor.
            assert!(!after(&[Some(1.2), None, None, None], fresh));
            // One reading is no touchdown.
            assert!(!after(&[Some(0.8), Some(0.3)], fresh));
            assert!(!after(&[None], fresh));
        }
        // Never in range since a take-off just now: still on the floor.
        assert!(after(&[None, None], true));
        // Never in range after a flight: a dead sensor as likely as the floor.
        assert!(!after(&[None, None, None, None], false));
    }
}
