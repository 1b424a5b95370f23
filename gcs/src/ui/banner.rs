//! The "link lost" banner: shown within a second of silence, whatever else is on screen.

use crate::link::LinkState;
use crate::station::Station;

use super::palette;

pub fn link_banner_ui(ui: &mut egui::Ui, station: &Station, now: f64) {
    let state = station.link_state_at(now);
    let text = match state {
        LinkState::Lost => {
            let s = station
                .quality
                .silence_s(now)
                .map_or("never heard".to_owned(), |s| {
                    format!("nothing heard for {s:.1} s")
                });
            format!("LINK LOST — {s}")
        }
        LinkState::Reconnecting => format!("PORT LOST — reconnecting ({})", station.port_detail()),
        _ => return,
    };
    egui::Frame::new()
        .fill(palette::BAD)
        .inner_margin(6.0)
        .show(ui, |ui| {
            ui.set_width(ui.available_width());
            ui.vertical_centered(|ui| {
                ui.label(
                    egui::RichText::new(text)
                        .strong()
                        .color(egui::Color32::WHITE)
                        .size(18.0),
                );
            });
        });
}
