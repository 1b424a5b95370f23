//! The synthetic operator in time against real people (issue 30): generated held-out
//! people repeat the flight gestures at their tempo, their skeletons go through the
//! tracker, and each repetition is measured by `gesture_dynamics.json`'s own definitions
//! (MSRC-12, Fothergill et al., CHI 2012: the arm elevation shoulder → wrist against the
//! torso's down axis, the lower arm's unless named; the plane at the peak; time above 45°
//! and 90°; rise from the last moment below 45° to the peak; the period between peaks;
//! the rest as the lower arm's 5th percentile). Printed side by side with the real
//! figures, for docs/GESTURES.md, and each checked against them.
//!
//! The file lives beside the project (`../shared/data/kinect/`, or `HEXA_KINECT_DIR`).
//! Without it the comparison falls back to the same percentiles as the repository ships
//! them (`plant::operator::tempo`) and says so.

use std::path::PathBuf;

use hexa_sim::hal::{SkeletonFrame, joint};
use hexa_sim::plant::operator::tempo::{lift_arms, push_right};
use hexa_sim::plant::operator::{self, CameraMotion, CameraView, Gesture, Motion, Person, Tracker};
use nalgebra::Vector3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde_json::Value;

type V3 = Vector3<f64>;

/// The real percentiles of `figure` for `gesture`: from the file, or as shipped.
fn real(file: &Option<Value>, gesture: &str, figure: &str, shipped: [f64; 3]) -> [f64; 3] {
    let Some(v) = file else { return shipped };
    let p = &v["gestures"][gesture][figure];
    let at = |i: usize| p[i].as_f64().expect("a number in gesture_dynamics.json");
    [at(0), at(1), at(2)]
}

fn dynamics_file() -> Option<Value> {
    let dir = std::env::var_os("HEXA_KINECT_DIR").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/data/kinect"),
        PathBuf::from,
    );
    let path = dir.join("gesture_dynamics.json");
    match std::fs::read_to_string(&path) {
        Ok(text) => Some(serde_json::from_str(&text).expect("gesture_dynamics.json is JSON")),
        Err(e) => {
            use std::io::Write;
            // Past the harness's capture: a user running `cargo test` sees what ran.
            let _ = writeln!(
                std::io::stderr(),
                "NOTE: {}: {e}; comparing with the percentiles the repository ships \
                 (plant::operator::tempo) instead (set HEXA_KINECT_DIR)",
                path.display()
            );
            None
        }
    }
}

fn v(f: &SkeletonFrame, j: usize) -> V3 {
    let p = f.joints[j];
    V3::new(p[0].into(), p[1].into(), p[2].into())
}

/// Each arm's (right, left) elevation and plane in a frame, °.
fn arms(f: &SkeletonFrame) -> [(f64, f64); 2] {
    let down = (v(f, joint::HIP_CENTER) - v(f, joint::SHOULDER_CENTER)).normalize();
    let across = v(f, joint::SHOULDER_RIGHT) - v(f, joint::SHOULDER_LEFT);
    let right = (across - down * across.dot(&down)).normalize();
    let ahead = down.cross(&right);
    let one = |s: usize, w: usize, out: V3| {
        let a = (v(f, w) - v(f, s)).normalize();
        let flat = a - down * a.dot(&down);
        (
            a.dot(&down).clamp(-1.0, 1.0).acos().to_degrees(),
            flat.dot(&ahead).abs().atan2(flat.dot(&out)).to_degrees(),
        )
    };
    [
        one(joint::SHOULDER_RIGHT, joint::WRIST_RIGHT, right),
        one(joint::SHOULDER_LEFT, joint::WRIST_LEFT, -right),
    ]
}

fn percentiles(xs: &mut [f64]) -> [f64; 3] {
    xs.sort_by(f64::total_cmp);
    let at = |q: f64| xs[((xs.len() - 1) as f64 * q).round() as usize];
    [at(0.1), at(0.5), at(0.9)]
}

/// Per repetition: the figures of the file.
#[derive(Default)]
struct Figures {
    peak: Vec<f64>,
    plane: Vec<f64>,
    above45: Vec<f64>,
    above90: Vec<f64>,
    rise: Vec<f64>,
    period: Vec<f64>,
    rest: Vec<f64>,
    peak_higher: Vec<f64>,
}

const DT: f64 = 1.0 / 30.0;

