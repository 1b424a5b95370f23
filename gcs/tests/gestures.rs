//! The Gestures panel and the station's gesture logic: the verdict and the inputs from
//! the tokens, a gesture's command on the console and the plots' time axis, the panel
//! drawn from a synthetic feed (snapshot), its buttons reaching the simulator, and the
//! embedded simulator's operator taking the vehicle off by a gesture.

use egui_kittest::Harness;
use egui_kittest::kittest::Queryable as _;
use hexa_gcs::gestures::{
    GestureHistory, JOINTS, OperatorFeed, OperatorRequest, OperatorSnapshot, VerdictDetail,
};
use hexa_gcs::link::LinkEvent;
use hexa_gcs::station::Station;
use hexa_gcs::ui::gestures::GesturesTab;
use hexa_protocol::fsm::Input;
use hexa_protocol::gesture::{GestureClass, GestureInput};
use hexa_protocol::{Token, TokenId};

fn decoded(station: &mut Station, t: f64, id: TokenId, value: i32) {
    station.apply(LinkEvent::Decoded {
        t,
        result: Ok(Token::new(id, value)),
    });
}

fn report(input: Input, refused: bool) -> i32 {
    GestureInput::new(input, refused).map_or(0, GestureInput::to_wire)
}

/// The vehicle reports three gesture inputs (one refused): each is one console line
/// and one mark on the plots' time axis, and the history holds them in order.
fn station_with_gesture_reports() -> Station {
    let mut s = Station::new();
    decoded(&mut s, 1.0, TokenId::GestureInput, 0);
    decoded(&mut s, 1.0, TokenId::GestureCount, 0);
    let steps = [
        (4.0, Input::TakeOff, false),
        (9.5, Input::Proceed, false),
        (12.25, Input::TakeOff, true),
    ];
    for (k, (t, input, refused)) in steps.into_iter().enumerate() {
        decoded(&mut s, t, TokenId::GestureInput, report(input, refused));
        decoded(&mut s, t, TokenId::GestureCount, k as i32 + 1);
        // The same count again (the next telemetry cycle) is not a new input.
        decoded(&mut s, t + 0.2, TokenId::GestureCount, k as i32 + 1);
    }
    decoded(&mut s, 12.4, TokenId::GestureHuman, 1);
    decoded(
        &mut s,
        12.4,
        TokenId::GestureClass,
        GestureClass::Proceed.code(),
    );
    decoded(&mut s, 12.4, TokenId::GestureConfidence, 98);
    s
}

#[test]
fn gesture_inputs_show_in_the_console_and_on_the_time_axis() {
    let s = station_with_gesture_reports();
    let lines: Vec<&str> = s
        .console
        .iter()
        .filter(|l| l.decoded.starts_with("gesture"))
        .map(|l| l.decoded.as_str())
        .collect();
    assert_eq!(
        lines,
        [
            "gesture → take off (accepted)",
            "gesture → proceed (accepted)",
            "gesture → take off (refused by the state table)"
        ]
    );
    let marks: Vec<(f64, TokenId, bool)> = s
        .store
        .gesture_commands()
        .iter()
        .map(|c| (c.t, c.id, c.refused))
        .collect();
    assert_eq!(
        marks,
        [
            (4.0, TokenId::TakeOff, false),
            (9.5, TokenId::Proceed, false),
            (12.25, TokenId::TakeOff, true)
        ]
    );
    // The station's own command list is not touched: these were not sent.
    assert!(s.store.commands().is_empty());
    assert_eq!((s.gestures.accepted(), s.gestures.refused()), (2, 1));
    assert_eq!(s.gestures.verdict.class, Some(GestureClass::Proceed));
}

/// A person facing the sensor with the right hand raised, 2.5 m away.
fn skeleton(t: f64) -> OperatorSnapshot {
    let j: [[f32; 3]; JOINTS] = [
        [0.0, 0.0, 2.5],     // hip_center
        [0.0, 0.25, 2.5],    // spine
        [0.0, 0.5, 2.5],     // shoulder_center
        [0.0, 0.72, 2.5],    // head
        [-0.2, 0.45, 2.5],   // shoulder_left
        [-0.25, 0.2, 2.5],   // elbow_left
        [-0.27, -0.02, 2.5], // wrist_left
        [-0.28, -0.1, 2.5],  // hand_left
        [0.2, 0.45, 2.5],    // shoulder_right
        [0.35, 0.62, 2.45],  // elbow_right
        [0.4, 0.85, 2.4],    // wrist_right
        [0.41, 0.93, 2.4],   // hand_right
        [-0.1, -0.05, 2.5],  // hip_left
        [-0.12, -0.5, 2.5],  // knee_left
        [-0.12, -0.92, 2.5], // ankle_left
        [-0.12, -0.98, 2.4], // foot_left
        [0.1, -0.05, 2.5],   // hip_right
        [0.12, -0.5, 2.5],   // knee_right
        [0.12, -0.92, 2.5],  // ankle_right
        [0.12, -0.98, 2.4],  // foot_right
    ];
    let mut joints = j.map(Some);
    // The tracker lost the left foot.
    joints[15] = None;
    OperatorSnapshot {
        t,
        joints,
        performing: "proceed".into(),
        noise: false,
        verdict: Some(VerdictDetail {
            classes: ["idle", "proceed", "retreat", "takeoff_landing"]
                .map(String::from)
                .to_vec(),
            probabilities: vec![0.01, 0.97, 0.015, 0.005],
            human: true,
            human_frames: 10,
            sampled_frames: 10,
        }),
    }
}

