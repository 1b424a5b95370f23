//! The tuning assistant against the embedded simulator: a step, its metrics, gains
//! uploaded, confirmed by the echo, and reverted; and against a scripted vehicle whose
//! telemetry arrives smoothly or in bursts.

mod common;

use std::time::Duration;

use hexa_gcs::link::LinkEvent;
use hexa_protocol::Token;

use hexa_gcs::station::Station;
use hexa_gcs::tuning::Tuning;
use hexa_protocol::{LoopAxis, TokenId};
// The embedded simulator's test only.
#[cfg(feature = "simulator")]
use {
    hexa_gcs::station::LinkTarget, hexa_gcs::tuning::thesis_metrics, hexa_protocol::FlightMode,
    std::time::Instant,
};

#[cfg(feature = "simulator")]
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

#[cfg(feature = "simulator")]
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
    let run = t.runs.last().expect("a run");
    assert!(
        run.t_step.is_some(),
        "the step was seen in the vehicle's reference"
    );
    assert!(
        run.response.len() > 20,
        "{} response samples",
        run.response.len()
    );
    let info = run.info.expect("metrics");
    println!(
        "station-measured pitch step: rise {:.3} s, overshoot {:.1} %, final {:.2}°",
        info.rise_time, info.overshoot_pct, info.steady_state
    );
    assert!(info.rise_time > 0.05 && info.rise_time < 0.5, "{info:?}");
    // The loop sees the step from wherever the position loop had the reference (held at
    // its last output, which moves by degrees a cycle while the vehicle settles), so the
    // change in pitch is not 5° but what the reference asked: at the step's end the
    // pitch is where the reference is, and the reference is 5° above its held base.
    let before_end = |s: &[[f64; 2]]| {
        s.iter()
            .rev()
            .find(|p| p[0] <= 0.98)
            .map(|p| p[1])
            .expect("a sample before the end")
    };
    let (pitch_end, reference_end) = (before_end(&run.response), before_end(&run.setpoint));
    println!("at the step's end: pitch {pitch_end:.2}°, reference {reference_end:.2}°");
    assert!(
        (pitch_end - reference_end).abs() < 1.0,
        "pitch {pitch_end:.2}° vs reference {reference_end:.2}°"
    );
    let during: Vec<f64> = run
        .setpoint
        .iter()
        .filter(|p| (0.0..0.98).contains(&p[0]))
        .map(|p| p[1])
        .collect();
    assert!(
        during.iter().all(|r| (r - reference_end).abs() < 0.01),
        "the reference held during an attitude step: {during:?}"
    );
    // `sr` dated the step: the first sample after it already carries it.
    let first_after = run.setpoint.iter().find(|p| p[0] > 0.0).expect("after");
    assert!(
        (first_after[1] - reference_end).abs() < 0.01,
        "{first_after:?}"
    );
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

/// Telemetry cycles of a scripted vehicle at 30 Hz from vehicle time 10 s: the pitch
/// reference steps by 5° at 10.5 s and the pitch follows the thesis's identified loop,
/// sampled from its exact step response. Before the step the reference may jitter by
/// ±`jitter`° from cycle to cycle (a restless position loop); `sr` is reported when
/// `running` is set.
fn scripted_cycles(running: bool, jitter: f64) -> Vec<(f64, Vec<(TokenId, f64)>)> {
    let tf = hexa_gcs::stepinfo::TransferFunction::new(&[101.0], &[1.0, 6.848, 95.52]).expect("tf");
    let at = |dt: f64| if dt <= 0.0 { 0.0 } else { tf.step_at(dt) };
    (0..60)
        .map(|k| {
            let tv = 10.0 + k as f64 / 30.0;
            let stepped = (10.5..11.5).contains(&tv);
            let wobble = if k % 2 == 0 { jitter } else { -jitter };
            let reference = if stepped { 5.0 } else { wobble };
            let mut cycle = vec![
                (TokenId::Clock, tv),
                (TokenId::RefPitch, reference),
                (TokenId::EstPitch, 5.0 * at(tv - 10.5)),
            ];
            if running {
                let code = if stepped { LoopAxis::Pitch.code() } else { 0 };
                cycle.push((TokenId::StepRunning, f64::from(code)));
            }
            (tv, cycle)
        })
        .collect()
}