fn measure(g: Gesture, seed: u64, people: usize, repetitions: u64) -> Figures {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut fig = Figures::default();
    let camera = CameraView::Wobble(CameraMotion::still());
    for _ in 0..people {
        let person = Person::random(&mut rng);
        let period = person.tempo.period_s(g);
        let mut tracker = Tracker::new(&mut rng, person.jitter_scale);
        let acts = [(Motion::Gesture(g), repetitions as f64 * period)];
        let frames = operator::session(&mut rng, &person, &acts, &camera, &mut tracker);
        let mut last_peak: Option<f64> = None;
        for k in 0..repetitions {
            let (from, to) = (k as f64 * period, (k + 1) as f64 * period);
            let rep: Vec<_> = frames
                .iter()
                .filter(|(t, _)| *t >= from && *t < to)
                .collect();
            let angles: Vec<[(f64, f64); 2]> = rep.iter().map(|(_, f)| arms(f)).collect();
            let lower: Vec<f64> = angles.iter().map(|a| a[0].0.min(a[1].0)).collect();
            let higher: Vec<f64> = angles.iter().map(|a| a[0].0.max(a[1].0)).collect();
            let (i_peak, &peak) = lower
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.total_cmp(b.1))
                .expect("frames in a repetition");
            let t_peak = rep[i_peak].0;
            fig.peak.push(peak);
            fig.plane
                .push(0.5 * (angles[i_peak][0].1 + angles[i_peak][1].1));
            fig.above45
                .push(lower.iter().filter(|&&e| e > 45.0).count() as f64 * DT);
            fig.above90
                .push(lower.iter().filter(|&&e| e > 90.0).count() as f64 * DT);
            let below = lower[..=i_peak].iter().rposition(|&e| e < 45.0);
            fig.rise
                .push(below.map_or(0.0, |i| (i_peak - i) as f64 * DT));
            let mut sorted = lower.clone();
            sorted.sort_by(f64::total_cmp);
            fig.rest.push(sorted[sorted.len() / 20]);
            fig.peak_higher
                .push(higher.iter().copied().fold(f64::NEG_INFINITY, f64::max));
            let t_higher = rep[higher
                .iter()
                .enumerate()
                .max_by(|a, b| a.1.total_cmp(b.1))
                .map_or(0, |m| m.0)]
            .0;
            let t_mark = if g == Gesture::TakeoffLanding {
                t_peak
            } else {
                t_higher
            };
            if let Some(last) = last_peak {
                fig.period.push(t_mark - last);
            }
            last_peak = Some(t_mark);
        }
    }
    fig
}

/// Take off/land against MSRC-12's lift_arms, retreat against its push_right (the
/// figures the generator takes from each: docs/GESTURES.md, "In time"), 40 held-out
/// people, 10 repetitions each. Angles within 12° of the real percentile, times within
/// 30 % (the p10 and p90 of a duration within 40 %).
#[test]
fn generated_strokes_measure_like_real_ones() {
    let file = dynamics_file();
    let lift = measure(Gesture::TakeoffLanding, 3101, 40, 10);
    let push = measure(Gesture::Retreat, 3102, 40, 10);
    // (gesture, key, row, shipped percentiles, generated values, a duration, checked).
    // Not checked, and why (docs/GESTURES.md): the rest, because generated people rest
    // between strokes in their own idle style (hands clasped, on the hips, folded…)
    // where MSRC-12's people let their arms hang; the push's peak, because a retreat
    // starts with the hands at the chest, which MSRC-12's one-arm push does not.
    let mut rows = vec![
        (
            "lift_arms",
            "peak_elev_deg",
            "peak elevation, °",
            lift_arms::PEAK_ELEV_DEG,
            lift.peak,
            false,
            true,
        ),
        (
            "lift_arms",
            "plane_at_peak_deg",
            "plane at the peak, °",
            lift_arms::PLANE_AT_PEAK_DEG,
            lift.plane,
            false,
            true,
        ),
        (
            "lift_arms",
            "stroke_s_above45",
            "both arms above 45°, s",
            lift_arms::STROKE_S_ABOVE45,
            lift.above45,
            true,
            true,
        ),
        (
            "lift_arms",
            "s_above90",
            "both arms above 90°, s",
            lift_arms::S_ABOVE90,
            lift.above90,
            true,
            true,
        ),
        (
            "lift_arms",
            "rise_s_45_to_peak",
            "rise from 45° to the peak, s",
            lift_arms::RISE_S_45_TO_PEAK,
            lift.rise,
            true,
            true,
        ),
        (
            "lift_arms",
            "period_s",
            "period, s",
            lift_arms::PERIOD_S,
            lift.period,
            true,
            true,
        ),
        (
            "lift_arms",
            "rest_elev_deg",
            "rest elevation, ° (not checked)",
            lift_arms::REST_ELEV_DEG,
            lift.rest,
            false,
            false,
        ),
        (
            "push_right",
            "peak_elev_higher_arm_deg",
            "retreat: higher arm's peak, ° (not checked)",
            push_right::PEAK_ELEV_HIGHER_ARM_DEG,
            push.peak_higher,
            false,
            false,
        ),
        (
            "push_right",
            "period_s",
            "retreat: period, s",
            push_right::PERIOD_S,
            push.period,
            true,
            true,
        ),
        (
            "push_right",
            "rest_elev_deg",
            "retreat: rest elevation, ° (not checked)",
            push_right::REST_ELEV_DEG,
            push.rest,
            false,
            false,
        ),
    ];
    println!("| figure (MSRC-12 gesture) | real p10 / p50 / p90 | generated p10 / p50 / p90 |");
    println!("|---|---|---|");
    let mut bad = Vec::new();
    for (gesture, key, name, shipped, generated, duration, checked) in &mut rows {
        let r = real(&file, gesture, key, *shipped);
        let g = percentiles(generated);
        println!(
            "| {name} ({gesture}) | {:.2} / {:.2} / {:.2} | {:.2} / {:.2} / {:.2} |",
            r[0], r[1], r[2], g[0], g[1], g[2]
        );
        for i in 0..3 {
            if !*checked {
                continue;
            }
            let ok = if *duration {
                let tol = if i == 1 { 0.3 } else { 0.4 };
                (g[i] - r[i]).abs() <= tol * r[i]
            } else {
                (g[i] - r[i]).abs() <= 12.0
            };
            if !ok {
                bad.push(format!(
                    "{name} p{}: real {:.2}, generated {:.2}",
                    [10, 50, 90][i],
                    r[i],
                    g[i]
                ));
            }
        }
    }
    assert!(bad.is_empty(), "{bad:#?}");
}
