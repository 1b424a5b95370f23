//! The command contract: every (state, input) pair of the flight state machine, including
//! the refused ones, and every combination of the reported facts.

use hexa_protocol::fsm::{Effect, Input, Preconditions, transition};
use hexa_protocol::{Failsafe, FlightMode, Readiness, RejectReason, TokenId};

const MET: Preconditions = Preconditions::MET;

/// SPEC §4, written out independently of the implementation's `match`.
fn expected(state: FlightMode, input: Input, has_target: bool) -> Result<Effect, RejectReason> {
    use FlightMode::*;
    use Input::*;
    let ok = |s| Ok(Effect::Goto(s));
    match (state, input) {
        (_, Kill) => ok(Ground),
        (Ground, TakeOff) => ok(Preflight),
        (Ground, ManualOn) => ok(Manual),
        (Ground, Arm) => ok(Armed),
        (Armed, TakeOff) => ok(Preflight),
        (Armed, Disarm | Land) => ok(Ground),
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
                let pre = Preconditions { has_target, ..MET };
                let got = transition(state, input, &pre);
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
        2 * (54 - 21),
        "54 pairs: kill in all 6 states and 15 others accepted"
    );
}

/// Every mode × every `fp` value (all 32 combinations of the five facts) × every input:
/// only starting the motors (arm, take off, Manual from the ground; take off from
/// Armed) depends on the battery, sensors, heartbeat and motor test;
/// the target only chooses where leaving Manual goes; a refused start is reason 7.
#[test]
fn every_combination_of_the_reported_facts() {
    let starts = |s: FlightMode, i: Input| {
        (s == FlightMode::Ground && matches!(i, Input::TakeOff | Input::ManualOn | Input::Arm))
            || (s == FlightMode::Armed && i == Input::TakeOff)
    };
    for bits in 0..=Readiness::all().0 {
        let r = Readiness(bits);
        let start_ok = [
            Readiness::BATTERY_OK,
            Readiness::SENSORS_OK,
            Readiness::HEARTBEAT,
            Readiness::MOTORS_IDLE,
        ]
        .iter()
        .all(|f| r.contains(*f));
        let target = r.contains(Readiness::TARGET);
        for heard in [false, true] {
            let pre = Preconditions::judge(Some(r), heard);
            for state in FlightMode::ALL {
                for input in Input::ALL {
                    let got = transition(state, input, &pre);
                    let want = if starts(state, input) && !(start_ok && heard) {
                        Err(RejectReason::Precondition)
                    } else {
                        expected(state, input, target)
                    };
                    assert_eq!(got, want, "fp {bits} heard {heard}: {state:?} + {input:?}");
                }
            }
        }
    }
}

#[test]
fn no_report_means_nothing_is_assumed() {
    let pre = Preconditions::judge(None, true);
    assert_eq!(pre, Preconditions::default());
    for input in [Input::TakeOff, Input::ManualOn, Input::Arm] {
        assert_eq!(
            transition(FlightMode::Ground, input, &pre),
            Err(RejectReason::Precondition)
        );
    }
    // Kill and landing never depend on preconditions.
    assert_eq!(
        transition(FlightMode::Tracking, Input::Kill, &pre),
        Ok(Effect::Goto(FlightMode::Ground))
    );
    assert_eq!(
        transition(FlightMode::Tracking, Input::Land, &pre),
        Ok(Effect::Goto(FlightMode::Landing))
    );
}

#[test]
fn inputs_and_their_uplink_commands_round_trip() {
    for input in Input::ALL {
        let (id, value) = input.token();
        assert!(id.entry().in_range(value), "{input:?}");
        assert_eq!(Input::from_token(id, value), Some(input));
    }
    assert_eq!(Input::from_token(TokenId::Heartbeat, 1), None);
}

#[test]
fn readiness_bits_fit_the_fp_range() {
    let e = TokenId::Readiness.entry();
    assert_eq!(e.max, i32::from(Readiness::all().0));
    assert_eq!(e.letters(), *b"fp");
    let named: u8 = Readiness::NAMED.iter().map(|(f, _)| f.0).sum();
    assert_eq!(named, Readiness::all().0);
}

/// A seventh failsafe flag (64) outside `ff`'s range would be clamped to 63 on the way
/// out and read as every failsafe set: adding a flag fails here until the token's range
/// (and its description) is widened with it.
#[test]
fn failsafe_flags_fit_the_ff_range() {
    let e = TokenId::FailsafeFlags.entry();
    assert_eq!(e.letters(), *b"ff");
    assert_eq!((e.min, e.max), (0, i32::from(Failsafe::all().0)));
    let named: u8 = Failsafe::NAMED.iter().map(|(f, _)| f.0).sum();
    assert_eq!(named, Failsafe::all().0, "one bit per flag, none shared");
    for (flag, name) in Failsafe::NAMED {
        let listed = format!("{} {name}", flag.0);
        assert!(
            e.quantity.contains(&listed),
            "`ff` does not describe {listed}"
        );
    }
}
