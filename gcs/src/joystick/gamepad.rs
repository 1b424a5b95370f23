//! gilrs behind [`InputSource`]. Axis and button numbers are stable codes for the
//! standard gamepad layout, so mappings can be saved.

use super::{InputEvent, InputSource};

pub const AXIS_LEFT_X: u32 = 0;
pub const AXIS_LEFT_Y: u32 = 1;
pub const AXIS_RIGHT_X: u32 = 2;
pub const AXIS_RIGHT_Y: u32 = 3;
pub const BUTTON_SOUTH: u32 = 0;
pub const BUTTON_EAST: u32 = 1;
pub const BUTTON_NORTH: u32 = 2;
pub const BUTTON_WEST: u32 = 3;
pub const BUTTON_SELECT: u32 = 4;
pub const BUTTON_LEFT_TRIGGER: u32 = 5;
pub const BUTTON_RIGHT_TRIGGER: u32 = 6;

fn axis_code(a: gilrs::Axis) -> Option<u32> {
    Some(match a {
        gilrs::Axis::LeftStickX => AXIS_LEFT_X,
        gilrs::Axis::LeftStickY => AXIS_LEFT_Y,
        gilrs::Axis::RightStickX => AXIS_RIGHT_X,
        gilrs::Axis::RightStickY => AXIS_RIGHT_Y,
        _ => return None,
    })
}

fn button_code(b: gilrs::Button) -> Option<u32> {
    Some(match b {
        gilrs::Button::South => BUTTON_SOUTH,
        gilrs::Button::East => BUTTON_EAST,
        gilrs::Button::North => BUTTON_NORTH,
        gilrs::Button::West => BUTTON_WEST,
        gilrs::Button::Select => BUTTON_SELECT,
        gilrs::Button::LeftTrigger => BUTTON_LEFT_TRIGGER,
        gilrs::Button::RightTrigger => BUTTON_RIGHT_TRIGGER,
        _ => return None,
    })
}

/// Gamepads through gilrs.
pub struct Gamepads {
    gilrs: gilrs::Gilrs,
    announced: bool,
}

impl Gamepads {
    /// `Err` with a reason when no gamepad backend is available (no udev, no
    /// permission): the station then flies without a joystick.
    pub fn new() -> Result<Gamepads, String> {
        gilrs::Gilrs::new()
            .map(|gilrs| Gamepads {
                gilrs,
                announced: false,
            })
            .map_err(|e| e.to_string())
    }
}

impl InputSource for Gamepads {
    fn poll(&mut self, out: &mut Vec<InputEvent>) {
        if !self.announced {
            self.announced = true;
            for (id, pad) in self.gilrs.gamepads() {
                out.push(InputEvent::Connected {
                    device: usize::from(id),
                    name: pad.name().to_owned(),
                });
            }
        }
        while let Some(gilrs::Event { id, event, .. }) = self.gilrs.next_event() {
            let device = usize::from(id);
            match event {
                gilrs::EventType::Connected => {
                    let name = self.gilrs.gamepad(id).name().to_owned();
                    out.push(InputEvent::Connected { device, name });
                }
                gilrs::EventType::Disconnected => out.push(InputEvent::Disconnected { device }),
                gilrs::EventType::AxisChanged(a, value, _) => {
                    if let Some(axis) = axis_code(a) {
                        out.push(InputEvent::Axis {
                            device,
                            axis,
                            value,
                        });
                    }
                }
                gilrs::EventType::ButtonPressed(b, _) => {
                    if let Some(button) = button_code(b) {
                        out.push(InputEvent::Button {
                            device,
                            button,
                            pressed: true,
                        });
                    }
                }
                gilrs::EventType::ButtonReleased(b, _) => {
                    if let Some(button) = button_code(b) {
                        out.push(InputEvent::Button {
                            device,
                            button,
                            pressed: false,
                        });
                    }
                }
                _ => {}
            }
        }
    }
}
