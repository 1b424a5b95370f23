//! Replay controls (play, pause, seek, speed) and the recording picker.

use std::path::PathBuf;

use crate::replay::{ReplaySession, SPEEDS};
use crate::station::Station;

pub fn replay_controls_ui(ui: &mut egui::Ui, session: &mut ReplaySession, station: &mut Station) {
    ui.horizontal_wrapped(|ui| {
        ui.label(egui::RichText::new(format!("Replay: {}", session.name)).strong());
        if ui
            .button(if session.playing { "Pause" } else { "Play" })
            .clicked()
        {
            let (_, end) = session.span();
            if !session.playing && session.position >= end {
                session.seek(station, session.span().0);
            }
            session.playing = !session.playing;
        }
        let (a, b) = session.span();
        let mut pos = session.position;
        let slider = egui::Slider::new(&mut pos, a..=b.max(a + 1e-3))
            .text("position (s)")
            .show_value(true);
        if ui.add_sized([360.0, 20.0], slider).changed() {
            session.seek(station, pos);
        }
        egui::ComboBox::from_label("speed")
            .selected_text(format!("×{}", session.speed))
            .show_ui(ui, |ui| {
                for s in SPEEDS {
                    ui.selectable_value(&mut session.speed, s, format!("×{s}"));
                }
            });
    });
}

/// The recording picker: the station's recordings, newest first, and a path field.
#[derive(Debug, Clone, Default)]
pub struct OpenDialog {
    pub open: bool,
    pub path: String,
    pub files: Vec<PathBuf>,
    pub error: Option<String>,
}

impl OpenDialog {
    pub fn refresh(&mut self, dir: &std::path::Path) {
        let mut files: Vec<(std::time::SystemTime, PathBuf)> = std::fs::read_dir(dir)
            .map(|rd| {
                rd.flatten()
                    .filter(|e| e.path().extension().is_some_and(|x| x == "hexarec"))
                    .map(|e| {
                        (
                            e.metadata()
                                .and_then(|m| m.modified())
                                .unwrap_or(std::time::UNIX_EPOCH),
                            e.path(),
                        )
                    })
                    .collect()
            })
            .unwrap_or_default();
        files.sort_by_key(|f| std::cmp::Reverse(f.0));
        self.files = files.into_iter().map(|f| f.1).collect();
    }
}

/// Returns the file the operator chose.
pub fn open_dialog_ui(ctx: &egui::Context, dialog: &mut OpenDialog) -> Option<PathBuf> {
    let mut chosen = None;
    let mut open = dialog.open;
    egui::Window::new("Open a recording")
        .open(&mut open)
        .default_width(520.0)
        .show(ctx, |ui| {
            ui.horizontal(|ui| {
                let label = ui.label("File:");
                ui.add(
                    egui::TextEdit::singleline(&mut dialog.path)
                        .hint_text("path to a .hexarec file")
                        .desired_width(360.0),
                )
                .labelled_by(label.id);
                if ui.button("Open").clicked() && !dialog.path.trim().is_empty() {
                    chosen = Some(PathBuf::from(dialog.path.trim()));
                }
            });
            if let Some(e) = &dialog.error {
                ui.colored_label(super::palette::BAD, e);
            }
            ui.separator();
            ui.label("Recordings (newest first):");
            egui::ScrollArea::vertical()
                .max_height(300.0)
                .show(ui, |ui| {
                    for f in &dialog.files {
                        let name = f.file_name().map_or_else(
                            || f.display().to_string(),
                            |n| n.to_string_lossy().into_owned(),
                        );
                        if ui.button(name).clicked() {
                            chosen = Some(f.clone());
                        }
                    }
                    if dialog.files.is_empty() {
                        ui.label("none yet");
                    }
                });
        });
    dialog.open = open && chosen.is_none();
    chosen
}
