//! Plots an operator can read: labelled y ticks whatever the range (even a flat
//! signal), a layout that fits every group at the default window size, legends outside
//! the plots; and the tab drawn with egui_kittest.

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use egui_plot::{GridInput, GridMark};
use hexa_gcs::store::TelemetryStore;
use hexa_gcs::ui::plot_scale::{
    self, GridLayout, MIN_CELL_HEIGHT, MIN_CELL_WIDTH, Y_LABEL_PX, grid_layout, y_range,
};
use hexa_gcs::ui::plots::{PlotView, groups, plot_group_ui, plots_tab_ui};
use hexa_protocol::TokenId;
use proptest::prelude::*;

/// The marks egui_plot would get for `[lo, hi]` drawn `px` tall, and the labelled ones.
fn y_marks(lo: f64, hi: f64, px: f64) -> (Vec<GridMark>, Vec<GridMark>) {
    let input = GridInput {
        bounds: (lo, hi),
        // egui_plot: the value spanned by 8 px.
        base_step_size: (hi - lo) / px * 8.0,
    };
    let all = plot_scale::marks(&input, Y_LABEL_PX);
    let top = all.iter().map(|m| m.step_size).fold(0.0, f64::max);
    let labelled = all.iter().copied().filter(|m| m.step_size == top).collect();
    (all, labelled)
}

proptest! {
    #[test]
    fn every_range_gets_at_least_two_distinct_tick_labels(
        lo in -20_000.0f64..20_000.0,
        span in 1e-3f64..1e5,
        px in 120.0f64..700.0,
    ) {
        let hi = lo + span;
        let (all, labelled) = y_marks(lo, hi, px);
        let px_per_value = px / span;
        prop_assert!(labelled.len() >= 2, "{} labels in {px} px", labelled.len());
        let step_px = labelled[0].step_size * px_per_value;
        // Far enough apart for egui_plot to paint them at full strength, never much
        // sparser than that.
        prop_assert!((Y_LABEL_PX - 1e-6..2.0 * Y_LABEL_PX + 1e-6).contains(&step_px), "{step_px}");
        for m in &all {
            prop_assert!(m.value >= lo - 1e-9 * span && m.value <= hi + 1e-9 * span);
            // Unlabelled lines are closer than egui_plot's 20 px label threshold.
            if m.step_size != labelled[0].step_size {
                prop_assert!(m.step_size * px_per_value < 20.0);
            }
        }
        let texts: Vec<String> = labelled.iter().map(|m| plot_scale::tick_label(*m)).collect();
        for w in texts.windows(2) {
            prop_assert_ne!(&w[0], &w[1], "neighbouring labels differ: {:?}", texts);
        }
        // A label says its value to within half a step.
        for (m, t) in labelled.iter().zip(&texts) {
            let v: f64 = t.parse().map_err(|e| TestCaseError::fail(format!("{t}: {e}")))?;
            prop_assert!((v - m.value).abs() <= 0.5 * m.step_size, "{t} for {}", m.value);
        }
    }

    #[test]
    fn the_y_range_holds_the_data_and_never_collapses(
        values in prop::collection::vec(-5_000.0f64..5_000.0, 0..50),
        flat in prop::option::of(-100.0f64..100.0),
        min_span in 1e-3f64..1_000.0,
    ) {
        let values: Vec<f64> = match flat {
            Some(v) => vec![v; values.len().max(1)],
            None => values,
        };
        let (lo, hi) = y_range(values.iter().copied(), min_span);
        prop_assert!(hi - lo >= min_span * (1.0 - 1e-9), "{lo}..{hi}");
        for v in &values {
            prop_assert!(lo <= *v && *v <= hi, "{v} outside {lo}..{hi}");
        }
    }
}

#[test]
fn a_flat_zero_signal_still_gets_labelled_ticks() {
    // The bug this replaces: a plot of zeros showed one tick, "0".
    let (lo, hi) = y_range([0.0; 100], 0.2);
    let (_, labelled) = y_marks(lo, hi, 130.0);
    let texts: Vec<String> = labelled
        .iter()
        .map(|m| plot_scale::tick_label(*m))
        .collect();
    assert!(texts.len() >= 3, "{texts:?}");
    let zero = texts
        .iter()
        .find(|t| t.parse::<f64>().is_ok_and(|v| v == 0.0));
    assert!(zero.is_some_and(|z| !z.starts_with('-')), "{texts:?}");
}

