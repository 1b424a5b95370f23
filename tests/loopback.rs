//! Station ↔ vehicle over real pseudo-terminals: a mission, corruption, link loss,
//! unplug/replug, a crash while recording, a terminal user's bad input, and the
//! heartbeat round trip. Each test owns its ptys and processes (they run in parallel);
//! children are killed when a test ends, also when it fails.

mod support;

use std::fs::File;
use std::io::{BufRead, BufReader, Read, Write};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use hexa_gcs::link::LinkState;
use hexa_gcs::recording::{Recording, Tail};
use hexa_gcs::station::{LinkTarget, Station};
use hexa_protocol::{Decoder, FlightMode, RejectReason, TokenId};
use support::{Proc, Pty, Relay, SIM_CAMERA, bin, percentile, sim_pty, temp_dir, wait_for};

fn serial(path: impl Into<String>) -> LinkTarget {
    LinkTarget::Serial {
        path: path.into(),
        baud: 115_200,
    }
}

fn mode_is(m: FlightMode) -> impl Fn(&Station) -> bool {
    move |s| s.mode() == Some(m)
}

#[test]
fn mission_over_a_pty_and_its_recording_replays_the_same() {
    let dir = temp_dir("mission");
    // The vehicle serves on a pty slave; the relay carries its master to the station.
    let vehicle_pty = Pty::open();
    let _sim = Proc(
        Command::new(bin("hexa-sim"))
            .args([
                "serve",
                "--port",
                &vehicle_pty.path,
                "--seed",
                "11",
                "--speed",
                "2",
            ])
            .args(SIM_CAMERA)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .expect("hexa-sim serve"),
    );
    let relay = Relay::start(vehicle_pty.master.try_clone().expect("dup"), &dir);
    let mut station = Station::new();
    station.recording_dir = Some(dir.clone());
    station.connect(serial(relay.station_path.display().to_string()));
    assert!(
        wait_for(&mut station, 5.0, |s| s.link_state()
            == LinkState::Connected
            && s.mode() == Some(FlightMode::Ground))
        .is_some()
    );
    wait_for(&mut station, 1.0, |_| false); // heartbeats reach the vehicle
    station.send(TokenId::TakeOff, 1).expect("send");
    assert!(
        wait_for(&mut station, 3.0, mode_is(FlightMode::Preflight)).is_some(),
        "Preflight confirmed"
    );
    assert!(
        wait_for(&mut station, 5.0, mode_is(FlightMode::Tracking)).is_some(),
        "Tracking confirmed"
    );
    wait_for(&mut station, 2.0, |_| false);
    station.send(TokenId::Proceed, 1).expect("send");
    assert!(
        wait_for(&mut station, 2.0, |s| s.store.latest_value(TokenId::SetX)
            == Some(-1250))
        .is_some(),
        "proceed seen in qx"
    );
    station.send(TokenId::Retreat, 1).expect("send");
    assert!(
        wait_for(&mut station, 2.0, |s| s.store.latest_value(TokenId::SetX)
            == Some(-1500))
        .is_some(),
        "retreat seen in qx"
    );
    station.send(TokenId::Land, 1).expect("send");
    assert!(wait_for(&mut station, 2.0, mode_is(FlightMode::Landing)).is_some());
    assert!(
        wait_for(&mut station, 10.0, mode_is(FlightMode::Ground)).is_some(),
        "landed"
    );
    let path = station.recording_path.clone().expect("recording");
    station.disconnect();
    drop(relay);
    let rec = Recording::open(&path).expect("recording reads");
    assert_eq!(rec.tail, Tail::Clean);
    let mut replayed = Station::new();
    hexa_gcs::replay::replay_all(&mut replayed, &rec);
    let mut samples = 0;
    for id in TokenId::on(hexa_protocol::Link::Downlink) {
        let a: Vec<(f64, f32)> = station.store.series(id).iter().collect();
        let b: Vec<(f64, f32)> = replayed.store.series(id).iter().collect();
        assert_eq!(a, b, "{id:?}");
        samples += a.len();
    }
    println!(
        "mission: {samples} samples, replayed identically; {} commands",
        station.store.commands().len()
    );
}

