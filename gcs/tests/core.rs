//! The station core on its own thread, with no window and no frame drawn: heartbeats,
//! the Manual stream and kill repeats keep their rates; a stalled core lets the
//! vehicle's own failsafe act. The rates are held exactly on a driven (manual) clock;
//! on the wall clock, loosely.

mod common;

use std::thread;
use std::time::{Duration, Instant};

use common::Fake;
use hexa_gcs::joystick::{InputEvent, InputSource};
use hexa_gcs::station_core::{CoreThread, GamepadFactory, SharedCore, StationCore};
use hexa_protocol::{FlightMode, TokenId};

/// A gamepad that is plugged in with its sticks centred and the throttle stick at the
/// bottom, then held still.
struct StillPad {
    sent: bool,
}

impl InputSource for StillPad {
    fn poll(&mut self, out: &mut Vec<InputEvent>) {
        if std::mem::replace(&mut self.sent, true) {
            return;
        }
        out.push(InputEvent::Connected {
            device: 0,
            name: "still pad".into(),
        });
        for (axis, value) in [(0, 0.0), (1, -1.0), (2, 0.0), (3, 0.0)] {
            out.push(InputEvent::Axis {
                device: 0,
                axis,
                value,
            });
        }
    }
}

fn still_pad() -> GamepadFactory {
    Box::new(|| Ok(Box::new(StillPad { sent: false }) as Box<dyn InputSource>))
}

/// A fake vehicle: telemetry every 33 ms, `mode(t)` deciding `fm` and `fa`.
fn fake_vehicle(
    fake: Fake,
    run_for: Duration,
    mode: impl Fn(f64) -> (FlightMode, i32) + Send + 'static,
) -> thread::JoinHandle<()> {
    thread::spawn(move || {
        let start = Instant::now();
        while start.elapsed() < run_for {
            let t = start.elapsed().as_secs_f64();
            let (fm, fa) = mode(t);
            let line = format!(
                "[tm{}][fm{}][fa{fa}][ct1500][ff0]",
                (t * 1000.0) as i64,
                fm as i32
            );
            fake.with(|l| l.to_station.extend(line.bytes()));
            thread::sleep(Duration::from_millis(33));
        }
    })
}

/// The stick stream in Manual, as the dictionary groups it (Rx Ry Rz Tc).
fn manual_stream() -> Vec<TokenId> {
    let ids: Vec<TokenId> = TokenId::on(hexa_protocol::Link::Uplink)
        .filter(|t| t.entry().group == hexa_protocol::Group::ManualReference)
        .collect();
    assert_eq!(ids.len(), 4, "{ids:?}");
    ids
}

/// Times (station clock) of every command of `id` the station sent.
fn sent_times(core: &SharedCore, id: TokenId) -> Vec<f64> {
    sent_times_of(&core.lock(), id)
}

fn max_gap(times: &[f64]) -> f64 {
    times.windows(2).map(|w| w[1] - w[0]).fold(0.0, f64::max)
}

/// Sequence numbers of `Hb` as written to the port.
fn heartbeat_seqs(wire: &str) -> Vec<i64> {
    wire.split(';')
        .filter_map(|tok| tok.strip_prefix("Hb"))
        .filter_map(|rest| rest.split('*').next()?.parse().ok())
        .collect()
}