#[test]
fn every_group_fits_the_tab_at_the_default_window_size() {
    // The tab's space at 1400×900 with the views panel and the console open: about
    // 1080 × 520 (measured in the window below).
    let space = egui::vec2(1080.0, 520.0);
    let n = groups().len();
    assert_eq!(
        n, 9,
        "the battery pack, the cells and the ultrasonic included"
    );
    for shown in 1..=n {
        let GridLayout {
            columns,
            rows,
            cell,
        } = grid_layout(shown, space, 10.0);
        assert!(columns * rows >= shown);
        assert!(
            rows as f32 * cell.y + (rows as f32 - 1.0) * 10.0 <= space.y + 0.5,
            "{shown} plots: {rows} rows of {} px do not fit",
            cell.y
        );
        assert!(
            columns as f32 * cell.x + (columns as f32 - 1.0) * 10.0 <= space.x + 0.5,
            "{shown} plots: too wide"
        );
        assert!(cell.y >= MIN_CELL_HEIGHT && (columns == 1 || cell.x >= MIN_CELL_WIDTH));
    }
    // A narrow window gets fewer columns, not cramped plots.
    assert_eq!(grid_layout(9, egui::vec2(640.0, 900.0), 10.0).columns, 2);
}

fn store_with_a_minute_of_flight() -> (TelemetryStore, f64) {
    store_with_a_minute_of(|k| ((f64::from(k) * 0.3).sin() * 300.0) as i32)
}

/// A minute of flight whose attitude, rates, accelerations and position follow
/// `wobble(k)` (wire units of est_roll) at sample `k` of 1200.
fn store_with_a_minute_of(wobble: impl Fn(i32) -> i32) -> (TelemetryStore, f64) {
    let mut store = TelemetryStore::default();
    let now = 100.0;
    for k in 0..1200 {
        let t = now - 60.0 + f64::from(k) * 0.05;
        let wobble = wobble(k);
        store.record(t, TokenId::EstRoll, wobble);
        store.record(t, TokenId::RefRoll, 0);
        store.record(t, TokenId::GyroX, wobble * 2);
        store.record(t, TokenId::AccelZ, -1000 + wobble / 30);
        store.record(t, TokenId::FieldX, 200);
        store.record(t, TokenId::PosX, -1500 + wobble);
        store.record(t, TokenId::SetX, -1500);
        store.record(t, TokenId::Collective, 1500 + wobble / 10);
        store.record(t, TokenId::Motor1, 1500 + wobble / 5);
        store.record(t, TokenId::PackVoltage, 24_360 - k / 10);
        store.record(t, TokenId::Cell1, 4_060 - k / 60);
        // On the ground the ultrasonic reads a constant: still gets ticks.
        store.record(t, TokenId::Ultrasonic, 0);
    }
    store.record_command(now - 20.0, TokenId::TakeOff, 1);
    (store, now)
}

#[test]
fn the_plots_tab_shows_every_group_with_its_legend_above_the_plot() {
    let (store, now) = store_with_a_minute_of_flight();
    let gs = groups();
    let state = (store, PlotView::default());
    let mut h = Harness::builder()
        .with_size(egui::vec2(1080.0, 560.0))
        .build_ui_state(
            move |ui, (store, view): &mut (TelemetryStore, PlotView)| {
                plots_tab_ui(ui, store, &gs, view, now)
            },
            state,
        );
    h.run();
    // Every group's title and legend is on screen, the battery and ultrasonic too.
    for name in [
        "est_roll", "gyro_x", "accel_z", "field_x", "pos_x", "motor_1",
    ] {
        let r = h.get_by_label(name).rect();
        assert!(r.max.y <= 560.0, "{name} at {r:?}");
    }
    for name in ["pack_voltage", "cell_1", "ultrasonic"] {
        let r = h.get_by_label(name).rect();
        assert!(r.max.y <= 560.0, "{name} at {r:?}: off screen");
    }
    // And every plot itself, whole, inside the tab: nothing needs a scroll.
    for g in groups() {
        let r = h.get_by_label(&format!("{} plot", g.title)).rect();
        assert!(
            r.min.x >= 0.0 && r.max.x <= 1080.5 && r.min.y >= 0.0 && r.max.y <= 560.5,
            "{}: {r:?}",
            g.title
        );
        assert!(r.height() >= 80.0, "{}: {r:?} too low to read", g.title);
    }
    h.snapshot("plots_tab");
    // Switching a group off in the chooser takes it off the tab.
    h.get_by_label("Field").click();
    h.run();
    assert!(h.query_by_label("field_x").is_none());
    h.get_by_label("All").click();
    h.run();
    assert!(h.query_by_label("field_x").is_some());
    // A legend entry hides its series (and shows it again).
    h.get_by_label("est_roll").click();
    h.run();
    assert!(h.state().1.hidden_series.contains(&TokenId::EstRoll));
    h.get_by_label("est_roll").click();
    h.run();
    assert!(h.state().1.hidden_series.is_empty());
}

