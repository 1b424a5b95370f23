//! The Gestures tab: what the vehicle's gesture recogniser says, and — with the embedded
//! simulator — what it sees. On any link: the last window's verdict from the telemetry
//! (human or noise, class, confidence) and the history of gesture inputs the state
//! machine accepted or refused. With the embedded simulator also the tracker's skeleton
//! (front view: as the camera sees the operator), every class's probability, and
//! buttons that make the synthetic operator perform a gesture or the tracker see
//! clutter. The logic is in [`crate::gestures`]; this file only draws it.

use egui::{Color32, Pos2, Stroke};
use hexa_protocol::gesture::GestureClass;

use super::palette;
use super::tabs::{TabContext, TabView};
use crate::gestures::{
    BONES, GestureHistory, OperatorFeed, OperatorRequest, OperatorSnapshot, input_name,
};

const BONE_COLOR: Color32 = Color32::from_rgb(90, 170, 240);
const NOISE_COLOR: Color32 = Color32::from_rgb(230, 160, 30);
/// How long the clutter toggle asks for, s (off again sends 0).
pub const NOISE_REQUEST_S: f64 = 3600.0;

/// The panel's own state.
#[derive(Default)]
pub struct GesturesTab {
    /// The clutter toggle.
    pub noise_on: bool,
}

impl TabView for GesturesTab {
    fn title(&self) -> &'static str {
        "Gestures"
    }

    fn ui(&mut self, ui: &mut egui::Ui, cx: &mut TabContext<'_>) {
        let station = &cx.core.station;
        let feed = station.operator.clone().filter(|_| cx.replay.is_none());
        let history = station.gestures.clone();
        self.panel_ui(ui, &history, feed.as_ref());
    }
}

impl GesturesTab {
    /// The whole panel: tokens and history always, the simulator's view with a feed.
    pub fn panel_ui(
        &mut self,
        ui: &mut egui::Ui,
        history: &GestureHistory,
        feed: Option<&OperatorFeed>,
    ) {
        verdict_tokens_ui(ui, history);
        ui.separator();
        match feed {
            Some(feed) => {
                self.controls_ui(ui, feed);
                ui.separator();
                let latest = feed.latest();
                ui.columns(2, |cols| {
                    match &latest {
                        Some((_, snap)) => skeleton_ui(&mut cols[0], snap),
                        None => {
                            cols[0].weak("Waiting for the simulator's first skeleton frame …");
                        }
                    }
                    if let Some((_, snap)) = &latest {
                        probabilities_ui(&mut cols[1], snap);
                    }
                    cols[1].separator();
                    history_ui(&mut cols[1], history);
                });
            }
            None => {
                ui.weak(
                    "A real vehicle keeps its skeleton frames on board: the station shows \
                     only the gesture tokens. The embedded simulator shows the skeleton, \
                     every class's probability and the operator's buttons here.",
                );
                ui.separator();
                history_ui(ui, history);
            }
        }
    }

    fn controls_ui(&mut self, ui: &mut egui::Ui, feed: &OperatorFeed) {
        let Self { noise_on } = self;
        ui.horizontal_wrapped(|ui| {
            ui.label("Synthetic operator:");
            for class in GestureClass::ALL {
                if ui
                    .button(class_title(class))
                    .on_hover_text(format!("the operator performs `{}` for 3 s", class.label()))
                    .clicked()
                {
                    feed.request(OperatorRequest::Perform(class));
                }
            }
            ui.separator();
            if ui
                .toggle_value(noise_on, "Clutter (noise skeletons)")
                .on_hover_text(
                    "skeleton-noise fault: the tracker reports clutter, not the operator",
                )
                .changed()
            {
                let seconds = if *noise_on { NOISE_REQUEST_S } else { 0.0 };
                feed.request(OperatorRequest::Noise { seconds });
            }
        });
    }
}

/// A class's name on a button or a bar.
pub fn class_title(class: GestureClass) -> &'static str {
    match class {
        GestureClass::Idle => "Idle",
        GestureClass::TakeoffLanding => "Take off / land",
        GestureClass::Proceed => "Proceed",
        GestureClass::Retreat => "Retreat",
        GestureClass::Other => "Other motion",
    }
}

fn label_title(label: &str) -> String {
    GestureClass::from_label(label).map_or_else(|| label.to_owned(), |c| class_title(c).to_owned())
}

/// What the vehicle says about its last window, from the telemetry.
pub fn verdict_tokens_ui(ui: &mut egui::Ui, history: &GestureHistory) {
    let v = history.verdict;
    ui.horizontal_wrapped(|ui| {
        let (text, color) = match v.human {
            Some(true) => ("human skeleton", palette::OK),
            Some(false) => ("noise skeleton (rejected)", palette::WARN),
            None => ("no gesture report yet", ui.visuals().weak_text_color()),
        };
        ui.colored_label(color, text);
        ui.separator();
        ui.label(match v.class {
            Some(c) => format!("class {}", class_title(c)),
            None => "no class".to_owned(),
        });
        ui.separator();
        ui.label(match v.confidence {
            Some(p) => format!("confidence {:.0} %", p * 100.0),
            None => "no confidence".to_owned(),
        });
        ui.separator();
        ui.label(format!(
            "gesture inputs: {} accepted, {} refused",
            history.accepted(),
            history.refused()
        ));
    });
}

