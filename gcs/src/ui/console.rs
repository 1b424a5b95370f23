//! The console: raw tokens both ways with their decoded meaning, and a line to send a
//! command by hand.

use crate::station::Station;

use super::palette;

#[derive(Debug, Clone, Default, PartialEq)]
pub struct ConsoleForm {
    pub line: String,
}

pub fn console_ui(ui: &mut egui::Ui, station: &mut Station, form: &mut ConsoleForm) {
    ui.horizontal(|ui| {
        let label = ui.label("Send:");
        let edit = ui
            .add(
                egui::TextEdit::singleline(&mut form.line)
                    .hint_text("e.g. Ct1  or  Pr4500;Dr800")
                    .desired_width(260.0),
            )
            .labelled_by(label.id);
        let enter = edit.lost_focus() && ui.input(|i| i.key_pressed(egui::Key::Enter));
        if ui.button("Send").clicked() || enter {
            let text = std::mem::take(&mut form.line);
            if let Err(e) = station.send_typed(&text) {
                station.last_error = Some(format!("not sent: {e}"));
                form.line = text;
            }
        }
        ui.checkbox(&mut station.console_verbose, "show all telemetry");
    });
    ui.separator();
    let rows = station.console.len();
    egui::ScrollArea::vertical()
        .stick_to_bottom(true)
        .auto_shrink([false, false])
        .show_rows(
            ui,
            ui.text_style_height(&egui::TextStyle::Monospace),
            rows,
            |ui, range| {
                for line in station.console.range(range) {
                    ui.horizontal(|ui| {
                        ui.monospace(format!("{:9.3}", line.t));
                        ui.monospace(if line.outgoing { "→" } else { "←" });
                        ui.monospace(format!("{:<18}", line.raw));
                        let text = egui::RichText::new(&line.decoded).monospace();
                        ui.label(if line.error {
                            text.color(palette::BAD)
                        } else {
                            text
                        });
                    });
                }
            },
        );
}