/// Run one step against the scripted vehicle, each cycle arriving at `arrival(k)` in
/// station time, and return the run.
fn scripted_step(
    cycles: &[(f64, Vec<(TokenId, f64)>)],
    arrival: impl Fn(usize) -> f64,
) -> hexa_gcs::tuning::StepRun {
    let (_fake, mut station) = common::Fake::connected_station();
    let mut t = Tuning {
        axis: LoopAxis::Pitch,
        amplitude: 5.0,
        duration_s: 1.0,
        ..Tuning::default()
    };
    let feed = |station: &mut Station, at: f64, tokens: &[(TokenId, f64)]| {
        for (id, v) in tokens {
            let tok = Token::new(*id, id.entry().from_physical(*v).expect("in range"));
            station.apply(LinkEvent::Decoded {
                t: at,
                result: Ok(tok),
            });
        }
    };
    // One cycle before the step so the station knows the vehicle's clock.
    feed(&mut station, 0.0, &cycles[0].1);
    t.run_step(&mut station).expect("sent");
    let t_sent = t.runs[0].t_sent;
    for (k, (_, tokens)) in cycles.iter().enumerate().skip(1) {
        let at = t_sent + arrival(k);
        feed(&mut station, at, tokens);
        t.update(&mut station, at);
    }
    t.runs.pop().expect("the run")
}

#[test]
fn a_step_is_measured_in_vehicle_time_however_the_telemetry_arrives() {
    let cycles = scripted_cycles(false, 0.0);
    let smooth = scripted_step(&cycles, |k| k as f64 / 30.0 + 0.005);
    // Bursts: ten cycles at once, up to a third of a second late.
    let bursty = scripted_step(&cycles, |k| (k / 10 + 1) as f64 * 10.0 / 30.0);
    let a = smooth.info.expect("smooth measured");
    let b = bursty.info.expect("bursty measured");
    println!("smooth {a:?}\nbursty {b:?}");
    assert_eq!(a, b, "the same response, whenever it arrived");
    assert_eq!(smooth.t_step, bursty.t_step);
    // The step lies between the cycles at 10.4667 s and 10.5 s.
    let t_step = smooth.t_step.expect("step seen");
    assert!((t_step - (10.5 - 1.0 / 60.0)).abs() < 1e-3, "{t_step}");
    // Against the same loop sampled every millisecond over the same window: sampling at
    // 30 Hz costs at most a cycle in time and a little of the peak.
    let tf = hexa_gcs::stepinfo::TransferFunction::new(&[101.0], &[1.0, 6.848, 95.52]).expect("tf");
    let last = 10.0 + 44.0 / 30.0; // the last cycle before the step ends (11.483 s)
    let dense_t: Vec<f64> = (0..)
        .map(|i| 10.5 + f64::from(i) * 0.001)
        .take_while(|t| *t <= last)
        .collect();
    let dense_y: Vec<f64> = dense_t.iter().map(|t| 5.0 * tf.step_at(t - 10.5)).collect();
    let exact = hexa_gcs::stepinfo::from_samples(&dense_t, &dense_y, 10.5).expect("dense");
    println!("dense  {exact:?}");
    assert!((a.rise_time - exact.rise_time).abs() < 1.0 / 30.0, "{a:?}");
    assert!((a.overshoot_pct - exact.overshoot_pct).abs() < 5.0, "{a:?}");
    assert!((a.peak_time - exact.peak_time).abs() < 1.0 / 30.0, "{a:?}");
    assert!((a.steady_state - exact.steady_state).abs() < 0.01, "{a:?}");
}

