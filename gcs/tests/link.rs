//! The link state machine against a fake transport that can be unplugged and replugged.

mod common;

use std::time::{Duration, Instant};

use common::Fake;
use hexa_gcs::link::{LOST_AFTER_S, LinkState};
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
