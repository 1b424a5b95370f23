//! The eframe application: the station plus the window's own form state, laid out in
//! panels. `StationApp::frame_ui` draws one frame and is what the UI tests drive.

use std::time::Duration;

use crate::station::Station;
use crate::ui;
use crate::ui::connection_bar::ConnectionForm;
use crate::ui::console::ConsoleForm;
use crate::ui::plots::{PlotGroup, PlotView};

pub struct StationApp {
    pub station: Station,
    pub form: ConnectionForm,
    pub console: ConsoleForm,
    pub view: PlotView,
    pub show_dictionary: bool,
    /// Set when showing a recording rather than a live link.
    pub replay_name: Option<String>,
    /// A notice for the operator (e.g. why the station fell back to the simulator).
    pub notice: Option<String>,
    groups: Vec<PlotGroup>,
    /// The station clock at which the frame is drawn; tests pin it.
    pub fixed_now: Option<f64>,
}

impl StationApp {
    pub fn new(station: Station) -> StationApp {
        StationApp {
            station,
            form: ConnectionForm::default(),
            console: ConsoleForm::default(),
            view: PlotView::default(),
            show_dictionary: false,
            replay_name: None,
            notice: None,
            groups: ui::plots::groups(),
            fixed_now: None,
        }
    }

    fn now(&self) -> f64 {
        self.fixed_now.unwrap_or_else(|| self.station.clock.now())
    }

    /// One frame of the whole window.
    pub fn frame_ui(&mut self, ui: &mut egui::Ui) {
        // Space is KILL wherever the focus is: take it before any widget sees it.
        let space = ui
            .ctx()
            .input_mut(|i| i.consume_key(egui::Modifiers::NONE, egui::Key::Space));
        if space && let Err(e) = self.station.kill() {
            self.station.last_error = Some(format!("kill: {e}"));
        }
        let now = self.now();
        egui::Panel::top("top").show(ui, |ui| {
            ui.add_space(2.0);
            if let Some(name) = &self.replay_name {
                ui.label(egui::RichText::new(format!("Replay of {name} (read-only)")).strong());
            } else {
                ui::connection_bar::connection_bar_ui(ui, &mut self.station, &mut self.form, now);
            }
            ui.separator();
            if self.replay_name.is_some() {
                // A recording cannot be commanded: status only.
                ui::status::status_ui(ui, &self.station, now);
            } else {
                ui.horizontal(|ui| {
                    ui::commands::kill_ui(ui, &mut self.station);
                    ui.vertical(|ui| {
                        ui::status::status_ui(ui, &self.station, now);
                        ui::commands::flight_commands_ui(ui, &mut self.station);
                    });
                });
            }
            ui::banner::link_banner_ui(ui, &self.station, now);
            for msg in [self.notice.clone(), self.station.last_error.clone()]
                .into_iter()
                .flatten()
            {
                ui.horizontal(|ui| {
                    ui.colored_label(ui::palette::WARN, msg);
                    if ui.small_button("dismiss").clicked() {
                        self.notice = None;
                        self.station.last_error = None;
                    }
                });
            }
            ui.add_space(2.0);
        });
        egui::Panel::right("views")
            .default_size(300.0)
            .show(ui, |ui| {
                ui.heading("Attitude");
                ui::attitude::attitude_ui(ui, &self.station.store, 260.0);
                ui.heading("Position (from above)");
                ui::xy_view::xy_view_ui(ui, &self.station.store, 260.0);
                ui.checkbox(&mut self.show_dictionary, "protocol dictionary");
            });
        egui::Panel::bottom("console")
            .resizable(true)
            .default_size(180.0)
            .show(ui, |ui| {
                ui.heading("Console");
                ui::console::console_ui(ui, &mut self.station, &mut self.console);
            });
        egui::CentralPanel::default().show(ui, |ui| {
            ui::plots::plot_controls_ui(ui, &mut self.view, now);
            egui::ScrollArea::vertical()
                .auto_shrink([false, false])
                .show(ui, |ui| {
                    let width = (ui.available_width() - 12.0) / 2.0;
                    egui::Grid::new("plots")
                        .num_columns(2)
                        .spacing([12.0, 8.0])
                        .show(ui, |ui| {
                            for (k, g) in self.groups.iter().enumerate() {
                                ui.vertical(|ui| {
                                    ui.set_width(width);
                                    ui::plots::plot_group_ui(
                                        ui,
                                        &self.station.store,
                                        g,
                                        &mut self.view,
                                        now,
                                        150.0,
                                    );
                                });
                                if k % 2 == 1 {
                                    ui.end_row();
                                }
                            }
                        });
                });
        });
        if self.show_dictionary {
            egui::Window::new("Protocol dictionary")
                .open(&mut self.show_dictionary)
                .default_height(500.0)
                .show(ui.ctx(), ui::dictionary_view::dictionary_ui);
        }
    }
}

impl eframe::App for StationApp {
    fn logic(&mut self, ctx: &egui::Context, _frame: &mut eframe::Frame) {
        self.station.tick();
        // Keep ticking (heartbeats, the lost-link banner) even with nothing to draw.
        ctx.request_repaint_after(Duration::from_millis(33));
    }

    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.frame_ui(ui);
    }
}

/// Open the station window and run until it is closed.
pub fn run_window(app: StationApp, title: &str) -> anyhow::Result<()> {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title(title)
            .with_inner_size([1400.0, 900.0])
            .with_min_inner_size([900.0, 600.0]),
        ..Default::default()
    };
    eframe::run_native("Hexa GCS", options, Box::new(move |_cc| Ok(Box::new(app))))
        .map_err(|e| anyhow::anyhow!("could not open the window: {e}"))
}
