//! The series of a plot painted into one image on the CPU, for a CPU rasterizer.
//!
//! Why: the plots decimate every series to a min and a max per pixel column. Drawn as
//! a line that is a zig-zag of thin triangles, and Mesa's llvmpipe (no GPU) shades
//! every 4×4 pixel block a triangle touches, once per triangle, so a noisy series costs
//! more than a quiet one. Painted straight into an image, the series cost the CPU a few
//! hundred thousand pixel writes and llvmpipe one textured rectangle per plot, whatever
//! they show. Measured on the Plots tab (docs/PERFORMANCE.md): alone it changed little
//! (the panels' background fills were most of the frame); with the fills gone it keeps
//! the frame at 28–41 ms where lines took 34–49 ms and rising as the plots filled with
//! flight, and the main thread at 0.14 cores where lines took 0.23. Drawing the lines
//! as a band of two triangles a column instead of four changed nothing. It is used
//! only on a CPU rasterizer (`renderer::draw_on_cpu`): the image has no anti-aliased
//! edge, so a GPU keeps the feathered line.
//!
//! Neighbouring columns' spans are joined (a rising edge is one continuous stroke, not
//! two bars) and every span is at least a line's width tall (a flat run still shows).
//! Where columns are missing (a gap in telemetry) a line segment crosses the gap, as
//! the line did.

use std::ops::RangeInclusive;

use egui::{Color32, ColorImage, Pos2, Rect, Shape, Stroke, TextureId, TextureOptions, Ui};
use egui_plot::{PlotBounds, PlotGeometry, PlotItem, PlotItemBase, PlotPoint, PlotTransform};

use crate::store::Column;

/// The line's width, points: egui_plot's default for a `Line`, so both paths look alike.
pub const WIDTH: f32 = 1.5;
/// Columns further apart than this many columns' widths are a gap (no telemetry).
const GAP_COLUMNS: f32 = 2.5;

/// One column in the image: its x and the span of its samples, `top ≤ bottom`, in
/// physical pixels from the frame's top left (y grows downwards).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScreenColumn {
    pub x: f32,
    pub top: f32,
    pub bottom: f32,
}

/// Join neighbouring spans and give each the least height `width`, in place. Every
/// span still holds the samples it held; each overlaps the next one; none is thinner
/// than `width`. The columns are one run (no gap between them).
pub fn join_spans(cols: &mut [ScreenColumn], width: f32) {
    // Each side of a jump meets the other half way, from the spans as sampled (so a
    // column's own extension does not move its neighbour's).
    let sampled: Vec<(f32, f32)> = cols.iter().map(|c| (c.top, c.bottom)).collect();
    for (i, pair) in sampled.windows(2).enumerate() {
        let [(a_top, a_bottom), (b_top, b_bottom)] = [pair[0], pair[1]];
        if a_bottom < b_top {
            let mid = 0.5 * (a_bottom + b_top);
            cols[i].bottom = cols[i].bottom.max(mid);
            cols[i + 1].top = cols[i + 1].top.min(mid);
        } else if b_bottom < a_top {
            let mid = 0.5 * (b_bottom + a_top);
            cols[i].top = cols[i].top.min(mid);
            cols[i + 1].bottom = cols[i + 1].bottom.max(mid);
        }
    }
    for c in cols.iter_mut() {
        if c.bottom - c.top < width {
            let centre = 0.5 * (c.top + c.bottom);
            c.top = centre - 0.5 * width;
            c.bottom = centre + 0.5 * width;
        }
    }
}

/// Dashes along x, in physical pixels from the frame's left edge: `on` long, then `off`.
/// egui_plot's `LineStyle::dashed_loose` measures its dashes along the path (10 px on,
/// 0.618 of that off); along x they look the same on the level lines references and
/// setpoints mostly are.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Dash {
    pub on: f32,
    pub off: f32,
}

impl Dash {
    /// egui_plot's loose dash at `pixels_per_point`.
    pub fn loose(pixels_per_point: f32) -> Dash {
        Dash {
            on: 10.0 * pixels_per_point,
            off: 10.0 * (std::f32::consts::GOLDEN_RATIO - 1.0) * pixels_per_point,
        }
    }

    pub fn on(self, x: f32) -> bool {
        let period = self.on + self.off;
        period <= 0.0 || x.rem_euclid(period) < self.on
    }
}

/// An RGBA image of `size` physical pixels, transparent where nothing is painted.
#[derive(Debug, Clone)]
pub struct Canvas {
    pub size: [usize; 2],
    pub pixels: Vec<Color32>,
}

