//! Always-visible status: flight mode and failsafe flags as the vehicle reports them,
//! battery, link.

use hexa_protocol::TokenId;

use crate::link::LinkState;
use crate::station::Station;

use super::palette;

pub fn status_ui(ui: &mut egui::Ui, station: &Station, now: f64) {
    ui.horizontal_wrapped(|ui| {
        let mode = station.mode().map_or("—", |m| m.name());
        ui.label(
            egui::RichText::new(format!("Mode: {mode}"))
                .strong()
                .size(16.0),
        );
        ui.separator();
        // Armed reports its motors as running (`fa` 1); they turn at idle on the floor.
        let motors = match (station.mode(), station.motor_state()) {
            (Some(hexa_protocol::FlightMode::Armed), Some(hexa_protocol::MotorState::Flying)) => {
                "idle (disarms itself after 10 s)"
            }
            (_, m) => m.map_or("—", |m| m.name()),
        };
        ui.label(format!("Motors: {motors}"));
        ui.separator();
        match station.failsafe() {
            Some(f) if !f.is_empty() => {
                for name in f.names() {
                    ui.label(
                        egui::RichText::new(format!("FAILSAFE: {name}"))
                            .color(palette::WARN)
                            .strong(),
                    );
                }
            }
            Some(_) => {
                ui.label(egui::RichText::new("no failsafe").color(palette::OK));
            }
            None => {
                ui.label("failsafes: —");
            }
        }
        ui.separator();
        match (station.battery_volts(), station.min_cell_volts()) {
            (Some(v), Some(c)) => {
                let colour = if c < 3.5 {
                    palette::BAD
                } else if c < 3.7 {
                    palette::WARN
                } else {
                    palette::OK
                };
                ui.label(
                    egui::RichText::new(format!("Battery {v:.2} V (min cell {c:.2} V)"))
                        .color(colour),
                );
            }
            _ => {
                ui.label("Battery —");
            }
        }
        ui.separator();
        let state = station.link_state_at(now);
        let colour = match state {
            LinkState::Connected => palette::OK,
            LinkState::Disconnected | LinkState::Connecting => ui.visuals().text_color(),
            _ => palette::BAD,
        };
        ui.label(egui::RichText::new(format!("Link: {}", state.label())).color(colour));
        if let Some(load) = station.store.latest_value(TokenId::TelemetryLoad) {
            ui.label(format!("load {load} %"));
        }
        if let Some(rtt) = station.round_trips.back() {
            ui.label(format!("rtt {:.0} ms", rtt * 1000.0));
        }
    });
}
