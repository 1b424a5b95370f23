//! Sticks → `Rx Ry Rz Tc`, and everything that keeps that safe.
//!
//! - Only in Manual, at 25 Hz, and only values read from the device since it was
//!   (re)connected: a stale value is never sent.
//! - Unplugged in Manual: neutral attitude at once (holding the collective), and a
//!   landing command after 2 s if still airborne.
//! - Replugged: nothing is sent until the sticks are centred and the throttle is low
//!   (QGroundControl users have been bitten by extreme values on replug).
//! - Entering Manual needs the throttle near the vehicle's current collective.

use std::collections::HashMap;

use hexa_protocol::{FlightMode, TokenId};

use super::mapping::throttle_fraction;
use super::{Action, InputEvent, Mapping, Stick};

/// Send period in Manual, s (25 Hz).
pub const SEND_PERIOD_S: f64 = 1.0 / 25.0;
/// Unplugged this long while airborne → land, s.
pub const UNPLUG_LAND_S: f64 = 2.0;
/// Sticks count as centred within this, and the throttle as low below this.
pub const CENTRED: f32 = 0.05;
pub const LOW_THROTTLE: f32 = 0.05;
/// Entering Manual: the stick's throttle must be within this of the collective, µs.
pub const THROTTLE_MATCH_US: f64 = 40.0;
/// Full stick → reference.
pub const MAX_TILT_CDEG: f32 = 2500.0;
pub const MAX_YAW_RATE_CDPS: f32 = 9000.0;
pub const THROTTLE_MIN_US: f32 = 1000.0;
pub const THROTTLE_MAX_US: f32 = 1800.0;

/// What the sticks may do now.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StickState {
    /// No device.
    Absent,
    /// A device is there but has not shown centred sticks and low throttle yet.
    WaitingForCentre,
    /// Values may be sent.
    Live,
}

/// What the station knows of the vehicle, from telemetry.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct VehicleView {
    pub mode: Option<FlightMode>,
    /// The vehicle's collective, µs.
    pub collective_us: Option<f64>,
}

#[derive(Debug, Clone)]
pub struct ManualControl {
    pub mapping: Mapping,
    /// The device in use (the first one seen, or the one picked).
    pub device: Option<usize>,
    pub devices: Vec<(usize, String)>,
    state: StickState,
    /// Raw values read from the device since it connected.
    raw: HashMap<u32, f32>,
    buttons: HashMap<u32, bool>,
    next_send: f64,
    unplugged_at: Option<f64>,
    land_sent: bool,
    kill_latched: bool,
}

impl ManualControl {
    pub fn new(mapping: Mapping) -> ManualControl {
        ManualControl {
            mapping,
            device: None,
            devices: Vec::new(),
            state: StickState::Absent,
            raw: HashMap::new(),
            buttons: HashMap::new(),
            next_send: 0.0,
            unplugged_at: None,
            land_sent: false,
            kill_latched: false,
        }
    }

    pub fn state(&self) -> StickState {
        self.state
    }

    /// A stick's mapped value, −1 … 1 (throttle 0 … 1), if read since connecting.
    pub fn stick(&self, s: Stick) -> Option<f32> {
        let (_, axis, m) = self.mapping.axes.iter().find(|(st, _, _)| *st == s)?;
        let v = m.apply(*self.raw.get(axis)?);
        Some(if s == Stick::Throttle {
            throttle_fraction(v)
        } else {
            v
        })
    }

    /// Raw value of an axis (for the calibration preview).
    pub fn raw_axis(&self, axis: u32) -> Option<f32> {
        self.raw.get(&axis).copied()
    }

    /// The throttle stick as a collective, µs.
    pub fn throttle_us(&self) -> Option<f64> {
        self.stick(Stick::Throttle)
            .map(|f| f64::from(THROTTLE_MIN_US + f * (THROTTLE_MAX_US - THROTTLE_MIN_US)))
    }

    /// Whether Manual may be entered now: sticks live and the throttle within
    /// `THROTTLE_MATCH_US` of the vehicle's collective, so it does not jump.
    pub fn can_enter_manual(&self, v: &VehicleView) -> bool {
        self.state == StickState::Live
            && match (self.throttle_us(), v.collective_us) {
                (Some(t), Some(c)) => (t - c).abs() <= THROTTLE_MATCH_US,
                _ => false,
            }
    }

    fn centred(&self) -> bool {
        let centred = [Stick::Roll, Stick::Pitch, Stick::YawRate]
            .iter()
            .all(|&s| self.stick(s).is_some_and(|v| v.abs() <= CENTRED));
        let low = self
            .stick(Stick::Throttle)
            .is_some_and(|t| t <= LOW_THROTTLE);
        centred && low
    }

