//! The eframe application: the station plus the window's own state, laid out in
//! panels. `StationApp::frame_ui` draws one frame and is what the UI tests drive.

use std::path::Path;
use std::time::Duration;

use crate::joystick::manual::{ManualControl, VehicleView};
use crate::joystick::{InputEvent, InputSource};
use crate::motor_test::{MotorTest, Reset};
use crate::recording::Recording;
use crate::replay::ReplaySession;
use crate::settings::{SavedLink, Settings, Tab};
use crate::station::Station;
use crate::ui;
use crate::ui::connection_bar::{BarAction, ConnectionForm};
use crate::ui::console::ConsoleForm;
use crate::ui::plots::{PlotGroup, PlotView};
use crate::ui::replay::OpenDialog;

pub struct StationApp {
    pub station: Station,
    pub form: ConnectionForm,
    pub console: ConsoleForm,
    pub view: PlotView,
    pub tab: Tab,
    pub show_console: bool,
    pub show_views: bool,
    pub show_dictionary: bool,
    pub motor_test: MotorTest,
    pub tuning: crate::tuning::Tuning,
    pub joystick: ManualControl,
    pub gamepads: Option<Box<dyn InputSource>>,
    /// Why there is no gamepad support, if there is none.
    pub gamepad_error: Option<String>,
    pub replay: Option<ReplaySession>,
    pub open_dialog: OpenDialog,
    /// A notice for the operator (e.g. why the station fell back to the simulator).
    pub notice: Option<String>,
    groups: Vec<PlotGroup>,
    /// The station clock at which the frame is drawn; tests pin it.
    pub fixed_now: Option<f64>,
    was_focused: bool,
    last_logic: Option<f64>,
    events: Vec<InputEvent>,
}

impl StationApp {
    pub fn new(station: Station) -> StationApp {
        StationApp {
            station,
            form: ConnectionForm::default(),
            console: ConsoleForm::default(),
            view: PlotView::default(),
            tab: Tab::Plots,
            show_console: true,
            show_views: true,
            show_dictionary: false,
            motor_test: MotorTest::default(),
            tuning: crate::tuning::Tuning::default(),
            joystick: ManualControl::new(crate::joystick::Mapping::default()),
            gamepads: None,
            gamepad_error: None,
            replay: None,
            open_dialog: OpenDialog::default(),
            notice: None,
            groups: ui::plots::groups(),
            fixed_now: None,
            was_focused: true,
            last_logic: None,
            events: Vec::new(),
        }
    }

    pub fn apply_settings(&mut self, s: &Settings) {
        self.joystick.mapping = s.mapping.clone();
        self.view.window_s = s.plot_window_s;
        self.tab = s.tab;
        self.show_console = s.show_console;
        self.show_views = s.show_views;
        self.show_dictionary = s.show_dictionary;
        if let Some(SavedLink::Serial { path, baud }) = &s.last_link {
            self.form.path = path.clone();
            self.form.baud = *baud;
        }
    }

    pub fn settings(&self) -> Settings {
        Settings {
            last_link: self.station.target().map(SavedLink::from_target),
            mapping: self.joystick.mapping.clone(),
            plot_window_s: self.view.window_s,
            // Never reopen on the motor test panel.
            tab: if self.tab == Tab::MotorTest {
                Tab::Plots
            } else {
                self.tab
            },
            show_console: self.show_console,
            show_views: self.show_views,
            show_dictionary: self.show_dictionary,
        }
    }

    fn now(&self) -> f64 {
        self.fixed_now.unwrap_or_else(|| self.station.clock.now())
    }

    /// Switch to viewing a recording (the live link is closed first).
    pub fn open_replay(&mut self, path: &Path) -> Result<(), String> {
        let rec = Recording::open(path).map_err(|e| e.to_string())?;
        self.motor_test
            .reset(&mut self.station, Reset::Disconnected);
        self.station.disconnect();
        self.station = Station::new();
        let mut session = ReplaySession::new(rec, path.display().to_string());
        let (a, b) = session.span();
        session.seek(&mut self.station, b);
        self.view.window_s = (b - a).max(10.0);
        self.view.paused_at = Some(b);
        self.view.cache.clear();
        self.replay = Some(session);
        Ok(())
    }

