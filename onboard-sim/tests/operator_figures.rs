//! The synthetic operator against real people (issue 21): the figures of
//! `skeleton_stats.json` (measured on real Kinect v1 skeletons of MSRC-12, Fothergill et
//! al., CHI 2012) measured the same way on generated people, side by side. The generator
//! takes its constants from those figures, so agreement on the medians is by
//! construction; what this checks is that the kinematics, the poses and the tracker
//! model put them together into skeletons that measure like real ones (spreads,
//! placement while standing, jitter), and it prints the table docs/GESTURES.md shows.
//!
//! The file lives beside the project (`../shared/data/kinect/`, or `HEXA_KINECT_DIR`).
//! Without it the test says so and passes, except under `CI=true`, where it fails.

use std::path::PathBuf;

mod support;
use support::people::median;

use hexa_sim::hal::{JOINT_NAMES, SkeletonFrame, joint};
use hexa_sim::plant::operator::{
    CameraMotion, CameraView, Gesture, Motion, Person, Tracker, motion_window,
};
use nalgebra::{Matrix3, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde_json::Value;

type V3 = Vector3<f64>;

fn stats_file() -> Option<Value> {
    let dir = std::env::var_os("HEXA_KINECT_DIR").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../shared/data/kinect"),
        PathBuf::from,
    );
    let path = dir.join("skeleton_stats.json");
    match std::fs::read_to_string(&path) {
        Ok(text) => Some(serde_json::from_str(&text).expect("skeleton_stats.json is JSON")),
        Err(e) => {
            let msg = format!(
                "{}: {e}; the real Kinect figures are not beside the project \
                 (set HEXA_KINECT_DIR): the generator is not compared with them",
                path.display()
            );
            assert!(std::env::var("CI").as_deref() != Ok("true"), "{msg}");
            // Past the harness's capture (it takes only the print macros): a user
            // running `cargo test` sees what did not run.
            use std::io::Write;
            let _ = writeln!(std::io::stderr(), "SKIPPED: {msg}");
            None
        }
    }
}

fn v(j: &SkeletonFrame, k: usize) -> V3 {
    let p = j.joints[k];
    V3::new(p[0].into(), p[1].into(), p[2].into())
}

fn mean_sd(xs: &[f64]) -> (f64, f64) {
    let n = xs.len().max(1) as f64;
    let m = xs.iter().sum::<f64>() / n;
    (
        m,
        (xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / n).sqrt(),
    )
}

fn index(name: &str) -> usize {
    JOINT_NAMES.iter().position(|n| *n == name).expect(name)
}

/// Body frame of the figures: origin centre shoulder, x the person's right, y up the
/// torso, z = x × y; rows of the returned matrix.
fn body_frame(f: &SkeletonFrame) -> (Matrix3<f64>, f64) {
    let across = v(f, joint::SHOULDER_RIGHT) - v(f, joint::SHOULDER_LEFT);
    let up = v(f, joint::SHOULDER_CENTER) - v(f, joint::HIP_CENTER);
    let torso = up.norm();
    let y = up / torso;
    let x = (across - y * y.dot(&across)).normalize();
    let z = x.cross(&y);
    (
        Matrix3::from_rows(&[x.transpose(), y.transpose(), z.transpose()]),
        torso,
    )
}

struct Generated {
    /// Per person: every frame (gestures and idle), and the idle frames as runs.
    all: Vec<Vec<SkeletonFrame>>,
    idle: Vec<Vec<Vec<SkeletonFrame>>>,
    persons: Vec<Person>,
}

