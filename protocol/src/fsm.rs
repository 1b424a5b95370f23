//! The command contract: the flight state machine's table (SPEC §4, thesis Table 4.1)
//! and the preconditions it is judged on.
//!
//! Both sides run this module: the vehicle to decide a command, the station to offer it.
//! They feed it the same facts — the vehicle its own [`Readiness`], the station the
//! `fp` the vehicle reported — through the one function [`Preconditions::judge`], so a
//! button is enabled exactly when the vehicle would accept its command.

use crate::codes::{FlightMode, Readiness, RejectReason};
use crate::dictionary::TokenId;

/// An operator input (uplink `Ct Cl Cp Cr Cm Ca Kk`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Input {
    TakeOff,
    Land,
    Proceed,
    Retreat,
    ManualOn,
    ManualOff,
    /// Motors to idle on the floor (`Ca1`): the MAVLink world's arm.
    Arm,
    /// Motors off from Armed (`Ca0`). Never in the air: that is the kill.
    Disarm,
    Kill,
}

impl Input {
    pub const ALL: [Input; 9] = [
        Input::TakeOff,
        Input::Land,
        Input::Proceed,
        Input::Retreat,
        Input::ManualOn,
        Input::ManualOff,
        Input::Arm,
        Input::Disarm,
        Input::Kill,
    ];

    /// The input an uplink command carries, if it is a flight command. The decoder has
    /// already checked the value against the dictionary's range.
    pub const fn from_token(id: TokenId, value: i32) -> Option<Input> {
        Some(match id {
            TokenId::TakeOff => Input::TakeOff,
            TokenId::Land => Input::Land,
            TokenId::Proceed => Input::Proceed,
            TokenId::Retreat => Input::Retreat,
            TokenId::Manual if value == 1 => Input::ManualOn,
            TokenId::Manual => Input::ManualOff,
            TokenId::Arm if value == 1 => Input::Arm,
            TokenId::Arm => Input::Disarm,
            TokenId::Kill => Input::Kill,
            _ => return None,
        })
    }

    /// The uplink command that carries this input.
    pub const fn token(self) -> (TokenId, i32) {
        match self {
            Input::TakeOff => (TokenId::TakeOff, 1),
            Input::Land => (TokenId::Land, 1),
            Input::Proceed => (TokenId::Proceed, 1),
            Input::Retreat => (TokenId::Retreat, 1),
            Input::ManualOn => (TokenId::Manual, 1),
            Input::ManualOff => (TokenId::Manual, 0),
            Input::Arm => (TokenId::Arm, 1),
            Input::Disarm => (TokenId::Arm, 0),
            Input::Kill => (TokenId::Kill, 1),
        }
    }
}

/// The facts the table is judged on besides the state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Preconditions {
    /// The battery has a valid measurement at or above the low threshold.
    pub battery_ok: bool,
    /// Filter initialised, IMU samples fresh, no sensor fault.
    pub sensors_ok: bool,
    /// A heartbeat within the link timeout (and, at the station, the vehicle is heard).
    pub heartbeat: bool,
    /// Motor test is off.
    pub motors_idle: bool,
    /// Vision has a valid fix on the target: leaving Manual goes to Tracking only then.
    /// Not needed to start the motors.
    pub has_target: bool,
}

impl Preconditions {
    /// Every precondition met.
    pub const MET: Preconditions = Preconditions {
        battery_ok: true,
        sensors_ok: true,
        heartbeat: true,
        motors_idle: true,
        has_target: true,
    };

    /// The one way to build preconditions, on both sides.
    ///
    /// `reported`: the vehicle's readiness — its own on the vehicle, the last `fp` at
    /// the station (`None` before the first `fp`: nothing is assumed, so the motors may
    /// not start). `heard`: the station hears the vehicle now (the vehicle passes
    /// `true`); a stale `fp` from a silent vehicle does not count as a heartbeat.
    pub const fn judge(reported: Option<Readiness>, heard: bool) -> Preconditions {
        let r = match reported {
            Some(r) => r,
            None => Readiness::empty(),
        };
        Preconditions {
            battery_ok: r.contains(Readiness::BATTERY_OK),
            sensors_ok: r.contains(Readiness::SENSORS_OK),
            heartbeat: heard && r.contains(Readiness::HEARTBEAT),
            motors_idle: r.contains(Readiness::MOTORS_IDLE),
            has_target: r.contains(Readiness::TARGET),
        }
    }

    /// Everything needed to start the motors (arm, take off, or Manual from the ground).
    pub const fn may_start_motors(&self) -> bool {
        self.battery_ok && self.sensors_ok && self.heartbeat && self.motors_idle
    }
}

/// The effect of an accepted input.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Effect {
    /// Go to this state (its entry action is the vehicle's).
    Goto(FlightMode),
    /// Stay, moving the distance setpoint by this many steps (−1 proceed, +1 retreat).
    Distance(i8),
    /// Stay; nothing to do (landing while already landing).
    Stay,
}

/// The table: what `input` does in `state`, or why it is refused.
pub const fn transition(
    state: FlightMode,
    input: Input,
    pre: &Preconditions,
) -> Result<Effect, RejectReason> {
    use Effect::{Distance, Goto, Stay};
    use FlightMode::{Armed, Ground, Landing, Manual, Preflight, Tracking};
    let may_start = pre.may_start_motors();
    match (state, input) {
        (_, Input::Kill) => Ok(Goto(Ground)),
        // Motors at idle are motors on: arming is judged as a take-off is, and a
        // take-off from Armed as one from the ground.
        (Ground, Input::Arm) if may_start => Ok(Goto(Armed)),
        (Ground | Armed, Input::TakeOff) if may_start => Ok(Goto(Preflight)),
        (Ground, Input::ManualOn) if may_start => Ok(Goto(Manual)),
        (Ground, Input::TakeOff | Input::ManualOn | Input::Arm) => Err(RejectReason::Precondition),
        (Armed, Input::TakeOff) => Err(RejectReason::Precondition),
        (Armed, Input::Disarm | Input::Land) => Ok(Goto(Ground)),
        (Preflight, Input::Land) => Ok(Goto(Ground)), // abort: still on the floor
        (Preflight, Input::ManualOn) => Ok(Goto(Manual)),
        (Tracking, Input::Proceed) => Ok(Distance(-1)),
        (Tracking, Input::Retreat) => Ok(Distance(1)),
        (Tracking, Input::Land) => Ok(Goto(Landing)),
        (Tracking, Input::ManualOn) => Ok(Goto(Manual)),
        (Landing, Input::Land) => Ok(Stay),
        (Manual, Input::ManualOff) => Ok(Goto(if pre.has_target { Tracking } else { Landing })),
        (Manual, Input::Land) => Ok(Goto(Landing)),
        _ => Err(RejectReason::WrongState),
    }
}