    /// Per-frame logic that is not drawing: link, replay, joystick, motor-test safety.
    pub fn logic_step(&mut self, focused: bool) {
        self.station.tick();
        let now = self.station.clock.now();
        let dt = self.last_logic.map_or(0.0, |t| now - t);
        self.last_logic = Some(now);
        if let Some(r) = self.replay.as_mut() {
            r.tick(&mut self.station, dt);
            if r.playing {
                self.view.paused_at = Some(r.position);
            }
        }
        if let Some(src) = self.gamepads.as_mut() {
            self.events.clear();
            src.poll(&mut self.events);
        }
        let view = VehicleView {
            mode: self.station.mode(),
            collective_us: self
                .station
                .store
                .latest_physical(hexa_protocol::TokenId::Collective),
        };
        let commands = self.joystick.update(now, &self.events, &view);
        self.events.clear();
        for (id, v) in commands {
            if let Err(e) = self.station.send(id, v) {
                log::debug!("joystick {}: {e}", id.entry().name);
            }
        }
        self.motor_test_safety(focused);
    }

    /// Motor test outputs never outlive the panel, the window's focus or the link.
    fn motor_test_safety(&mut self, focused: bool) {
        if self.tab != Tab::MotorTest {
            return;
        }
        if !focused && self.was_focused {
            self.motor_test.reset(&mut self.station, Reset::FocusLost);
        }
        self.was_focused = focused;
        let linked = self.station.link_state() == crate::link::LinkState::Connected;
        if !linked && self.motor_test.consent {
            self.motor_test
                .reset(&mut self.station, Reset::Disconnected);
        }
        if self.motor_test.consent {
            let now = self.station.clock.now();
            self.motor_test.tick(now, &mut self.station);
        }
    }

    fn set_tab(&mut self, tab: Tab) {
        if self.tab == Tab::MotorTest && tab != Tab::MotorTest {
            self.motor_test.reset(&mut self.station, Reset::LeftPanel);
        }
        self.tab = tab;
    }

    /// One frame of the whole window.
    pub fn frame_ui(&mut self, ui: &mut egui::Ui) {
        // Space is KILL wherever the focus is: take it before any widget sees it.
        let space = ui
            .ctx()
            .input_mut(|i| i.consume_key(egui::Modifiers::NONE, egui::Key::Space));
        if space
            && self.replay.is_none()
            && let Err(e) = self.station.kill()
        {
            self.station.last_error = Some(format!("kill: {e}"));
        }
        let dropped: Vec<std::path::PathBuf> = ui.ctx().input(|i| {
            i.raw
                .dropped_files
                .iter()
                .map(|f| f.path().to_path_buf())
                .filter(|p| !p.as_os_str().is_empty())
                .collect()
        });
        if let Some(p) = dropped.first()
            && let Err(e) = self.open_replay(p)
        {
            self.notice = Some(e);
        }
        let now = self.now();
        egui::Panel::top("top").show(ui, |ui| self.top_ui(ui, now));
        if self.show_views {
            egui::Panel::right("views")
                .default_size(300.0)
                .show(ui, |ui| {
                    ui.heading("Attitude");
                    ui::attitude::attitude_ui(ui, &self.station.store, 260.0);
                    ui.heading("Position (from above)");
                    ui::xy_view::xy_view_ui(ui, &self.station.store, 260.0);
                });
        }
        if self.show_console {
            egui::Panel::bottom("console")
                .resizable(true)
                .default_size(180.0)
                .show(ui, |ui| {
                    ui.heading("Console");
                    ui::console::console_ui(ui, &mut self.station, &mut self.console);
                });
        }
        egui::CentralPanel::default().show(ui, |ui| {
            ui.horizontal(|ui| {
                let mut tab = self.tab;
                ui.selectable_value(&mut tab, Tab::Plots, "Plots");
                if self.replay.is_none() {
                    ui.selectable_value(&mut tab, Tab::MotorTest, "Motor test");
                }
                ui.selectable_value(&mut tab, Tab::Joystick, "Joystick");
                if self.replay.is_none() {
                    ui.selectable_value(&mut tab, Tab::Tuning, "Tuning");
                }
                ui.separator();
                ui.checkbox(&mut self.show_views, "views");
                ui.checkbox(&mut self.show_console, "console");
                ui.checkbox(&mut self.show_dictionary, "dictionary");
                if tab != self.tab {
                    self.set_tab(tab);
                }
            });
            ui.separator();
            match self.tab {
                Tab::Plots => self.plots_ui(ui, now),
                Tab::MotorTest => {
                    ui::motor_test::motor_test_ui(ui, &mut self.motor_test, &mut self.station)
                }
                Tab::Joystick => {
                    ui::joystick::joystick_ui(ui, &mut self.joystick, self.gamepad_error.as_deref())
                }
                Tab::Tuning => ui::tuning::tuning_ui(ui, &mut self.tuning, &mut self.station, now),
            }
        });
        if self.show_dictionary {
            egui::Window::new("Protocol dictionary")
                .open(&mut self.show_dictionary)
                .default_height(500.0)
                .show(ui.ctx(), ui::dictionary_view::dictionary_ui);
        }
        if self.open_dialog.open
            && let Some(path) = ui::replay::open_dialog_ui(ui.ctx(), &mut self.open_dialog)
        {
            match self.open_replay(&path) {
                Ok(()) => self.open_dialog.error = None,
                Err(e) => {
                    self.open_dialog.error = Some(e);
                    self.open_dialog.open = true;
                }
            }
        }
    }

