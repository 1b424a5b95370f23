//! The arithmetic behind readable plots, kept apart from drawing so that it can be
//! tested: tick steps of 1, 2, 2.5 or 5 × 10ⁿ far enough apart to carry a label, their
//! labels' decimals, a y range that never collapses onto a constant signal, and a grid
//! of plots that fits the space it is given.

use egui_plot::{GridInput, GridMark};

/// Labelled y ticks are at least this far apart, px (egui_plot fades a label in
/// between 20 and 30 px and hides it below).
pub const Y_LABEL_PX: f64 = 30.0;
/// Labelled x ticks are at least this far apart, px (times are wider than values).
pub const X_LABEL_PX: f64 = 84.0;
/// egui_plot's `base_step_size` is the value spanned by this many pixels.
const BASE_PX: f64 = 8.0;

/// The smallest step of 1, 2, 2.5 or 5 × 10ⁿ that is ≥ `at_least` (> 0 and finite).
/// Neighbouring steps differ at most two-fold, so labels are never much sparser than
/// asked for.
pub fn nice_step(at_least: f64) -> f64 {
    let decade = 10f64.powf(at_least.log10().floor());
    [1.0, 2.0, 2.5, 5.0, 10.0]
        .into_iter()
        .map(|m| m * decade)
        .find(|s| *s >= at_least * (1.0 - 1e-9))
        .unwrap_or(10.0 * decade)
}

/// Grid marks for egui_plot: labelled ticks at a nice step at least `label_px` apart,
/// and unlabelled lines between them (too close for egui_plot to label).
pub fn marks(input: &GridInput, label_px: f64) -> Vec<GridMark> {
    let (lo, hi) = input.bounds;
    let per_px = input.base_step_size / BASE_PX;
    if !(per_px > 0.0 && per_px.is_finite() && lo.is_finite() && hi.is_finite() && hi > lo) {
        return Vec::new();
    }
    let major = nice_step(per_px * label_px);
    // A mantissa of 2 splits in four (0.5 steps); 1, 2.5 and 5 in five. Either way the
    // lines between labels are under 20 px apart, where egui_plot labels nothing.
    let mantissa = major / 10f64.powf(major.log10().floor());
    let minor = if (mantissa - 2.0).abs() < 1e-6 {
        major / 4.0
    } else {
        major / 5.0
    };
    let first = (lo / minor).ceil() as i64;
    let last = (hi / minor).floor() as i64;
    // A window of a million lines cannot be drawn anyway; never loop over one.
    if last - first > 10_000 {
        return Vec::new();
    }
    (first..=last)
        .map(|k| {
            let value = k as f64 * minor;
            let on_major = ((value / major).round() * major - value).abs() < minor * 1e-6;
            GridMark {
                value: if on_major {
                    (value / major).round() * major
                } else {
                    value
                },
                step_size: if on_major { major } else { minor },
            }
        })
        .collect()
}

/// Decimals for a tick label at `step` spacing: the fewest that write every multiple
/// of the step exactly (0.25 needs two, 2.5 one, 50 none).
pub fn decimals(step: f64) -> usize {
    if !(step > 0.0 && step.is_finite()) {
        return 0;
    }
    (0..9)
        .find(|&d| {
            let scaled = step * 10f64.powi(d);
            (scaled - scaled.round()).abs() < 1e-6 * scaled.max(1.0)
        })
        .map_or(9, |d| d as usize)
}

/// A tick label: the mark's value with the decimals its step needs ("-0" is "0").
pub fn tick_label(mark: GridMark) -> String {
    let d = decimals(mark.step_size);
    let text = format!("{:.*}", d, mark.value);
    if text
        .trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        text.trim_start_matches('-').to_owned()
    } else {
        text
    }
}

/// The y range that shows `values` with a margin, at least `min_span` tall (centred
/// on the data), so a flat signal still gets ticks around its value.
pub fn y_range(values: impl IntoIterator<Item = f64>, min_span: f64) -> (f64, f64) {
    let (lo, hi) = values
        .into_iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    let min_span = if min_span > 0.0 { min_span } else { 1.0 };
    if lo > hi {
        return (-min_span / 2.0, min_span / 2.0);
    }
    let margin = 0.06 * (hi - lo);
    let (lo, hi) = (lo - margin, hi + margin);
    if hi - lo >= min_span {
        (lo, hi)
    } else {
        let mid = 0.5 * (lo + hi);
        (mid - min_span / 2.0, mid + min_span / 2.0)
    }
}

/// Cells narrower than this get fewer columns, px.
pub const MIN_CELL_WIDTH: f32 = 300.0;
/// Cells are never lower than this (below it the tab scrolls), px.
pub const MIN_CELL_HEIGHT: f32 = 110.0;

/// Where `n` plots go: columns, rows and the size of each cell.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridLayout {
    pub columns: usize,
    pub rows: usize,
    pub cell: egui::Vec2,
}

/// Lay out `n` plots in `space` with `gap` between cells: the time axis is the long
/// one, so few plots get the full width; many go in up to three columns.
pub fn grid_layout(n: usize, space: egui::Vec2, gap: f32) -> GridLayout {
    let mut columns: usize = match n {
        0..=3 => 1,
        4..=6 => 2,
        _ => 3,
    };
    let width = |c: usize| (space.x - gap * (c as f32 - 1.0)) / c as f32;
    while columns > 1 && width(columns) < MIN_CELL_WIDTH {
        columns -= 1;
    }
    let rows = n.max(1).div_ceil(columns);
    let height = (space.y - gap * (rows as f32 - 1.0)) / rows as f32;
    GridLayout {
        columns,
        rows,
        cell: egui::vec2(width(columns).max(1.0), height.max(MIN_CELL_HEIGHT)),
    }
}