#[test]
fn the_vehicles_step_report_dates_the_step_where_the_reference_jitters() {
    let exact = 10.5 - 1.0 / 60.0;
    let smooth = |k: usize| k as f64 / 30.0 + 0.005;
    // Without `sr`, a position loop moving the reference by 3° a cycle looks like the
    // 5° step: the fallback dates it too early (the documented limit of the fallback).
    let fooled = scripted_step(&scripted_cycles(false, 3.0), smooth);
    assert!(
        fooled.t_step.is_some_and(|t| t < exact - 0.01),
        "{:?}",
        fooled.t_step
    );
    // With `sr` the vehicle says which cycle had the step.
    let told = scripted_step(&scripted_cycles(true, 3.0), smooth);
    let t = told.t_step.expect("step seen");
    assert!((t - exact).abs() < 1e-3, "{t}");
    let calm = scripted_step(&scripted_cycles(false, 0.0), smooth);
    assert_eq!(
        told.info, calm.info,
        "the same metrics as without the jitter"
    );
}

#[test]
fn a_step_the_vehicle_never_applies_is_reported_not_measured() {
    let (_fake, mut station) = common::Fake::connected_station();
    let mut t = Tuning::default();
    t.run_step(&mut station).expect("sent");
    assert_eq!(
        t.run_step(&mut station).expect_err("one at a time"),
        "a step is still being measured"
    );
    let t_sent = t.runs[0].t_sent;
    t.update(&mut station, t_sent + 1.0);
    assert!(t.runs[0].is_measuring());
    t.update(&mut station, t_sent + 10.0);
    let run = &t.runs[0];
    assert!(run.info.is_none());
    assert!(
        run.failure
            .as_deref()
            .is_some_and(|f| f.contains("did not apply")),
        "{run:?}"
    );
    assert!(station.capture().is_none(), "capture released");
    t.run_step(&mut station).expect("the next step may run");
}

#[test]
fn the_gain_editor_never_uploads_zeros_or_another_loops_gains() {
    use hexa_protocol::GainTerm;
    let (fake, mut station) = common::Fake::connected_station();
    let mut t = Tuning::default();
    let report = |station: &mut Station, axis: LoopAxis, gains: [f64; 3]| {
        for (term, g) in [GainTerm::P, GainTerm::I, GainTerm::D]
            .into_iter()
            .zip(gains)
        {
            let id = TokenId::gain(term, axis);
            let tok = Token::new(id, id.entry().from_physical(g).expect("in range"));
            station.apply(LinkEvent::Decoded {
                t: 0.0,
                result: Ok(tok),
            });
        }
    };
    // Nothing reported yet: nothing to upload, however the fields were touched.
    t.edit = [0.0, 0.0, 0.0];
    t.update(&mut station, 0.0);
    assert!(t.upload(&mut station).unwrap_err().contains("not reported"));
    report(&mut station, LoopAxis::Pitch, [4.5, 2.0, 0.8]);
    report(&mut station, LoopAxis::Roll, [3.0, 1.0, 0.5]);
    t.update(&mut station, 0.1);
    assert_eq!(t.edit, [4.5, 2.0, 0.8], "loaded from the vehicle");
    t.edit[0] = 6.0;
    // Another loop selected: its own gains come in, not the pitch edit.
    t.axis = LoopAxis::Roll;
    t.update(&mut station, 0.2);
    assert_eq!(t.edit, [3.0, 1.0, 0.5]);
    t.edit = [0.0, 1.0, 0.5];
    assert!(t.upload(&mut station).unwrap_err().contains("P = 0"));
    t.edit = [f64::NAN, 1.0, 0.5];
    assert!(t.upload(&mut station).is_err());
    assert!(
        !fake.sent_text().contains("Pp") && !fake.sent_text().contains("Pr"),
        "nothing sent: {}",
        fake.sent_text()
    );
    t.edit = [3.5, 1.0, 0.5];
    t.upload(&mut station).expect("a real change goes");
    std::thread::sleep(Duration::from_millis(50));
    let sent = fake.sent_text();
    let p_roll = TokenId::gain(GainTerm::P, LoopAxis::Roll).entry();
    let wire = p_roll.from_physical(3.5).expect("in range");
    assert!(sent.contains(&format!("Pr{wire}*")), "{sent}");
}