#[test]
fn one_percent_byte_corruption_both_ways_for_a_simulated_minute() {
    // Real time (×1): the vehicle's 1 s link-loss timeout is then ten of the station's
    // 10 Hz heartbeats, and a second of wall time. At ×2 (five heartbeats, half a
    // second) a loaded CI machine stalling the test's threads for half a second made the
    // vehicle land mid-minute (seen once in four runs with seven tests in parallel).
    let (_sim, path) = sim_pty(&["--strict", "--fault", "byte-error=0.01", "--seed", "5"]);
    let mut station = Station::new();
    station.connect(serial(path));
    assert!(wait_for(&mut station, 5.0, |s| s.mode() == Some(FlightMode::Ground)).is_some());
    // A corrupted command is refused by the vehicle; the operator (here: the test) tries again.
    let mut tries = 0;
    while station.mode() != Some(FlightMode::Preflight)
        && station.mode() != Some(FlightMode::Tracking)
        && tries < 5
    {
        station.send(TokenId::TakeOff, 1).expect("send");
        tries += 1;
        wait_for(&mut station, 1.0, |s| {
            matches!(s.mode(), Some(FlightMode::Preflight | FlightMode::Tracking))
        });
    }
    assert!(
        wait_for(&mut station, 5.0, mode_is(FlightMode::Tracking)).is_some(),
        "tracking despite corruption"
    );
    // A simulated minute: every accepted value must be plausible.
    let mut last_tm = 0;
    let mut tm_seen = 0;
    let start = Instant::now();
    let minute_from = station.clock.now();
    let mut checked_tokens = 0;
    while start.elapsed() < Duration::from_secs(60) {
        station.tick();
        if let Some(tm) = station.store.latest_value(TokenId::Clock)
            && tm != last_tm
        {
            assert!(
                tm > last_tm,
                "vehicle clock went back: {last_tm} → {tm} (a wrong value was accepted)"
            );
            last_tm = tm;
            tm_seen += 1;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    for id in [TokenId::Cell1, TokenId::Cell4, TokenId::PackVoltage] {
        let mut checked = 0;
        for (_, v) in station.store.series(id).iter() {
            let v = f64::from(v);
            let ok = if id == TokenId::PackVoltage {
                (18.0..26.0).contains(&v)
            } else {
                (3.0..4.3).contains(&v)
            };
            assert!(ok, "{id:?} = {v}: a corrupted value was accepted");
            checked += 1;
        }
        // The battery tier goes out about once a simulated second: a minute of it, less
        // what corruption dropped, must have been checked, not an empty series.
        assert!(checked >= 20, "only {checked} values of {id:?} checked");
        checked_tokens += checked;
    }
    let mut modes_checked = 0;
    for (t, m) in station
        .store
        .series(TokenId::FlightMode)
        .iter()
        .filter(|(t, _)| *t >= minute_from)
    {
        assert!(m == 2.0, "mode {m} at {t:.2} s while tracking");
        modes_checked += 1;
    }
    assert!(modes_checked >= 100, "only {modes_checked} modes checked");
    // 60 Hz of cycles on the wire; this thread samples the newest only when it runs, so
    // the bound is loose (a busy machine delays it), but never nothing.
    assert!(tm_seen >= 100, "only {tm_seen} cycles seen");
    assert_eq!(station.mode(), Some(FlightMode::Tracking), "still flying");
    let c = station.quality.counters;
    let vehicle_rejected = station.store.latest_value(TokenId::Rejected).unwrap_or(0);
    println!(
        "corruption: station ok {} dropped {} (syntax {} overflow {} checksum {} unknown {} range {}) noise {}; vehicle rejected {vehicle_rejected}; {tm_seen} cycles, {checked_tokens} battery values checked",
        c.ok,
        c.dropped(),
        c.syntax,
        c.overflow,
        c.checksum,
        c.unknown,
        c.range,
        c.noise
    );
    assert!(c.dropped() > 100, "the station counted what it dropped");
    assert!(vehicle_rejected > 10, "the vehicle counted what it dropped");
    // One press: the station repeats the kill until the vehicle confirms it.
    station.kill().expect("kill");
    let t = wait_for(&mut station, 3.0, |s| {
        s.mode() == Some(FlightMode::Ground) && !s.kill_pending()
    });
    println!("corruption: one kill press obeyed and confirmed after {t:?} s");
    assert!(t.is_some(), "kill obeyed");
}

#[test]
fn link_loss_while_tracking_lands_and_the_picture_comes_back() {
    let dir = temp_dir("linkloss");
    let (_sim, path) = sim_pty(&["--seed", "8", "--speed", "2"]);
    let relay = Relay::to_path(&path, &dir);
    let mut station = Station::new();
    station.connect(serial(relay.station_path.display().to_string()));
    assert!(wait_for(&mut station, 5.0, |s| s.mode() == Some(FlightMode::Ground)).is_some());
    wait_for(&mut station, 1.0, |_| false);
    station.send(TokenId::TakeOff, 1).expect("send");
    assert!(wait_for(&mut station, 8.0, mode_is(FlightMode::Tracking)).is_some());
    wait_for(&mut station, 2.0, |_| false);
    let cut = station.clock.now();
    relay
        .link_up
        .store(false, std::sync::atomic::Ordering::Relaxed);
    // Wall-clock waits only loosely (a busy machine delays this thread); the figure that
    // matters is read off the station's own clock, stamped by its link thread.
    let t = wait_for(&mut station, 5.0, |s| s.link_state() == LinkState::Lost)
        .expect("link lost shown");
    let heard = station.quality.last_heard.expect("heard before the cut");
    println!(
        "link loss: last byte {:.3} s after the cut, shown lost from {:.2} s after it (this thread saw it after {t:.2} s)",
        heard - cut,
        heard + hexa_gcs::link::LOST_AFTER_S - cut
    );
    assert!(heard - cut < 0.2, "bytes kept coming after the cut");
    assert_eq!(
        station.link_state_at(cut + 1.0),
        LinkState::Lost,
        "link lost shown within 1 s"
    );
    assert_eq!(
        station.link_state_at(heard + 0.5),
        LinkState::Connected,
        "not lost before the vehicle was silent for half a second"
    );
    // The vehicle lands on its own (at ×2: 1 s to notice, ~4 s to descend).
    wait_for(&mut station, 6.0, |_| false);
    relay
        .link_up
        .store(true, std::sync::atomic::Ordering::Relaxed);
    let back = wait_for(&mut station, 3.0, |s| {
        s.link_state() == LinkState::Connected
    })
    .expect("picture back");
    assert!(
        wait_for(&mut station, 2.0, mode_is(FlightMode::Ground)).is_some(),
        "landed by itself: {:?}",
        station.mode()
    );
    println!(
        "link loss: picture back {back:.2} s after the link returned; mode {:?}",
        station.mode()
    );
}

#[test]
fn unplug_and_replug_under_the_station() {
    let dir = temp_dir("replug");
    let (_sim, path) = sim_pty(&["--seed", "4"]);
    let relay = Relay::to_path(&path, &dir);
    let mut station = Station::new();
    station.connect(serial(relay.station_path.display().to_string()));
    assert!(
        wait_for(&mut station, 5.0, |s| s.link_state()
            == LinkState::Connected)
        .is_some()
    );
    for round in 0..3 {
        let ok_before = station.quality.counters.ok;
        relay
            .replug
            .store(true, std::sync::atomic::Ordering::Relaxed);
        assert!(
            wait_for(&mut station, 3.0, |s| s.link_state()
                != LinkState::Connected)
            .is_some(),
            "round {round}: unplug seen"
        );
        // Time from the new port appearing to the station hearing the vehicle.
        assert!(
            wait_for(&mut station, 3.0, |_| !relay
                .unplugged
                .load(std::sync::atomic::Ordering::Relaxed))
            .is_some()
        );
        let t = wait_for(&mut station, 4.0, |s| {
            s.link_state() == LinkState::Connected
        })
        .expect("reconnected");
        println!("replug round {round}: reconnected {t:.2} s after the port came back");
        assert!(t <= 2.0, "round {round}: {t:.2} s");
        wait_for(&mut station, 0.3, |_| false);
        assert!(station.quality.counters.ok > ok_before, "counters continue");
    }
    assert_eq!(station.mode(), Some(FlightMode::Ground));
}

#[test]
fn monitor_killed_mid_recording_loses_at_most_half_a_second() {
    let dir = temp_dir("crash");
    let (_sim, path) = sim_pty(&["--seed", "2"]);
    let mut monitor = Proc(
        Command::new(bin("hexa-gcs"))
            .args(["monitor", "--port", &path])
            .env("HEXA_GCS_DATA_DIR", &dir)
            .stdout(Stdio::piped())
            .stderr(Stdio::null())
            .spawn()
            .expect("hexa-gcs monitor"),
    );
    // Each status line carries the monitor's clock: pin it to ours.
    let mut lines = BufReader::new(monitor.0.stdout.take().expect("stdout")).lines();
    let mut offset = f64::NAN;
    let start = Instant::now();
    for _ in 0..3 {
        let line = lines.next().expect("a status line").expect("utf-8");
        let t: f64 = line
            .split_whitespace()
            .next()
            .and_then(|w| w.strip_prefix("t="))
            .and_then(|v| v.parse().ok())
            .expect("t=");
        offset = start.elapsed().as_secs_f64() - t; // our time = their time + offset (upper bound)
        assert!(line.contains("link=connected"), "{line}");
    }
    std::thread::sleep(Duration::from_millis(370));
    let kill_at = start.elapsed().as_secs_f64() - offset;
    nix::sys::signal::kill(
        nix::unistd::Pid::from_raw(monitor.0.id() as i32),
        nix::sys::signal::Signal::SIGKILL,
    )
    .expect("kill -9");
    let _ = monitor.0.wait();
    let file = std::fs::read_dir(dir.join("recordings"))
        .expect("recordings")
        .flatten()
        .next()
        .expect("a recording")
        .path();
    let rec = Recording::open(&file).expect("reads back");
    let last = rec.records.last().map(|r| r.t).expect("records");
    let lost = kill_at - last;
    println!(
        "crash: last record {last:.3} s, killed at ≤{kill_at:.3} s → lost ≤ {lost:.3} s; tail {:?}",
        rec.tail
    );
    assert!(lost <= 0.5, "lost {lost:.3} s");
    // The station's tools read it too, truncated tail or not.
    let out = Command::new(bin("hexa-gcs"))
        .arg("export")
        .arg(&file)
        .arg(dir.join("crash.csv"))
        .output()
        .expect("export");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// A person at a terminal (raw pty, no station, no heartbeats).
struct Terminal {
    port: File,
    dec: Decoder,
    last: std::collections::HashMap<TokenId, i32>,
    /// Every (token, value) ever received: a value shown only briefly is still seen.
    seen: std::collections::HashSet<(TokenId, i32)>,
}

impl Terminal {
    fn open(path: &str) -> Terminal {
        let port = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .open(path)
            .expect("open pty");
        support::make_raw(&port);
        support::set_nonblocking(&port);
        Terminal {
            port,
            dec: Decoder::downlink(),
            last: Default::default(),
            seen: Default::default(),
        }
    }

    /// Type a line and wait for its answer: the accepted or rejected count moving (the
    /// vehicle answers every command at once; a busy machine may take a while).
    fn type_line(&mut self, text: &str) -> (i32, i32, i32) {
        let before = self.get(TokenId::Accepted) + self.get(TokenId::Rejected);
        self.port.write_all(text.as_bytes()).expect("type");
        let answered = self.listen_until(5.0, |t| {
            t.get(TokenId::Accepted) + t.get(TokenId::Rejected) > before
        });
        assert!(answered, "{text:?} not answered");
        // Anything else it caused (a second rejection would show in the next answer).
        self.listen(0.1);
        (
            self.get(TokenId::Accepted),
            self.get(TokenId::Rejected),
            self.get(TokenId::RejectCode),
        )
    }

    fn get(&self, id: TokenId) -> i32 {
        self.last.get(&id).copied().unwrap_or(0)
    }

    fn listen(&mut self, secs: f64) {
        self.listen_until(secs, |_| false);
    }

    /// Read telemetry until `pred` holds (`true`) or `secs` pass (`false`).
    fn listen_until(&mut self, secs: f64, pred: impl Fn(&Terminal) -> bool) -> bool {
        let end = Instant::now() + Duration::from_secs_f64(secs);
        let mut buf = [0u8; 2048];
        while Instant::now() < end {
            if pred(self) {
                return true;
            }
            if let Ok(n) = self.port.read(&mut buf) {
                let (last, seen) = (&mut self.last, &mut self.seen);
                self.dec.feed(&buf[..n], |r| {
                    if let Ok(t) = r {
                        last.insert(t.id, t.value);
                        seen.insert((t.id, t.value));
                    }
                });
            }
            std::thread::sleep(Duration::from_millis(2));
        }
        pred(self)
    }
}

#[test]
fn a_terminal_user_typing_bad_input() {
    let (_sim, path) = sim_pty(&["--seed", "6"]);
    let mut term = Terminal::open(&path);
    term.listen(0.5);
    let cases: [(&str, RejectReason); 6] = [
        ("hello there;", RejectReason::Syntax),
        ("Rx9999;", RejectReason::Range),
        ("Qq1;", RejectReason::Unknown),
        ("Cl1;", RejectReason::WrongState),
        ("M11111111111111111111111111111;", RejectReason::Syntax),
        ("M11200;", RejectReason::WrongState),
    ];
    let mut rejected = 0;
    for (text, reason) in cases {
        let (_, kr, ke) = term.type_line(text);
        rejected += 1;
        assert_eq!(kr, rejected, "{text:?} counted");
        assert_eq!(ke, reason as i32, "{text:?}");
    }
    assert_eq!(
        term.get(TokenId::FlightMode),
        FlightMode::Ground as i32,
        "nothing acted on"
    );
    // Take off without heartbeats: the precondition refuses it.
    let (_, _, ke) = term.type_line("Ct1;");
    assert_eq!(ke, RejectReason::Precondition as i32);
    // Inside motor test the thesis's bare command works.
    let (ka, _, _) = term.type_line("Xm1;");
    assert_eq!(ka, 1);
    let (ka, _, _) = term.type_line("M11200;");
    assert_eq!(ka, 2, "M11200; accepted in motor test");
    assert!(
        term.listen_until(2.0, |t| t.seen.contains(&(TokenId::Motor1, 1200))),
        "motor 1 at {}",
        term.get(TokenId::Motor1)
    );
    term.type_line("Xm0;");
    assert!(
        term.listen_until(2.0, |t| t.get(TokenId::Motor1) == 1000),
        "motor 1 back at {}",
        term.get(TokenId::Motor1)
    );
}

#[test]
fn heartbeat_round_trip_at_115200_with_full_telemetry() {
    let (_sim, path) = sim_pty(&["--seed", "9"]);
    let mut station = Station::new();
    station.connect(serial(path));
    assert!(
        wait_for(&mut station, 5.0, |s| s.link_state()
            == LinkState::Connected)
        .is_some()
    );
    wait_for(&mut station, 1.0, |_| false); // heartbeats reach the vehicle
    station.send(TokenId::TakeOff, 1).expect("send");
    // Full telemetry is the flying vehicle's: the round trips are measured in Tracking.
    assert!(
        wait_for(&mut station, 8.0, mode_is(FlightMode::Tracking)).is_some(),
        "the take-off was obeyed: mode {:?}",
        station.mode()
    );
    wait_for(&mut station, 12.0, |_| false);
    let mut rtt: Vec<f64> = station.round_trips.iter().map(|s| s * 1000.0).collect();
    rtt.sort_by(f64::total_cmp);
    let (p50, p99) = (percentile(&rtt, 0.5), percentile(&rtt, 0.99));
    let load = station
        .store
        .latest_value(TokenId::TelemetryLoad)
        .unwrap_or(0);
    println!(
        "heartbeat round trip over a pty at 115200: n={} p50 {p50:.1} ms p99 {p99:.1} ms (telemetry load {load} %)",
        rtt.len()
    );
    assert!(rtt.len() > 80, "{} round trips", rtt.len());
    // Loosely: the goal (p99 ≤ 30 ms) is a benchmark figure (docs/PERFORMANCE.md). Two
    // busy loops on a 2-core machine pushed p99 to 0.8–1.7 s while p50 stayed at 3 ms:
    // the tail measures the machine, so only the median is asserted (an echo held back
    // to a later telemetry cycle, 33 ms, would fail it).
    assert!(p50 < 30.0, "p50 {p50:.1} ms");
}