/// The rates themselves are held on a driven clock below, exactly; this is the loose
/// check that the real thing, on the wall clock, keeps them with no frame drawn. Its
/// bounds allow a busy machine's late wake-ups (CI shares its cores), not a lost stream.
#[test]
fn without_a_frame_the_core_thread_keeps_heartbeats_and_the_manual_stream_going() {
    let (fake, station) = Fake::connected_station();
    let core = SharedCore::new(StationCore::new(station));
    let vehicle = fake_vehicle(fake.clone(), Duration::from_secs(6), |_| {
        (FlightMode::Manual, 1)
    });
    let thread = CoreThread::spawn(core.clone(), Some(still_pad())).expect("core thread");
    // No window, no frame: only the core thread runs.
    thread::sleep(Duration::from_secs(5));
    drop(thread);
    let _ = vehicle.join();

    let hb = sent_times(&core, TokenId::Heartbeat);
    let span = hb.last().copied().unwrap_or(0.0) - hb.first().copied().unwrap_or(0.0);
    let rate = (hb.len() as f64 - 1.0) / span;
    println!(
        "heartbeats: {} in {span:.3} s = {rate:.2} Hz, max gap {:.3} s",
        hb.len(),
        max_gap(&hb)
    );
    assert!(span > 4.5, "heartbeats throughout: {span:.2} s");
    assert!((rate - 10.0).abs() < 1.0, "heartbeat rate {rate:.3} Hz");
    assert!(max_gap(&hb) < 0.5, "heartbeat gap {:.3} s", max_gap(&hb));
    let seqs = heartbeat_seqs(&fake.sent_text());
    assert_eq!(seqs.len(), hb.len(), "every heartbeat reached the port");
    assert!(
        seqs.windows(2).all(|w| w[1] == w[0] + 1),
        "sequence numbers consecutive: {seqs:?}"
    );

    // The stick stream in Manual: Rx Ry Rz Tc throughout, near 25 Hz.
    for id in manual_stream() {
        let t = sent_times(&core, id);
        let span = t.last().copied().unwrap_or(0.0) - t.first().copied().unwrap_or(0.0);
        let rate = (t.len() as f64 - 1.0) / span;
        println!(
            "{}: {} sent, {rate:.2} Hz, max gap {:.3} s",
            id.entry().name,
            t.len(),
            max_gap(&t)
        );
        assert!(
            span > 4.5,
            "{} streamed throughout: {span:.2} s",
            id.entry().name
        );
        assert!(
            (rate - 25.0).abs() < 2.5,
            "{} at {rate:.3} Hz",
            id.entry().name
        );
        assert!(
            max_gap(&t) < 0.25,
            "{} gap {:.3} s",
            id.entry().name,
            max_gap(&t)
        );
    }
    let wire = fake.sent_text();
    assert!(
        wire.contains("Tc1000*"),
        "throttle stick at the bottom: {wire:.200}"
    );
}

#[test]
fn a_kill_pressed_before_the_window_stops_repeats_until_the_vehicle_confirms() {
    let (fake, station) = Fake::connected_station();
    let core = SharedCore::new(StationCore::new(station));
    // The vehicle misses the kill for 1.2 s (still flying), then reports Ground, off.
    let vehicle = fake_vehicle(fake.clone(), Duration::from_secs(4), |t| {
        if t < 1.2 {
            (FlightMode::Tracking, 1)
        } else {
            (FlightMode::Ground, 0)
        }
    });
    let thread = CoreThread::spawn(core.clone(), None).expect("core thread");
    thread::sleep(Duration::from_millis(200));
    core.lock().station.kill().expect("kill");
    // From here on no frame is drawn.
    thread::sleep(Duration::from_millis(2500));
    drop(thread);
    let _ = vehicle.join();

    let wire = fake.sent_text();
    let kills = wire.matches("Kk1*").count();
    let times = sent_times(&core, TokenId::Kill);
    println!("kill: {kills} on the wire, sends at {times:.3?}");
    // Three at once, then at 10 Hz until the Ground report (about 1 s later), then none.
    assert!(
        (3 + 8..=3 + 12).contains(&kills),
        "{kills} kills on the wire"
    );
    assert!(max_gap(&times) < 0.2, "repeats kept going: {times:?}");
    let last = times.last().copied().unwrap_or(0.0) - times[0];
    assert!(
        (0.8..1.4).contains(&last),
        "repeats stop once confirmed: last {last:.2} s after the press"
    );
    assert!(!core.lock().station.kill_pending(), "confirmed");
}

