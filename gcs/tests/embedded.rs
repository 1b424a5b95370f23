//! The station against the embedded simulator, in process and in real time.
#![cfg(feature = "simulator")]

use std::time::{Duration, Instant};

use hexa_gcs::link::LinkState;
use hexa_gcs::station::{LinkTarget, Station};
use hexa_protocol::{FlightMode, TokenId};

fn wait(station: &mut Station, timeout: f64, pred: impl Fn(&Station) -> bool) -> bool {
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

#[test]
fn take_off_from_the_command_sender_and_see_tracking() {
    let mut station = Station::new();
    station.connect(LinkTarget::Simulator);
    assert!(wait(&mut station, 3.0, |s| s.link_state()
        == LinkState::Connected
        && s.mode() == Some(FlightMode::Ground)));
    // Let the vehicle's filter settle and hear a heartbeat.
    assert!(wait(&mut station, 3.0, |s| s
        .store
        .latest_value(TokenId::HeartbeatEcho)
        .is_some_and(|v| v > 5)));
    station.send(TokenId::TakeOff, 1).expect("send");
    assert!(
        wait(&mut station, 2.0, |s| s.mode()
            == Some(FlightMode::Preflight)),
        "Preflight confirmed"
    );
    assert!(
        wait(&mut station, 5.0, |s| s.mode()
            == Some(FlightMode::Tracking)),
        "Tracking confirmed"
    );
    assert_eq!(station.store.latest_value(TokenId::Accepted), Some(1));
    assert!(station.quality.counters.dropped() == 0);
    assert!(
        !station.round_trips.is_empty(),
        "heartbeat round trips measured"
    );
    station.kill().expect("kill");
    assert!(wait(&mut station, 2.0, |s| s.mode() == Some(FlightMode::Ground)));
}