impl Canvas {
    pub fn new(size: [usize; 2]) -> Canvas {
        Canvas {
            size,
            pixels: vec![Color32::TRANSPARENT; size[0] * size[1]],
        }
    }

    /// Paint pixel columns `x0..x1` from row `top` to `bottom` (rounded outwards, at
    /// least one row), clipped to the image.
    fn fill(&mut self, x0: f32, x1: f32, top: f32, bottom: f32, color: Color32) {
        let [w, h] = self.size;
        // Wholly outside (a zoomed or panned plot): nothing, not a line along the edge.
        if bottom < 0.0 || top >= h as f32 || x1 < 0.0 || x0 >= w as f32 {
            return;
        }
        let clamp = |v: f32, n: usize| (v.max(0.0) as usize).min(n);
        let (xa, xb) = (clamp(x0.round(), w), clamp(x1.round(), w));
        let xb = if xb == xa && xa < w { xa + 1 } else { xb };
        let ya = clamp(top.floor(), h);
        let yb = clamp(bottom.ceil(), h).max((ya + 1).min(h));
        for y in ya..yb {
            self.pixels[y * w + xa..y * w + xb].fill(color);
        }
    }

    /// Paint one run of joined columns: each column reaches the next one's x. A
    /// `dash` paints only where [`Dash::on`] says.
    pub fn paint_run(
        &mut self,
        run: &[ScreenColumn],
        column_px: f32,
        color: Color32,
        dash: Option<Dash>,
    ) {
        for (i, c) in run.iter().enumerate() {
            if dash.is_some_and(|d| !d.on(c.x)) {
                continue;
            }
            let next_x = run.get(i + 1).map_or(c.x + column_px, |n| n.x);
            self.fill(c.x, next_x, c.top, c.bottom, color);
        }
    }
}

/// The solid series of one plot, painted as one image into the plot's frame.
pub struct RasterTraces {
    base: PlotItemBase,
    texture: TextureId,
    /// Runs of columns, their colours and whether they are dashed, in drawing order
    /// (later on top).
    runs: Vec<(Vec<Column>, Color32, bool)>,
    /// The time one column spans, s.
    column_s: f64,
}

impl RasterTraces {
    /// `texture` is the plot's own ([`plot_texture`]); `column_s` the time a pixel
    /// column of the decimation spans.
    pub fn new(texture: TextureId, column_s: f64) -> RasterTraces {
        RasterTraces {
            base: PlotItemBase::new("series".to_owned()),
            texture,
            runs: Vec::new(),
            column_s,
        }
    }

    pub fn push(&mut self, columns: Vec<Column>, color: Color32, dashed: bool) {
        self.runs.push((columns, color, dashed));
    }

    /// The image of every run for `transform` at `pixels_per_point`, and the segments
    /// that cross gaps (in points, drawn over it).
    pub fn paint(&self, transform: &PlotTransform, pixels_per_point: f32) -> (Canvas, Vec<Shape>) {
        let frame = *transform.frame();
        let ppp = pixels_per_point;
        let size = [
            (frame.width() * ppp).round().max(0.0) as usize,
            (frame.height() * ppp).round().max(0.0) as usize,
        ];
        let mut canvas = Canvas::new(size);
        let mut gaps = Vec::new();
        let column_px = ((self.column_s * transform.dpos_dvalue_x()).abs() as f32 * ppp).max(1.0);
        for (columns, color, dashed) in &self.runs {
            let dash = dashed.then(|| Dash::loose(ppp));
            let cols: Vec<ScreenColumn> = columns
                .iter()
                .filter(|c| c.t.is_finite() && c.min.is_finite() && c.max.is_finite())
                .map(|c| {
                    let a = transform.position_from_point_y(f64::from(c.max));
                    let b = transform.position_from_point_y(f64::from(c.min));
                    ScreenColumn {
                        x: (transform.position_from_point_x(c.t) - frame.left()) * ppp,
                        top: (a.min(b) - frame.top()) * ppp,
                        bottom: (a.max(b) - frame.top()) * ppp,
                    }
                })
                .collect();
            let mut previous: Option<ScreenColumn> = None;
            for run in cols.chunk_by(|a, b| b.x - a.x <= GAP_COLUMNS * column_px) {
                let mut run = run.to_vec();
                join_spans(&mut run, WIDTH * ppp);
                canvas.paint_run(&run, column_px, *color, dash);
                if let (Some(a), Some(b), false) = (previous, run.first(), dashed) {
                    // Across the gap, centre to centre, as the line did.
                    let point = |c: &ScreenColumn| {
                        Pos2::new(
                            frame.left() + c.x / ppp,
                            frame.top() + 0.5 * (c.top + c.bottom) / ppp,
                        )
                    };
                    gaps.push(Shape::line_segment(
                        [point(&a), point(b)],
                        Stroke::new(WIDTH, *color),
                    ));
                }
                previous = run.last().copied();
            }
        }
        (canvas, gaps)
    }
}

