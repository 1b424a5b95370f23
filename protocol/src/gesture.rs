//! The operator's gestures as both sides name them (SPEC §9): the flight classes, their
//! codes in `oc`, the state-machine input each asks for, and the `oi` report of the last
//! gesture input. The vehicle recognises; the station only reads these codes.

use crate::codes::FlightMode;
use crate::fsm::Input;

/// Skeleton frames in one classification window: 1 s at the Kinect's 30 Hz (SPEC §9).
/// The vehicle's recogniser, the skeleton-window CSV and the station's panels use this one
/// number.
pub const WINDOW_FRAMES: usize = 30;

/// Joints of a Kinect SDK v1 skeleton (SPEC §9): the tracker's report, the recogniser's
/// input and the station's drawing all count them, name them and join them from here.
pub const JOINTS: usize = 20;

/// The joints' names, in the SDK's order (the skeleton CSVs' column stems).
pub const JOINT_NAMES: [&str; JOINTS] = [
    "hip_center",
    "spine",
    "shoulder_center",
    "head",
    "shoulder_left",
    "elbow_left",
    "wrist_left",
    "hand_left",
    "shoulder_right",
    "elbow_right",
    "wrist_right",
    "hand_right",
    "hip_left",
    "knee_left",
    "ankle_left",
    "foot_left",
    "hip_right",
    "knee_right",
    "ankle_right",
    "foot_right",
];

/// Index of each joint in a skeleton frame, in the SDK's order.
pub mod joint {
    pub const HIP_CENTER: usize = 0;
    pub const SPINE: usize = 1;
    pub const SHOULDER_CENTER: usize = 2;
    pub const HEAD: usize = 3;
    pub const SHOULDER_LEFT: usize = 4;
    pub const ELBOW_LEFT: usize = 5;
    pub const WRIST_LEFT: usize = 6;
    pub const HAND_LEFT: usize = 7;
    pub const SHOULDER_RIGHT: usize = 8;
    pub const ELBOW_RIGHT: usize = 9;
    pub const WRIST_RIGHT: usize = 10;
    pub const HAND_RIGHT: usize = 11;
    pub const HIP_LEFT: usize = 12;
    pub const KNEE_LEFT: usize = 13;
    pub const ANKLE_LEFT: usize = 14;
    pub const FOOT_LEFT: usize = 15;
    pub const HIP_RIGHT: usize = 16;
    pub const KNEE_RIGHT: usize = 17;
    pub const ANKLE_RIGHT: usize = 18;
    pub const FOOT_RIGHT: usize = 19;
}

/// The skeleton's bones, as pairs of joints: spine and head, the arms, the legs.
pub const BONES: [(usize, usize); 19] = {
    use joint::*;
    [
        (HIP_CENTER, SPINE),
        (SPINE, SHOULDER_CENTER),
        (SHOULDER_CENTER, HEAD),
        (SHOULDER_CENTER, SHOULDER_LEFT),
        (SHOULDER_LEFT, ELBOW_LEFT),
        (ELBOW_LEFT, WRIST_LEFT),
        (WRIST_LEFT, HAND_LEFT),
        (SHOULDER_CENTER, SHOULDER_RIGHT),
        (SHOULDER_RIGHT, ELBOW_RIGHT),
        (ELBOW_RIGHT, WRIST_RIGHT),
        (WRIST_RIGHT, HAND_RIGHT),
        (HIP_CENTER, HIP_LEFT),
        (HIP_LEFT, KNEE_LEFT),
        (KNEE_LEFT, ANKLE_LEFT),
        (ANKLE_LEFT, FOOT_LEFT),
        (HIP_CENTER, HIP_RIGHT),
        (HIP_RIGHT, KNEE_RIGHT),
        (KNEE_RIGHT, ANKLE_RIGHT),
        (ANKLE_RIGHT, FOOT_RIGHT),
    ]
};

/// A gesture class of the flight label set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum GestureClass {
    Idle,
    TakeoffLanding,
    Proceed,
    Retreat,
    /// "None of these": the operator moves, but makes no gesture of the vocabulary
    /// (hands to the head, bowing, throwing…). The recogniser's reject class: it never
    /// becomes an input, and it breaks a run of any other class.
    Other,
}

impl GestureClass {
    pub const ALL: [GestureClass; 5] = [
        GestureClass::Idle,
        GestureClass::TakeoffLanding,
        GestureClass::Proceed,
        GestureClass::Retreat,
        GestureClass::Other,
    ];

