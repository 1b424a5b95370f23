//! The eframe application: the window's own state around the shared station core,
//! laid out in panels. `StationApp::frame_ui` draws one frame and is what the UI tests
//! drive. The window never runs a safety duty: the core thread (`station_core.rs`) does, and
//! the window only draws the core and hands it the operator's intents.

use std::path::Path;
use std::sync::MutexGuard;
use std::time::Duration;

use crate::draw_budget::{DrawBudget, FrameMeter};
use crate::replay::ReplaySession;
use crate::settings::{Layout, SavedLink, Settings, Tab};
use crate::station::Station;
use crate::station_core::{CoreThread, GamepadFactory, SharedCore, StationCore};
use crate::ui;
use crate::ui::connection_bar::{BarAction, ConnectionForm};
use crate::ui::console::ConsoleForm;
use crate::ui::replay::OpenDialog;
use crate::ui::tabs::{TabContext, Tabs};

/// Redraw period while the window is focused and live data arrive, s (30 Hz).
pub const REDRAW_FOCUSED_S: f64 = 1.0 / 30.0;
/// … while it is visible but another window has the focus, s.
pub const REDRAW_UNFOCUSED_S: f64 = 0.1;
/// … while it is minimised or hidden, s (only the title and the taskbar change).
pub const REDRAW_HIDDEN_S: f64 = 1.0;
pub struct StationApp {
    core: SharedCore,
    /// The thread that steps the core; `None` in tests, which step it in `logic_step`.
    core_thread: Option<CoreThread>,
    pub form: ConnectionForm,
    pub console: ConsoleForm,
    pub layout: Layout,
    /// Every tab's view (`ui/tabs.rs` lists them).
    pub tabs: Tabs,
    pub replay: Option<ReplaySession>,
    pub open_dialog: OpenDialog,
    /// A notice for the operator (e.g. why the station fell back to the simulator).
    pub notice: Option<String>,
    /// The station clock at which the frame is drawn; tests pin it.
    pub fixed_now: Option<f64>,
    focused: bool,
    last_logic: Option<f64>,
    /// Stretches the redraw period when drawing costs too much CPU (a software
    /// rasterizer): `draw_budget.rs`.
    pub draw_budget: DrawBudget,
    frames: FrameMeter,
}

impl StationApp {
    /// A window around `station` with no core thread: the caller steps the core with
    /// [`logic_step`](Self::logic_step) (tests and benchmarks, deterministic).
    pub fn new(station: Station) -> StationApp {
        StationApp::around(SharedCore::new(StationCore::new(station)), None)
    }

    /// The real window: the core runs on its own thread from now on.
    pub fn with_core_thread(
        station: Station,
        gamepads: Option<GamepadFactory>,
    ) -> std::io::Result<StationApp> {
        let shared = SharedCore::new(StationCore::new(station));
        let thread = CoreThread::spawn(shared.clone(), gamepads)?;
        Ok(StationApp::around(shared, Some(thread)))
    }

    fn around(core: SharedCore, core_thread: Option<CoreThread>) -> StationApp {
        StationApp {
            core,
            core_thread,
            form: ConnectionForm::default(),
            console: ConsoleForm::default(),
            layout: Layout::default(),
            tabs: Tabs::default(),
            replay: None,
            open_dialog: OpenDialog::default(),
            notice: None,
            fixed_now: None,
            focused: true,
            last_logic: None,
            draw_budget: DrawBudget::new(REDRAW_FOCUSED_S),
            frames: FrameMeter::default(),
        }
    }

