//! KILL and the flight commands. A button is enabled only where the command contract
//! says the vehicle accepts its input ([`crate::commands::enabled`]), and lit only once
//! telemetry confirms the change.

use hexa_protocol::TokenId;

use crate::commands::{self, BUTTONS};
use crate::station::Station;

use super::palette;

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
    let link = station.link_state();
    ui.horizontal_wrapped(|ui| {
        for b in BUTTONS {
            let refusal = commands::refusal(&station.store, link, b.input);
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
                let (id, value) = b.command();
                send(station, id, value);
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
