//! The Camera tab: what the vehicle's camera sees and what the vision pipeline made of
//! it. With the embedded simulator: the RGB frame and the threshold mask side by side,
//! the chosen blob outlined with its centre, depth, area and the frame's times, and
//! toggles for the scene faults. With a real vehicle only the vision tokens (its pixels
//! stay on board). The frame is uploaded as a texture only when a new one arrived.

use std::sync::Arc;

use egui::{Color32, ColorImage, TextureHandle, TextureOptions};
use hexa_protocol::TokenId;

use super::palette;
use super::tabs::{TabContext, TabView};
use crate::camera::{CameraFeed, CameraSnapshot, SceneFault};
use crate::position_validity::PositionValidity;
use crate::store::TelemetryStore;

const BLOB_COLOR: Color32 = Color32::from_rgb(250, 220, 40);

/// The panel's own state: the textures of the frame shown, and the fault toggles.
#[derive(Default)]
pub struct CameraTab {
    /// The sequence number of the frame whose textures are loaded.
    shown_seq: Option<u64>,
    rgb: Option<TextureHandle>,
    mask: Option<TextureHandle>,
    /// Texture uploads so far (two per new frame), for tests.
    pub uploads: u64,
    faults_on: [bool; SceneFault::ALL.len()],
}

impl TabView for CameraTab {
    fn title(&self) -> &'static str {
        "Camera"
    }

    fn ui(&mut self, ui: &mut egui::Ui, cx: &mut TabContext<'_>) {
        let station = &cx.core.station;
        vision_tokens_ui(ui, &station.store);
        ui.separator();
        match station.camera.clone() {
            Some(feed) if cx.replay.is_none() => self.frame_ui(ui, &feed),
            _ => {
                ui.weak(
                    "A real vehicle keeps its camera frames on board: the station shows \
                     only the vision tokens above. The embedded simulator shows its frames here.",
                );
            }
        }
    }
}

impl CameraTab {
    /// The embedded simulator's frame, its mask and the fault toggles.
    pub fn frame_ui(&mut self, ui: &mut egui::Ui, feed: &CameraFeed) {
        self.fault_toggles_ui(ui, feed);
        let Some((seq, snap)) = feed.latest() else {
            ui.weak("Waiting for the simulator's first camera frame …");
            return;
        };
        self.upload_if_new(ui.ctx(), seq, &snap);
        ui.label(snapshot_text(&snap));
        let (Some(rgb), Some(mask)) = (&self.rgb, &self.mask) else {
            return;
        };
        let gap = 8.0;
        let w = ((ui.available_width() - gap) / 2.0).max(40.0);
        let aspect = snap.height.max(1) as f32 / snap.width.max(1) as f32;
        let h = (w * aspect).min(ui.available_height().max(40.0));
        let size = egui::vec2(h / aspect, h);
        ui.horizontal(|ui| {
            ui.spacing_mut().item_spacing.x = gap;
            image_with_blob_ui(ui, rgb, size, &snap, "Camera RGB frame");
            image_with_blob_ui(ui, mask, size, &snap, "Threshold mask");
        });
    }

    fn fault_toggles_ui(&mut self, ui: &mut egui::Ui, feed: &CameraFeed) {
        let Self { faults_on, .. } = self;
        ui.horizontal_wrapped(|ui| {
            ui.label("Scene faults:");
            for (fault, on) in SceneFault::ALL.iter().zip(faults_on.iter_mut()) {
                if ui
                    .toggle_value(on, fault.label())
                    .on_hover_text(format!("{}={}", fault.name(), fault.value(true)))
                    .changed()
                {
                    feed.request_fault(*fault, *on);
                }
            }
        });
    }

