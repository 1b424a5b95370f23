//! Kill is repeated until the vehicle confirms it, and only the operator's next request
//! for motion ends the repeats early.

mod common;

use std::time::{Duration, Instant};

use common::Fake;
use hexa_gcs::kill::{KILL_COPIES, KILL_REPEAT_FOR_S, KILL_REPEAT_S};
use hexa_gcs::station::Station;
use hexa_protocol::{FlightMode, Link, MotorState, TokenId, push_token};

fn tick_for(station: &mut Station, secs: f64) {
    let start = Instant::now();
    while start.elapsed().as_secs_f64() < secs {
        station.tick();
        std::thread::sleep(Duration::from_millis(5));
    }
}

fn kills(fake: &Fake) -> usize {
    fake.sent_text().matches("Kk1*").count()
}

fn report(fake: &Fake, mode: FlightMode, motors: MotorState) {
    let mut b = Vec::new();
    push_token(
        &mut b,
        Link::Downlink,
        TokenId::FlightMode,
        mode as i32,
        true,
    )
    .expect("fm");
    push_token(
        &mut b,
        Link::Downlink,
        TokenId::MotorsArmed,
        motors as i32,
        true,
    )
    .expect("fa");
    fake.with(|l| l.to_station.extend(b));
}

fn flying_station() -> (Fake, Station) {
    let (fake, mut station) = Fake::connected_station();
    report(&fake, FlightMode::Tracking, MotorState::Flying);
    tick_for(&mut station, 0.2);
    assert_eq!(station.mode(), Some(FlightMode::Tracking));
    (fake, station)
}

#[test]
fn kill_goes_out_three_times_and_again_until_the_vehicle_reports_motors_off() {
    let (fake, mut station) = flying_station();
    station.kill().expect("kill");
    std::thread::sleep(Duration::from_millis(30));
    assert_eq!(kills(&fake), KILL_COPIES, "one burst at once");
    assert!(station.kill_pending());
    // The vehicle still says it flies (telemetry sampled before the kill arrived).
    report(&fake, FlightMode::Tracking, MotorState::Flying);
    tick_for(&mut station, 0.35);
    let repeated = kills(&fake) - KILL_COPIES;
    // Three at 10 Hz; fewer only if this thread was held up (the repeats follow the
    // station's clock and never catch up in a burst).
    assert!((1..=4).contains(&repeated), "{repeated} repeats in 0.35 s");
    report(&fake, FlightMode::Ground, MotorState::Off);
    tick_for(&mut station, 0.1);
    assert!(!station.kill_pending(), "confirmed");
    let after = kills(&fake);
    tick_for(&mut station, 0.3);
    assert_eq!(kills(&fake), after, "no repeats once confirmed");
    assert!(station.last_error.is_none());
}

/// Kill sends the station has logged (the burst counts once): synchronous with `tick`,
/// unlike the fake line, which the link thread fills.
fn kills_logged(station: &Station) -> usize {
    station
        .console
        .iter()
        .filter(|l| l.outgoing && l.raw.starts_with("Kk1"))
        .count()
}

#[test]
fn an_unconfirmed_kill_stops_after_two_seconds_and_says_so() {
    let (fake, mut station) = flying_station();
    station.kill().expect("kill");
    // Drive the station's clock by hand, 10 ms a tick, so the count is exact whatever
    // the machine's load: one repeat at each 0.1 s of the grid from the first send,
    // up to the 2 s deadline (the one due at 2.0 s is past it), never more.
    let since = station.clock.now();
    let periods = (KILL_REPEAT_FOR_S / KILL_REPEAT_S).round() as usize;
    let mut repeats_at = Vec::new();
    for tick in 1..=250 {
        let before = kills_logged(&station);
        station.tick_at(since + tick as f64 * 0.01);
        if kills_logged(&station) > before {
            repeats_at.push(tick);
        }
    }
    assert!(!station.kill_pending());
    let expected: Vec<usize> = (1..periods).map(|k| k * 10).collect();
    assert_eq!(
        repeats_at, expected,
        "ticks (10 ms) at which a repeat went out"
    );
    // Every one of them reached the line: the first burst plus one per repeat.
    let want = KILL_COPIES + expected.len();
    let start = Instant::now();
    while kills(&fake) < want && start.elapsed() < Duration::from_secs(2) {
        std::thread::sleep(Duration::from_millis(5));
    }
    std::thread::sleep(Duration::from_millis(50));
    assert_eq!(kills(&fake), want, "{}", fake.sent_text());
    assert!(
        station
            .last_error
            .as_deref()
            .is_some_and(|e| e.contains("kill not confirmed")),
        "{:?}",
        station.last_error
    );
}

#[test]
fn taking_off_again_ends_the_repeats_so_a_late_repeat_cannot_kill_it() {
    let (fake, mut station) = flying_station();
    station.kill().expect("kill");
    tick_for(&mut station, 0.15);
    station.send(TokenId::TakeOff, 1).expect("take off");
    assert!(!station.kill_pending());
    let after = kills(&fake);
    tick_for(&mut station, 0.4);
    assert_eq!(kills(&fake), after, "no kill after the take-off");
    // Manual references do not count as a new request: the joystick keeps sending them.
    station.kill().expect("kill");
    station.send(TokenId::ManualThrottle, 1000).expect("Tc");
    assert!(station.kill_pending());
}