#[cfg(feature = "simulator")]
#[test]
fn a_stalled_core_stops_heartbeats_and_the_embedded_vehicle_lands_within_its_second() {
    use hexa_gcs::station::{LinkTarget, Station};
    let mut station = Station::new();
    station.connect(LinkTarget::Simulator);
    let core = SharedCore::new(StationCore::new(station));
    let thread = CoreThread::spawn(core.clone(), None).expect("core thread");
    let wait = |secs: f64, what: &str, pred: &dyn Fn(&Station) -> bool| {
        let start = Instant::now();
        while !pred(&core.lock().station) {
            assert!(start.elapsed().as_secs_f64() < secs, "timed out: {what}");
            thread::sleep(Duration::from_millis(10));
        }
    };
    wait(5.0, "heartbeats answered", &|s| {
        s.store
            .latest_value(TokenId::HeartbeatEcho)
            .is_some_and(|v| v > 10)
    });
    core.lock()
        .station
        .send(TokenId::TakeOff, 1)
        .expect("take off");
    wait(8.0, "Tracking", &|s| s.mode() == Some(FlightMode::Tracking));
    thread::sleep(Duration::from_millis(500));

    let stalled_at = core.lock().station.clock.now();
    let last_hb = sent_times(&core, TokenId::Heartbeat)
        .last()
        .copied()
        .unwrap_or(0.0);
    thread.set_stalled(true);
    thread::sleep(Duration::from_millis(1800));
    let hb_during = sent_times(&core, TokenId::Heartbeat)
        .into_iter()
        .filter(|t| *t > stalled_at)
        .count();
    thread.set_stalled(false);
    // The backlog the link thread stamped on arrival is taken in now.
    wait(2.0, "backlog drained", &|s| {
        s.store.last_time().is_some_and(|t| t > stalled_at + 1.7)
    });
    let c = core.lock();
    let landing_at = c
        .station
        .store
        .series(TokenId::FlightMode)
        .iter()
        .find(|(t, v)| *t > stalled_at && *v == FlightMode::Landing as i32 as f32)
        .map(|(t, _)| t);
    drop(c);
    drop(thread);
    assert_eq!(hb_during, 0, "no heartbeat while the core is stalled");
    let landing_at = landing_at.expect("the vehicle went to Landing on its own");
    let after = landing_at - last_hb;
    println!("Landing reported {after:.3} s after the last heartbeat");
    // The vehicle's link-loss failsafe: 1.0 s after the last valid uplink, plus at most
    // one telemetry cycle, the pipe, and a busy machine.
    assert!(
        (0.95..1.35).contains(&after),
        "Landing {after:.3} s after the last heartbeat"
    );
}

/// A core on a manual clock over a fake port, the port opened at t = 0.
fn driven_core() -> (Fake, hexa_gcs::link::StationClock, StationCore) {
    let fake = Fake::default();
    fake.with(|l| l.plugged = true);
    let clock = hexa_gcs::link::StationClock::manual();
    let mut station = hexa_gcs::station::Station::with_clock(clock.clone());
    station.connect_with(
        Box::new(fake.clone()),
        hexa_gcs::station::LinkTarget::Serial {
            path: "fake".into(),
            baud: 115_200,
        },
    );
    let mut core = StationCore::new(station);
    // Wait (in wall time) until the link thread has opened the port.
    let start = Instant::now();
    while !core.station.is_connected()
        || core.station.link_state() == hexa_gcs::link::LinkState::Connecting
    {
        core.step(clock.now(), &[]);
        assert!(start.elapsed() < Duration::from_secs(2), "port opened");
        thread::sleep(Duration::from_millis(5));
    }
    (fake, clock, core)
}

