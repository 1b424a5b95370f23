//! The protocol reference, drawn from the dictionary (never a second list).

use hexa_protocol::DICTIONARY;

pub fn dictionary_ui(ui: &mut egui::Ui) {
    ui.heading("Hexa GCS — protocol dictionary");
    ui.label(
        "Every token the vehicle and the station exchange. The live station arrives with the link.",
    );
    ui.separator();
    egui::ScrollArea::vertical().show(ui, |ui| {
        egui::Grid::new("dictionary").striped(true).show(ui, |ui| {
            for h in [
                "token",
                "name",
                "quantity",
                "wire unit",
                "wire range",
                "scale",
                "direction",
            ] {
                ui.strong(h);
            }
            ui.end_row();
            for e in DICTIONARY {
                ui.monospace(format!("{}{}", e.kind as char, e.channel as char));
                ui.label(e.name);
                ui.label(e.quantity);
                ui.label(e.wire_unit);
                ui.label(format!("{} … {}", e.min, e.max));
                ui.label(
                    format!("{} {}", e.scale, e.unit.symbol())
                        .trim_end()
                        .to_owned(),
                );
                ui.label(format!("{:?}", e.direction));
                ui.end_row();
            }
        });
    });
}