    /// Load the frame's RGB and mask as textures if `seq` is not the frame shown.
    fn upload_if_new(&mut self, ctx: &egui::Context, seq: u64, snap: &CameraSnapshot) {
        if self.shown_seq == Some(seq) {
            return;
        }
        self.shown_seq = Some(seq);
        let size = [snap.width as usize, snap.height as usize];
        // `CameraSnapshot::new` checked the sizes; a frame built by hand that is wrong
        // is skipped, never a panic inside egui.
        if snap.rgb.len() != size[0] * size[1] * 3 || snap.mask.len() != size[0] * size[1] {
            self.rgb = None;
            self.mask = None;
            return;
        }
        let rgb = ColorImage::from_rgb(size, &snap.rgb);
        let mask_bytes: Vec<u8> = snap
            .mask
            .iter()
            .map(|m| if *m > 0 { 255 } else { 0 })
            .collect();
        let mask = ColorImage::from_gray(size, &mask_bytes);
        let nearest = TextureOptions::NEAREST;
        match &mut self.rgb {
            Some(t) => t.set(rgb, nearest),
            None => self.rgb = Some(ctx.load_texture("camera-rgb", rgb, nearest)),
        }
        match &mut self.mask {
            Some(t) => t.set(mask, nearest),
            None => self.mask = Some(ctx.load_texture("camera-mask", mask, nearest)),
        }
        self.uploads += 2;
    }
}

/// What the vehicle says about its camera, from the telemetry: the same on any link.
pub fn vision_tokens_ui(ui: &mut egui::Ui, store: &TelemetryStore) {
    let detected = store.latest_value(TokenId::VisionDetected);
    let area = store.latest_value(TokenId::VisionArea);
    let depth = store
        .latest_physical(TokenId::VisionDepth)
        .filter(|d| *d > 0.0);
    let validity = PositionValidity::latest(store);
    ui.horizontal_wrapped(|ui| {
        let (text, color) = match detected {
            Some(1) => ("target detected", palette::OK),
            Some(_) => ("no target", palette::WARN),
            None => ("no vision report yet", ui.visuals().weak_text_color()),
        };
        ui.colored_label(color, text);
        ui.separator();
        ui.label(match area {
            Some(a) if a > 0 => format!("blob {a} px"),
            _ => "no blob".to_owned(),
        });
        ui.separator();
        ui.label(match depth {
            Some(d) => format!("depth {d:.2} m"),
            None => "no depth".to_owned(),
        });
        ui.separator();
        let (text, color) = match validity {
            PositionValidity::Measured => ("position measured", palette::OK),
            PositionValidity::Unknown => ("position unknown", palette::WARN),
            PositionValidity::NotReported => (
                "position validity not reported",
                ui.visuals().weak_text_color(),
            ),
        };
        ui.colored_label(color, text);
    });
}

/// The numbers of a frame, one line.
pub fn snapshot_text(s: &CameraSnapshot) -> String {
    let centre = s.centre_px.map_or("no blob".to_owned(), |[x, y]| {
        format!("centre ({x:.1}, {y:.1}) px")
    });
    let depth = s
        .depth_m
        .map_or("no depth".to_owned(), |d| format!("depth {d:.2} m"));
    format!(
        "{centre} · {depth} · area {} px · pipeline {:.1} ms · exposed at {:.2} s",
        s.area_px, s.pipeline_ms, s.t
    )
}

/// An image scaled to `size`, with the blob's box and a cross at its centre.
fn image_with_blob_ui(
    ui: &mut egui::Ui,
    texture: &TextureHandle,
    size: egui::Vec2,
    snap: &Arc<CameraSnapshot>,
    name: &str,
) {
    let response = ui.add(egui::Image::new((texture.id(), size)));
    response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Image, true, name));
    let rect = response.rect;
    let sx = rect.width() / snap.width.max(1) as f32;
    let sy = rect.height() / snap.height.max(1) as f32;
    let to_screen = |x: f32, y: f32| rect.min + egui::vec2(x * sx, y * sy);
    let painter = ui.painter_at(rect);
    if let Some([x0, y0, x1, y1]) = snap.bbox {
        // Inclusive pixel bounds: the box runs to the far edge of the last pixel.
        let r = egui::Rect::from_min_max(
            to_screen(f32::from(x0), f32::from(y0)),
            to_screen(f32::from(x1) + 1.0, f32::from(y1) + 1.0),
        );
        painter.rect_stroke(
            r,
            0.0,
            egui::Stroke::new(2.0, BLOB_COLOR),
            egui::StrokeKind::Outside,
        );
    }
    if let Some([x, y]) = snap.centre_px {
        let c = to_screen(x, y);
        let stroke = egui::Stroke::new(2.0, BLOB_COLOR);
        painter.line_segment([c - egui::vec2(6.0, 0.0), c + egui::vec2(6.0, 0.0)], stroke);
        painter.line_segment([c - egui::vec2(0.0, 6.0), c + egui::vec2(0.0, 6.0)], stroke);
    }
}