#[test]
fn on_a_driven_clock_the_manual_stream_sits_exactly_on_its_25_hz_grid() {
    let (fake, clock, mut core) = driven_core();
    // The vehicle reports Manual (the link thread takes it in, in wall time).
    fake.with(|l| {
        l.to_station
            .extend(format!("[fm{}][fa1][ct1500]", FlightMode::Manual as i32).bytes())
    });
    let start = Instant::now();
    while core.station.mode() != Some(FlightMode::Manual) {
        core.step(clock.now(), &[]);
        assert!(start.elapsed() < Duration::from_secs(2), "mode reported");
        thread::sleep(Duration::from_millis(5));
    }
    let mut pad = StillPad { sent: false };
    let mut events = Vec::new();
    // 10 s in steps of 7 ms (not a divisor of 40 ms), the pad read at every step. A
    // millisecond of wall time a step lets the link thread keep up with the writes (its
    // queue is bounded; the stream alone would fill it in 10 s of clock).
    for _ in 0..(10.0f64 / 0.007).round() as u32 {
        clock.advance(0.007);
        events.clear();
        pad.poll(&mut events);
        core.step(clock.now(), &events);
        thread::sleep(Duration::from_millis(1));
    }
    assert_eq!(
        core.station.quality.drops.commands, 0,
        "every write was queued"
    );
    for id in manual_stream() {
        let t = sent_times_of(&core, id);
        let name = id.entry().name;
        // From the first step to the last: 10 s of a 40 ms grid.
        assert!((249..=251).contains(&t.len()), "{name}: {} sent", t.len());
        // Each goes out at the first step on or after its slot, so none is off the
        // first one's 40 ms grid by more than a step: the stream never drifts.
        let first = t[0];
        for (k, at) in t.iter().enumerate() {
            let off = at - (first + k as f64 * 0.04);
            assert!(
                off.abs() <= 0.007 + 1e-6,
                "{name} #{k} at {at:.6} s is {off:.6} s off its slot"
            );
        }
    }
    assert!(
        fake.sent_text().contains("Tc1000*"),
        "throttle stick at the bottom"
    );
}

/// Times of every command of `id` a core sent (no thread).
fn sent_times_of(core: &StationCore, id: TokenId) -> Vec<f64> {
    core.station
        .store
        .commands()
        .iter()
        .filter(|c| c.id == id)
        .map(|c| c.t)
        .collect()
}

#[test]
fn on_a_driven_clock_heartbeats_sit_exactly_on_their_grid_and_a_stall_skips_slots() {
    let (_fake, clock, mut core) = driven_core();
    // 5 s in steps of 7 ms (not a divisor of 100 ms), then a 0.35 s stall, then 2 s more.
    let mut run = |secs: f64| {
        for _ in 0..(secs / 0.007).round() as u32 {
            clock.advance(0.007);
            core.step(clock.now(), &[]);
        }
    };
    run(5.0);
    clock.advance(0.35);
    run(2.0);
    let hb = core
        .station
        .store
        .commands()
        .iter()
        .filter(|c| c.id == TokenId::Heartbeat)
        .map(|c| c.t)
        .collect::<Vec<_>>();
    // Each heartbeat goes out at the first step on or after its slot: never more than
    // one step late, so the grid does not drift. The one exception is the first after
    // the stall, which goes out at once, at the first step after it.
    let first_after_stall = (5.0f64 / 0.007).round() * 0.007 + 0.35 + 0.007;
    let after_stall = hb
        .iter()
        .position(|t| *t > 5.0)
        .expect("heartbeats after the stall");
    assert!(
        (hb[after_stall] - first_after_stall).abs() < 1e-6,
        "at once after the stall: {:.6} s",
        hb[after_stall]
    );
    for t in hb
        .iter()
        .enumerate()
        .filter(|(k, _)| *k != after_stall)
        .map(|(_, t)| t)
    {
        // The manual clock counts whole microseconds.
        let late_us = ((t * 1e6).round() as i64).rem_euclid(100_000);
        assert!(
            late_us <= 7_000,
            "heartbeat at {t:.6} s is {late_us} µs late"
        );
    }
    let gaps: Vec<f64> = hb.windows(2).map(|w| w[1] - w[0]).collect();
    // The stall skipped its slots: one heartbeat at once, then the grid again, no burst
    // of catch-up heartbeats (the one short gap is the rest of that slot).
    let short = gaps.iter().filter(|g| **g < 0.09).count();
    assert!(
        short <= 1 && gaps.iter().all(|g| *g > 0.04),
        "no burst: {gaps:.3?}"
    );
    assert!(gaps.iter().any(|g| *g > 0.3), "the stall shows as one gap");
    // 7.35 s of clock minus the 0.35 s stall's three or four slots.
    assert!((70..=73).contains(&hb.len()), "{} heartbeats", hb.len());
}

