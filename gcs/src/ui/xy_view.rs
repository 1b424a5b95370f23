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
    painter.text(
        target + egui::vec2(8.0, -8.0),
        egui::Align2::LEFT_BOTTOM,
        "target",
        egui::FontId::proportional(12.0),
        ui.visuals().text_color(),
    );
    if let Some((n, e)) = setpoint {
        let p = to_screen(n, e);
        painter.circle_stroke(
            p,
            8.0,
            egui::Stroke::new(1.5, egui::Color32::from_rgb(80, 200, 120)),
        );
        painter.text(
            p + egui::vec2(10.0, 8.0),
            egui::Align2::LEFT_TOP,
            "setpoint",
            egui::FontId::proportional(12.0),
            ui.visuals().text_color(),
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
        painter.text(
            p + egui::vec2(9.0, 6.0),
            egui::Align2::LEFT_TOP,
            "vehicle",
            egui::FontId::proportional(12.0),
            ui.visuals().text_color(),
        );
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