/// A 19-minute flight as a replay opens it: the whole flight in view, paused at its
/// end. The vehicle travels 1.63 m north of the target and back; vision is lost for the
/// first and last 20 s on the ground and for 0.4 s mid-flight.
fn store_with_a_long_flight() -> (TelemetryStore, f64) {
    let mut store = TelemetryStore::default();
    let end = 19.0 * 60.0;
    for k in 0..=(end as i32 * 10) {
        let t = f64::from(k) * 0.1;
        let travel = (t / end * std::f64::consts::PI).sin();
        store.record(t, TokenId::PosX, (-1630.0 * travel) as i32);
        store.record(t, TokenId::PosY, 40);
        store.record(t, TokenId::PosZ, (-1000.0 * travel.min(0.5) * 2.0) as i32);
        store.record(t, TokenId::SetX, -1500);
        let lost = t < 20.0 || t > end - 20.0 || (600.0..600.4).contains(&t);
        store.record(t, TokenId::PosValid, i32::from(!lost));
    }
    (store, end)
}

#[test]
fn a_long_replay_keeps_the_position_axis_on_the_flight() {
    let (store, end) = store_with_a_long_flight();
    let group = groups()
        .into_iter()
        .find(|g| g.short == "Position")
        .expect("a Position group");
    let view = PlotView {
        window_s: end,
        paused_at: Some(end),
        ..PlotView::default()
    };
    let mut h = Harness::builder()
        .with_size(egui::vec2(900.0, 320.0))
        .build_ui_state(
            move |ui,
                  (store, view, bounds): &mut (
                TelemetryStore,
                PlotView,
                Option<egui_plot::PlotBounds>,
            )| {
                *bounds = Some(plot_group_ui(ui, store, &group, view, end));
            },
            (store, view, None),
        );
    // A replay stays open for many frames: whatever the plot's bounds do, they do it
    // frame after frame (they once grew by a margin each frame, to ±250 m).
    for _ in 0..120 {
        h.step();
    }
    let bounds = h.state().2.expect("drawn");
    let (lo, hi) = (bounds.min()[1], bounds.max()[1]);
    assert!(
        lo <= -1.63 && hi >= 0.04,
        "the flight's -1.63…0.04 m is in view: {lo}…{hi}"
    );
    assert!(
        hi - lo < 2.0 * 1.67,
        "the flight fills the plot, not a sliver of it: {lo}…{hi} m"
    );
    h.snapshot("plots_long_replay");
}

/// Where a colour is drawn inside `rect` (points; the harness draws one pixel a point):
/// how many pixels are within a small distance of it, their mean row, and per column
/// of the rect the mean row of its pixels of that colour (`None`: none there).
fn colour_in(
    h: &mut Harness<'_, (TelemetryStore, PlotView)>,
    rect: egui::Rect,
    colour: [u8; 3],
) -> (usize, f64, Vec<Option<f64>>) {
    let image = h.render().expect("a wgpu adapter (software is enough)");
    let (mut n, mut rows) = (0usize, 0.0);
    let columns = rect.min.x.ceil() as u32..(rect.max.x as u32).min(image.width());
    let mut by_column = vec![(0usize, 0.0); columns.len()];
    for y in rect.min.y.ceil() as u32..(rect.max.y as u32).min(image.height()) {
        for (x, column) in columns.clone().zip(by_column.iter_mut()) {
            let p = image.get_pixel(x, y).0;
            let d: i32 = (0..3)
                .map(|c| (i32::from(p[c]) - i32::from(colour[c])).abs())
                .sum();
            if d < 60 {
                n += 1;
                rows += f64::from(y);
                column.0 += 1;
                column.1 += f64::from(y);
            }
        }
    }
    let by_column = by_column
        .into_iter()
        .map(|(k, sum)| (k > 0).then(|| sum / k as f64))
        .collect();
    (n, if n > 0 { rows / n as f64 } else { f64::NAN }, by_column)
}

