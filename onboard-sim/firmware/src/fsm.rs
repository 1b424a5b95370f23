//! The flight state machine's state on the vehicle: the mode and when it was entered.
//!
//! The table itself is the protocol's contract ([`hexa_protocol::fsm`]), shared with the
//! station. Operator inputs go through it in `commands`; the automatic transitions
//! (Preflight's ramp elapsing, Landing's touchdown, failsafes) are decided by the
//! firmware each tick and applied with [`Fsm::force`].

use crate::real::Real;
use hexa_protocol::FlightMode;

/// The state and when it was entered.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fsm {
    state: FlightMode,
    since_us: u64,
}

impl Default for Fsm {
    fn default() -> Fsm {
        Fsm {
            state: FlightMode::Ground,
            since_us: 0,
        }
    }
}

impl Fsm {
    pub fn state(&self) -> FlightMode {
        self.state
    }

    /// Seconds in the current state at `now_us`.
    pub fn time_in_state(&self, now_us: u64) -> Real {
        now_us.saturating_sub(self.since_us) as Real * 1e-6
    }

    /// Enter `to` (no check: for transitions the table allowed, or automatic ones).
    pub fn force(&mut self, to: FlightMode, now_us: u64) {
        if to != self.state {
            self.state = to;
            self.since_us = now_us;
        }
    }
}