    fn top_ui(&mut self, ui: &mut egui::Ui, now: f64) {
        ui.add_space(2.0);
        ui.horizontal(|ui| {
            if ui.button("Open recording…").clicked() {
                self.open_dialog.open = true;
                if let Some(dir) = &self.station.recording_dir {
                    self.open_dialog.refresh(dir);
                } else {
                    self.open_dialog.refresh(&crate::recording::default_dir());
                }
            }
            if self.replay.is_some() {
                if ui.button("Back to live").clicked() {
                    self.replay = None;
                    let dir = self.station.recording_dir.clone();
                    self.station = Station::new();
                    self.station.recording_dir = dir;
                    self.view.paused_at = None;
                    self.view.cache.clear();
                }
            } else {
                ui.separator();
                match ui::connection_bar::connection_bar_ui(ui, &self.station, &mut self.form, now)
                {
                    Some(BarAction::Connect(target)) => self.station.connect(target),
                    Some(BarAction::Disconnect) => {
                        self.motor_test
                            .reset(&mut self.station, Reset::Disconnected);
                        self.station.disconnect();
                    }
                    None => {}
                }
            }
        });
        if let Some(session) = self.replay.as_mut() {
            ui::replay::replay_controls_ui(ui, session, &mut self.station);
            ui.separator();
            // A recording cannot be commanded: status only.
            ui::status::status_ui(ui, &self.station, now);
        } else {
            ui.separator();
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
    }

    fn plots_ui(&mut self, ui: &mut egui::Ui, now: f64) {
        let now = self.replay.as_ref().map_or(now, |r| r.position);
        ui::plots::plots_tab_ui(ui, &self.station.store, &self.groups, &mut self.view, now);
    }
}

impl eframe::App for StationApp {
    fn logic(&mut self, ctx: &egui::Context, _frame: &mut eframe::Frame) {
        let focused = ctx.input(|i| i.viewport().focused.unwrap_or(true));
        self.logic_step(focused);
        // Keep ticking (heartbeats, the lost-link banner) even with nothing to draw.
        ctx.request_repaint_after(Duration::from_millis(33));
    }

    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.frame_ui(ui);
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        self.settings().save(storage);
    }

    fn on_exit(&mut self) {
        self.motor_test.reset(&mut self.station, Reset::LeftPanel);
        self.station.disconnect();
    }
}

/// Open the station window and run until it is closed. `build` makes the app from
/// the settings saved last time.
pub fn run_window(
    title: &str,
    build: impl FnOnce(Settings) -> StationApp + 'static,
) -> anyhow::Result<()> {
    let options = eframe::NativeOptions {
        viewport: egui::ViewportBuilder::default()
            .with_title(title)
            .with_inner_size([1400.0, 900.0])
            .with_min_inner_size([900.0, 600.0])
            .with_drag_and_drop(true),
        ..Default::default()
    };
    eframe::run_native(
        "Hexa GCS",
        options,
        Box::new(move |cc| {
            let settings = Settings::load(cc.storage);
            Ok(Box::new(build(settings)))
        }),
    )
    .map_err(|e| anyhow::anyhow!("could not open the window: {e}"))
}