/// The texture a plot's series are painted into, kept in egui's memory under the plot's
/// id (so it lives as long as the plot is drawn, and no caller state holds it).
pub fn plot_texture(ctx: &egui::Context, id: egui::Id) -> TextureId {
    let key = id.with("raster-traces");
    if let Some(handle) = ctx.data(|d| d.get_temp::<egui::TextureHandle>(key)) {
        return handle.id();
    }
    let handle = ctx.load_texture(
        format!("plot series {id:?}"),
        ColorImage::filled([1, 1], Color32::TRANSPARENT),
        TextureOptions::NEAREST,
    );
    let texture = handle.id();
    ctx.data_mut(|d| d.insert_temp(key, handle));
    texture
}

impl PlotItem for RasterTraces {
    fn shapes(&self, ui: &Ui, transform: &PlotTransform, shapes: &mut Vec<Shape>) {
        let ppp = ui.ctx().pixels_per_point();
        let (canvas, gaps) = self.paint(transform, ppp);
        if canvas.size[0] == 0 || canvas.size[1] == 0 {
            return;
        }
        let frame = *transform.frame();
        let rect = Rect::from_min_size(
            frame.min,
            egui::vec2(canvas.size[0] as f32, canvas.size[1] as f32) / ppp,
        );
        let image = ColorImage::new(canvas.size, canvas.pixels);
        ui.ctx().tex_manager().write().set(
            self.texture,
            egui::epaint::ImageDelta::full(image, TextureOptions::NEAREST),
        );
        shapes.push(Shape::image(
            self.texture,
            rect,
            Rect::from_min_max(Pos2::ZERO, Pos2::new(1.0, 1.0)),
            Color32::WHITE,
        ));
        shapes.extend(gaps);
    }

    fn initialize(&mut self, _x_range: RangeInclusive<f64>) {}

    fn color(&self) -> Color32 {
        Color32::TRANSPARENT
    }

    fn allow_hover(&self) -> bool {
        false
    }

    fn geometry(&self) -> PlotGeometry<'_> {
        PlotGeometry::None
    }

    /// Nothing: the series' [`HoverPoints`] give egui_plot their bounds. The image
    /// fills the frame, and bounds that grew with it would grow every frame.
    fn bounds(&self) -> PlotBounds {
        PlotBounds::NOTHING
    }

    fn base(&self) -> &PlotItemBase {
        &self.base
    }

    fn base_mut(&mut self) -> &mut PlotItemBase {
        &mut self.base
    }
}

/// A series' min and max points, drawn by [`RasterTraces`]: what egui_plot hovers (the
/// name and value under the pointer) and fits its bounds to, as it did the line.
pub struct HoverPoints {
    base: PlotItemBase,
    points: Vec<PlotPoint>,
    color: Color32,
}

impl HoverPoints {
    pub fn new(name: impl Into<String>, columns: &[Column], color: Color32) -> HoverPoints {
        let points = columns
            .iter()
            .flat_map(|c| {
                [c.min, c.max]
                    .into_iter()
                    .map(|v| PlotPoint::new(c.t, f64::from(v)))
            })
            .collect();
        HoverPoints {
            base: PlotItemBase::new(name.into()),
            points,
            color,
        }
    }
}

impl PlotItem for HoverPoints {
    fn shapes(&self, _ui: &Ui, _transform: &PlotTransform, _shapes: &mut Vec<Shape>) {}

    fn initialize(&mut self, _x_range: RangeInclusive<f64>) {}

    fn color(&self) -> Color32 {
        self.color
    }