/// 30 people of held-out seeds, each making the four flight gestures and standing
/// idle in 1 s windows, a level still camera (as the real figures were taken).
fn generate() -> Generated {
    let mut rng = ChaCha8Rng::seed_from_u64(2101);
    let camera = CameraView::Wobble(CameraMotion::still());
    let mut g = Generated {
        all: Vec::new(),
        idle: Vec::new(),
        persons: Vec::new(),
    };
    for _ in 0..30 {
        let p = Person::random(&mut rng);
        let mut all = Vec::new();
        let mut idle = Vec::new();
        let mut tracker = Tracker::new(&mut rng, p.jitter_scale);
        for _ in 0..16 {
            for class in [
                Gesture::Idle,
                Gesture::TakeoffLanding,
                Gesture::Proceed,
                Gesture::Retreat,
            ] {
                let w = motion_window(&mut rng, &p, &Motion::Gesture(class), &camera, &mut tracker);
                if class == Gesture::Idle {
                    idle.push(w.clone());
                }
                all.extend(w);
            }
        }
        g.all.push(all);
        g.idle.push(idle);
        g.persons.push(p);
    }
    g
}

/// People in the real figures (MSRC-12 persons 1–20) and generated here.
const REAL_PEOPLE: f64 = 20.0;
const GENERATED_PEOPLE: f64 = 30.0;

/// How far a spread between people measured on the generated people may sit from the
/// real one and still be the same spread: three standard errors of the log ratio of two
/// sample SDs, each 1/√(2(n − 1)) of its own, from 20 and 30 people: e^0.63 = 1.87 either
/// way. The figures are given to the millimetre: half of one more either way.
fn same_spread(ours: f64, real: f64) -> bool {
    let se = (1.0 / (2.0 * (REAL_PEOPLE - 1.0)) + 1.0 / (2.0 * (GENERATED_PEOPLE - 1.0))).sqrt();
    let factor = (3.0 * se).exp();
    let rounding = 0.0005;
    (real / factor - rounding..=real * factor + rounding).contains(&ours)
}

/// How far the tracker's jitter on one joint may sit from the real one: the jitter
/// grows with the square of the distance, and the real people stood from 1.99 to 3.25 m
/// (`hip_center_sensor_frame_m`), so one person's jitter spans (3.25 / 1.99)² = 2.7×
/// between the nearest and the farthest of them. A joint whose mean jitter is off by more
/// than that span is not jittering as real ones do. The figures are given to 0.1 mm:
/// half of one more either way.
fn same_jitter(ours: f64, real: f64, span: f64) -> bool {
    let rounding = 0.00005;
    (real / span - rounding..=real * span + rounding).contains(&ours)
}

/// Joint axes whose jitter is known not to match (docs/GESTURES.md, "Synthetic against
/// real": the tracker's hand jumps near the body make the hands' x jitter 3–4× the real
/// one standing still). Measured and printed, not bounded: each is an open difference of
/// the generator, listed here so that no other joint can drift the same way unnoticed.
const KNOWN_JITTER_DIFFERENCES: [(&str, usize); 2] = [("hand_left", 0), ("hand_right", 0)];

fn row(name: &str, real: f64, ours: f64) -> String {
    format!("| {name} | {real:.3} | {ours:.3} |\n")
}

