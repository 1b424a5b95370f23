//! The Plots tab: groups of the dictionary's quantities against station time, with the
//! commands sent drawn on the same axis. Each series is decimated to one min/max pair
//! per pixel column, so a plot costs the same with ten seconds or ten hours behind it.
//!
//! Readable at the default window size: every chosen group is laid out to fit the tab
//! (no scrolling), each plot's legend sits above it (never over the newest data) and
//! hides a series on click, and the y axis always carries labelled ticks
//! (`plot_scale.rs`).

use std::collections::{HashMap, HashSet};

use egui::Color32;
use egui_plot::{Line, LineStyle, Plot, PlotPoint, PlotPoints, Polygon, Text, VLine};
use hexa_protocol::{Group, TokenId};

use super::plot_scale::{self, X_LABEL_PX, Y_LABEL_PX};
use super::trace::{HoverPoints, RasterTraces, plot_texture};
use crate::position_validity::{in_spans, unknown_spans};
use crate::store::{Column, ColumnCache, TelemetryStore};

/// x/roll, y/pitch, z/yaw: the usual red, green, blue, bright enough on dark grey.
const AXIS_COLORS: [Color32; 3] = [
    Color32::from_rgb(235, 90, 80),
    Color32::from_rgb(110, 200, 90),
    Color32::from_rgb(80, 150, 245),
];
/// Six motors or six cells.
const SIX_COLORS: [Color32; 6] = [
    Color32::from_rgb(235, 90, 80),
    Color32::from_rgb(240, 170, 60),
    Color32::from_rgb(210, 210, 80),
    Color32::from_rgb(110, 200, 90),
    Color32::from_rgb(80, 150, 245),
    Color32::from_rgb(190, 120, 240),
];
const SINGLE_COLOR: Color32 = Color32::from_rgb(120, 190, 240);
const COLLECTIVE_COLOR: Color32 = Color32::from_gray(225);
const COMMAND_COLOR: Color32 = Color32::from_gray(140);
/// Flight commands the operator's gestures gave (accepted, and refused by the table).
const GESTURE_COLOR: Color32 = Color32::from_rgb(150, 110, 220);
const GESTURE_REFUSED_COLOR: Color32 = Color32::from_rgb(200, 170, 110);
/// A position nobody measured: its line and the span behind it.
const UNKNOWN_COLOR: Color32 = Color32::from_gray(110);
const UNKNOWN_FILL: Color32 = Color32::from_rgba_premultiplied(40, 40, 40, 60);
/// The label of such a span.
pub const UNKNOWN_LABEL: &str = "position unknown";
/// An unknown span is drawn at least this many pixel columns wide.
const MIN_SPAN_COLUMNS: f64 = 3.0;
/// A span is labelled when it is at least this wide, px (the label's width, small text).
const UNKNOWN_LABEL_PX: f64 = 90.0;

/// One line in a plot.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlotSeries {
    pub id: TokenId,
    pub color: Color32,
    /// References and setpoints are dashed, in the colour of the quantity they steer.
    pub dashed: bool,
}

/// One plot: a title, a short name for the chooser, and its lines.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotGroup {
    pub title: &'static str,
    pub short: &'static str,
    pub series: Vec<PlotSeries>,
    /// The y range is never narrower than this (in the plot's unit), so a flat signal
    /// still shows tick values around its level.
    pub min_span: f64,
}

/// The series of `solid` groups, then of `dashed` ones, from the dictionary; colours by
/// the position of each token in its own group (x y z, or 1 … 6).
fn series_of(solid: &[Group], dashed: &[Group]) -> Vec<PlotSeries> {
    let of = |g: Group| -> Vec<TokenId> {
        TokenId::on(hexa_protocol::Link::Downlink)
            // The position's validity is drawn as greyed spans over it, not as a line
            // (and px py pz keep their x y z colours).
            .filter(|t| t.entry().group == g && *t != TokenId::PosValid)
            .collect()
    };
    let mut out = Vec::new();
    for (groups, is_dashed) in [(solid, false), (dashed, true)] {
        for &g in groups {
            let ids = of(g);
            for (k, &id) in ids.iter().enumerate() {
                let color = match (g, ids.len()) {
                    (Group::Collective, _) => COLLECTIVE_COLOR,
                    (_, 1) => SINGLE_COLOR,
                    (_, 3) => AXIS_COLORS[k],
                    _ => SIX_COLORS[k % SIX_COLORS.len()],
                };
                out.push(PlotSeries {
                    id,
                    color,
                    dashed: is_dashed,
                });
            }
        }
    }
    out
}

