//! The tuning assistant against the embedded simulator: a step, its metrics, gains
//! uploaded, confirmed by the echo, and reverted.

use std::time::{Duration, Instant};

use hexa_gcs::station::{LinkTarget, Station};
use hexa_gcs::tuning::{Tuning, thesis_metrics};
use hexa_protocol::{FlightMode, LoopAxis, TokenId};

fn wait(
    station: &mut Station,
    t: &mut Tuning,
    timeout: f64,
    pred: impl Fn(&Station, &Tuning) -> bool,
) -> bool {
    let start = Instant::now();
    while start.elapsed().as_secs_f64() < timeout {
        station.tick();
        let now = station.clock.now();
        t.update(station, now);
        if pred(station, t) {
            return true;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    false
}

#[test]
fn step_metrics_and_gain_upload_through_the_station() {
    let mut station = Station::new();
    station.connect(LinkTarget::Simulator);
    let mut t = Tuning::default();
    assert!(wait(&mut station, &mut t, 3.0, |s, _| s.mode()
        == Some(FlightMode::Ground)));
    wait(&mut station, &mut t, 1.0, |_, _| false);
    station.send(TokenId::TakeOff, 1).expect("send");
    assert!(wait(&mut station, &mut t, 8.0, |s, _| s.mode()
        == Some(FlightMode::Tracking)));
    wait(&mut station, &mut t, 3.0, |_, _| false);
    t.axis = LoopAxis::Pitch;
    t.amplitude = 5.0;
    t.duration_s = 1.0;
    t.run_step(&mut station).expect("step sent");
    assert!(
        wait(&mut station, &mut t, 4.0, |_, t| t
            .runs
            .last()
            .is_some_and(|r| r.info.is_some())),
        "measured"
    );
    let info = t.runs.last().and_then(|r| r.info).expect("metrics");
    println!(
        "station-measured pitch step: rise {:.3} s, overshoot {:.1} %, final {:.2}°",
        info.rise_time, info.overshoot_pct, info.steady_state
    );
    assert!(info.rise_time > 0.05 && info.rise_time < 0.5, "{info:?}");
    assert!((info.steady_state - 5.0).abs() < 2.5, "{info:?}");
    assert!(thesis_metrics(LoopAxis::Pitch).is_some_and(|m| (m.overshoot_pct - 30.88).abs() < 0.1));
    // Wait for the gains in the (slowest) telemetry, then upload new ones.
    assert!(wait(&mut station, &mut t, 3.0, |s, _| {
        Tuning::reported_gains(s, LoopAxis::Pitch)
            .iter()
            .all(Option::is_some)
    }));
    let before = Tuning::reported_gains(&station, LoopAxis::Pitch);
    t.edit = [5.0, 2.0, 0.9];
    t.upload(&mut station).expect("upload");
    assert!(
        wait(&mut station, &mut t, 2.0, |s, t| t.confirmed(s)
            == Some(true)),
        "echo confirms"
    );
    t.revert(&mut station).expect("revert");
    assert!(
        wait(&mut station, &mut t, 2.0, |s, t| t.confirmed(s)
            == Some(true)),
        "revert confirmed"
    );
    assert_eq!(Tuning::reported_gains(&station, LoopAxis::Pitch), before);
    station.kill().expect("kill");
}
