//! Joystick flying: a small input-source trait (gilrs behind it, fakes in tests),
//! the axis mapping, and the safety logic that turns sticks into `Rx Ry Rz Tc`.

pub mod gamepad;
pub mod manual;
pub mod mapping;

use serde::{Deserialize, Serialize};

pub use mapping::AxisMapping;

/// A stick function the station maps an axis to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Stick {
    Roll,
    Pitch,
    YawRate,
    Throttle,
}

impl Stick {
    pub const ALL: [Stick; 4] = [Stick::Roll, Stick::Pitch, Stick::YawRate, Stick::Throttle];

    pub fn label(self) -> &'static str {
        match self {
            Stick::Roll => "roll",
            Stick::Pitch => "pitch",
            Stick::YawRate => "yaw rate",
            Stick::Throttle => "throttle",
        }
    }
}

/// A button function.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Action {
    TakeOff,
    Land,
    Proceed,
    Retreat,
    Manual,
    /// Kill needs two buttons held together (a deliberate combination).
    KillA,
    KillB,
}

/// What an input device reports. Axes and buttons are numbered as the device
/// numbers them; `Axis` values are raw (−1 … 1 for gilrs).
#[derive(Debug, Clone, PartialEq)]
pub enum InputEvent {
    Connected {
        device: usize,
        name: String,
    },
    Disconnected {
        device: usize,
    },
    Axis {
        device: usize,
        axis: u32,
        value: f32,
    },
    Button {
        device: usize,
        button: u32,
        pressed: bool,
    },
}

/// Something that produces input events: gilrs, or a fake in tests.
pub trait InputSource {
    fn poll(&mut self, out: &mut Vec<InputEvent>);
}

/// Which raw axis and button does what, and how axes are shaped.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Mapping {
    /// Raw axis number and its shaping, per stick.
    pub axes: Vec<(Stick, u32, AxisMapping)>,
    pub buttons: Vec<(Action, u32)>,
}

impl Default for Mapping {
    /// A standard gamepad in gilrs's numbering: left stick = throttle (Y) and yaw (X),
    /// right stick = pitch (Y) and roll (X) — "mode 2"; South = take off, East = land,
    /// North = proceed, West = retreat, Select = manual; kill = both shoulder buttons.
    fn default() -> Mapping {
        let stick = AxisMapping::default();
        let throttle = AxisMapping {
            deadband: 0.0,
            expo: 0.0,
            ..AxisMapping::default()
        };
        let pitch = AxisMapping {
            invert: true,
            ..AxisMapping::default()
        };
        Mapping {
            axes: vec![
                (Stick::YawRate, gamepad::AXIS_LEFT_X, stick),
                (Stick::Throttle, gamepad::AXIS_LEFT_Y, throttle),
                (Stick::Roll, gamepad::AXIS_RIGHT_X, stick),
                (Stick::Pitch, gamepad::AXIS_RIGHT_Y, pitch),
            ],
            buttons: vec![
                (Action::TakeOff, gamepad::BUTTON_SOUTH),
                (Action::Land, gamepad::BUTTON_EAST),
                (Action::Proceed, gamepad::BUTTON_NORTH),
                (Action::Retreat, gamepad::BUTTON_WEST),
                (Action::Manual, gamepad::BUTTON_SELECT),
                (Action::KillA, gamepad::BUTTON_LEFT_TRIGGER),
                (Action::KillB, gamepad::BUTTON_RIGHT_TRIGGER),
            ],
        }
    }
}