/// Column by column, how far the painted trace's row is from the line's, rows: the
/// median over the columns both have, and how many columns that is. The trace's mean
/// row alone would pass one drawn upside down when the trace is symmetric about its
/// mean; column by column a flipped or mirrored trace is off by the trace's height.
fn column_distance(line: &[Option<f64>], painted: &[Option<f64>]) -> (f64, usize) {
    let mut d: Vec<f64> = line
        .iter()
        .zip(painted)
        .filter_map(|(a, b)| Some((a.as_ref()? - b.as_ref()?).abs()))
        .collect();
    d.sort_by(f64::total_cmp);
    (
        d.get(d.len() / 2).copied().unwrap_or(f64::INFINITY),
        d.len(),
    )
}

#[test]
fn on_a_cpu_rasterizer_the_series_are_painted_where_the_lines_were() {
    let build = |on_cpu: bool, wobble: fn(i32) -> i32| {
        let (store, now) = store_with_a_minute_of(wobble);
        let gs = groups();
        let mut h = Harness::builder()
            .with_size(egui::vec2(1080.0, 560.0))
            .build_ui_state(
                move |ui, (store, view): &mut (TelemetryStore, PlotView)| {
                    plots_tab_ui(ui, store, &gs, view, now)
                },
                (store, PlotView::default()),
            );
        if on_cpu {
            hexa_gcs::renderer::draw_on_cpu(&h.ctx);
        }
        h.run();
        h
    };
    let fast = |k: i32| ((f64::from(k) * 0.3).sin() * 300.0) as i32;
    let mut lines = build(false, fast);
    let mut painted = build(true, fast);
    // The est_roll / gyro_x / pos_x red, the accel_z blue, each in its own plot.
    for (plot, colour) in [
        ("Attitude vs reference (°) plot", [235, 90, 80]),
        ("Angular rates (°/s) plot", [235, 90, 80]),
        ("Accelerations (g) plot", [80, 150, 245]),
        ("Position vs setpoint (m) plot", [235, 90, 80]),
    ] {
        let rect = lines.get_by_label(plot).rect();
        assert_eq!(
            rect,
            painted.get_by_label(plot).rect(),
            "{plot}: same layout"
        );
        let (n_line, y_line, _) = colour_in(&mut lines, rect, colour);
        let (n_paint, y_paint, _) = colour_in(&mut painted, rect, colour);
        assert!(n_line > 50, "{plot}: the line is drawn ({n_line} px)");
        assert!(
            (0.5..=2.0).contains(&(n_paint as f64 / n_line as f64)),
            "{plot}: {n_paint} px painted against {n_line} px of line"
        );
        assert!(
            (y_paint - y_line).abs() < 3.0,
            "{plot}: painted around row {y_paint:.1}, the line around {y_line:.1}"
        );
    }
    painted.snapshot("plots_tab_on_cpu");
    // The fast wobble is a band symmetric about its mean: drawn upside down it would
    // pass the rows above. A climb from −3° to +3° with a slow swing on it is not:
    // column by column the painted trace is where the line is, over at least half the
    // line's columns, in the median column within a tenth of what a trace turned upside
    // down or back to front would be off by (half the line's height on average).
    let climb = |k: i32| {
        let u = f64::from(k) / 1200.0;
        (600.0 * u - 300.0 + 80.0 * (std::f64::consts::TAU * 3.0 * u).sin()) as i32
    };
    let mut lines = build(false, climb);
    let mut painted = build(true, climb);
    for (plot, colour) in [
        ("Attitude vs reference (°) plot", [235, 90, 80]),
        ("Angular rates (°/s) plot", [235, 90, 80]),
        ("Position vs setpoint (m) plot", [235, 90, 80]),
    ] {
        let rect = lines.get_by_label(plot).rect();
        let (_, _, line_columns) = colour_in(&mut lines, rect, colour);
        let (_, _, painted_columns) = colour_in(&mut painted, rect, colour);
        let (median, columns) = column_distance(&line_columns, &painted_columns);
        let drawn = line_columns.iter().flatten().count();
        let rows: Vec<f64> = line_columns.iter().flatten().copied().collect();
        let height = rows.iter().copied().fold(f64::MIN, f64::max)
            - rows.iter().copied().fold(f64::MAX, f64::min);
        let bound = 0.1 * height / 2.0;
        println!(
            "{plot}: {columns} of {drawn} columns compared, median {median:.2} rows apart \
             (bound {bound:.1}: the line {height:.0} rows high)"
        );
        assert!(
            median < bound && 2 * columns >= drawn,
            "{plot}: {columns} of {drawn} columns, median {median:.1} rows apart"
        );
    }
}
