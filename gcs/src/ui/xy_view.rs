//! The indoor X–Y view, seen from above with north up: the target at the centre, the
//! vehicle where vision places it, the distance setpoint, and the camera's field of view.
//! A position the vehicle reports unknown (`pv` 0) gets no marker: the last value it
//! holds is not a place, and the view says so.

use hexa_protocol::TokenId;

use crate::position_validity::PositionValidity;
use crate::store::TelemetryStore;

/// Metres from the centre to the edge of the view.
const HALF_SPAN_M: f32 = 3.0;

pub fn xy_view_ui(ui: &mut egui::Ui, store: &TelemetryStore, size: f32) {
    let (rect, resp) = ui.allocate_exact_size(egui::vec2(size, size), egui::Sense::hover());
    let get = |id| store.latest_physical(id).map(|v| v as f32);
    let validity = PositionValidity::latest(store);
    let vehicle = get(TokenId::PosX)
        .zip(get(TokenId::PosY))
        .filter(|_| validity.is_drawable());
    let setpoint = get(TokenId::SetX).zip(get(TokenId::SetY));
    let yaw = get(TokenId::EstYaw).unwrap_or(0.0).to_radians();
    let seen = store.latest_value(TokenId::VisionDetected) == Some(1);
    resp.widget_info(|| {
        let text = match vehicle {
            Some((n, e)) => {
                format!("Position view: vehicle {n:.2} m north, {e:.2} m east of the target")
            }
            None if validity == PositionValidity::Unknown => {
                "Position view: position unknown (no vision fix)".to_owned()
            }
            None => "Position view: no position yet".to_owned(),
        };
        egui::WidgetInfo::labeled(egui::Role::Image, true, text)
    });
    let painter = ui.painter_at(rect);
    painter.rect_filled(rect, 4.0, ui.visuals().extreme_bg_color);
    let scale = rect.width() / (2.0 * HALF_SPAN_M);
    // North up: +x (north) is up the screen, +y (east) to the right.
    let to_screen = |n: f32, e: f32| rect.center() + egui::vec2(e * scale, -n * scale);
    let grid = ui.visuals().weak_text_color().gamma_multiply(0.4);
    for k in -3..=3 {
        let m = k as f32;
        painter.line_segment(
            [to_screen(m, -HALF_SPAN_M), to_screen(m, HALF_SPAN_M)],
            egui::Stroke::new(0.5, grid),
        );
        painter.line_segment(
            [to_screen(-HALF_SPAN_M, m), to_screen(HALF_SPAN_M, m)],
            egui::Stroke::new(0.5, grid),
        );
    }
    let target = to_screen(0.0, 0.0);
    painter.circle_filled(target, 6.0, egui::Color32::from_rgb(220, 50, 50));
    let target_label = painter.text(
        target + egui::vec2(8.0, -8.0),
        egui::Align2::LEFT_BOTTOM,
        "target",
        egui::FontId::proportional(12.0),
        ui.visuals().text_color(),
    );
    let label_font = egui::FontId::proportional(12.0);
    let text_color = ui.visuals().text_color();
    let setpoint_px = setpoint.map(|(n, e)| to_screen(n, e));
    if let Some(p) = setpoint_px {
        painter.circle_stroke(
            p,
            8.0,
            egui::Stroke::new(1.5, egui::Color32::from_rgb(80, 200, 120)),
        );
    }
    if let Some((n, e)) = vehicle {
        let p = to_screen(n, e);
        let fwd = egui::vec2(yaw.sin(), -yaw.cos());
        // The camera's 62° horizontal field of view, out to its 3 m range.
        let half = 31f32.to_radians();
        for s in [-half, half] {
            let d = egui::vec2((yaw + s).sin(), -(yaw + s).cos());
            painter.line_segment(
                [p, p + d * 3.0 * scale],
                egui::Stroke::new(0.5, egui::Color32::from_gray(120)),
            );
        }
        let colour = if seen {
            egui::Color32::from_rgb(60, 140, 230)
        } else {
            egui::Color32::from_gray(150)
        };
        painter.circle_filled(p, 7.0, colour);
        painter.line_segment([p, p + fwd * 14.0], egui::Stroke::new(2.5, colour));
    }
    // Labels last, placed so that neither covers the other: the vehicle holds its
    // setpoint most of a flight, and the two markers then sit on the same pixels.
    let mut taken = vec![target_label];
    let vehicle_px = vehicle.map(|(n, e)| to_screen(n, e));
    for (at, text) in [(vehicle_px, "vehicle"), (setpoint_px, "setpoint")] {
        let Some(at) = at else { continue };
        let galley = painter.layout_no_wrap(text.to_owned(), label_font.clone(), text_color);
        let rect = place_label(at, galley.size(), &taken);
        painter.galley(rect.min, galley, text_color);
        taken.push(rect);
    }
    if validity == PositionValidity::Unknown {
        painter.text(
            rect.center_bottom() - egui::vec2(0.0, 8.0),
            egui::Align2::CENTER_BOTTOM,
            "position unknown: no vision fix",
            egui::FontId::proportional(13.0),
            ui.visuals().weak_text_color(),
        );
    }
    painter.text(
        rect.center_top() + egui::vec2(0.0, 4.0),
        egui::Align2::CENTER_TOP,
        "north up, 1 m grid",
        egui::FontId::proportional(11.0),
        ui.visuals().weak_text_color(),
    );
}

/// Where a marker's label goes: the first place around the marker at `at` whose `size`
/// rectangle overlaps none of the labels already `taken` — below right, below left,
/// above right, above left, then the same a line further out, twice; below right when
/// every place is taken.
pub fn place_label(at: egui::Pos2, size: egui::Vec2, taken: &[egui::Rect]) -> egui::Rect {
    // Clear of a marker's 8 px radius.
    const OFF: f32 = 10.0;
    let candidates = (0..3).flat_map(|ring| {
        let dy = 6.0 + ring as f32 * (size.y + 2.0);
        [
            egui::pos2(at.x + OFF, at.y + dy),
            egui::pos2(at.x - OFF - size.x, at.y + dy),
            egui::pos2(at.x + OFF, at.y - dy - size.y),
            egui::pos2(at.x - OFF - size.x, at.y - dy - size.y),
        ]
    });
    let first = egui::Rect::from_min_size(egui::pos2(at.x + OFF, at.y + 6.0), size);
    candidates
        .map(|min| egui::Rect::from_min_size(min, size))
        .find(|r| taken.iter().all(|t| !t.intersects(*r)))
        .unwrap_or(first)
}
