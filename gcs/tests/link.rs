//! The link state machine against a fake transport that can be unplugged and replugged.

mod common;

use std::time::{Duration, Instant};

use common::Fake;
use hexa_gcs::link::{
    KILL_RESERVE, LOST_AFTER_S, LinkEvent, LinkHandle, LinkState, QueueError, StationClock,
};
use hexa_gcs::station::{LinkTarget, Station};

/// Tick the station until `pred` holds, feeding `[tm…]` tokens while `talking`.
fn until(
    station: &mut Station,
    fake: &Fake,
    talking: bool,
    timeout: f64,
    pred: impl Fn(&Station) -> bool,
) -> Option<f64> {
    let start = Instant::now();
    let mut k = 0u32;
    while start.elapsed().as_secs_f64() < timeout {
        if talking {
            k += 1;
            fake.with(|l| l.to_station.extend(format!("[tm{k}]").bytes()));
        }
        station.tick();
        if pred(station) {
            return Some(start.elapsed().as_secs_f64());
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    None
}

#[test]
fn lost_after_silence_back_when_heard_and_no_stuck_state_after_replugs() {
    let fake = Fake::default();
    fake.with(|l| l.plugged = true);
    let mut station = Station::new();
    station.connect_with(
        Box::new(fake.clone()),
        LinkTarget::Serial {
            path: "fake".into(),
            baud: 115_200,
        },
    );
    assert!(
        until(&mut station, &fake, true, 2.0, |s| s.link_state()
            == LinkState::Connected)
        .is_some()
    );
    // Heartbeats go out at 10 Hz while connected (the station sends them from its tick).
    let before = fake.with(|l| {
        String::from_utf8_lossy(&l.from_station)
            .matches("Hb")
            .count()
    });
    until(&mut station, &fake, true, 0.55, |_| false);
    std::thread::sleep(Duration::from_millis(20));
    let sent = fake.with(|l| {
        String::from_utf8_lossy(&l.from_station)
            .matches("Hb")
            .count()
    }) - before;
    assert!((3..=7).contains(&sent), "{sent} heartbeats in 0.55 s");

    // Silence: Lost after LOST_AFTER_S (0.75 s), not before; the upper bound is loose
    // because a busy machine delays this thread, not the station's logic.
    let t = until(&mut station, &fake, false, 3.0, |s| {
        s.link_state() == LinkState::Lost
    })
    .expect("lost");
    assert!(
        (LOST_AFTER_S - 0.05..2.5).contains(&t),
        "lost after {t:.2} s"
    );
    assert!(
        until(&mut station, &fake, true, 1.0, |s| s.link_state()
            == LinkState::Connected)
        .is_some()
    );

    for round in 0..5 {
        fake.with(|l| l.plugged = false);
        assert!(
            until(&mut station, &fake, false, 2.0, |s| s.link_state()
                == LinkState::Reconnecting)
            .is_some(),
            "round {round}: unplug seen"
        );
        fake.with(|l| l.plugged = true);
        let t = until(&mut station, &fake, true, 3.0, |s| {
            s.link_state() == LinkState::Connected
        })
        .expect("reconnected");
        assert!(t < 2.0, "round {round}: reconnected after {t:.2} s");
    }
    assert_eq!(fake.with(|l| l.opens), 6);
    assert!(
        station.quality.counters.ok > 0,
        "counters continue across reconnects"
    );
    station.disconnect();
    assert_eq!(station.link_state(), LinkState::Disconnected);
}

#[test]
fn a_port_that_is_missing_at_first_is_picked_up_when_it_appears() {
    let fake = Fake::default();
    let mut station = Station::new();
    station.connect_with(
        Box::new(fake.clone()),
        LinkTarget::Serial {
            path: "fake".into(),
            baud: 115_200,
        },
    );
    assert!(
        until(&mut station, &fake, false, 0.5, |s| s.link_state()
            == LinkState::Connecting)
        .is_some()
    );
    fake.with(|l| l.plugged = true);
    assert!(
        until(&mut station, &fake, true, 2.0, |s| s.link_state()
            == LinkState::Connected)
        .is_some()
    );
}

#[test]
fn typed_commands_are_checked_before_anything_is_sent() {
    let fake = Fake::default();
    fake.with(|l| l.plugged = true);
    let mut station = Station::new();
    station.connect_with(
        Box::new(fake.clone()),
        LinkTarget::Serial {
            path: "fake".into(),
            baud: 115_200,
        },
    );
    until(&mut station, &fake, true, 2.0, |s| {
        s.link_state() == LinkState::Connected
    })
    .expect("connected");
    assert!(
        station.send_typed("Ct1;Zz9").is_err(),
        "an unknown token stops the whole line"
    );
    assert_eq!(station.send_typed("Pr4500; Dr800").expect("valid"), 2);
    std::thread::sleep(Duration::from_millis(100));
    station.tick();
    let out = fake.with(|l| String::from_utf8_lossy(&l.from_station).into_owned());
    assert!(!out.contains("Ct1"), "nothing of a bad line is sent: {out}");
    assert!(
        out.contains("Pr4500*") && out.contains("Dr800*"),
        "sent with checksums: {out}"
    );
}

/// Wait (wall time) until the fake's downlink bytes have all been read.
fn drained(fake: &Fake) {
    let start = Instant::now();
    while fake.with(|l| !l.to_station.is_empty()) {
        assert!(
            start.elapsed() < Duration::from_secs(5),
            "the link read it all"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    // The last read's events.
    std::thread::sleep(Duration::from_millis(50));
}

#[test]
fn a_station_that_stops_taking_events_costs_a_bounded_queue_and_what_is_dropped_is_counted() {
    let fake = Fake::default();
    fake.with(|l| l.plugged = true);
    const QUEUE: usize = 500;
    let link =
        LinkHandle::spawn_with_queues(Box::new(fake.clone()), StationClock::new(), None, QUEUE, 8)
            .expect("link thread");
    // 5000 tokens while nobody takes the events.
    let tokens = 5000u64;
    fake.with(|l| {
        for k in 0..tokens {
            l.to_station.extend(format!("[tm{k}]").bytes());
        }
    });
    drained(&fake);
    let queued: Vec<LinkEvent> = link.events.try_iter().collect();
    let drops = link.drops();
    assert!(
        queued.len() <= QUEUE && queued.len() >= QUEUE / 2,
        "{} events held",
        queued.len()
    );
    assert!(matches!(queued[0], LinkEvent::Port { open: true, .. }));
    // Every event is either held or counted: the port's, one per token, one per read.
    assert!(
        queued.len() as u64 + drops.events > tokens,
        "{} held + {} dropped for {tokens} tokens",
        queued.len(),
        drops.events
    );
    assert_eq!(drops.commands, 0);
    // Flooded again, the port's own event still gets through: it has a reserve.
    fake.with(|l| {
        for k in 0..tokens {
            l.to_station.extend(format!("[tm{k}]").bytes());
        }
    });
    drained(&fake);
    fake.with(|l| l.plugged = false);
    std::thread::sleep(Duration::from_millis(100));
    let queued: Vec<LinkEvent> = link.events.try_iter().collect();
    assert!(
        queued
            .iter()
            .any(|e| matches!(e, LinkEvent::Port { open: false, .. })),
        "the unplug reached the station through a full queue"
    );
    assert!(
        link.drops().events > drops.events,
        "the second flood dropped too"
    );
}

#[test]
fn a_port_that_stops_taking_writes_fills_a_bounded_queue_and_sends_then_fail_but_kills() {
    let fake = Fake::default();
    fake.with(|l| {
        l.plugged = true;
        l.writes_stalled = true;
    });
    const QUEUE: usize = 40;
    // What ordinary commands may fill; the rest is the kill's.
    const ORDINARY: usize = QUEUE - KILL_RESERVE;
    let link = LinkHandle::spawn_with_queues(
        Box::new(fake.clone()),
        StationClock::new(),
        None,
        500,
        QUEUE,
    )
    .expect("link thread");
    std::thread::sleep(Duration::from_millis(50));
    let mut results = vec![link.send(b"Hb0;".to_vec())];
    // The thread takes the first into its write, which stalls.
    let start = Instant::now();
    while link.queued_writes() > 0 {
        assert!(
            start.elapsed() < Duration::from_secs(2),
            "the write was taken"
        );
        std::thread::sleep(Duration::from_millis(2));
    }
    let sends = 2 * QUEUE;
    results.extend((1..sends).map(|k| link.send(format!("Hb{k};").into_bytes())));
    let refused = results
        .iter()
        .filter(|r| **r == Err(QueueError::Full))
        .count();
    // One in the stalled write, the ordinary places filled, the rest refused, counted.
    assert_eq!(refused, sends - ORDINARY - 1, "{results:?}");
    assert_eq!(link.drops().commands, refused as u64);
    // A kill still gets in, behind what was queued.
    assert_eq!(link.send_urgent(b"Kk1;".to_vec()), Ok(()));
    // The port takes writes again: everything queued goes out, in order, the kill last.
    fake.with(|l| l.writes_stalled = false);
    let expected: String = (0..=ORDINARY)
        .map(|k| format!("Hb{k};"))
        .chain(["Kk1;".to_owned()])
        .collect();
    let start = Instant::now();
    while fake.with(|l| l.from_station.len()) < expected.len() {
        assert!(
            start.elapsed() < Duration::from_secs(2),
            "queued writes went out"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    let sent = fake.with(|l| String::from_utf8_lossy(&l.from_station).into_owned());
    assert_eq!(sent, expected);
}

#[test]
fn the_station_shows_what_its_link_dropped() {
    let (fake, mut station) = Fake::connected_station();
    // The core stalls (no tick) while the vehicle sends more than the queue holds.
    let tokens = hexa_gcs::link::EVENT_QUEUE as u64 + 10_000;
    fake.with(|l| {
        for k in 0..tokens {
            l.to_station.extend(format!("[tm{}]", k % 1000).bytes());
        }
    });
    drained(&fake);
    station.tick();
    let drops = station.quality.drops;
    assert!(drops.events >= 10_000, "{drops:?}");
    let line = hexa_gcs::monitor::status_line(&station, station.clock.now());
    assert!(
        line.contains(&format!(
            "queue-full-dropped(events={} commands=0)",
            drops.events
        )),
        "{line}"
    );
}

#[test]
fn a_write_queue_full_of_stale_commands_still_takes_the_kill() {
    let (fake, mut station) = Fake::connected_station();
    let start = Instant::now();
    while station.link_state() == LinkState::Connecting {
        station.tick();
        assert!(start.elapsed() < Duration::from_secs(2), "port opened");
        std::thread::sleep(Duration::from_millis(5));
    }
    fake.with(|l| l.writes_stalled = true);
    let refused = (0..2 * hexa_gcs::link::COMMAND_QUEUE as i32)
        .filter(|k| {
            matches!(
                station.send(hexa_protocol::TokenId::Heartbeat, *k),
                Err(hexa_gcs::station::SendError::QueueFull)
            )
        })
        .count();
    assert!(refused > 0, "the queue filled");
    // The kill has places of its own: queued, and repeated until confirmed.
    assert!(station.kill().is_ok(), "the kill was queued");
    assert!(station.kill_pending());
    fake.with(|l| l.writes_stalled = false);
    let start = Instant::now();
    while !fake.sent_text().contains("Kk1*") {
        assert!(
            start.elapsed() < Duration::from_secs(3),
            "the kill went out"
        );
        std::thread::sleep(Duration::from_millis(5));
    }
}
