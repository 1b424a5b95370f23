//! An attitude indicator: the horizon rolls and moves with the estimated attitude;
//! the reference is drawn as a second, thinner horizon.

use std::f32::consts::PI;

use hexa_protocol::TokenId;

use crate::store::TelemetryStore;

pub fn attitude_ui(ui: &mut egui::Ui, store: &TelemetryStore, size: f32) {
    let (rect, resp) = ui.allocate_exact_size(egui::vec2(size, size), egui::Sense::hover());
    let roll = store.latest_physical(TokenId::EstRoll).unwrap_or(0.0) as f32;
    let pitch = store.latest_physical(TokenId::EstPitch).unwrap_or(0.0) as f32;
    let yaw = store.latest_physical(TokenId::EstYaw).unwrap_or(0.0) as f32;
    let ref_roll = store.latest_physical(TokenId::RefRoll).unwrap_or(0.0) as f32;
    let ref_pitch = store.latest_physical(TokenId::RefPitch).unwrap_or(0.0) as f32;
    resp.widget_info(|| {
        egui::WidgetInfo::labeled(
            egui::Role::Image,
            true,
            format!("Attitude: roll {roll:.1}°, pitch {pitch:.1}°, yaw {yaw:.1}°"),
        )
    });
    let painter = ui.painter_at(rect);
    let c = rect.center();
    let r = size / 2.0 - 4.0;
    painter.circle_filled(c, r, egui::Color32::from_rgb(40, 90, 160));
    // Ground: everything below the horizon line, rotated by roll, shifted by pitch.
    let px_per_deg = r / 45.0;
    let horizon = |roll_deg: f32, pitch_deg: f32| {
        let a = -roll_deg * PI / 180.0;
        let dir = egui::vec2(a.cos(), a.sin());
        let normal = egui::vec2(-dir.y, dir.x);
        let mid = c + normal * (pitch_deg * px_per_deg);
        (mid, dir, normal)
    };
    let (mid, dir, normal) = horizon(roll, pitch);
    // The ground: the part of the dial below the horizon line.
    let n = 48;
    let mut poly = Vec::with_capacity(n + 2);
    for k in 0..n {
        let t = k as f32 / n as f32 * 2.0 * PI;
        let p = c + egui::vec2(t.cos(), t.sin()) * r;
        if (p - mid).dot(normal) >= 0.0 {
            poly.push(p);
        }
    }
    // Where the horizon line crosses the dial: |m + dir·s − c| = r.
    let m = mid - c;
    let b = dir.dot(m);
    let disc = b * b - (m.length_sq() - r * r);
    if disc > 0.0 {
        for s in [-b - disc.sqrt(), -b + disc.sqrt()] {
            poly.push(mid + dir * s);
        }
    }
    if poly.len() > 2 {
        painter.add(egui::Shape::convex_polygon(
            order_around(&poly),
            egui::Color32::from_rgb(120, 80, 40),
            egui::Stroke::NONE,
        ));
    }
    painter.line_segment(
        [mid - dir * r * 1.5, mid + dir * r * 1.5],
        egui::Stroke::new(2.0, egui::Color32::WHITE),
    );
    let (rmid, rdir, _) = horizon(ref_roll, ref_pitch);
    painter.line_segment(
        [rmid - rdir * r * 0.5, rmid + rdir * r * 0.5],
        egui::Stroke::new(1.5, egui::Color32::YELLOW),
    );
    // The aircraft symbol, fixed.
    painter.line_segment(
        [c - egui::vec2(r * 0.4, 0.0), c - egui::vec2(r * 0.1, 0.0)],
        egui::Stroke::new(3.0, egui::Color32::from_rgb(255, 200, 0)),
    );
    painter.line_segment(
        [c + egui::vec2(r * 0.1, 0.0), c + egui::vec2(r * 0.4, 0.0)],
        egui::Stroke::new(3.0, egui::Color32::from_rgb(255, 200, 0)),
    );
    painter.circle_stroke(c, r, egui::Stroke::new(2.0, egui::Color32::from_gray(200)));
    painter.text(
        rect.left_bottom() + egui::vec2(4.0, -4.0),
        egui::Align2::LEFT_BOTTOM,
        format!("R {roll:+.1}° P {pitch:+.1}° Y {yaw:+.0}°"),
        egui::FontId::monospace(12.0),
        ui.visuals().text_color(),
    );
}

/// Sort points by angle around their centroid, for a convex polygon.
fn order_around(points: &[egui::Pos2]) -> Vec<egui::Pos2> {
    let n = points.len() as f32;
    let cx = points.iter().map(|p| p.x).sum::<f32>() / n;
    let cy = points.iter().map(|p| p.y).sum::<f32>() / n;
    let mut v = points.to_vec();
    v.sort_by(|a, b| {
        (a.y - cy)
            .atan2(a.x - cx)
            .total_cmp(&(b.y - cy).atan2(b.x - cx))
    });
    v
}
