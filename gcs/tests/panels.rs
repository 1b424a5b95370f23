//! Motor test panel safety (egui_kittest), replay equals live, settings round trip.

mod common;

use std::collections::HashMap;
use std::time::Duration;

use common::Fake;
use egui_kittest::Harness;
use egui_kittest::kittest::{NodeT as _, Queryable as _};
use hexa_gcs::app::StationApp;
use hexa_gcs::settings::{Layout, Settings, Tab};
use hexa_protocol::{FlightMode, TokenId};

fn connected_app() -> (Fake, StationApp) {
    let (fake, mut station) = Fake::connected_station();
    for _ in 0..100 {
        fake.with(|l| l.to_station.extend(b"[tm1]".iter()));
        station.tick();
        if station.link_state() == hexa_gcs::link::LinkState::Connected {
            break;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let t = station.clock.now();
    station
        .store
        .record(t, TokenId::FlightMode, FlightMode::Ground as i32);
    (fake, StationApp::new(station))
}

fn harness(
    app: StationApp,
    focused: std::rc::Rc<std::cell::Cell<bool>>,
) -> Harness<'static, StationApp> {
    Harness::builder()
        .with_size(egui::vec2(1400.0, 900.0))
        .build_ui_state(
            move |ui, app: &mut StationApp| {
                app.logic_step(focused.get());
                app.frame_ui(ui)
            },
            app,
        )
}

/// Open the motor test tab, consent, set the master slider, let outputs go out.
fn start_motor_test(h: &mut Harness<'static, StationApp>, fake: &Fake) {
    h.get_by_label("Motor test").click();
    h.run();
    h.get_by_label_contains("Propellers removed").click();
    h.run();
    h.state_mut().core().motor_test.set_master(1300);
    for _ in 0..20 {
        fake.with(|l| l.to_station.extend(b"[tm1]".iter()));
        h.run();
        std::thread::sleep(Duration::from_millis(15));
    }
    let sent = fake.sent_text();
    assert!(
        sent.contains("Xm1*") && sent.contains("M11300*") && sent.contains("M61300*"),
        "{sent}"
    );
}

/// Consent withdrawn and every output at 1000 µs (one lock).
fn zeroed(app: &StationApp) -> bool {
    let core = app.core();
    !core.motor_test.consent && core.motor_test.outputs == [1000; 6]
}

fn xm0_count(fake: &Fake) -> usize {
    std::thread::sleep(Duration::from_millis(50));
    fake.sent_text().matches("Xm0*").count()
}

#[test]
fn motor_test_zeroes_on_leaving_the_panel() {
    let (fake, app) = connected_app();
    let focused = std::rc::Rc::new(std::cell::Cell::new(true));
    let mut h = harness(app, focused);
    h.run();
    start_motor_test(&mut h, &fake);
    h.get_by_label("Plots").click();
    h.run();
    assert_eq!(xm0_count(&fake), 1, "Xm0 on leaving");
    assert!(zeroed(h.state()));
}

#[test]
fn motor_test_zeroes_on_focus_loss() {
    let (fake, app) = connected_app();
    let focused = std::rc::Rc::new(std::cell::Cell::new(true));
    let mut h = harness(app, focused.clone());
    h.run();
    start_motor_test(&mut h, &fake);
    focused.set(false);
    h.run();
    assert_eq!(xm0_count(&fake), 1, "Xm0 on focus loss");
    assert!(zeroed(h.state()));
    // Nothing more goes out while consent is withdrawn.
    let before = fake.sent_text().matches("M1").count();
    focused.set(true);
    for _ in 0..10 {
        h.run();
    }
    assert_eq!(fake.sent_text().matches("M1").count(), before);
}

#[test]
fn motor_test_zeroes_on_disconnect() {
    let (fake, app) = connected_app();
    let focused = std::rc::Rc::new(std::cell::Cell::new(true));
    let mut h = harness(app, focused);
    h.run();
    start_motor_test(&mut h, &fake);
    // Silence: the link is lost after a second; the panel zeroes and says Xm0 while it can.
    let start = std::time::Instant::now();
    while start.elapsed() < Duration::from_secs(3) && h.state().core().motor_test.consent {
        h.run();
        std::thread::sleep(Duration::from_millis(20));
    }
    assert!(
        !h.state().core().motor_test.consent,
        "reset when the link went"
    );
    assert_eq!(h.state().core().motor_test.outputs, [1000; 6]);
    // Disconnecting by hand while testing zeroes as well.
    let (fake2, app2) = connected_app();
    let mut h2 = harness(app2, std::rc::Rc::new(std::cell::Cell::new(true)));
    h2.run();
    start_motor_test(&mut h2, &fake2);
    h2.get_by_label("Disconnect").click();
    h2.run();
    h2.run();
    assert!(zeroed(h2.state()));
    assert_eq!(xm0_count(&fake2), 1, "Xm0 goes out before the link closes");
    assert_eq!(
        xm0_count(&fake),
        1,
        "and when the link was lost (queued for its return)"
    );
}

#[cfg(feature = "simulator")]
#[test]
fn replay_of_a_recording_equals_the_live_session() {
    let dir = std::env::temp_dir().join(format!("hexa-replay-eq-{}", std::process::id()));
    let mut station = hexa_gcs::station::Station::new();
    station.recording_dir = Some(dir.clone());
    station.connect(hexa_gcs::station::LinkTarget::Simulator);
    let start = std::time::Instant::now();
    let mut took_off = false;
    while start.elapsed() < Duration::from_secs(4) {
        station.tick();
        if !took_off && start.elapsed() > Duration::from_millis(1500) {
            took_off = station.send(TokenId::TakeOff, 1).is_ok();
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let path = station.recording_path.clone().expect("recording");
    station.disconnect();
    station.tick();
    let rec = hexa_gcs::recording::Recording::open(&path).expect("open");
    let mut replayed = hexa_gcs::station::Station::new();
    hexa_gcs::replay::replay_all(&mut replayed, &rec);
    let mut compared = 0;
    for id in TokenId::on(hexa_protocol::Link::Downlink) {
        let live: Vec<(f64, f32)> = station.store.series(id).iter().collect();
        let again: Vec<(f64, f32)> = replayed.store.series(id).iter().collect();
        assert_eq!(live, again, "{id:?}");
        compared += live.len();
    }
    assert!(compared > 1000, "{compared} samples compared");
    let cmds = |s: &hexa_gcs::station::Station| {
        s.store
            .commands()
            .iter()
            .filter(|c| c.id != TokenId::Heartbeat)
            .map(|c| (c.id, c.value))
            .collect::<Vec<_>>()
    };
    assert_eq!(cmds(&station), cmds(&replayed));
    assert!(cmds(&replayed).contains(&(TokenId::TakeOff, 1)));
}

/// The tab list (`ui/tabs.rs`) is the one place a tab is added: every tab it names has
/// its own title on the tab bar, in the list's order, is selected by clicking it, and is
/// remembered by the settings (but the motor test, which reopens on the plots).
#[test]
fn every_listed_tab_is_on_the_bar_selectable_and_remembered() {
    let (_fake, mut app) = connected_app();
    let titles: Vec<&'static str> = Tab::ALL
        .iter()
        .map(|t| app.tabs.view_mut(*t).title())
        .collect();
    let mut distinct = titles.clone();
    distinct.sort_unstable();
    distinct.dedup();
    assert_eq!(distinct.len(), Tab::ALL.len(), "{titles:?}");
    let mut h = harness(app, std::rc::Rc::new(std::cell::Cell::new(true)));
    h.run();
    let mut lefts = Vec::new();
    for (tab, title) in Tab::ALL.into_iter().zip(&titles) {
        // The tab bar's buttons are the toggles with the title.
        let button = h
            .query_all_by_label(title)
            .find(|n| n.accesskit_node().toggled().is_some())
            .unwrap_or_else(|| panic!("no tab button {title}"));
        lefts.push(button.accesskit_node().bounding_box().map_or(0.0, |r| r.x0));
        button.click();
        h.run();
        assert_eq!(h.state().layout.tab, tab, "{title}");
        let mut storage = MemStorage::default();
        h.state().settings().save(&mut storage);
        let remembered = Settings::load(Some(&storage)).layout.tab;
        let expected = if tab == Tab::MotorTest {
            Tab::Plots
        } else {
            tab
        };
        assert_eq!(remembered, expected, "{title}");
    }
    assert!(lefts.is_sorted(), "the bar follows the list: {lefts:?}");
}

/// eframe's storage, in memory.
#[derive(Default)]
struct MemStorage(HashMap<String, String>);

impl eframe::Storage for MemStorage {
    fn get_string(&self, key: &str) -> Option<String> {
        self.0.get(key).cloned()
    }
    fn set_string(&mut self, key: &str, value: String) {
        self.0.insert(key.to_owned(), value);
    }
    fn remove_string(&mut self, key: &str) {
        self.0.remove(key);
    }
    fn flush(&mut self) {}
}

#[test]
fn settings_round_trip_through_storage() {
    let mut s = Settings {
        last_link: Some(hexa_gcs::settings::SavedLink::Serial {
            path: "/dev/ttyUSB7".into(),
            baud: 57_600,
        }),
        layout: Layout {
            plot_window_s: 300.0,
            tab: Tab::Joystick,
            show_console: false,
            ..Layout::default()
        },
        ..Settings::default()
    };
    s.mapping.axes[0].2.expo = 0.7;
    s.mapping.axes[1].2.invert = true;
    let mut storage = MemStorage::default();
    s.save(&mut storage);
    assert_eq!(Settings::load(Some(&storage)), s);
    assert_eq!(Settings::load(None), Settings::default());
    // A remembered port that is gone falls back to the simulator with a notice (or,
    // built without one, is waited for).
    let (target, notice) = s.startup_link();
    if cfg!(feature = "simulator") {
        assert_eq!(target, hexa_gcs::station::LinkTarget::Simulator);
    } else {
        assert_eq!(
            target,
            hexa_gcs::station::LinkTarget::Serial {
                path: "/dev/ttyUSB7".into(),
                baud: 57_600
            }
        );
    }
    assert!(notice.is_some_and(|n| n.contains("/dev/ttyUSB7")));
    // The app applies and reports them; it never reopens on the motor test.
    let mut app = StationApp::new(hexa_gcs::station::Station::new());
    app.apply_settings(&s);
    let mut back = app.settings();
    back.last_link = s.last_link.clone();
    assert_eq!(back, s);
    app.layout.tab = Tab::MotorTest;
    assert_eq!(app.settings().layout.tab, Tab::Plots);
}
