//! The eframe application shell.

use crate::ui;

/// Open the station window and run until it is closed.
pub fn run_window() -> anyhow::Result<()> {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title("Hexa GCS")
            .with_inner_size([1280.0, 800.0])
            .with_min_inner_size([800.0, 500.0]),
        ..Default::default()
    };
    eframe::run_native(
        "Hexa GCS",
        options,
        Box::new(|_cc| Ok(Box::new(StationApp::default()))),
    )
    .map_err(|e| anyhow::anyhow!("could not open the window: {e}"))
}

#[derive(Default)]
pub struct StationApp {}

impl eframe::App for StationApp {
    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        egui::CentralPanel::default().show(ui, ui::dictionary_view::dictionary_ui);
    }
}