fn panel(
    history: GestureHistory,
    feed: Option<OperatorFeed>,
) -> Harness<'static, (GesturesTab, GestureHistory, Option<OperatorFeed>)> {
    Harness::builder()
        .with_size(egui::vec2(900.0, 560.0))
        .build_ui_state(
            |ui, (tab, history, feed): &mut (GesturesTab, GestureHistory, Option<OperatorFeed>)| {
                tab.panel_ui(ui, history, feed.as_ref())
            },
            (GesturesTab::default(), history, feed),
        )
}

#[test]
fn the_gestures_panel_with_a_skeleton_probabilities_and_history() {
    let s = station_with_gesture_reports();
    let feed = OperatorFeed::new();
    feed.publish(skeleton(12.4));
    let mut h = panel(s.gestures.clone(), Some(feed));
    h.run();
    assert!(h.query_by_label("Skeleton front view").is_some());
    assert!(h.query_by_label_contains("Proceed 97.0 %").is_some());
    assert!(
        h.query_by_label_contains("suppressed: refused by the table")
            .is_some()
    );
    assert!(h.query_by_label_contains("2 accepted, 1 refused").is_some());
    assert!(h.query_by_label("human skeleton").is_some());
    h.snapshot("gestures_panel");
}

#[test]
fn the_buttons_ask_the_simulator_for_gestures_and_clutter() {
    let feed = OperatorFeed::new();
    let producer = feed.clone();
    let mut h = panel(GestureHistory::default(), Some(feed));
    h.run();
    assert!(
        h.query_by_label_contains("Waiting for the simulator")
            .is_some()
    );
    h.get_by_label("Take off / land").click();
    h.run();
    h.get_by_label("Retreat").click();
    h.run();
    h.get_by_label("Clutter (noise skeletons)").click();
    h.run();
    h.get_by_label("Clutter (noise skeletons)").click();
    h.run();
    let got = producer.take_requests();
    assert_eq!(got.len(), 4, "{got:?}");
    assert_eq!(
        got[0],
        OperatorRequest::Perform(GestureClass::TakeoffLanding)
    );
    assert_eq!(got[1], OperatorRequest::Perform(GestureClass::Retreat));
    assert!(matches!(got[2], OperatorRequest::Noise { seconds } if seconds > 60.0));
    assert_eq!(got[3], OperatorRequest::Noise { seconds: 0.0 });
}

#[test]
fn without_a_feed_only_the_tokens_and_the_history() {
    let s = station_with_gesture_reports();
    let mut h = panel(s.gestures.clone(), None);
    h.run();
    assert!(
        h.query_by_label_contains("keeps its skeleton frames on board")
            .is_some()
    );
    assert!(h.query_by_label("Skeleton front view").is_none());
    assert!(h.query_by_label("Take off / land").is_none());
    assert!(h.query_by_label_contains("confidence 98 %").is_some());
}

/// Tick the station until `pred` holds, up to `timeout` s of wall time.
#[cfg(feature = "simulator")]
fn wait(station: &mut Station, timeout: f64, pred: impl Fn(&Station) -> bool) -> bool {
    use std::time::{Duration, Instant};
    let start = Instant::now();
    while start.elapsed().as_secs_f64() < timeout {
        station.tick();
        if pred(station) {
            return true;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    false
}

/// The embedded simulator's operator, asked by the panel's button, takes the vehicle
/// off; the station sees the skeleton, the input and Preflight.
#[cfg(feature = "simulator")]
#[test]
fn the_embedded_operator_takes_off_by_a_gesture() {
    use hexa_gcs::station::LinkTarget;
    use hexa_protocol::FlightMode;
    let mut station = Station::new();
    station.connect(LinkTarget::Simulator);
    let feed = station
        .operator
        .clone()
        .expect("the simulator has an operator");
    assert!(wait(&mut station, 5.0, |s| s
        .store
        .latest_value(TokenId::HeartbeatEcho)
        .is_some_and(|v| v > 5)));
    assert!(wait(&mut station, 3.0, |_| feed
        .latest()
        .is_some_and(|(_, s)| s.verdict.is_some())));
    assert_eq!(station.mode(), Some(FlightMode::Ground));
    feed.request(OperatorRequest::Perform(GestureClass::TakeoffLanding));
    assert!(
        wait(&mut station, 6.0, |s| s.gestures.accepted() == 1),
        "{:?}",
        station.gestures
    );
    assert!(wait(&mut station, 2.0, |s| s.mode() != Some(FlightMode::Ground)));
    assert_eq!(station.store.gesture_commands()[0].id, TokenId::TakeOff);
    let (_, snap) = feed.latest().expect("a skeleton");
    assert!(snap.joints.iter().flatten().count() >= 15);
    station.kill().expect("kill");
}
