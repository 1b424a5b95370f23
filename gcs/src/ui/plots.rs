//! Plot groups of the dictionary's quantities against station time, with the commands
//! sent drawn on the same axis. Each series is decimated to one min/max pair per
//! pixel column, so a plot costs the same with ten seconds or ten hours behind it.

use egui_plot::{Legend, Line, Plot, PlotPoints, VLine};
use hexa_protocol::{Group, TokenId};

use crate::store::{ColumnCache, TelemetryStore};

/// One plot: a title and the tokens drawn in it.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotGroup {
    pub title: &'static str,
    pub tokens: Vec<TokenId>,
}

/// The plot groups, from the dictionary's groups (SPEC §7's grouping).
pub fn groups() -> Vec<PlotGroup> {
    let of = |gs: &[Group]| -> Vec<TokenId> {
        TokenId::on(hexa_protocol::Link::Downlink)
            .filter(|t| gs.contains(&t.entry().group))
            .collect()
    };
    vec![
        PlotGroup {
            title: "Attitude vs reference (°)",
            tokens: of(&[Group::Attitude, Group::Reference]),
        },
        PlotGroup {
            title: "Angular rates (°/s)",
            tokens: of(&[Group::Rates]),
        },
        PlotGroup {
            title: "Accelerations (g)",
            tokens: of(&[Group::Acceleration]),
        },
        PlotGroup {
            title: "Magnetic field (µT)",
            tokens: of(&[Group::Field]),
        },
        PlotGroup {
            title: "Position vs setpoint (m)",
            tokens: of(&[Group::Position, Group::Setpoint]),
        },
        PlotGroup {
            title: "Motors and collective (µs)",
            tokens: of(&[Group::Motors, Group::Collective]),
        },
        PlotGroup {
            title: "Battery (V)",
            tokens: of(&[Group::Battery]),
        },
        PlotGroup {
            title: "Ultrasonic (m)",
            tokens: of(&[Group::Ultrasonic]),
        },
    ]
}

/// How the plots follow time.
#[derive(Debug, Clone)]
pub struct PlotView {
    /// Width of the time window, s.
    pub window_s: f64,
    /// Frozen at this time (the operator zooms and pans freely).
    pub paused_at: Option<f64>,
    /// Decimated columns kept between frames, per plot and token.
    pub cache: std::collections::HashMap<(&'static str, TokenId), ColumnCache>,
}

impl Default for PlotView {
    fn default() -> PlotView {
        PlotView {
            window_s: 30.0,
            paused_at: None,
            cache: Default::default(),
        }
    }
}

pub const WINDOWS: [(f64, &str); 6] = [
    (10.0, "10 s"),
    (30.0, "30 s"),
    (60.0, "1 min"),
    (300.0, "5 min"),
    (1800.0, "30 min"),
    (3600.0, "1 h"),
];

pub fn plot_controls_ui(ui: &mut egui::Ui, view: &mut PlotView, now: f64) {
    ui.horizontal(|ui| {
        ui.label("Window:");
        for (w, label) in WINDOWS {
            ui.selectable_value(&mut view.window_s, w, label);
        }
        ui.separator();
        let paused = view.paused_at.is_some();
        if ui.button(if paused { "Follow" } else { "Pause" }).clicked() {
            view.paused_at = if paused { None } else { Some(now) };
        }
        ui.label("drag to pan, scroll/ctrl-scroll to zoom, double-click to reset")
            .on_hover_text("Zoom and pan while paused");
    });
}

/// The visible time range.
pub fn time_range(view: &PlotView, now: f64) -> (f64, f64) {
    let end = view.paused_at.unwrap_or(now);
    (end - view.window_s, end)
}

/// Points for one series: a min and a max per pixel column.
pub fn series_points(
    store: &TelemetryStore,
    id: TokenId,
    t0: f64,
    t1: f64,
    columns: usize,
    cache: &mut ColumnCache,
) -> Vec<[f64; 2]> {
    let cols = store.series(id).decimate_cached(cache, t0, t1, columns);
    let mut pts = Vec::with_capacity(cols.len() * 2);
    for c in cols {
        pts.push([c.t, f64::from(c.min)]);
        if c.max != c.min {
            pts.push([c.t, f64::from(c.max)]);
        }
    }
    pts
}

pub fn plot_group_ui(
    ui: &mut egui::Ui,
    store: &TelemetryStore,
    group: &PlotGroup,
    view: &mut PlotView,
    now: f64,
    height: f32,
) {
    let (t0, t1) = time_range(view, now);
    let columns = ui.available_width().max(10.0) as usize;
    ui.label(egui::RichText::new(group.title).strong());
    let follow = view.paused_at.is_none();
    let mut plot = Plot::new(group.title)
        .height(height)
        .legend(Legend::default())
        .x_axis_label("station time (s)")
        .allow_zoom(!follow)
        .allow_drag(!follow)
        .link_axis(egui::Id::unique("hexa-plots-time-axis"), [true, false]);
    // The x range is ours (the window, or where the operator panned and zoomed to);
    // auto-bounds would move it with the data and force every column to be redone.
    plot = plot.default_x_bounds(t0, t1).auto_bounds([false, true]);
    let shown = plot.show(ui, |p| {
        if follow {
            p.set_plot_bounds_x(t0..=t1);
        }
        let (v0, v1) = if follow {
            (t0, t1)
        } else {
            (p.plot_bounds().min()[0], p.plot_bounds().max()[0])
        };
        for &id in &group.tokens {
            let cache = view.cache.entry((group.title, id)).or_default();
            let pts = series_points(store, id, v0, v1, columns, cache);
            if !pts.is_empty() {
                p.line(Line::new(id.entry().name, PlotPoints::new(pts)));
            }
        }
        for c in store
            .commands()
            .iter()
            .filter(|c| c.t >= v0 && c.t <= v1 && c.id != TokenId::Heartbeat)
        {
            p.vline(
                VLine::new(format!("sent {}", c.id.entry().name), c.t)
                    .color(egui::Color32::from_gray(140)),
            );
        }
    });
    // The plot is a control (pan, zoom, hover): name it for a screen reader.
    shown.response.widget_info(|| {
        egui::WidgetInfo::labeled(egui::Role::Figure, true, format!("{} plot", group.title))
    });
}

/// The plots tab: the controls, then every group.
pub fn plots_tab_ui(
    ui: &mut egui::Ui,
    store: &TelemetryStore,
    groups: &[PlotGroup],
    view: &mut PlotView,
    now: f64,
) {
    plot_controls_ui(ui, view, now);
    egui::ScrollArea::vertical()
        .auto_shrink([false, false])
        .show(ui, |ui| {
            let width = (ui.available_width() - 12.0) / 2.0;
            egui::Grid::new("plots")
                .num_columns(2)
                .spacing([12.0, 8.0])
                .show(ui, |ui| {
                    for (k, g) in groups.iter().enumerate() {
                        ui.vertical(|ui| {
                            ui.set_width(width);
                            plot_group_ui(ui, store, g, view, now, 150.0);
                        });
                        if k % 2 == 1 {
                            ui.end_row();
                        }
                    }
                });
        });
}