    /// The station core (a short lock: do not hold it across frames).
    pub fn core(&self) -> MutexGuard<'_, StationCore> {
        self.core.lock()
    }

    pub fn apply_settings(&mut self, s: &Settings) {
        self.core().joystick.mapping = s.mapping.clone();
        self.layout = s.layout.clone();
        self.tabs.plots.view.window_s = s.layout.plot_window_s;
        if let Some(SavedLink::Serial { path, baud }) = &s.last_link {
            self.form.path = path.clone();
            self.form.baud = *baud;
        }
    }

    pub fn settings(&self) -> Settings {
        let core = self.core();
        Settings {
            last_link: core.station.target().map(SavedLink::from_target),
            mapping: core.joystick.mapping.clone(),
            layout: Layout {
                plot_window_s: self.tabs.plots.view.window_s,
                ..self.layout.to_save()
            },
        }
    }

    fn now(&self, core: &StationCore) -> f64 {
        self.fixed_now.unwrap_or_else(|| core.station.clock.now())
    }

    /// Switch to viewing a recording (the live link is closed first).
    pub fn open_replay(&mut self, path: &Path) -> Result<(), String> {
        let shared = self.core.clone();
        let mut core = shared.lock();
        let mut station = Station::new();
        station.recording_dir = core.station.recording_dir.clone();
        // Read into a station of its own first: a file that is not a recording leaves
        // the live link as it was.
        let started = std::time::Instant::now();
        let session = ReplaySession::open(path, &mut station).map_err(|e| e.to_string())?;
        let (a, b) = session.span();
        log::info!(
            "{}: {:.2} h of telemetry read in {:.2} s: {} values, {:.1} MB held",
            session.name,
            (b - a) / 3600.0,
            started.elapsed().as_secs_f64(),
            station.store.total_samples(),
            (station.store.bytes() + session.bytes()) as f64 / 1e6
        );
        core.disconnect();
        core.station = station;
        self.tabs.plots.view.window_s = (b - a).max(10.0);
        self.tabs.plots.view.paused_at = Some(b);
        self.tabs.plots.view.cache.clear();
        self.replay = Some(session);
        Ok(())
    }

    /// Per-frame logic that is not drawing: the replay's clock, and — without a core
    /// thread (tests) — one core step.
    pub fn logic_step(&mut self, focused: bool) {
        self.focused = focused;
        let shared = self.core.clone();
        let mut core = shared.lock();
        let now = core.station.clock.now();
        if self.core_thread.is_none() {
            core.step(now, &[]);
        }
        let dt = self.last_logic.map_or(0.0, |t| now - t);
        self.last_logic = Some(now);
        if let Some(r) = self.replay.as_mut() {
            r.tick(&mut core.station, dt);
            if r.playing {
                self.tabs.plots.view.paused_at = Some(r.position);
            }
        }
    }

    /// Switch tabs; the tab left makes itself safe first.
    pub fn set_tab(&mut self, tab: Tab) {
        if tab != self.layout.tab {
            let shared = self.core.clone();
            let mut core = shared.lock();
            let old = self.layout.tab;
            self.tabs.view_mut(old).on_leave(&mut core);
        }
        self.layout.tab = tab;
    }

    /// One whole-window frame without a window (benches, tests, examples): laid out at
    /// `size` points and tessellated. The textures it would upload are dropped: there is
    /// no renderer to take them.
    pub fn headless_frame(
        &mut self,
        ctx: &egui::Context,
        size: egui::Vec2,
    ) -> Vec<egui::ClippedPrimitive> {
        let input = egui::RawInput {
            screen_rect: Some(egui::Rect::from_min_size(egui::Pos2::ZERO, size)),
            ..Default::default()
        };
        let mut out = ctx.run_ui(input, |ui| self.frame_ui(ui));
        out.textures_delta.clear();
        ctx.tessellate(out.shapes, out.pixels_per_point)
    }

    /// One frame of the whole window.
    pub fn frame_ui(&mut self, ui: &mut egui::Ui) {
        // Space is KILL wherever the focus is: take it before any widget sees it.
        let space = ui
            .ctx()
            .input_mut(|i| i.consume_key(egui::Modifiers::NONE, egui::Key::Space));
        if space && self.replay.is_none() {
            let mut core = self.core();
            if let Err(e) = core.station.kill() {
                core.station.last_error = Some(format!("kill: {e}"));
            }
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
        let mut tab = self.layout.tab;
        {
            let shared = self.core.clone();
            let mut core = shared.lock();
            let now = self.now(&core);
            let side =
                crate::renderer::panel_frame(ui.ctx(), egui::Frame::side_top_panel(ui.style()));
            let central =
                crate::renderer::panel_frame(ui.ctx(), egui::Frame::central_panel(ui.style()));
            egui::Panel::top("top")
                .frame(side)
                .show(ui, |ui| self.top_ui(ui, &mut core, now));
            if self.layout.show_views {
                egui::Panel::right("views")
                    .frame(side)
                    .default_size(300.0)
                    .show(ui, |ui| {
                        ui.heading("Attitude");
                        ui::attitude::attitude_ui(ui, &core.station.store, 260.0);
                        ui.heading("Position (from above)");
                        ui::xy_view::xy_view_ui(ui, &core.station.store, 260.0);
                    });
            }
            if self.layout.show_console {
                egui::Panel::bottom("console")
                    .frame(side)
                    .resizable(true)
                    .default_size(180.0)
                    .show(ui, |ui| {
                        ui.heading("Console");
                        ui::console::console_ui(ui, &mut core.station, &mut self.console);
                    });
            }
            egui::CentralPanel::default().frame(central).show(ui, |ui| {
                ui.horizontal(|ui| {
                    for t in Tab::ALL {
                        let replay = self.replay.is_some();
                        let view = self.tabs.view_mut(t);
                        if !replay || view.in_replay() {
                            let title = view.title();
                            ui.selectable_value(&mut tab, t, title);
                        }
                    }
                    ui.separator();
                    ui.checkbox(&mut self.layout.show_views, "views");
                    ui.checkbox(&mut self.layout.show_console, "console");
                    ui.checkbox(&mut self.layout.show_dictionary, "dictionary");
                });
                ui.separator();
                if tab == self.layout.tab {
                    let focused = self.focused;
                    let replay = self.replay.take();
                    let mut cx = TabContext {
                        core: &mut core,
                        now,
                        focused,
                        replay: replay.as_ref(),
                    };
                    self.tabs.view_mut(tab).ui(ui, &mut cx);
                    self.replay = replay;
                }
            });
        }
        if tab != self.layout.tab {
            self.set_tab(tab);
        }
        if self.layout.show_dictionary {
            egui::Window::new("Protocol dictionary")
                .open(&mut self.layout.show_dictionary)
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

    fn top_ui(&mut self, ui: &mut egui::Ui, core: &mut StationCore, now: f64) {
        ui.add_space(2.0);
        ui.horizontal(|ui| {
            if ui.button("Open recording…").clicked() {
                self.open_dialog.open = true;
                if let Some(dir) = &core.station.recording_dir {
                    self.open_dialog.refresh(dir);
                } else {
                    self.open_dialog.refresh(&crate::recording::default_dir());
                }
            }
            if self.replay.is_some() {
                if ui.button("Back to live").clicked() {
                    self.replay = None;
                    let dir = core.station.recording_dir.clone();
                    core.station = Station::new();
                    core.station.recording_dir = dir;
                    self.tabs.plots.view.paused_at = None;
                    self.tabs.plots.view.cache.clear();
                }
            } else {
                ui.separator();
                match ui::connection_bar::connection_bar_ui(ui, &core.station, &mut self.form, now)
                {
                    Some(BarAction::Connect(target)) => core.station.connect(target),
                    Some(BarAction::Disconnect) => core.disconnect(),
                    None => {}
                }
            }
        });
        if let Some(b) = &core.bridge {
            ui::connection_bar::mavlink_line_ui(ui, b, now);
        }
        if let Some(session) = self.replay.as_mut() {
            ui::replay::replay_controls_ui(ui, session, &mut core.station);
            ui.separator();
            // A recording cannot be commanded: status only.
            ui::status::status_ui(ui, &core.station, now);
        } else {
            ui.separator();
            ui.horizontal(|ui| {
                ui::commands::kill_ui(ui, &mut core.station);
                ui.vertical(|ui| {
                    ui::status::status_ui(ui, &core.station, now);
                    ui::commands::flight_commands_ui(ui, &mut core.station);
                });
            });
        }
        ui::banner::link_banner_ui(ui, &core.station, now);
        for msg in [self.notice.clone(), core.station.last_error.clone()]
            .into_iter()
            .flatten()
        {
            ui.horizontal(|ui| {
                ui.colored_label(ui::palette::WARN, msg);
                if ui.small_button("dismiss").clicked() {
                    self.notice = None;
                    core.station.last_error = None;
                }
            });
        }
        ui.add_space(2.0);
    }

    /// How soon the window should draw again: 30 Hz while focused (slower where the
    /// draw budget says drawing is expensive), 10 Hz when another window has the focus,
    /// 1 Hz when minimised. Nothing safety-related depends on it.
    pub fn redraw_after(&self, focused: bool, minimised: bool) -> Duration {
        let fast = self.draw_budget.period_s();
        let s = if minimised {
            REDRAW_HIDDEN_S
        } else if focused || self.replay.as_ref().is_some_and(|r| r.playing) {
            fast
        } else {
            REDRAW_UNFOCUSED_S.max(fast)
        };
        Duration::from_secs_f64(s)
    }
}

impl eframe::App for StationApp {
    fn logic(&mut self, ctx: &egui::Context, _frame: &mut eframe::Frame) {
        let (focused, minimised) = ctx.input(|i| {
            let v = i.viewport();
            (v.focused.unwrap_or(true), v.minimized.unwrap_or(false))
        });
        self.logic_step(focused);
        let now = self.core().station.clock.now();
        self.draw_budget
            .observe(now, crate::draw_budget::process_cpu_seconds);
        ctx.request_repaint_after(self.redraw_after(focused, minimised));
    }

    fn clear_color(&self, visuals: &egui::Visuals) -> [f32; 4] {
        crate::renderer::clear_color(visuals)
    }

    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        self.frame_ui(ui);
        let now = self.core().station.clock.now();
        self.frames.frame(now, &self.draw_budget);
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        self.settings().save(storage);
    }

    fn on_exit(&mut self, _gl: Option<&eframe::glow::Context>) {
        let tab = self.layout.tab;
        let shared = self.core.clone();
        let mut core = shared.lock();
        self.tabs.view_mut(tab).on_leave(&mut core);
        core.disconnect();
    }
}

/// Open the station window and run until it is closed. `build` makes the app from
/// the settings saved last time.
pub fn run_window(
    title: &str,
    renderer: crate::renderer::RendererChoice,
    build: impl FnOnce(Settings) -> anyhow::Result<StationApp> + 'static,
) -> anyhow::Result<()> {
    let (renderer, why) = crate::renderer::choose(renderer);
    log::info!("renderer: {renderer:?} ({why})");
    let options = eframe::NativeOptions {
        renderer,
        viewport: egui::ViewportBuilder::default()
            .with_title(title)
            .with_inner_size([1400.0, 900.0])
            .with_min_inner_size([900.0, 600.0])
            .with_drag_and_drop(true),
        // Dithering runs two sRGB conversions with `pow` per fragment: on a CPU
        // rasterizer (llvmpipe) that is most of a frame's cost, and this window has no
        // gradients that would band without it.
        dithering: false,
        ..Default::default()
    };
    eframe::run_native(
        "Hexa GCS",
        options,
        Box::new(move |cc| {
            let settings = Settings::load(cc.storage);
            let app = build(settings).map_err(|e| format!("{e:#}"))?;
            let wgpu_on_cpu = cc.wgpu_render_state.as_ref().is_some_and(|rs| {
                rs.adapter.get_info().device_type == eframe::egui_wgpu::wgpu::DeviceType::Cpu
            });
            let gl_on_cpu = cc.gl.as_ref().is_some_and(|gl| {
                use eframe::glow::HasContext as _;
                // SAFETY: eframe made this context current for the creation callback;
                // reading a string parameter changes no GL state.
                let name = unsafe { gl.get_parameter_string(eframe::glow::RENDERER) };
                log::info!("OpenGL renderer: {name}");
                crate::renderer::is_software_gl(&name)
            });
            if wgpu_on_cpu || gl_on_cpu {
                log::info!(
                    "software rasterizer: the window redraws as often as {:.1} cores of CPU allow",
                    crate::draw_budget::CPU_BUDGET_CORES
                );
                // No anti-aliasing feather, no panel fills, the plots' series painted
                // on the CPU (`renderer::draw_on_cpu`; docs/PERFORMANCE.md). Edges are a
                // pixel harder; a GPU keeps egui's drawing.
                crate::renderer::draw_on_cpu(&cc.egui_ctx);
            }
            Ok(Box::new(app))
        }),
    )
    .map_err(|e| anyhow::anyhow!("could not open the window: {e}"))
}