/// The plot groups, from the dictionary's groups (SPEC §7's grouping; the battery's
/// pack and cells apart, their scales differ six-fold).
pub fn groups() -> Vec<PlotGroup> {
    let group = |title, short, solid: &[Group], dashed: &[Group], min_span| PlotGroup {
        title,
        short,
        series: series_of(solid, dashed),
        min_span,
    };
    vec![
        group(
            "Attitude vs reference (°)",
            "Attitude",
            &[Group::Attitude],
            &[Group::Reference],
            2.0,
        ),
        group("Angular rates (°/s)", "Rates", &[Group::Rates], &[], 10.0),
        group(
            "Accelerations (g)",
            "Accel.",
            &[Group::Acceleration],
            &[],
            0.2,
        ),
        group("Magnetic field (µT)", "Field", &[Group::Field], &[], 10.0),
        group(
            "Position vs setpoint (m)",
            "Position",
            &[Group::Position],
            &[Group::Setpoint],
            0.5,
        ),
        group(
            "Motors and collective (µs)",
            "Motors",
            &[Group::Motors],
            &[Group::Collective],
            100.0,
        ),
        group("Battery pack (V)", "Pack", &[Group::Battery], &[], 0.5)
            .only(|id| id == TokenId::PackVoltage),
        group("Battery cells (V)", "Cells", &[Group::Battery], &[], 0.1)
            .only(|id| id != TokenId::PackVoltage)
            .recolour_six(),
        group(
            "Ultrasonic range (m)",
            "Ultrasonic",
            &[Group::Ultrasonic],
            &[],
            0.2,
        ),
    ]
}

impl PlotGroup {
    fn only(mut self, keep: impl Fn(TokenId) -> bool) -> PlotGroup {
        self.series.retain(|s| keep(s.id));
        self
    }

    fn recolour_six(mut self) -> PlotGroup {
        for (k, s) in self.series.iter_mut().enumerate() {
            s.color = SIX_COLORS[k % SIX_COLORS.len()];
        }
        self
    }
}

