//! Every (state, input) pair of the flight state machine, including the refused ones.

use hexa_protocol::{FlightMode, RejectReason};
use hexa_sim::firmware::fsm::{Effect, Input, Preconditions, transition};

const MET: Preconditions = Preconditions {
    battery_ok: true,
    sensors_ok: true,
    heartbeat: true,
    motors_idle: true,
};

/// SPEC §4, written out independently of the implementation's `match`.
fn expected(state: FlightMode, input: Input, has_target: bool) -> Result<Effect, RejectReason> {
    use FlightMode::*;
    use Input::*;
    let ok = |s| Ok(Effect::Goto(s));
    match (state, input) {
        (_, Kill) => ok(Ground),
        (Ground, TakeOff) => ok(Preflight),
        (Ground, ManualOn) => ok(Manual),
        (Preflight, Land) => ok(Ground),
        (Preflight, ManualOn) => ok(Manual),
        (Tracking, Proceed) => Ok(Effect::Distance(-1)),
        (Tracking, Retreat) => Ok(Effect::Distance(1)),
        (Tracking, Land) => ok(Landing),
        (Tracking, ManualOn) => ok(Manual),
        (Landing, Land) => Ok(Effect::Stay),
        (Manual, ManualOff) => ok(if has_target { Tracking } else { Landing }),
        (Manual, Land) => ok(Landing),
        _ => Err(RejectReason::WrongState),
    }
}

#[test]
fn every_state_input_pair() {
    let mut refused = 0;
    for state in FlightMode::ALL {
        for input in Input::ALL {
            for has_target in [false, true] {
                let got = transition(state, input, &MET, has_target);
                assert_eq!(
                    got,
                    expected(state, input, has_target),
                    "{state:?} + {input:?} (target {has_target})"
                );
                refused += usize::from(got == Err(RejectReason::WrongState));
            }
        }
    }
    assert_eq!(
        refused,
        2 * (35 - 16),
        "35 pairs: kill in all 5 states and 11 others accepted"
    );
}

#[test]
fn starting_the_motors_needs_every_precondition() {
    for (i, pre) in [
        Preconditions {
            battery_ok: false,
            ..MET
        },
        Preconditions {
            sensors_ok: false,
            ..MET
        },
        Preconditions {
            heartbeat: false,
            ..MET
        },
        Preconditions {
            motors_idle: false,
            ..MET
        },
    ]
    .iter()
    .enumerate()
    {
        for input in [Input::TakeOff, Input::ManualOn] {
            assert_eq!(
                transition(FlightMode::Ground, input, pre, true),
                Err(RejectReason::Precondition),
                "case {i}"
            );
        }
        // Kill never depends on preconditions.
        assert_eq!(
            transition(FlightMode::Tracking, Input::Kill, pre, true),
            Ok(Effect::Goto(FlightMode::Ground))
        );
    }
}
