//! The flight state machine (SPEC §4, thesis Table 4.1), as one explicit table.
//!
//! The state is the wire's `FlightMode`. Operator inputs go through [`transition`];
//! the automatic ones (Preflight's ramp elapsing, Landing's touchdown, failsafes) are
//! decided by the firmware each tick and applied with [`Fsm::force`].

use hexa_protocol::{FlightMode, RejectReason};

/// An operator input (uplink `Ct Cl Cp Cr Cm Kk`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Input {
    TakeOff,
    Land,
    Proceed,
    Retreat,
    ManualOn,
    ManualOff,
    Kill,
}

impl Input {
    pub const ALL: [Input; 7] = [
        Input::TakeOff,
        Input::Land,
        Input::Proceed,
        Input::Retreat,
        Input::ManualOn,
        Input::ManualOff,
        Input::Kill,
    ];
}

/// What must hold for the motors to start (take off, or Manual from the ground).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Preconditions {
    pub battery_ok: bool,
    pub sensors_ok: bool,
    pub heartbeat: bool,
    /// Motor test is off.
    pub motors_idle: bool,
}

impl Preconditions {
    pub fn all_met(&self) -> bool {
        self.battery_ok && self.sensors_ok && self.heartbeat && self.motors_idle
    }
}

/// The effect of an accepted input.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Effect {
    /// Go to this state (its entry action is the firmware's).
    Goto(FlightMode),
    /// Stay, moving the distance setpoint by this many steps (−1 proceed, +1 retreat).
    Distance(i8),
    /// Stay; nothing to do (landing while already landing).
    Stay,
}

/// The table: what `input` does in `state`, or why it is refused.
///
/// `has_target`: vision sees the target (leaving Manual goes to Tracking only then).
pub fn transition(
    state: FlightMode,
    input: Input,
    pre: &Preconditions,
    has_target: bool,
) -> Result<Effect, RejectReason> {
    use Effect::{Distance, Goto, Stay};
    use FlightMode::{Ground, Landing, Manual, Preflight, Tracking};
    let start = |to| {
        if pre.all_met() {
            Ok(Goto(to))
        } else {
            Err(RejectReason::Precondition)
        }
    };
    match (state, input) {
        (_, Input::Kill) => Ok(Goto(Ground)),
        (Ground, Input::TakeOff) => start(Preflight),
        (Ground, Input::ManualOn) => start(Manual),
        (Preflight, Input::Land) => Ok(Goto(Ground)), // abort: still on the floor
        (Preflight, Input::ManualOn) => Ok(Goto(Manual)),
        (Tracking, Input::Proceed) => Ok(Distance(-1)),
        (Tracking, Input::Retreat) => Ok(Distance(1)),
        (Tracking, Input::Land) => Ok(Goto(Landing)),
        (Tracking, Input::ManualOn) => Ok(Goto(Manual)),
        (Landing, Input::Land) => Ok(Stay),
        (Manual, Input::ManualOff) => Ok(Goto(if has_target { Tracking } else { Landing })),
        (Manual, Input::Land) => Ok(Goto(Landing)),
        _ => Err(RejectReason::WrongState),
    }
}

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
    pub fn time_in_state(&self, now_us: u64) -> f64 {
        now_us.saturating_sub(self.since_us) as f64 * 1e-6
    }

    /// Enter `to` (no check: for transitions the table allowed, or automatic ones).
    pub fn force(&mut self, to: FlightMode, now_us: u64) {
        if to != self.state {
            self.state = to;
            self.since_us = now_us;
        }
    }
}