/// The skeleton in the image plane, as the camera sees the operator: the person's
/// right on the viewer's left (Kinect x grows to the sensor's left: screen x = −x).
pub fn skeleton_ui(ui: &mut egui::Ui, snap: &OperatorSnapshot) {
    ui.label(format!(
        "t {:.2} s · performing {}{}",
        snap.t,
        label_title(&snap.performing),
        if snap.noise {
            " · tracker sees clutter"
        } else {
            ""
        }
    ));
    let side = ui
        .available_width()
        .min(ui.available_height() - 8.0)
        .clamp(80.0, 420.0);
    let (response, painter) = ui.allocate_painter(egui::vec2(side, side), egui::Sense::hover());
    response
        .widget_info(|| egui::WidgetInfo::labeled(egui::Role::Image, true, "Skeleton front view"));
    let rect = response.rect;
    painter.rect_filled(rect, 4.0, ui.visuals().extreme_bg_color);
    let tracked: Vec<[f32; 2]> = snap.joints.iter().flatten().map(|p| [p[0], p[1]]).collect();
    if tracked.is_empty() {
        painter.text(
            rect.center(),
            egui::Align2::CENTER_CENTER,
            "no joints tracked",
            egui::FontId::proportional(14.0),
            ui.visuals().weak_text_color(),
        );
        return;
    }
    // A fixed 2.4 m square around the skeleton's middle: sizes stay comparable.
    let mid = |k: usize| {
        let (lo, hi) = tracked
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), p| {
                (lo.min(p[k]), hi.max(p[k]))
            });
        0.5 * (lo + hi)
    };
    let (cx, cy) = (mid(0), mid(1));
    let scale = rect.width() / 2.4;
    let to_screen = |p: [f32; 3]| {
        Pos2::new(
            rect.center().x - (p[0] - cx) * scale,
            rect.center().y - (p[1] - cy) * scale,
        )
    };
    let color = if snap.noise { NOISE_COLOR } else { BONE_COLOR };
    let painter = painter.with_clip_rect(rect);
    for (a, b) in BONES {
        if let (Some(Some(pa)), Some(Some(pb))) = (snap.joints.get(a), snap.joints.get(b)) {
            painter.line_segment([to_screen(*pa), to_screen(*pb)], Stroke::new(3.0, color));
        }
    }
    for p in snap.joints.iter().flatten() {
        painter.circle_filled(to_screen(*p), 4.0, ui.visuals().strong_text_color());
    }
}

/// Every class's probability from the last window.
pub fn probabilities_ui(ui: &mut egui::Ui, snap: &OperatorSnapshot) {
    ui.strong("Class probabilities (last window)");
    let Some(v) = &snap.verdict else {
        ui.weak("no full window yet");
        return;
    };
    let best = v
        .probabilities
        .iter()
        .enumerate()
        .fold(None, |b: Option<(usize, f32)>, (i, p)| match b {
            Some((_, bp)) if bp >= *p => b,
            _ => Some((i, *p)),
        })
        .map(|(i, _)| i);
    for (i, (label, p)) in v.classes.iter().zip(&v.probabilities).enumerate() {
        let bar = egui::ProgressBar::new(p.clamp(0.0, 1.0))
            .text(format!("{} {:.1} %", label_title(label), p * 100.0))
            .desired_width(ui.available_width().min(320.0));
        let bar = if Some(i) == best && v.human {
            bar.fill(palette::LIT)
        } else {
            bar.fill(Color32::from_gray(110))
        };
        ui.add(bar);
    }
    let (text, color) = if v.human {
        ("human", palette::OK)
    } else {
        ("noise: no input", palette::WARN)
    };
    ui.colored_label(
        color,
        format!(
            "{text} · {} of {} sampled frames in the human band",
            v.human_frames, v.sampled_frames
        ),
    );
}

/// Gesture inputs, newest first: accepted green, refused (by the state table) amber.
pub fn history_ui(ui: &mut egui::Ui, history: &GestureHistory) {
    ui.strong("Gesture inputs");
    if history.events.is_empty() {
        ui.weak("none yet");
        return;
    }
    egui::ScrollArea::vertical()
        .id_salt("gesture-history")
        .max_height(220.0)
        .show(ui, |ui| {
            egui::Grid::new("gesture-history-grid")
                .striped(true)
                .show(ui, |ui| {
                    for e in history.events.iter().rev() {
                        ui.monospace(format!("{:9.2}", e.t));
                        ui.label(input_name(e.input.input));
                        if e.input.refused {
                            ui.colored_label(palette::WARN, "suppressed: refused by the table");
                        } else {
                            ui.colored_label(palette::OK, "accepted");
                        }
                        ui.end_row();
                    }
                });
        });
}