/// Issue 31: with a MAVLink bridge attached the core also steps whenever the link or a
/// client rings it. A client flooding the bridge with valid frames as fast as it can
/// must change nothing on the grid: heartbeats at 10 Hz without a gap, the Manual
/// stream at 25 Hz, the gamepad still read — and the thread still stops at once.
#[test]
fn a_flooding_mavlink_client_does_not_hold_off_the_grid_duties() {
    use hexa_gcs::bridge::{Bridge, BridgeConfig, Endpoint, Mode};
    use mavlink::dialects::common::{HEARTBEAT_DATA, MavMessage};

    let (fake, station) = Fake::connected_station();
    let mut core = StationCore::new(station);
    let bridge = Bridge::open(BridgeConfig {
        endpoints: vec![Endpoint {
            mode: Mode::UdpIn,
            addr: "127.0.0.1:0".parse().expect("addr"),
        }],
        commands: false,
        sysid: 1,
        signing_key: None,
    })
    .expect("bridge");
    let to = bridge.local_addrs()[0];
    core.bridge = Some(bridge);
    let core = SharedCore::new(core);
    let vehicle = fake_vehicle(fake.clone(), Duration::from_secs(4), |_| {
        (FlightMode::Manual, 1)
    });
    // The gamepad, counting how often the grid step reads it (every 5 ms: 200 Hz).
    let polls = std::sync::Arc::new(std::sync::atomic::AtomicU64::new(0));
    struct CountingPad(std::sync::Arc<std::sync::atomic::AtomicU64>, StillPad);
    impl InputSource for CountingPad {
        fn poll(&mut self, out: &mut Vec<InputEvent>) {
            self.0.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            self.1.poll(out);
        }
    }
    let p = polls.clone();
    let pad: GamepadFactory = Box::new(move || {
        Ok(Box::new(CountingPad(p, StillPad { sent: false })) as Box<dyn InputSource>)
    });
    let thread = CoreThread::spawn(core.clone(), Some(pad)).expect("core thread");
    let client = std::net::UdpSocket::bind("127.0.0.1:0").expect("client");
    let frame = hexa_gcs::bridge::frame(
        mavlink::MavHeader {
            system_id: 255,
            component_id: 190,
            sequence: 0,
        },
        &MavMessage::HEARTBEAT(HEARTBEAT_DATA::DEFAULT),
    )
    .expect("frame");
    let start = Instant::now();
    let mut sent = 0u64;
    while start.elapsed() < Duration::from_secs(3) {
        if client.send_to(&frame, to).is_ok() {
            sent += 1;
        }
    }
    let poll_rate = polls.load(std::sync::atomic::Ordering::Relaxed) as f64 / 3.0;
    let stopping = Instant::now();
    drop(thread);
    let stop_took = stopping.elapsed();
    let _ = vehicle.join();
    let totals = core.lock().bridge.as_ref().map(|b| b.totals());
    println!("flood: {sent} frames sent in 3 s; bridge {totals:?}; stop took {stop_took:?}");
    assert!(sent > 10_000, "a flood: {sent}");
    println!("gamepad read {poll_rate:.0} times a second");
    assert!(
        poll_rate > 150.0,
        "the grid step kept its pace: {poll_rate:.0} Hz"
    );
    assert!(
        stop_took < Duration::from_millis(500),
        "stopped in {stop_took:?}"
    );
    let hb = sent_times(&core, TokenId::Heartbeat);
    let span = hb.last().copied().unwrap_or(0.0) - hb.first().copied().unwrap_or(0.0);
    let rate = (hb.len() as f64 - 1.0) / span;
    println!("heartbeats {rate:.2} Hz, max gap {:.3} s", max_gap(&hb));
    assert!(span > 2.5, "heartbeats throughout: {span:.2} s");
    assert!((rate - 10.0).abs() < 1.0, "heartbeat rate {rate:.3} Hz");
    assert!(max_gap(&hb) < 0.3, "heartbeat gap {:.3} s", max_gap(&hb));
    for id in manual_stream() {
        let t = sent_times(&core, id);
        let span = t.last().copied().unwrap_or(0.0) - t.first().copied().unwrap_or(0.0);
        let rate = (t.len() as f64 - 1.0) / span;
        assert!(
            span > 2.5 && (rate - 25.0).abs() < 2.5,
            "{} at {rate:.2} Hz over {span:.2} s",
            id.entry().name
        );
    }
}