    fn action_button(&self, a: Action) -> Option<u32> {
        self.mapping
            .buttons
            .iter()
            .find(|(x, _)| *x == a)
            .map(|(_, b)| *b)
    }

    /// Take in device events at `now` and return the commands to send.
    pub fn update(
        &mut self,
        now: f64,
        events: &[InputEvent],
        v: &VehicleView,
    ) -> Vec<(TokenId, i32)> {
        let mut out = Vec::new();
        let manual = v.mode == Some(FlightMode::Manual);
        for e in events {
            match e {
                InputEvent::Connected { device, name } => {
                    if !self.devices.iter().any(|(d, _)| d == device) {
                        self.devices.push((*device, name.clone()));
                    }
                    if self.device.is_none() || self.device == Some(*device) {
                        self.device = Some(*device);
                        self.raw.clear();
                        self.buttons.clear();
                        self.state = StickState::WaitingForCentre;
                        self.unplugged_at = None;
                        self.land_sent = false;
                    }
                }
                InputEvent::Disconnected { device } => {
                    self.devices.retain(|(d, _)| d != device);
                    if self.device == Some(*device) {
                        self.raw.clear();
                        self.buttons.clear();
                        self.state = StickState::Absent;
                        self.unplugged_at = Some(now);
                        self.land_sent = false;
                        if manual {
                            // Neutral attitude at once, holding the collective.
                            out.extend([
                                (TokenId::ManualRoll, 0),
                                (TokenId::ManualPitch, 0),
                                (TokenId::ManualYawRate, 0),
                            ]);
                            if let Some(c) = v.collective_us {
                                out.push((
                                    TokenId::ManualThrottle,
                                    c.round().clamp(1000.0, 2000.0) as i32,
                                ));
                            }
                        }
                    }
                }
                InputEvent::Axis {
                    device,
                    axis,
                    value,
                } if Some(*device) == self.device => {
                    self.raw.insert(*axis, *value);
                }
                InputEvent::Button {
                    device,
                    button,
                    pressed,
                } if Some(*device) == self.device => {
                    let was = self.buttons.insert(*button, *pressed).unwrap_or(false);
                    if *pressed && !was && self.state == StickState::Live {
                        self.on_press(*button, v, &mut out);
                    }
                }
                _ => {}
            }
        }
        if self.state == StickState::WaitingForCentre && self.centred() {
            self.state = StickState::Live;
        }
        // Kill: both kill buttons held (latched until released).
        let held = |a| {
            self.action_button(a)
                .is_some_and(|b| self.buttons.get(&b).copied().unwrap_or(false))
        };
        let both = held(Action::KillA) && held(Action::KillB);
        if both && !self.kill_latched {
            out.push((TokenId::Kill, 1));
        }
        self.kill_latched = both;
        // Unplugged and still airborne after 2 s: land.
        if let Some(t) = self.unplugged_at
            && !self.land_sent
            && now - t >= UNPLUG_LAND_S
            && v.mode
                .is_some_and(|m| m.is_airborne() && m != FlightMode::Landing)
        {
            out.push((TokenId::Land, 1));
            self.land_sent = true;
        }
        if manual && self.state == StickState::Live && now >= self.next_send {
            self.next_send = crate::station::next_on_grid(self.next_send, SEND_PERIOD_S, now);
            if let (Some(r), Some(p), Some(y), Some(t)) = (
                self.stick(Stick::Roll),
                self.stick(Stick::Pitch),
                self.stick(Stick::YawRate),
                self.throttle_us(),
            ) {
                out.push((TokenId::ManualRoll, (r * MAX_TILT_CDEG).round() as i32));
                out.push((TokenId::ManualPitch, (p * MAX_TILT_CDEG).round() as i32));
                out.push((
                    TokenId::ManualYawRate,
                    (y * MAX_YAW_RATE_CDPS).round() as i32,
                ));
                out.push((TokenId::ManualThrottle, t.round() as i32));
            }
        }
        out
    }

    fn on_press(&self, button: u32, v: &VehicleView, out: &mut Vec<(TokenId, i32)>) {
        let Some(action) = self
            .mapping
            .buttons
            .iter()
            .find(|(_, b)| *b == button)
            .map(|(a, _)| *a)
        else {
            return;
        };
        match action {
            Action::TakeOff => out.push((TokenId::TakeOff, 1)),
            Action::Land => out.push((TokenId::Land, 1)),
            Action::Proceed => out.push((TokenId::Proceed, 1)),
            Action::Retreat => out.push((TokenId::Retreat, 1)),
            Action::Manual => {
                if v.mode == Some(FlightMode::Manual) {
                    out.push((TokenId::Manual, 0));
                } else if self.can_enter_manual(v) {
                    out.push((TokenId::Manual, 1));
                }
            }
            Action::KillA | Action::KillB => {}
        }
    }
}
