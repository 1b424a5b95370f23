//! The main window with egui_kittest: KILL from any state and on Space, mode buttons
//! follow the state machine, plots and console render with data, every control named.

mod common;

use std::time::Duration;

use common::Fake;
use egui::accesskit::{Action, Role, Toggled};
use egui_kittest::Harness;
use egui_kittest::kittest::{AccessKitNode, By, NodeT as _, Queryable as _};
use hexa_gcs::app::StationApp;
use hexa_protocol::fsm::{Input, Preconditions, transition};
use hexa_protocol::{FlightMode, Readiness, TokenId};

fn app_in(mode: FlightMode) -> (Fake, StationApp) {
    app_reporting(mode, Some(Readiness::all()))
}

/// A station connected to a vehicle in `mode` that reported `fp` (`None`: no `fp` yet).
fn app_reporting(mode: FlightMode, fp: Option<Readiness>) -> (Fake, StationApp) {
    let (fake, mut station) = Fake::connected_station();
    // Wait for the link thread to open the port.
    for _ in 0..100 {
        station.tick();
        if station.link_state() != hexa_gcs::link::LinkState::Connecting {
            break;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let t = station.clock.now();
    let store = &mut station.store;
    store.record(t, TokenId::FlightMode, mode as i32);
    store.record(
        t,
        TokenId::MotorsArmed,
        i32::from(mode != FlightMode::Ground),
    );
    store.record(t, TokenId::FailsafeFlags, 0);
    store.record(t, TokenId::VisionDetected, 1);
    if let Some(fp) = fp {
        store.record(t, TokenId::Readiness, i32::from(fp.0));
    }
    for (k, id) in [
        TokenId::Cell1,
        TokenId::Cell2,
        TokenId::Cell3,
        TokenId::Cell4,
        TokenId::Cell5,
        TokenId::Cell6,
    ]
    .into_iter()
    .enumerate()
    {
        store.record(t, id, 4100 - k as i32);
    }
    store.record(t, TokenId::PackVoltage, 24_585);
    // Keep the link "heard" for the preconditions.
    fake.with(|l| l.to_station.extend(b"[tm1]".iter()));
    let mut app = StationApp::new(station);
    app.fixed_now = None;
    (fake, app)
}

fn harness(app: StationApp) -> Harness<'static, StationApp> {
    Harness::builder()
        .with_size(egui::vec2(1400.0, 900.0))
        .build_ui_state(
            |ui, app: &mut StationApp| {
                app.logic_step(true);
                app.frame_ui(ui)
            },
            app,
        )
}

fn wait_sent(fake: &Fake, needle: &str) -> bool {
    for _ in 0..100 {
        if fake.sent_text().contains(needle) {
            return true;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    false
}

#[test]
fn kill_sends_kk1_from_every_state() {
    for mode in FlightMode::ALL {
        let (fake, app) = app_in(mode);
        let mut h = harness(app);
        h.run();
        h.get_by_label("KILL").click();
        h.run();
        assert!(wait_sent(&fake, "Kk1*"), "{mode:?}: {}", fake.sent_text());
    }
}

#[test]
fn space_is_kill_whatever_has_focus() {
    let (fake, app) = app_in(FlightMode::Tracking);
    let mut h = harness(app);
    h.run();
    // Focus the console's text field, then press Space.
    h.get_by_label("Send:").focus();
    h.run();
    h.key_press(egui::Key::Space);
    h.run();
    assert!(wait_sent(&fake, "Kk1*"), "{}", fake.sent_text());
    // And with a flight button focused (Space would otherwise click it).
    let before = fake.sent_text().matches("Kk1*").count();
    h.get_by_label("Land").focus();
    h.run();
    h.key_press(egui::Key::Space);
    h.run();
    std::thread::sleep(Duration::from_millis(100));
    h.run();
    let text = fake.sent_text();
    assert!(
        text.matches("Kk1*").count() >= before + hexa_gcs::kill::KILL_COPIES,
        "a kill burst for the press: {text}"
    );
    assert!(
        !text.contains("Cl1"),
        "Space did not press the focused Land button"
    );
}

#[test]
fn mode_buttons_are_enabled_only_where_the_state_machine_accepts_them() {
    let expect: [(FlightMode, &[&str]); 5] = [
        (FlightMode::Ground, &["Take off", "Manual"]),
        (FlightMode::Preflight, &["Land", "Manual"]),
        (
            FlightMode::Tracking,
            &["Land", "Proceed", "Retreat", "Manual"],
        ),
        (FlightMode::Landing, &["Land"]),
        (FlightMode::Manual, &["Land", "Leave manual"]),
    ];
    for (mode, enabled) in expect {
        let (_fake, app) = app_in(mode);
        let mut h = harness(app);
        h.run();
        for label in [
            "Take off",
            "Land",
            "Proceed",
            "Retreat",
            "Manual",
            "Leave manual",
        ] {
            let node = h.get_by_label(label);
            let is_enabled = !node.accesskit_node().is_disabled();
            assert_eq!(is_enabled, enabled.contains(&label), "{mode:?}: '{label}'");
        }
    }
}

const LABELS: [&str; 6] = [
    "Take off",
    "Land",
    "Proceed",
    "Retreat",
    "Manual",
    "Leave manual",
];

fn input_of(label: &str) -> Input {
    match label {
        "Take off" => Input::TakeOff,
        "Land" => Input::Land,
        "Proceed" => Input::Proceed,
        "Retreat" => Input::Retreat,
        "Manual" => Input::ManualOn,
        _ => Input::ManualOff,
    }
}

/// The drawn buttons follow the contract for every mode and every reported `fp`
/// (and no `fp` at all): enabled exactly where the vehicle's table accepts the input.
#[test]
fn buttons_are_enabled_exactly_where_the_contract_allows() {
    // Each fact missing once, all of them, none, and no report (the pure walk over all
    // 32 values is `tests/contract.rs`; this checks the drawn buttons follow it).
    let all = Readiness::all();
    let mut fps: Vec<Option<Readiness>> = vec![None, Some(all), Some(Readiness::empty())];
    fps.extend(
        Readiness::NAMED
            .iter()
            .map(|(f, _)| Some(all.with(*f, false))),
    );
    for mode in FlightMode::ALL {
        for fp in &fps {
            let (_fake, app) = app_reporting(mode, *fp);
            let mut h = harness(app);
            h.run();
            let pre = Preconditions::judge(*fp, true);
            for label in LABELS {
                let node = h.get_by_label(label);
                let is_enabled = !node.accesskit_node().is_disabled();
                let accepted = transition(mode, input_of(label), &pre).is_ok();
                assert_eq!(is_enabled, accepted, "{mode:?} fp {fp:?}: '{label}'");
            }
        }
    }
}

#[test]
fn without_fp_take_off_is_not_offered_but_land_is() {
    let (_fake, app) = app_reporting(FlightMode::Ground, None);
    let mut h = harness(app);
    h.run();
    assert!(h.get_by_label("Take off").accesskit_node().is_disabled());
    assert!(h.get_by_label("Manual").accesskit_node().is_disabled());
    let (_fake, app) = app_reporting(FlightMode::Tracking, None);
    let mut h = harness(app);
    h.run();
    assert!(!h.get_by_label("Land").accesskit_node().is_disabled());
}

#[test]
fn plots_and_console_render_with_data() {
    let (_fake, app) = app_in(FlightMode::Tracking);
    let mut core = app.core();
    let station = &mut core.station;
    let now = station.clock.now();
    for k in 0..600 {
        let t = now - 30.0 + f64::from(k) * 0.05;
        station
            .store
            .record(t, TokenId::EstRoll, (k % 200) * 10 - 1000);
        station.store.record(t, TokenId::GyroX, (k % 50) * 20);
        station.store.record(t, TokenId::PosX, -1500 + (k % 30));
        station.store.record(t, TokenId::SetX, -1500);
        station.store.record(t, TokenId::PosY, 20);
        station.store.record(t, TokenId::SetY, 0);
    }
    station
        .store
        .record_command(now - 10.0, TokenId::Proceed, 1);
    station.console_verbose = true;
    let _ = station.send(TokenId::Retreat, 1);
    drop(core);
    let mut h = harness(app);
    h.run();
    // The legends name the series drawn; the console shows the sent command decoded.
    h.get_by_label("est_roll");
    h.get_by_label("gyro_x");
    h.get_by_label("pos_x");
    assert!(h.query_all_by_label_contains("cmd_retreat = 1").count() >= 1);
    assert!(h.query_by_label_contains("Mode: Tracking").is_some());
    h.get_by_label_contains("Attitude: roll");
    h.get_by_label_contains("Position view: vehicle");
}

#[test]
fn link_lost_banner_within_a_second_of_silence() {
    let (fake, app) = app_in(FlightMode::Tracking);
    let mut h = harness(app);
    fake.with(|l| l.to_station.extend(b"[tm2]".iter()));
    h.run();
    assert!(
        h.query_by_label_contains("LINK LOST").is_none(),
        "no banner while the vehicle talks"
    );
    let start = std::time::Instant::now();
    let mut shown_after = None;
    while start.elapsed() < Duration::from_secs(3) {
        h.run();
        if h.query_by_label_contains("LINK LOST").is_some() {
            shown_after = Some(start.elapsed().as_secs_f64());
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    let t = shown_after.expect("banner shown");
    assert!(t <= 1.5, "banner after {t:.2} s of silence");
}

/// A widget the operator can act on: egui says so with the actions it offers (click,
/// focus, value changes), and some roles are controls whatever they offer.
fn is_control(n: &AccessKitNode<'_>) -> bool {
    let d = n.data();
    [
        Action::Click,
        Action::Focus,
        Action::Increment,
        Action::Decrement,
        Action::SetValue,
    ]
    .into_iter()
    .any(|a| d.supports_action(a))
        // A label's name is its text; egui's scroll bars belong to their area and are
        // never named (and a screen reader scrolls the area, not the bar).
        && !matches!(n.role(), Role::Label | Role::ScrollBar)
        || matches!(
            n.role(),
            Role::Button
                | Role::CheckBox
                | Role::RadioButton
                | Role::ComboBox
                | Role::TextInput
                | Role::MultilineTextInput
                | Role::SearchInput
                | Role::Slider
                | Role::SpinButton
                | Role::Switch
                | Role::Tab
        )
}

/// Every control on screen now, as (role, label); the label is what a screen reader
/// (and `get_by_label`) finds: the widget's own, or the label it is labelled by.
fn controls(h: &Harness<'_, StationApp>) -> Vec<(Role, String)> {
    h.query_all(By::new().predicate(is_control))
        .map(|n| {
            let a = n.accesskit_node();
            (a.role(), a.label().unwrap_or_default())
        })
        .collect()
}

/// The unnamed controls on screen now, described for the failure message.
fn unnamed_controls(h: &Harness<'_, StationApp>, place: &str) -> Vec<String> {
    controls(h)
        .iter()
        .filter(|(_, l)| l.trim().is_empty())
        .map(|(role, _)| format!("{place}: {role:?}"))
        .collect()
}

#[test]
fn every_control_of_every_tab_is_named() {
    let (_fake, app) = app_in(FlightMode::Ground);
    let mut h = harness(app);
    h.run();
    let mut walked = 0;
    let mut unnamed = Vec::new();
    for tab in ["Plots", "Motor test", "Joystick", "Tuning"] {
        h.get_by_label(tab).click();
        h.run();
        h.run();
        let all = controls(&h);
        // The walk found this tab's window, not an empty or stale tree: the kill button,
        // and the tab shown selected.
        assert!(all.iter().any(|(_, l)| l == "KILL"), "{tab}: {all:?}");
        assert!(
            h.query_all_by_label(tab)
                .any(|n| n.accesskit_node().toggled() == Some(Toggled::True)),
            "{tab} is the selected tab"
        );
        unnamed.extend(unnamed_controls(&h, tab));
        walked += all.len();
    }
    println!("{walked} controls walked over four tabs");
    assert!(unnamed.is_empty(), "controls without a name: {unnamed:?}");
}

/// Triangles and area of one whole-window frame, 1400×900, after two to settle the
/// layout; and the area painted from images (textures other than the font's).
fn frame_cost(ctx: &egui::Context, app: &mut StationApp) -> (usize, f64, f64) {
    for _ in 0..2 {
        app.headless_frame(ctx, egui::vec2(1400.0, 900.0));
    }
    let frame = app.headless_frame(ctx, egui::vec2(1400.0, 900.0));
    let (triangles, area) = hexa_gcs::renderer::raster_load(&frame);
    let images: Vec<egui::ClippedPrimitive> = frame
        .into_iter()
        .filter(|p| {
            matches!(&p.primitive, egui::epaint::Primitive::Mesh(m)
                if m.texture_id != egui::TextureId::default())
        })
        .collect();
    (triangles, area, hexa_gcs::renderer::raster_load(&images).1)
}

/// What a CPU rasterizer pays for (docs/PERFORMANCE.md): on one, the window covers
/// less than itself (no panel paints a background under everything) and the plots'
/// lines are images, not thousands of triangles.
#[test]
fn on_a_cpu_rasterizer_a_frame_is_cheap_to_rasterize() {
    let flying = || {
        let mut station = hexa_gcs::station::Station::new();
        let mut x: u32 = 7;
        for k in 0..1500u32 {
            let t = f64::from(k) / 50.0;
            for id in TokenId::on(hexa_protocol::Link::Downlink) {
                x ^= x << 13;
                x ^= x >> 17;
                x ^= x << 5;
                station.store.record(t, id, (x % 400) as i32 - 200);
            }
        }
        let mut app = StationApp::new(station);
        app.fixed_now = Some(30.0);
        app
    };
    let gpu = egui::Context::default();
    let (gpu_triangles, gpu_area, gpu_images) = frame_cost(&gpu, &mut flying());
    let cpu = egui::Context::default();
    hexa_gcs::renderer::draw_on_cpu(&cpu);
    let (cpu_triangles, cpu_area, cpu_images) = frame_cost(&cpu, &mut flying());
    let window = 1400.0 * 900.0;
    println!(
        "GPU frame: {gpu_triangles} triangles, {gpu_area:.0} px, {gpu_images:.0} px of images; \
         CPU frame: {cpu_triangles} triangles, {cpu_area:.0} px, {cpu_images:.0} px of images"
    );
    assert!(
        gpu_area > window,
        "egui's frame paints the window and more: {gpu_area}"
    );
    assert!(
        cpu_area < window,
        "{cpu_area} px against a window of {window}"
    );
    assert!(
        cpu_triangles * 10 < gpu_triangles,
        "{cpu_triangles} triangles against egui's {gpu_triangles}"
    );
    // And it is not empty: the plots are there as images (measured 28 % of the window;
    // at least a tenth), on a GPU as triangles, and the tab's text and controls beside
    // them (a glyph is two triangles: some 5 000 measured, at least 1 000).
    assert_eq!(gpu_images, 0.0, "on a GPU the lines are triangles");
    assert!(
        cpu_images >= 0.1 * window,
        "the plots painted as images: {cpu_images} px"
    );
    assert!(
        cpu_area > cpu_images && cpu_triangles >= 1000,
        "text and controls beside the plots: {cpu_triangles} triangles, {cpu_area} px"
    );
}