#[test]
fn generated_people_measure_like_real_ones() {
    let Some(real) = stats_file() else { return };
    let g = generate();
    let mut table = String::from("| figure | real (MSRC-12) | generated |\n|---|---:|---:|\n");
    let mut failures = Vec::new();

    // Bone lengths: median over all frames, spread of per-person medians, within.
    let bones = real["bone_lengths"].as_object().expect("bone_lengths");
    for (name, fig) in bones {
        let (a, b) = name.split_once('-').expect("a-b");
        let (a, b) = (index(a), index(b));
        let mut all = Vec::new();
        let mut medians = Vec::new();
        let mut within = Vec::new();
        for frames in &g.all {
            let mut l: Vec<f64> = frames.iter().map(|f| (v(f, a) - v(f, b)).norm()).collect();
            within.push(mean_sd(&l).1);
            medians.push(median(&mut l));
            all.extend(l);
        }
        let ours = median(&mut all);
        let ours_across = mean_sd(&medians).1;
        let ours_within = median(&mut within);
        let real_median = fig["median_m"].as_f64().expect("median");
        let real_across = fig["across_persons_sd_m"].as_f64().expect("sd");
        let real_within = fig["within_person_sd_m"].as_f64().expect("sd");
        table += &format!(
            "| bone {name}: median / across people / within a person, m | {real_median:.3} / {real_across:.3} / {real_within:.3} | {ours:.3} / {ours_across:.3} / {ours_within:.3} |\n"
        );
        if (ours - real_median).abs() > 0.12 * real_median {
            failures.push(format!("bone {name}: median {ours:.3} vs {real_median:.3}"));
        }
        if !same_spread(ours_across, real_across) {
            failures.push(format!(
                "bone {name}: across {ours_across:.3} vs {real_across:.3}"
            ));
        }
        // The median over people of each one's own spread: the same sampling (20
        // people, 30), so the same band.
        if !same_spread(ours_within, real_within) {
            failures.push(format!(
                "bone {name}: within {ours_within:.3} vs {real_within:.3}"
            ));
        }
    }

    // Where the SDK puts each joint while a person stands still, body frame / torso.
    let idle = real["idle_pose_body_frame_over_torso"]
        .as_object()
        .expect("idle pose");
    for (name, fig) in idle {
        let k = index(name);
        let mut coords: [Vec<f64>; 3] = Default::default();
        for person in &g.idle {
            for f in person.iter().flatten() {
                let (r, t) = body_frame(f);
                let d = r * (v(f, k) - v(f, joint::SHOULDER_CENTER)) / t;
                for (c, x) in coords.iter_mut().zip(d.iter()) {
                    c.push(*x);
                }
            }
        }
        let mean: Vec<f64> = (0..3)
            .map(|i| fig["mean"][i].as_f64().expect("mean"))
            .collect();
        let sd: Vec<f64> = (0..3).map(|i| fig["sd"][i].as_f64().expect("sd")).collect();
        let ours: Vec<(f64, f64)> = coords.iter().map(|c| mean_sd(c)).collect();
        table += &format!(
            "| idle {name}: mean (x, y, z) ± SD, torso lengths | {:.2}, {:.2}, {:.2} ± {:.2}, {:.2}, {:.2} | {:.2}, {:.2}, {:.2} ± {:.2}, {:.2}, {:.2} |\n",
            mean[0],
            mean[1],
            mean[2],
            sd[0],
            sd[1],
            sd[2],
            ours[0].0,
            ours[1].0,
            ours[2].0,
            ours[0].1,
            ours[1].1,
            ours[2].1
        );
        for i in 0..3 {
            // Within the real SD's spread plus a margin for the tracker's own offsets.
            if (ours[i].0 - mean[i]).abs() > sd[i].max(0.03) + 0.06 {
                failures.push(format!(
                    "idle {name}[{i}]: mean {:.3} vs {:.3} ± {:.3}",
                    ours[i].0, mean[i], sd[i]
                ));
            }
        }
    }

    // Tracker jitter on people standing still: SD of each joint's second difference.
    let jitter = real["idle_jitter_second_difference_sd_m"]
        .as_object()
        .expect("jitter");
    let mut ratios = Vec::new();
    let stood = &real["hip_center_sensor_frame_m"];
    let span = (stood["max"][2].as_f64().expect("farthest")
        / stood["min"][2].as_f64().expect("nearest"))
    .powi(2);
    for (name, fig) in jitter {
        let k = index(name);
        let mut d2: [Vec<f64>; 3] = Default::default();
        for person in &g.idle {
            for w in person {
                for t in w.windows(3) {
                    let a = v(&t[2], k) - 2.0 * v(&t[1], k) + v(&t[0], k);
                    for (c, x) in d2.iter_mut().zip(a.iter()) {
                        c.push(*x);
                    }
                }
            }
        }
        let ours: Vec<f64> = d2.iter().map(|c| mean_sd(c).1).collect();
        let real_sd: Vec<f64> = (0..3).map(|i| fig[i].as_f64().expect("sd")).collect();
        table += &format!(
            "| jitter {name} (x, y, z), mm | {:.1}, {:.1}, {:.1} | {:.1}, {:.1}, {:.1} |\n",
            1e3 * real_sd[0],
            1e3 * real_sd[1],
            1e3 * real_sd[2],
            1e3 * ours[0],
            1e3 * ours[1],
            1e3 * ours[2]
        );
        for i in 0..3 {
            ratios.push(ours[i] / real_sd[i]);
            if !same_jitter(ours[i], real_sd[i], span)
                && !KNOWN_JITTER_DIFFERENCES.contains(&(name.as_str(), i))
            {
                failures.push(format!(
                    "jitter {name}[{i}]: {:.1} mm vs {:.1} mm",
                    1e3 * ours[i],
                    1e3 * real_sd[i]
                ));
            }
        }
    }
    let ratio = median(&mut ratios);
    table += &row("jitter: median ratio generated / real", 1.0, ratio);

    // Stance, lean and turn: widened on purpose (Person::random says why: twice the real
    // spread); the real medians must lie well inside the generated spread, and that
    // spread be twice the real one within the sampling band of `same_spread`.
    let mut pitch = Vec::new();
    let mut yaw = Vec::new();
    let mut hip_z = Vec::new();
    for frames in &g.all {
        for f in frames.iter().step_by(15) {
            let up = v(f, joint::SHOULDER_CENTER) - v(f, joint::HIP_CENTER);
            pitch.push((-up.z).atan2(up.y).to_degrees());
            let across = v(f, joint::SHOULDER_RIGHT) - v(f, joint::SHOULDER_LEFT);
            yaw.push((-across.z).atan2(across.x).to_degrees());
            hip_z.push(v(f, joint::HIP_CENTER).z);
        }
    }
    let pct = |xs: &mut Vec<f64>, q: f64| {
        xs.sort_by(f64::total_cmp);
        xs[((xs.len() - 1) as f64 * q) as usize]
    };
    for (name, key, xs) in [
        (
            "torso pitch towards the sensor, °",
            "torso_pitch_deg_toward_sensor_positive",
            &mut pitch,
        ),
        ("shoulder line yaw, °", "shoulder_line_yaw_deg", &mut yaw),
    ] {
        let r = &real[key];
        let (rm, r5, r95) = (
            r["median"].as_f64().expect("median"),
            r["p5"].as_f64().expect("p5"),
            r["p95"].as_f64().expect("p95"),
        );
        let (m, p5, p95) = (pct(xs, 0.5), pct(xs, 0.05), pct(xs, 0.95));
        table += &format!(
            "| {name}: median [p5, p95] | {rm:.1} [{r5:.1}, {r95:.1}] | {m:.1} [{p5:.1}, {p95:.1}] |\n"
        );
        let widened = (p95 - p5) / (r95 - r5);
        if !(p5 < r5
            && r95 < p95
            && (m - rm).abs() < (r95 - r5) / 2.0
            && same_spread(widened / 2.0, 1.0))
        {
            failures.push(format!(
                "{name}: {m:.1} [{p5:.1}, {p95:.1}] vs {rm:.1} [{r5:.1}, {r95:.1}], \
                 {widened:.2}× as wide"
            ));
        }
    }
    let real_z = real["hip_center_sensor_frame_m"]["mean"][2]
        .as_f64()
        .expect("z");
    let (z5, z95) = (pct(&mut hip_z, 0.05), pct(&mut hip_z, 0.95));
    table += &format!(
        "| hip centre distance from the sensor, m: mean / generated [p5, p95] | {real_z:.2} | [{z5:.2}, {z95:.2}] |\n"
    );
    // Where this vehicle's operator stands: 1.5 to 4 m (Person::random), give or take
    // the lean about the feet (a few degrees at the hips' metre of height: 0.1 m).
    if !(z5 < real_z && real_z < z95 && z5 > 1.4 && z95 < 4.1) {
        failures.push(format!(
            "distance {real_z} outside [{z5}, {z95}], or that outside [1.4, 4.1]"
        ));
    }
    println!("{table}");
    let torso: Vec<f64> = g.persons.iter().map(|p| p.torso_m).collect();
    println!(
        "generated torso: mean {:.3} m, SD {:.3} m",
        mean_sd(&torso).0,
        mean_sd(&torso).1
    );
    assert!(failures.is_empty(), "{}\n{table}", failures.join("\n"));
}