/// How the plots follow time, and what the operator chose to see.
#[derive(Debug, Clone)]
pub struct PlotView {
    /// Width of the time window, s.
    pub window_s: f64,
    /// Frozen at this time (the operator zooms and pans freely).
    pub paused_at: Option<f64>,
    /// Groups taken off the tab (by title).
    pub hidden_groups: HashSet<&'static str>,
    /// Series switched off in their legend.
    pub hidden_series: HashSet<TokenId>,
    /// Decimated columns kept between frames, per plot and token.
    pub cache: HashMap<(&'static str, TokenId), ColumnCache>,
}

impl Default for PlotView {
    fn default() -> PlotView {
        PlotView {
            window_s: 30.0,
            paused_at: None,
            hidden_groups: HashSet::new(),
            hidden_series: HashSet::new(),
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

/// Gap between plots, px.
const GAP: f32 = 10.0;

/// The whole tab: time window, group chooser, and the chosen groups laid out to fit.
/// `now` is the station clock (or the replay's position).
pub fn plots_tab_ui(
    ui: &mut egui::Ui,
    store: &TelemetryStore,
    groups: &[PlotGroup],
    view: &mut PlotView,
    now: f64,
) {
    plot_controls_ui(ui, view, now);
    group_chooser_ui(ui, groups, view);
    let shown: Vec<&PlotGroup> = groups
        .iter()
        .filter(|g| !view.hidden_groups.contains(g.title))
        .collect();
    if shown.is_empty() {
        ui.weak("No plot chosen: pick one above.");
        return;
    }
    let space = ui.available_size();
    let layout = plot_scale::grid_layout(shown.len(), space, GAP);
    // Scrolls only when the window is too small for the smallest cells.
    egui::ScrollArea::vertical()
        .auto_shrink([false, false])
        .show(ui, |ui| {
            ui.spacing_mut().item_spacing = egui::vec2(GAP, GAP);
            for row in shown.chunks(layout.columns) {
                ui.horizontal(|ui| {
                    for g in row {
                        ui.allocate_ui_with_layout(
                            layout.cell,
                            egui::Layout::top_down(egui::Align::Min),
                            |ui| {
                                ui.set_min_size(layout.cell);
                                ui.spacing_mut().item_spacing = egui::vec2(6.0, 2.0);
                                plot_group_ui(ui, store, g, view, now);
                            },
                        );
                    }
                });
            }
        });
}

pub fn plot_controls_ui(ui: &mut egui::Ui, view: &mut PlotView, now: f64) {
    ui.horizontal(|ui| {
        ui.label("Window:");
        for (w, label) in WINDOWS {
            ui.selectable_value(&mut view.window_s, w, label);
        }
        ui.separator();
        let paused = view.paused_at.is_some();
        if ui
            .button(if paused { "Follow" } else { "Pause" })
            .on_hover_text(
                "Paused: drag to pan, scroll / ctrl-scroll to zoom, double-click to reset",
            )
            .clicked()
        {
            view.paused_at = if paused { None } else { Some(now) };
        }
        ui.weak(
            "x: station time (s) · grey lines: commands sent · click a legend entry to hide it",
        );
    });
}

/// One toggle per group; "All" brings every group back.
fn group_chooser_ui(ui: &mut egui::Ui, groups: &[PlotGroup], view: &mut PlotView) {
    ui.horizontal_wrapped(|ui| {
        ui.label("Plots:");
        for g in groups {
            let mut shown = !view.hidden_groups.contains(g.title);
            if ui
                .toggle_value(&mut shown, g.short)
                .on_hover_text(g.title)
                .changed()
            {
                if shown {
                    view.hidden_groups.remove(g.title);
                } else {
                    view.hidden_groups.insert(g.title);
                }
            }
        }
        if ui
            .add_enabled(!view.hidden_groups.is_empty(), egui::Button::new("All"))
            .clicked()
        {
            view.hidden_groups.clear();
        }
    });
}

/// The visible time range.
pub fn time_range(view: &PlotView, now: f64) -> (f64, f64) {
    let end = view.paused_at.unwrap_or(now);
    (end - view.window_s, end)
}

/// A series' columns as the points of a line: a min and a max per pixel column.
pub fn column_points(cols: &[Column]) -> Vec<[f64; 2]> {
    let mut pts = Vec::with_capacity(cols.len() * 2);
    for c in cols {
        pts.push([c.t, f64::from(c.min)]);
        if c.max != c.min {
            pts.push([c.t, f64::from(c.max)]);
        }
    }
    pts
}

/// The title and, beside it, one entry per series: a sample of its line and its
/// dictionary name; a click hides or shows the series.
fn legend_ui(ui: &mut egui::Ui, group: &PlotGroup, hidden: &mut HashSet<TokenId>) {
    ui.horizontal_wrapped(|ui| {
        ui.label(egui::RichText::new(group.title).strong());
        for s in &group.series {
            legend_entry_ui(ui, s, hidden);
        }
    });
}

/// A sample of the series' line and its name, as one widget (so the two wrap together);
/// its accessible label is the dictionary name.
fn legend_entry_ui(ui: &mut egui::Ui, s: &PlotSeries, hidden: &mut HashSet<TokenId>) {
    const SWATCH: f32 = 14.0;
    let off = hidden.contains(&s.id);
    let entry = s.id.entry();
    let color = if off {
        ui.visuals().weak_text_color()
    } else {
        s.color
    };
    let text = egui::RichText::new(entry.name).small().color(color);
    let text = if off { text.strikethrough() } else { text };
    let galley = egui::WidgetText::from(text).into_galley(
        ui,
        Some(egui::TextWrapMode::Extend),
        f32::INFINITY,
        egui::TextStyle::Small,
    );
    let size = egui::vec2(SWATCH + 3.0 + galley.size().x, galley.size().y.max(10.0));
    let (rect, response) = ui.allocate_exact_size(size, egui::Sense::click());
    response
        .widget_info(|| egui::WidgetInfo::labeled(egui::Role::Button, ui.is_enabled(), entry.name));
    let y = rect.center().y;
    let x0 = rect.left();
    if s.dashed {
        for k in 0..3 {
            let x = x0 + k as f32 * 5.0;
            ui.painter()
                .line_segment([egui::pos2(x, y), egui::pos2(x + 3.0, y)], (2.0, color));
        }
    } else {
        ui.painter().line_segment(
            [egui::pos2(x0, y), egui::pos2(x0 + SWATCH, y)],
            (2.0, color),
        );
    }
    let text_pos = egui::pos2(x0 + SWATCH + 3.0, rect.center().y - galley.size().y / 2.0);
    ui.painter().galley(text_pos, galley, color);
    let response = response.on_hover_text(format!(
        "{} ({}) — click to {}",
        entry.quantity,
        entry.unit.symbol(),
        if off { "show" } else { "hide" }
    ));
    if response.clicked() && !hidden.remove(&s.id) {
        hidden.insert(s.id);
    }
}

/// One plot filling the rest of its cell; returns the bounds it was drawn with.
pub fn plot_group_ui(
    ui: &mut egui::Ui,
    store: &TelemetryStore,
    group: &PlotGroup,
    view: &mut PlotView,
    now: f64,
) -> egui_plot::PlotBounds {
    legend_ui(ui, group, &mut view.hidden_series);
    let (t0, t1) = time_range(view, now);
    let columns = ui.available_width().max(10.0) as usize;
    let follow = view.paused_at.is_none();
    let plot = Plot::new(group.title)
        .height(ui.available_height().max(60.0))
        .allow_zoom(!follow)
        .allow_drag(!follow)
        .allow_scroll(!follow)
        .link_axis(egui::Id::unique("hexa-plots-time-axis"), [true, false])
        .x_grid_spacer(|input| plot_scale::marks(&input, X_LABEL_PX))
        .y_grid_spacer(|input| plot_scale::marks(&input, Y_LABEL_PX))
        .x_axis_formatter(|mark, _| plot_scale::tick_label(mark))
        .y_axis_formatter(|mark, _| plot_scale::tick_label(mark))
        // Room for "-1500" or "24.36", so the plots of a column line up.
        .y_axis_min_width(36.0)
        // The x range is ours (the window, or where the operator panned and zoomed to);
        // auto-bounds would move it with the data and force every column to be redone.
        .default_x_bounds(t0, t1)
        .auto_bounds([false, true]);
    let cache = &mut view.cache;
    let hidden = &view.hidden_series;
    // On a CPU rasterizer (`renderer::draw_on_cpu`) the series are painted into an
    // image on the CPU: one rectangle for llvmpipe to shade, whatever the noise in the
    // data, where a line is a thin triangle pair per sample column (`trace.rs`). The
    // groups list solid series before dashed ones, so references stay on top either way.
    let raster_texture = crate::renderer::draws_on_cpu(ui.ctx())
        .then(|| plot_texture(ui.ctx(), egui::Id::unique(("plot-series", group.title))));
    let shown = plot.show(ui, |p| {
        let (v0, v1) = if follow {
            (t0, t1)
        } else {
            (p.plot_bounds().min()[0], p.plot_bounds().max()[0])
        };
        let mut values = Vec::new();
        let column_s = (v1 - v0) / columns as f64;
        let mut raster = raster_texture.map(|t| RasterTraces::new(t, column_s));
        let unknown = if shows_position(group) {
            unknown_spans(store, v0, v1)
        } else {
            Vec::new()
        };
        for s in group.series.iter().filter(|s| !hidden.contains(&s.id)) {
            let cache = cache.entry((group.title, s.id)).or_default();
            let cols = store.series(s.id).decimate_cached(cache, v0, v1, columns);
            values.extend(cols.iter().flat_map(|c| [c.min, c.max].map(f64::from)));
            let greyed = s.id.entry().group == Group::Position;
            let name = s.id.entry().name;
            for (run, known) in validity_runs(cols, |c| c.t, &unknown, greyed) {
                let color = if known { s.color } else { UNKNOWN_COLOR };
                if let Some(raster) = raster.as_mut() {
                    p.add(HoverPoints::new(name, &run, color));
                    raster.push(run, color, s.dashed);
                    continue;
                }
                let line = Line::new(name, PlotPoints::new(column_points(&run))).color(color);
                p.line(if s.dashed {
                    line.style(LineStyle::dashed_loose())
                } else {
                    line
                });
            }
        }
        if let Some(raster) = raster {
            p.add(raster);
        }
        // The data's range, ours, not egui_plot's auto-bounds: those collapse onto a
        // flat signal and leave a single tick ("0") or none.
        let (lo, hi) = plot_scale::y_range(values, group.min_span);
        if follow {
            p.set_plot_bounds_x(t0..=t1);
            p.set_plot_bounds_y(lo..=hi);
        }
        // The unknown spans are drawn over the data's range, never over the plot's
        // bounds: paused (a replay), egui_plot fits its bounds to every item, so a
        // span as tall as the bounds made them grow by a margin each frame (the
        // Position axis of a 19-minute replay ended at ±250 m). Each span is at least
        // three pixel columns wide, so a short loss of vision shows in a long view.
        for (a, b) in unknown
            .iter()
            .map(|&(a, b)| (a, b.max(a + MIN_SPAN_COLUMNS * column_s)))
        {
            let corners = vec![[a, lo], [b, lo], [b, hi], [a, hi]];
            p.polygon(
                Polygon::new(UNKNOWN_LABEL, PlotPoints::new(corners))
                    .fill_color(UNKNOWN_FILL)
                    .stroke(egui::Stroke::NONE),
            );
            // Labelled where the label fits in the span, so a long view of many short
            // losses is not written over.
            if (b - a) / column_s < UNKNOWN_LABEL_PX {
                continue;
            }
            p.text(
                Text::new(
                    UNKNOWN_LABEL,
                    PlotPoint::new(a, hi),
                    egui::RichText::new(UNKNOWN_LABEL)
                        .small()
                        .color(UNKNOWN_COLOR),
                )
                .anchor(egui::Align2::LEFT_TOP),
            );
        }
        for c in store
            .commands()
            .iter()
            .filter(|c| c.t >= v0 && c.t <= v1 && c.id != TokenId::Heartbeat)
        {
            p.vline(VLine::new(format!("sent {}", c.id.entry().name), c.t).color(COMMAND_COLOR));
        }
        for c in store
            .gesture_commands()
            .iter()
            .filter(|c| c.t >= v0 && c.t <= v1)
        {
            let (name, color) = if c.refused {
                (
                    format!("gesture {} (refused)", c.id.entry().name),
                    GESTURE_REFUSED_COLOR,
                )
            } else {
                (format!("gesture {}", c.id.entry().name), GESTURE_COLOR)
            };
            p.vline(VLine::new(name, c.t).color(color));
        }
    });
    // The plot is a control (pan, zoom, hover): name it for a screen reader.
    shown.response.widget_info(|| {
        egui::WidgetInfo::labeled(egui::Role::Figure, true, format!("{} plot", group.title))
    });
    *shown.transform.bounds()
}

/// The group plots the relative position, whose validity the vehicle reports.
fn shows_position(group: &PlotGroup) -> bool {
    group
        .series
        .iter()
        .any(|s| s.id.entry().group == Group::Position)
}

/// `items` (in time order; `time` gives each one's) cut into runs that are all measured
/// or all unknown (`greyed` series only; others are one measured run). Neighbouring
/// runs share their boundary item so the line stays continuous.
pub fn validity_runs<P: Copy>(
    items: Vec<P>,
    time: impl Fn(&P) -> f64,
    unknown: &[(f64, f64)],
    greyed: bool,
) -> Vec<(Vec<P>, bool)> {
    if items.is_empty() {
        return Vec::new();
    }
    if !greyed || unknown.is_empty() {
        return vec![(items, true)];
    }
    let mut runs: Vec<(Vec<P>, bool)> = Vec::new();
    for p in items {
        let known = !in_spans(unknown, time(&p));
        match runs.last_mut() {
            Some((run, k)) if *k == known => run.push(p),
            Some((run, _)) => {
                let joint = run.last().copied();
                runs.push((joint.into_iter().chain([p]).collect(), known));
            }
            None => runs.push((vec![p], known)),
        }
    }
    runs
}
