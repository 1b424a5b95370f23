//! KILL and the flight commands. A button is enabled only where the vehicle's state
//! machine (the same table the firmware runs) accepts its input, and lit only once
//! telemetry confirms the change.

use hexa_protocol::{Failsafe, FlightMode, MotorState, TokenId};
use hexa_sim::firmware::fsm::{self, Input, Preconditions};

use crate::station::Station;

use super::palette;

/// A flight command button.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct FlightButton {
    pub label: &'static str,
    pub input: Input,
    pub token: TokenId,
    pub value: i32,
}

pub const BUTTONS: [FlightButton; 6] = [
    FlightButton {
        label: "Take off",
        input: Input::TakeOff,
        token: TokenId::TakeOff,
        value: 1,
    },
    FlightButton {
        label: "Land",
        input: Input::Land,
        token: TokenId::Land,
        value: 1,
    },
    FlightButton {
        label: "Proceed",
        input: Input::Proceed,
        token: TokenId::Proceed,
        value: 1,
    },
    FlightButton {
        label: "Retreat",
        input: Input::Retreat,
        token: TokenId::Retreat,
        value: 1,
    },
    FlightButton {
        label: "Manual",
        input: Input::ManualOn,
        token: TokenId::Manual,
        value: 1,
    },
    FlightButton {
        label: "Leave manual",
        input: Input::ManualOff,
        token: TokenId::Manual,
        value: 0,
    },
];

/// What the station knows of the vehicle's preconditions, from telemetry.
pub fn preconditions(station: &Station) -> Preconditions {
    let f = station.failsafe().unwrap_or_default();
    Preconditions {
        battery_ok: !f.contains(Failsafe::BATTERY_LOW) && !f.contains(Failsafe::BATTERY_CRITICAL),
        sensors_ok: !f.contains(Failsafe::SENSOR_FAULT),
        heartbeat: station.link_state() == crate::link::LinkState::Connected,
        motors_idle: station.motor_state() != Some(MotorState::Test),
    }
}

/// Whether the vehicle's state machine accepts `b` now (per telemetry).
pub fn enabled(station: &Station, b: &FlightButton) -> bool {
    let Some(mode) = station.mode() else {
        return false;
    };
    let has_target = station.store.latest_value(TokenId::VisionDetected) == Some(1);
    fsm::transition(mode, b.input, &preconditions(station), has_target).is_ok()
}

/// Whether telemetry shows the state the button asks for.
pub fn confirmed(mode: Option<FlightMode>, b: &FlightButton) -> bool {
    matches!(
        (b.input, mode),
        (
            Input::TakeOff,
            Some(FlightMode::Preflight | FlightMode::Tracking)
        ) | (Input::Land, Some(FlightMode::Landing))
            | (Input::ManualOn, Some(FlightMode::Manual))
    )
}

/// The red KILL button (Space works from anywhere; see `app.rs`).
pub fn kill_ui(ui: &mut egui::Ui, station: &mut Station) {
    let kill = egui::Button::new(
        egui::RichText::new("KILL")
            .size(22.0)
            .strong()
            .color(egui::Color32::WHITE),
    )
    .fill(palette::KILL)
    .min_size(egui::vec2(110.0, 44.0));
    if ui
        .add(kill)
        .on_hover_text("Motors off now, whatever the state (Space)")
        .clicked()
    {
        send(station, TokenId::Kill, 1);
    }
}

pub fn flight_commands_ui(ui: &mut egui::Ui, station: &mut Station) {
    let mode = station.mode();
    ui.horizontal_wrapped(|ui| {
        for b in BUTTONS {
            let on = enabled(station, &b);
            let lit = confirmed(mode, &b);
            let mut button = egui::Button::new(b.label).min_size(egui::vec2(90.0, 32.0));
            if lit {
                button = button.fill(palette::LIT);
            }
            let resp = ui.add_enabled(on, button);
            if resp.clicked() {
                send(station, b.token, b.value);
            }
        }
        if let Some(d) = station.store.latest_physical(TokenId::SetX) {
            ui.label(format!("distance setpoint {:.2} m", -d));
        }
    });
}

fn send(station: &mut Station, id: TokenId, value: i32) {
    if let Err(e) = station.send(id, value) {
        station.last_error = Some(format!("{}: {e}", id.entry().name));
    }
}