    /// The label in the skeleton-window CSV and the model file.
    pub const fn label(self) -> &'static str {
        match self {
            GestureClass::Idle => "idle",
            GestureClass::TakeoffLanding => "takeoff_landing",
            GestureClass::Proceed => "proceed",
            GestureClass::Retreat => "retreat",
            GestureClass::Other => "other",
        }
    }

    pub fn from_label(label: &str) -> Option<GestureClass> {
        GestureClass::ALL.into_iter().find(|g| g.label() == label)
    }

    /// The class's code in `oc`: 1 … 5 in [`GestureClass::ALL`]'s order; 0 is no
    /// window yet, or a class outside this set (a model trained on other labels).
    pub const fn code(self) -> i32 {
        self as i32 + 1
    }

    pub fn from_code(code: i32) -> Option<GestureClass> {
        code.checked_sub(1)
            .and_then(|i| usize::try_from(i).ok())
            .and_then(|i| GestureClass::ALL.get(i).copied())
    }

    /// Whether the class is a command: it asks for an input in some state (idle and
    /// other never do).
    pub const fn commands(self) -> bool {
        !matches!(self, GestureClass::Idle | GestureClass::Other)
    }

    /// The input this class asks for in `state` (thesis §4.3.3): takeoff_landing is
    /// take off in Ground and landing anywhere else, proceed and retreat as named,
    /// idle and other nothing. The table then decides as for any input; kill is never a
    /// gesture.
    pub const fn input(self, state: FlightMode) -> Option<Input> {
        match (self, state) {
            // On the floor (motors idle in Armed, waiting for exactly this): take off.
            (GestureClass::TakeoffLanding, FlightMode::Ground | FlightMode::Armed) => {
                Some(Input::TakeOff)
            }
            (GestureClass::TakeoffLanding, _) => Some(Input::Land),
            (GestureClass::Proceed, _) => Some(Input::Proceed),
            (GestureClass::Retreat, _) => Some(Input::Retreat),
            (GestureClass::Idle | GestureClass::Other, _) => None,
        }
    }
}

/// The `oi` report: the input the last recognised gesture produced, and whether the
/// state machine's table refused it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct GestureInput {
    pub input: Input,
    pub refused: bool,
}

impl GestureInput {
    /// Added to the input's code when the table refused it.
    pub const REFUSED: i32 = 8;
    /// The inputs a gesture can produce, coded 1 … 4 in this order (0: none yet).
    pub const INPUTS: [Input; 4] = [Input::TakeOff, Input::Land, Input::Proceed, Input::Retreat];

    /// `None` for an input no gesture produces (manual, arm, disarm, kill).
    pub fn new(input: Input, refused: bool) -> Option<GestureInput> {
        GestureInput::INPUTS
            .contains(&input)
            .then_some(GestureInput { input, refused })
    }

    pub fn to_wire(self) -> i32 {
        let code = GestureInput::INPUTS
            .iter()
            .position(|i| *i == self.input)
            .map_or(0, |i| i as i32 + 1);
        code + if self.refused {
            GestureInput::REFUSED
        } else {
            0
        }
    }

    /// `None` for 0 (no gesture input yet) and codes outside the table.
    pub fn from_wire(wire: i32) -> Option<GestureInput> {
        let refused = wire & GestureInput::REFUSED != 0;
        let code = wire & !GestureInput::REFUSED;
        let input = *usize::try_from(code - 1)
            .ok()
            .and_then(|i| GestureInput::INPUTS.get(i))?;
        Some(GestureInput { input, refused })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn class_codes_and_labels_round_trip() {
        for c in GestureClass::ALL {
            assert_eq!(GestureClass::from_code(c.code()), Some(c));
            assert_eq!(GestureClass::from_label(c.label()), Some(c));
        }
        assert_eq!(GestureClass::from_code(0), None);
        assert_eq!(GestureClass::from_code(5), Some(GestureClass::Other));
        assert_eq!(GestureClass::from_code(6), None);
        assert_eq!(GestureClass::from_label("wave"), None);
    }

    #[test]
    fn takeoff_landing_is_take_off_on_the_ground_and_landing_elsewhere() {
        use FlightMode::*;
        let tl = GestureClass::TakeoffLanding;
        assert_eq!(tl.input(Ground), Some(Input::TakeOff));
        assert_eq!(tl.input(Armed), Some(Input::TakeOff));
        for m in [Preflight, Tracking, Landing, Manual] {
            assert_eq!(tl.input(m), Some(Input::Land));
        }
        for m in FlightMode::ALL {
            assert_eq!(GestureClass::Idle.input(m), None);
            assert_eq!(GestureClass::Other.input(m), None);
            for c in GestureClass::ALL {
                assert_eq!(c.input(m).is_some(), c.commands());
            }
            assert_eq!(GestureClass::Proceed.input(m), Some(Input::Proceed));
            assert_eq!(GestureClass::Retreat.input(m), Some(Input::Retreat));
            for c in GestureClass::ALL {
                assert_ne!(c.input(m), Some(Input::Kill));
            }
        }
    }

    #[test]
    fn gesture_input_reports_round_trip_and_never_carry_kill() {
        for input in Input::ALL {
            for refused in [false, true] {
                match GestureInput::new(input, refused) {
                    Some(g) => {
                        let w = g.to_wire();
                        assert!((1..=12).contains(&w));
                        assert_eq!(GestureInput::from_wire(w), Some(g));
                    }
                    None => assert!(matches!(
                        input,
                        Input::Kill
                            | Input::ManualOn
                            | Input::ManualOff
                            | Input::Arm
                            | Input::Disarm
                    )),
                }
            }
        }
        assert_eq!(GestureInput::from_wire(0), None);
        assert_eq!(GestureInput::from_wire(5), None);
        assert_eq!(GestureInput::from_wire(8), None);
    }
}
