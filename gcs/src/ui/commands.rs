//! KILL and the flight commands. A button is enabled only where the command contract
//! says the vehicle accepts its input ([`crate::commands::enabled`]), and lit only once
//! telemetry confirms the change.

use hexa_protocol::TokenId;

use crate::commands::{self, BUTTONS, FlightButton};
use crate::link::LinkState;
use crate::station::Station;
use crate::store::TelemetryStore;

use super::palette;

/// The red KILL button (Space works from anywhere; see `app.rs`).
pub fn kill_ui(ui: &mut egui::Ui, station: &mut Station) {
    if kill_button_ui(ui) {
        send(station, TokenId::Kill, 1);
    }
}

/// The KILL button itself, always enabled; whether it was clicked.
pub fn kill_button_ui(ui: &mut egui::Ui) -> bool {
    let kill = egui::Button::new(
        egui::RichText::new("KILL")
            .size(22.0)
            .strong()
            .color(egui::Color32::WHITE),
    )
    .fill(palette::KILL)
    .min_size(egui::vec2(110.0, 44.0));
    ui.add(kill)
        .on_hover_text("Motors off now, whatever the state (Space)")
        .clicked()
}

pub fn flight_commands_ui(ui: &mut egui::Ui, station: &mut Station) {
    let link = station.link_state();
    ui.horizontal_wrapped(|ui| {
        if let Some(b) = flight_buttons_ui(ui, &station.store, link) {
            let (id, value) = b.command();
            send(station, id, value);
        }
        if let Some(d) = station.store.latest_physical(TokenId::SetX) {
            ui.label(format!("distance setpoint {:.2} m", -d));
        }
    });
}

/// The flight command buttons as telemetry (`store`) and the link's state leave them:
/// each enabled only where the contract says the vehicle accepts its input, with the
/// reason on hover where not. Returns the button clicked.
pub fn flight_buttons_ui(
    ui: &mut egui::Ui,
    store: &TelemetryStore,
    link: LinkState,
) -> Option<FlightButton> {
    let mode = commands::mode(store);
    let mut clicked = None;
    for b in BUTTONS {
        let refusal = commands::refusal(store, link, b.input);
        let lit = commands::confirmed(mode, b.input);
        let mut button = egui::Button::new(b.label).min_size(egui::vec2(90.0, 32.0));
        if lit {
            button = button.fill(palette::LIT);
        }
        let mut resp = ui.add_enabled(refusal.is_none(), button);
        if let Some(why) = refusal {
            resp = resp.on_disabled_hover_text(why);
        }
        if resp.clicked() {
            clicked = Some(b);
        }
    }
    clicked
}

fn send(station: &mut Station, id: TokenId, value: i32) {
    if let Err(e) = station.send(id, value) {
        station.last_error = Some(format!("{}: {e}", id.entry().name));
    }
}
