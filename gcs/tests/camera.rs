//! The Camera panel: a synthetic frame published into the feed reaches the view, is
//! drawn with its blob, and is uploaded as a texture only when it changed.

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use hexa_gcs::app::StationApp;
use hexa_gcs::camera::{CameraFeed, CameraSnapshot, SceneFault};
use hexa_gcs::settings::Tab;
use hexa_gcs::station::Station;
use hexa_gcs::ui::camera::CameraTab;
use hexa_protocol::TokenId;

const W: u32 = 160;
const H: u32 = 120;

/// A grey room with a red disc of radius 14 px at (100, 50), its mask and its blob.
fn synthetic_frame(t: f64) -> CameraSnapshot {
    let (cx, cy, r) = (100.0f32, 50.0f32, 14.0f32);
    let mut rgb = Vec::with_capacity((W * H * 3) as usize);
    let mut mask = Vec::with_capacity((W * H) as usize);
    let mut area = 0;
    for y in 0..H {
        for x in 0..W {
            let inside = (x as f32 + 0.5 - cx).hypot(y as f32 + 0.5 - cy) <= r;
            let floor = if y > H / 2 { 90 } else { 130 };
            let px: [u8; 3] = if inside { [200, 30, 30] } else { [floor; 3] };
            rgb.extend_from_slice(&px);
            mask.push(u8::from(inside));
            area += u32::from(inside);
        }
    }
    let mut s = CameraSnapshot::new(W, H, rgb.into(), mask.into(), t).expect("consistent");
    s.bbox = Some([86, 36, 113, 63]);
    s.centre_px = Some([cx, cy]);
    s.depth_m = Some(1.52);
    s.area_px = area;
    s.pipeline_ms = 2.4;
    s
}

fn panel(feed: CameraFeed) -> Harness<'static, (CameraTab, CameraFeed)> {
    Harness::builder()
        .with_size(egui::vec2(720.0, 360.0))
        .build_ui_state(
            |ui, (tab, feed): &mut (CameraTab, CameraFeed)| tab.frame_ui(ui, feed),
            (CameraTab::default(), feed),
        )
}

#[test]
fn a_published_frame_reaches_the_panel_and_is_uploaded_only_when_it_changes() {
    let feed = CameraFeed::new();
    let producer = feed.clone();
    let mut h = panel(feed);
    h.run();
    assert!(
        h.query_by_label_contains("Waiting for the simulator")
            .is_some()
    );
    producer.publish(synthetic_frame(12.5));
    h.run();
    assert!(h.query_by_label("Camera RGB frame").is_some());
    assert!(h.query_by_label("Threshold mask").is_some());
    assert!(
        h.query_by_label_contains("centre (100.0, 50.0) px · depth 1.52 m")
            .is_some()
    );
    assert!(h.query_by_label_contains("exposed at 12.50 s").is_some());
    let after_first = h.state().0.uploads;
    assert_eq!(after_first, 2, "RGB and mask, once");
    for _ in 0..5 {
        h.run();
    }
    assert_eq!(
        h.state().0.uploads,
        after_first,
        "the same frame is not uploaded again"
    );
    producer.publish(synthetic_frame(12.533));
    h.run();
    assert_eq!(h.state().0.uploads, after_first + 2, "a new frame is");
}

#[test]
fn the_fault_toggles_ask_the_simulator_on_then_off() {
    let feed = CameraFeed::new();
    let producer = feed.clone();
    producer.publish(synthetic_frame(1.0));
    let mut h = panel(feed);
    h.run();
    h.get_by_label(SceneFault::Distractor.label()).click();
    h.run();
    h.get_by_label(SceneFault::Distractor.label()).click();
    h.run();
    let asked: Vec<(SceneFault, bool)> = producer
        .take_requests()
        .iter()
        .map(|r| (r.fault, r.on))
        .collect();
    assert_eq!(
        asked,
        vec![
            (SceneFault::Distractor, true),
            (SceneFault::Distractor, false)
        ]
    );
}

#[test]
fn the_camera_panel_with_a_synthetic_frame() {
    let feed = CameraFeed::new();
    feed.publish(synthetic_frame(12.5));
    let mut h = panel(feed);
    h.run();
    h.snapshot("camera_panel");
}

#[test]
fn in_the_window_the_tab_shows_the_feed_or_only_the_tokens() {
    let mut station = Station::new();
    let t = station.clock.now();
    station.store.record(t, TokenId::VisionDetected, 1);
    station.store.record(t, TokenId::VisionArea, 3900);
    station.store.record(t, TokenId::VisionDepth, 1520);
    station.store.record(t, TokenId::PosValid, 1);
    // No feed: a real vehicle.
    let mut app = StationApp::new(station);
    app.set_tab(Tab::Camera);
    let mut h = Harness::builder()
        .with_size(egui::vec2(1400.0, 900.0))
        .build_ui_state(
            |ui, app: &mut StationApp| {
                app.logic_step(true);
                app.frame_ui(ui)
            },
            app,
        );
    h.run();
    assert!(h.query_by_label("blob 3900 px").is_some());
    assert!(h.query_by_label("depth 1.52 m").is_some());
    assert!(h.query_by_label("position measured").is_some());
    assert!(
        h.query_by_label_contains("keeps its camera frames on board")
            .is_some()
    );
    assert!(h.query_by_label("Camera RGB frame").is_none());
    // The embedded simulator's feed: the frame is drawn.
    let feed = CameraFeed::new();
    feed.publish(synthetic_frame(3.0));
    h.state_mut().core().station.camera = Some(feed);
    h.run();
    assert!(h.query_by_label("Camera RGB frame").is_some());
}