    fn geometry(&self) -> PlotGeometry<'_> {
        PlotGeometry::Points(&self.points)
    }

    fn bounds(&self) -> PlotBounds {
        let mut b = PlotBounds::NOTHING;
        for p in &self.points {
            b.extend_with(p);
        }
        b
    }

    fn base(&self) -> &PlotItemBase {
        &self.base
    }

    fn base_mut(&mut self) -> &mut PlotItemBase {
        &mut self.base
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn column(x: f32, a: f32, b: f32) -> ScreenColumn {
        ScreenColumn {
            x,
            top: a.min(b),
            bottom: a.max(b),
        }
    }

    proptest! {
        /// Joined spans keep their samples, meet their neighbours and are never thinner
        /// than a line: a jump is one stroke, a flat run a visible one.
        #[test]
        fn joined_spans_hold_their_samples_and_touch_their_neighbours(
            spans in proptest::collection::vec((0.0f32..500.0, 0.0f32..500.0), 1..60),
            width in 0.5f32..4.0,
        ) {
            let sampled: Vec<ScreenColumn> = spans
                .iter()
                .enumerate()
                .map(|(i, &(a, b))| column(i as f32, a, b))
                .collect();
            let mut joined = sampled.clone();
            join_spans(&mut joined, width);
            for (s, j) in sampled.iter().zip(&joined) {
                prop_assert!(j.top <= s.top && j.bottom >= s.bottom, "{s:?} → {j:?}");
                prop_assert!(j.bottom - j.top >= width - 1e-3, "{j:?}");
            }
            for pair in joined.windows(2) {
                let (a, b) = (pair[0], pair[1]);
                prop_assert!(a.top.max(b.top) <= a.bottom.min(b.bottom) + 1e-3, "{a:?} {b:?}");
            }
        }
    }

    fn painted(canvas: &Canvas, color: Color32) -> Vec<(usize, usize)> {
        let w = canvas.size[0];
        (0..canvas.pixels.len())
            .filter(|&i| canvas.pixels[i] == color)
            .map(|i| (i % w, i / w))
            .collect()
    }

    #[test]
    fn a_level_run_paints_one_line_and_nothing_else() {
        let mut canvas = Canvas::new([20, 20]);
        let mut run: Vec<ScreenColumn> = (0..10).map(|x| column(x as f32, 8.0, 8.0)).collect();
        join_spans(&mut run, 1.5);
        canvas.paint_run(&run, 1.0, Color32::RED, None);
        let px = painted(&canvas, Color32::RED);
        // Rows 7 and 8 (8 ± 0.75 rounded outwards), columns 0 … 9.
        assert_eq!(px.len(), 20, "{px:?}");
        assert!(
            px.iter().all(|&(x, y)| x < 10 && (7..=8).contains(&y)),
            "{px:?}"
        );
    }

    #[test]
    fn a_span_outside_the_frame_paints_nothing_at_its_edge() {
        let mut canvas = Canvas::new([20, 20]);
        for (a, b) in [(-30.0, -5.0), (25.0, 40.0)] {
            let mut run: Vec<ScreenColumn> = (0..10).map(|x| column(x as f32, a, b)).collect();
            join_spans(&mut run, 1.5);
            canvas.paint_run(&run, 1.0, Color32::RED, None);
        }
        for x in [-5.0, 30.0] {
            canvas.paint_run(&[column(x, 5.0, 6.0)], 1.0, Color32::RED, None);
        }
        assert!(painted(&canvas, Color32::RED).is_empty());
        // A span that crosses the edge is painted up to it.
        canvas.paint_run(&[column(3.0, -10.0, 2.0)], 1.0, Color32::RED, None);
        assert_eq!(painted(&canvas, Color32::RED), vec![(3, 0), (3, 1)]);
    }

    #[test]
    fn a_step_is_painted_without_a_hole() {
        let mut canvas = Canvas::new([10, 60]);
        let mut run: Vec<ScreenColumn> = (0..10)
            .map(|x| {
                let y = if x < 5 { 5.0 } else { 50.0 };
                column(x as f32, y, y)
            })
            .collect();
        join_spans(&mut run, 1.5);
        canvas.paint_run(&run, 1.0, Color32::RED, None);
        let px = painted(&canvas, Color32::RED);
        for y in 5..50 {
            assert!(px.iter().any(|&(_, py)| py == y), "row {y} is a hole");
        }
        // The edge is two columns (4 down to half way, 5 up from it), not a smear.
        assert!(
            px.iter()
                .filter(|&&(_, y)| y == 27)
                .all(|&(x, _)| x == 4 || x == 5)
        );
    }

    #[test]
    fn dashes_follow_egui_plots_loose_dash() {
        let d = Dash::loose(1.0);
        assert!(d.on(0.0) && d.on(9.9) && !d.on(10.1) && !d.on(16.0) && d.on(16.3));
        let d2 = Dash::loose(2.0);
        assert!(d2.on(19.9) && !d2.on(20.1), "in physical pixels");
        let mut canvas = Canvas::new([40, 4]);
        let run: Vec<ScreenColumn> = (0..40).map(|x| column(x as f32, 1.0, 3.0)).collect();
        canvas.paint_run(&run, 1.0, Color32::RED, Some(d));
        let columns: Vec<usize> = (0..40)
            .filter(|&x| canvas.pixels[2 * 40 + x] == Color32::RED)
            .collect();
        let expected: Vec<usize> = (0..40).filter(|&x| d.on(x as f32)).collect();
        assert_eq!(columns, expected);
    }

    fn transform() -> PlotTransform {
        // A 100 × 50 pt frame at (10, 20) showing t 0 … 10 s and y −1 … 1.
        PlotTransform::new(
            Rect::from_min_size(Pos2::new(10.0, 20.0), egui::vec2(100.0, 50.0)),
            PlotBounds::from_min_max([0.0, -1.0], [10.0, 1.0]),
            false,
        )
    }

    fn level(t0: f64, t1: f64, v: f32) -> Vec<Column> {
        (0..100)
            .map(|k| t0 + (t1 - t0) * f64::from(k) / 100.0)
            .filter(|t| *t < t1)
            .map(|t| Column { t, min: v, max: v })
            .collect()
    }

    #[test]
    fn a_series_lands_where_the_plot_puts_its_value() {
        for ppp in [1.0, 2.0] {
            let mut traces = RasterTraces::new(TextureId::default(), 0.1);
            traces.push(level(0.0, 10.0, 0.5), Color32::RED, false);
            let (canvas, gaps) = traces.paint(&transform(), ppp);
            assert_eq!(canvas.size, [(100.0 * ppp) as usize, (50.0 * ppp) as usize]);
            assert!(gaps.is_empty());
            // y = 0.5 is a quarter of the way down the frame: 12.5 pt.
            let rows: Vec<usize> = painted(&canvas, Color32::RED).iter().map(|p| p.1).collect();
            let centre = 12.5 * ppp;
            assert!(
                rows.iter()
                    .all(|&y| (y as f32 - centre).abs() <= 0.75 * ppp + 1.0),
                "{ppp}: rows {:?}",
                rows.iter().min()..=rows.iter().max()
            );
            let columns: std::collections::BTreeSet<usize> =
                painted(&canvas, Color32::RED).iter().map(|p| p.0).collect();
            assert_eq!(columns.len(), canvas.size[0], "{ppp}: every column painted");
        }
    }

    #[test]
    fn a_gap_in_telemetry_is_crossed_by_a_line_not_painted_over() {
        let mut traces = RasterTraces::new(TextureId::default(), 0.1);
        let mut cols = level(0.0, 4.0, 0.0);
        cols.extend(level(6.0, 10.0, 0.0));
        traces.push(cols, Color32::RED, false);
        let (canvas, gaps) = traces.paint(&transform(), 1.0);
        assert_eq!(gaps.len(), 1);
        let xs: Vec<usize> = painted(&canvas, Color32::RED).iter().map(|p| p.0).collect();
        assert!(
            xs.iter().all(|&x| !(41..60).contains(&x)),
            "the gap stays empty"
        );
        // Non-finite values are left out, not painted at an edge.
        let mut traces = RasterTraces::new(TextureId::default(), 0.1);
        traces.push(
            vec![Column {
                t: 5.0,
                min: f32::NAN,
                max: 1.0,
            }],
            Color32::RED,
            false,
        );
        assert!(painted(&traces.paint(&transform(), 1.0).0, Color32::RED).is_empty());
    }

    #[test]
    fn the_painted_series_still_answer_the_pointer_and_fit_the_bounds() {
        let cols = vec![
            Column {
                t: 2.0,
                min: -0.5,
                max: 0.25,
            },
            Column {
                t: 3.0,
                min: 0.5,
                max: 0.5,
            },
        ];
        let hover = HoverPoints::new("est_roll", &cols, Color32::RED);
        let t = transform();
        // The pointer just above (2 s, 0.25): that sample, under its series' name.
        let near = t.position_from_point(&PlotPoint::new(2.0, 0.3));
        let closest = hover.find_closest(near, &t).expect("points to hover");
        let PlotGeometry::Points(points) = hover.geometry() else {
            panic!("hover points have points")
        };
        assert_eq!(
            (points[closest.index].x, points[closest.index].y),
            (2.0, 0.25)
        );
        assert_eq!(hover.name(), "est_roll");
        let b = hover.bounds();
        assert_eq!((b.min(), b.max()), ([2.0, -0.5], [3.0, 0.5]));
        // The image itself neither hovers nor moves the bounds (it fills the frame).
        let traces = RasterTraces::new(TextureId::default(), 0.1);
        assert!(!traces.allow_hover() && !traces.bounds().is_valid());
    }
}
