//! Step tests: how long the next lasts, and when the running one ends.

use crate::real::{Real, wide};
use hexa_protocol::FlightMode;

use crate::clock::Micros;

/// Duration of a step when the station has not set one (`Sd`), s.
pub const DEFAULT_STEP_S: Real = 2.0;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepTest {
    duration_s: Real,
    until: Option<Micros>,
}

impl Default for StepTest {
    fn default() -> StepTest {
        StepTest {
            duration_s: DEFAULT_STEP_S,
            until: None,
        }
    }
}

impl StepTest {
    pub fn set_duration(&mut self, seconds: Real) {
        self.duration_s = seconds;
    }

    /// A step starts at `now` and lasts the set duration.
    pub fn start(&mut self, now: Micros) {
        self.until = Some(now.saturating_add_secs(wide(self.duration_s)));
    }

    /// Whether the running step ends at `now`: after its time, or as soon as the state
    /// it ran in is left. Ends it if so.
    pub fn ends(&mut self, now: Micros, state: FlightMode) -> bool {
        let over = self.until.is_some_and(|until| {
            now >= until || !matches!(state, FlightMode::Tracking | FlightMode::Manual)
        });
        if over {
            self.until = None;
        }
        over
    }
}
