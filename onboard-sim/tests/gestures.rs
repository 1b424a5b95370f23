//! The operator's gestures (SPEC §9, issues 16 and 21): the shipped model on synthetic
//! people it never saw — drawn from real people's figures, flight gestures, other
//! motions of a family it was not trained on, noise skeletons, a robustness table — and
//! the recogniser inside the flying vehicle: the state table decides, one stray window
//! changes nothing, clutter never commands, and a whole mission flown by gestures alone.
//!
//! `HEXA_GESTURE_MODEL=FILE` evaluates another model file instead of the shipped one.

use std::collections::BTreeMap;

mod support;
use support::people::{angle_deg, record, torso_axis};
use support::probe::{Probe, Seen};

use hexa_protocol::gesture::{GestureClass, GestureInput};
use hexa_protocol::{Decoder, FlightMode, Link, TokenId, push_token};
use hexa_sim::faults::Fault;
use hexa_sim::onboard::gestures::GestureModel;
use hexa_sim::plant::operator::{
    self, CameraMotion, CameraPose, CameraView, Everyday, Gesture, Motion, NoiseKind, Person,
    Tracker, motion_window,
};
use hexa_sim::skeleton_csv::{self, NOISE_LABEL};
use hexa_sim::{LinkConfig, Vehicle, VehicleConfig, gesture_stream, script};
use nalgebra::{UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The shipped model was trained on the 40 people of `gestures synth --persons 40
/// --seed 1` (docs/GESTURES.md); these seeds draw other people (every person's body,
/// speed and style come from the seed).
const HELD_OUT_SEEDS: [u64; 2] = [901, 902];
const HELD_OUT_PERSONS: u32 = 20;

fn model() -> GestureModel {
    match std::env::var_os("HEXA_GESTURE_MODEL") {
        Some(path) => GestureModel::load(std::path::Path::new(&path)).expect("the model loads"),
        None => GestureModel::shipped().expect("the shipped model loads"),
    }
}

fn confusion_table(
    classes: &[String],
    confusion: &[Vec<usize>],
) -> (String, Vec<(String, f64)>, f64) {
    let mut table = String::from("| truth \\ predicted |");
    for c in classes {
        table += &format!(" {c} |");
    }
    table += " accuracy |\n|---|";
    table += &"---:|".repeat(classes.len() + 1);
    table.push('\n');
    let mut correct = 0;
    let mut total = 0;
    let mut per_class = Vec::new();
    for (i, row) in confusion.iter().enumerate() {
        let n: usize = row.iter().sum();
        let acc = row[i] as f64 / n.max(1) as f64;
        correct += row[i];
        total += n;
        per_class.push((classes[i].clone(), acc));
        table += &format!("| {} |", classes[i]);
        for v in row {
            table += &format!(" {v} |");
        }
        table += &format!(" {:.2} % |\n", 100.0 * acc);
    }
    (table, per_class, correct as f64 / total.max(1) as f64)
}

/// Accuracy per class and the confusion matrix (rows: truth, columns: prediction) on
/// people who were not in the training set, drawn from the real figures' spread; the
/// "other" windows here are family A (the family training used) — family B is tested
/// apart below. Goal: ≥ 97 % of windows, ≥ 95 % per class, ≥ 99 % called human.
#[test]
fn held_out_people_are_recognised_per_class_with_the_confusion_matrix() {
    let m = model();
    let classes = m.network.classes.clone();
    let mut confusion = vec![vec![0usize; classes.len()]; classes.len()];
    let mut rejected_humans = 0;
    let mut humans = 0;
    for seed in HELD_OUT_SEEDS {
        for w in skeleton_csv::synth_windows(HELD_OUT_PERSONS, seed) {
            let label = w.label.as_deref().unwrap_or("");
            if label == NOISE_LABEL {
                continue;
            }
            let truth = classes
                .iter()
                .position(|c| c == label)
                .expect("a model class");
            let v = m.classify(&w.frames).expect("30 frames");
            confusion[truth][v.class] += 1;
            humans += 1;
            rejected_humans += usize::from(!v.human);
        }
    }
    let (table, per_class, overall) = confusion_table(&classes, &confusion);
    println!(
        "{table}overall {:.2} % of {humans} windows",
        100.0 * overall
    );
    println!(
        "human windows rejected as noise: {rejected_humans} ({:.2} %)",
        100.0 * rejected_humans as f64 / humans as f64
    );
    assert!(overall >= 0.97, "overall {overall:.4}\n{table}");
    for (c, acc) in per_class {
        assert!(acc >= 0.95, "{c}: {acc:.4}\n{table}");
    }
    // A person the model never saw is still a person.
    assert!(
        (rejected_humans as f64) < 0.01 * humans as f64,
        "{rejected_humans} of {humans} human windows rejected"
    );
}

/// The recogniser's confidence threshold is its rule's (recogniser::MIN_CONFIDENCE): the
/// 5th percentile of the confidence of correctly classified flight-gesture windows of
/// held-out people, rounded down to 0.05 — so a retrained model that moves it fails here
/// until the constant follows.
#[test]
fn the_confidence_threshold_follows_its_rule() {
    let m = model();
    let mut right = Vec::new();
    for seed in HELD_OUT_SEEDS {
        for w in skeleton_csv::synth_windows(HELD_OUT_PERSONS, seed) {
            let label = w.label.as_deref().unwrap_or("");
            if !GestureClass::from_label(label).is_some_and(GestureClass::commands) {
                continue;
            }
            let v = m.classify(&w.frames).expect("30 frames");
            if m.label(v.class) == label {
                right.push(v.confidence);
            }
        }
    }
    right.sort_by(f64::total_cmp);
    let p5 = right[right.len() / 20];
    let rule = (p5 * 20.0).floor() / 20.0;
    println!(
        "5th percentile of {} correct windows: {p5:.3} → {rule:.2}",
        right.len()
    );
    assert!(
        (rule - hexa_sim::onboard::gestures::recogniser::MIN_CONFIDENCE).abs() < 1e-9,
        "the rule gives {rule:.2}"
    );
}

/// Noise skeletons of every kind are rejected by the human/noise classifier.
#[test]
fn noise_skeletons_are_rejected() {
    let m = model();
    let mut rng = ChaCha8Rng::seed_from_u64(903);
    let mut by_kind: BTreeMap<String, (usize, usize)> = BTreeMap::new();
    for k in 0..600 {
        let kind = NoiseKind::ALL[k % NoiseKind::ALL.len()];
        let w = operator::noise_window(&mut rng, kind);
        let v = m.classify(&w).expect("30 frames");
        let e = by_kind.entry(format!("{kind:?}")).or_default();
        e.0 += 1;
        e.1 += usize::from(!v.human);
    }
    let total: usize = by_kind.values().map(|e| e.0).sum();
    let rejected: usize = by_kind.values().map(|e| e.1).sum();
    println!("noise windows rejected: {rejected} of {total}: {by_kind:?}");
    assert!(rejected as f64 >= 0.99 * total as f64, "{by_kind:?}");
    for (kind, (n, r)) in &by_kind {
        assert!(*r as f64 >= 0.97 * *n as f64, "{kind}: {r} of {n}");
    }
}

/// Family B — everyday motions the model never saw in training (hands to the head,
/// goggles, winding up, ducking, bowing, throwing, kicking, pushing, shooting, waving,
/// clapping, stretching…), 30 held-out people each doing them for 4–9 s at a time with
/// idle pauses, 60 minutes in all, through the recogniser exactly as in flight: wrong
/// commands a minute. Goal ≤ 0.05, issue 30's for real people (a wrong command is worse
/// than a missed one).
#[test]
fn other_motions_of_a_family_never_trained_on_rarely_command() {
    let m = model();
    let mut rng = ChaCha8Rng::seed_from_u64(2102);
    let mut minutes = 0.0;
    let mut wrong: BTreeMap<String, usize> = BTreeMap::new();
    let mut by_motion: BTreeMap<String, usize> = BTreeMap::new();
    for _ in 0..30 {
        let person = Person::random(&mut rng);
        let mut acts = Vec::new();
        let mut t = 0.0;
        while t < 120.0 {
            let e = Everyday::random(&mut rng);
            let d = rng.random_range(4.0..9.0);
            acts.push((Motion::Everyday(e), d));
            let pause = rng.random_range(1.0..3.0);
            acts.push((Motion::Gesture(Gesture::Idle), pause));
            t += d + pause;
        }
        let frames = record(&mut rng, &person, &acts);
        minutes += frames.len() as f64 / 30.0 / 60.0;
        for e in gesture_stream::events(m.clone(), &frames, [0.0, 0.0]) {
            *wrong.entry(e.input.to_string()).or_default() += 1;
            // Which motion was under way when it fired.
            let mut end = 0.0;
            for (motion, d) in &acts {
                end += d;
                if e.t_s < end {
                    let name = match motion {
                        Motion::Everyday(x) => format!("{x:?}"),
                        _ => "idle".into(),
                    };
                    *by_motion.entry(name).or_default() += 1;
                    break;
                }
            }
        }
    }
    let n: usize = wrong.values().sum();
    let rate = n as f64 / minutes;
    println!(
        "family B, {minutes:.1} min: {n} wrong commands, {rate:.3} a minute; by input {wrong:?}; by motion {by_motion:?}"
    );
    assert!(
        rate <= 0.05,
        "{rate:.3} wrong commands a minute: {wrong:?} {by_motion:?}"
    );
}

/// Each flight gesture performed once — one stroke of the person's — between idle
/// spells, as an operator does, fires its input: once, within the stroke or within half
/// a second of its end, and nothing else fires, for held-out people. (Strokes repeated
/// at a real tempo: tests/gesture_strokes.rs.)
#[test]
fn performed_gestures_fire_once_at_the_right_time() {
    let m = model();
    let mut rng = ChaCha8Rng::seed_from_u64(2103);
    let mut performed = 0;
    let mut fired_right = 0;
    let mut extra = 0;
    for _ in 0..20 {
        let person = Person::random(&mut rng);
        let mut acts = vec![(Motion::Gesture(Gesture::Idle), 2.0)];
        let mut spans = Vec::new();
        let mut t = 2.0;
        for _ in 0..2 {
            for g in [Gesture::TakeoffLanding, Gesture::Proceed, Gesture::Retreat] {
                let stroke = person.tempo.stroke(g, 0).duration_s();
                acts.push((Motion::Gesture(g), stroke));
                spans.push((g, t, t + stroke));
                t += stroke;
                let idle = rng.random_range(2.0..4.0);
                acts.push((Motion::Gesture(Gesture::Idle), idle));
                t += idle;
            }
        }
        let frames = record(&mut rng, &person, &acts);
        let events = gesture_stream::events(m.clone(), &frames, [0.0, 0.0]);
        for &(g, from, to) in &spans {
            performed += 1;
            let hits = events
                .iter()
                .filter(|e| e.t_s >= from && e.t_s <= to + 0.5)
                .collect::<Vec<_>>();
            fired_right += usize::from(hits.len() == 1 && hits[0].input == g.label());
            // A wrong command fired during a gesture is as bad as one outside.
            extra += hits.iter().filter(|e| e.input != g.label()).count();
        }
        extra += events
            .iter()
            .filter(|e| {
                !spans
                    .iter()
                    .any(|&(_, from, to)| e.t_s >= from && e.t_s <= to + 0.5)
            })
            .count();
    }
    let rate = fired_right as f64 / performed as f64;
    println!("{fired_right} of {performed} performed gestures fired once and right; {extra} wrong");
    assert!(rate >= 0.9, "{fired_right} of {performed}");
    assert_eq!(extra, 0);
}

/// The public view of what the onboard computer saw (all a station's panels read) says
/// what the recogniser and the camera got: the operator's cue, a verdict over the
/// model's classes, the skeleton's joints, and the newest processed frame with its mask.
#[test]
fn the_seen_view_reports_the_skeleton_the_verdict_and_the_frame() {
    let mut b = Bench::new(5);
    b.run(3.0);
    assert!(b.v.perform_gesture(Gesture::Proceed));
    b.run(1.5);
    let s = b.v.seen_skeleton().expect("a skeleton");
    assert_eq!(s.operator_cue, "proceed");
    assert!(!s.noisy);
    assert!(
        s.joints.iter().filter(|j| j.is_some()).count() >= 15,
        "{:?}",
        s.joints
    );
    assert!(
        b.v.now().as_secs_f64() - s.t.as_secs_f64() < 0.05,
        "the newest frame"
    );
    let verdict = s.verdict.expect("a verdict after 4.5 s");
    assert_eq!(verdict.classes.len(), verdict.probabilities.len());
    let total: f64 = verdict.probabilities.iter().sum();
    assert!((total - 1.0).abs() < 1e-6, "probabilities sum to {total}");
    // Every third frame of the 30-frame window is checked for a human.
    assert_eq!(verdict.sampled_frames, 10);
    assert!(verdict.human && verdict.human_frames <= verdict.sampled_frames);
    let f = b.v.seen_frame().expect("the rendered camera's frames");
    assert_eq!((f.width, f.height, f.rgb.len()), (640, 480, 640 * 480 * 3));
    assert!(f.processed && f.seq > 100, "{} frames", f.seq);
    let mask = f.mask();
    assert_eq!(mask.len(), 640 * 480);
    let set = mask.iter().filter(|&&m| m == 255).count();
    assert!(
        set >= f.area_px as usize,
        "the largest blob ({} px) is in the mask ({set} px)",
        f.area_px
    );
}

/// A flick of a gesture, its first half second in a stream of idle — the arms on their
/// way up, or a beckon's reach before its curl — never fires: the spotter wants the
/// stroke's shape, not only four agreeing windows.
#[test]
fn a_single_window_of_a_gesture_never_fires() {
    let m = model();
    let mut rng = ChaCha8Rng::seed_from_u64(2104);
    for _ in 0..10 {
        let person = Person::random(&mut rng);
        let mut acts = Vec::new();
        for g in [Gesture::TakeoffLanding, Gesture::Proceed, Gesture::Retreat] {
            acts.push((Motion::Gesture(Gesture::Idle), 2.0));
            acts.push((Motion::Gesture(g), 0.5));
        }
        acts.push((Motion::Gesture(Gesture::Idle), 2.0));
        let frames = record(&mut rng, &person, &acts);
        let events = gesture_stream::events(m.clone(), &frames, [0.0, 0.0]);
        assert!(events.is_empty(), "{events:?}");
    }
}

/// A condition of the robustness table: what changes for every person and window.
struct Condition {
    name: &'static str,
    person: fn(&mut Person),
    tracker: fn(&mut Tracker),
    /// The camera's roll and pitch, degrees (the frames are not levelled).
    tilt_deg: [f64; 2],
}

fn unchanged_person(_: &mut Person) {}
fn unchanged_tracker(_: &mut Tracker) {}

/// Human rate and accuracy of the flight classes under one condition, held-out people,
/// and what the condition did to the windows.
fn measure(m: &GestureModel, c: &Condition, seed: u64) -> (f64, f64, Probe) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let reference = CameraPose {
        position: Vector3::zeros(),
        attitude: UnitQuaternion::identity(),
    };
    let [roll, pitch] = c.tilt_deg.map(f64::to_radians);
    let camera = if c.tilt_deg == [0.0, 0.0] {
        CameraView::Wobble(CameraMotion::still())
    } else {
        CameraView::Vehicle {
            reference,
            now: CameraPose {
                position: Vector3::zeros(),
                attitude: UnitQuaternion::from_euler_angles(roll, pitch, 0.0),
            },
        }
    };
    let (mut n, mut human, mut right) = (0, 0, 0);
    let mut probe = Probe::default();
    for _ in 0..12 {
        let mut person = Person::random(&mut rng);
        (c.person)(&mut person);
        let mut tracker = Tracker::new(&mut rng, person.jitter_scale);
        (c.tracker)(&mut tracker);
        // What the condition asks of the tracker, for the probe to expect.
        let mut asked = Tracker::still(person.jitter_scale);
        (c.tracker)(&mut asked);
        for g in [
            Gesture::Idle,
            Gesture::TakeoffLanding,
            Gesture::Proceed,
            Gesture::Retreat,
        ] {
            for _ in 0..8 {
                let w = motion_window(
                    &mut rng,
                    &person,
                    &Motion::Gesture(g),
                    &camera,
                    &mut tracker,
                );
                probe.add(&w, &person, &asked, g == Gesture::Idle);
                let v = m.classify(&w).expect("30 frames");
                n += 1;
                human += usize::from(v.human);
                right += usize::from(v.human && m.label(v.class) == g.label());
            }
        }
    }
    (human as f64 / n as f64, right as f64 / n as f64, probe)
}

/// Whether what `c` sets reached its windows (`seen`, against "as generated"'s
/// `baseline`); the reasons it did not. Each bound says where it comes from.
fn setting_reached(c: &Condition, probe: &Probe, baseline: &Seen) -> Vec<String> {
    let seen = probe.seen();
    let mut wrong = Vec::new();
    let mut check = |ok: bool, what: String| {
        if !ok {
            wrong.push(format!("{}: {what}", c.name));
        }
    };
    // The settings, read off a person and a tracker the condition changes.
    let before = Person::random(&mut ChaCha8Rng::seed_from_u64(0));
    let mut person = before.clone();
    (c.person)(&mut person);
    let mut tracker = Tracker::still(1.0);
    (c.tracker)(&mut tracker);
    // Lost joints: the share drawn, within 5 binomial standard deviations.
    let p = tracker.drop_probability;
    let sd = (p * (1.0 - p) / probe.joints() as f64).sqrt();
    check(
        (seen.lost - p).abs() <= 5.0 * sd,
        format!("{:.4} of joints lost, set {p}", seen.lost),
    );
    // Tilt: the torso as seen turns with the camera, against as generated's (other
    // people, their own lean taken out): within 2°, the mean of the bends and turns left.
    let want = c.tilt_deg.map(|d| -d);
    let got = [
        seen.roll_deg - baseline.roll_deg,
        seen.pitch_deg - baseline.pitch_deg,
    ];
    check(
        (got[0] - want[0]).abs() < 2.0 && (got[1] - want[1]).abs() < 2.0,
        format!("torso roll, pitch moved {got:.1?}°, want {want:?}"),
    );
    // Facing: the shoulder line's yaw is the setting, within the slow turn (≤ 6°).
    if person.facing_rad != before.facing_rad {
        let want = person.facing_rad.to_degrees();
        check(
            (seen.yaw_deg.abs() - want).abs() < 6.0,
            format!("shoulder yaw {:.1}°, set {want:.0}°", seen.yaw_deg),
        );
    }
    // Distance: the hip centre stands there, but for the lean about the feet (a few
    // degrees at a metre's height: under 0.15 m).
    if person.stand_z_m != before.stand_z_m {
        check(
            (seen.hip_z_m - person.stand_z_m).abs() < 0.15,
            format!(
                "hip centre at {:.2} m, set {}",
                seen.hip_z_m, person.stand_z_m
            ),
        );
    }
    // Sensor height: the floor under the lowest foot, within the feet's own lean (5 cm).
    if person.sensor_height_m != before.sensor_height_m {
        check(
            (seen.floor_y_m + person.sensor_height_m).abs() < 0.05,
            format!(
                "floor at {:.2} m, sensor at {}",
                seen.floor_y_m, person.sensor_height_m
            ),
        );
    }
    // Jitter and extra noise: what the tracker's settings give, within a quarter (its
    // slow drift and motion error add a little; a setting that did not reach is off by
    // 2× or more).
    check(
        (0.8..1.25).contains(&seen.jitter_ratio),
        format!("hip jitter {:.2}× the settings'", seen.jitter_ratio),
    );
    // Hand jumps: at least twice as often (a rate that did not reach measures 1×; who
    // holds their hands near the body differs between people, and at 30× a hand is
    // mostly mid-jump, so the count cannot follow the setting all the way).
    if tracker.hand_jumps > 1.0 {
        let ratio = seen.hand_jumps / baseline.hand_jumps;
        check(
            ratio >= 2.0,
            format!(
                "hand jumps {ratio:.1}× as often, set {}×",
                tracker.hand_jumps
            ),
        );
    }
    wrong
}

/// The robustness table of docs/GESTURES.md: sensor tilt (frames not levelled), body
/// turn, distance, sensor height, jitter, occluded hands — human rate and accuracy on
/// held-out people for each. Each row must keep ≥ 95 % human and ≥ 90 % right, except
/// the rows marked as beyond what the operator or the sensor is asked to do, which show
/// where it gives way. Every row, beyond or not, must show its setting in its windows
/// (`setting_reached`: the share of lost joints, the torso's tilt, the shoulders' yaw,
/// the distance, the floor, the jitter, the hand jumps), or it would only repeat the
/// "as generated" row.
#[test]
fn robustness_table() {
    let m = model();
    let conditions = [
        Condition {
            name: "as generated",
            person: unchanged_person,
            tracker: unchanged_tracker,
            tilt_deg: [0.0, 0.0],
        },
        Condition {
            name: "sensor pitched −15° (not levelled)",
            person: unchanged_person,
            tracker: unchanged_tracker,
            tilt_deg: [0.0, -15.0],
        },
        Condition {
            name: "sensor pitched +15°, rolled 10°",
            person: unchanged_person,
            tracker: unchanged_tracker,
            tilt_deg: [10.0, 15.0],
        },
        Condition {
            name: "body turned 30°",
            person: |p| p.facing_rad = 30f64.to_radians(),
            tracker: unchanged_tracker,
            tilt_deg: [0.0, 0.0],
        },
        Condition {
            name: "body turned 60° (beyond)",
            person: |p| p.facing_rad = 60f64.to_radians(),
            tracker: unchanged_tracker,
            tilt_deg: [0.0, 0.0],
        },
        Condition {
            name: "1.5 m from the sensor",
            person: |p| p.stand_z_m = 1.5,
            tracker: unchanged_tracker,
            tilt_deg: [0.0, 0.0],
        },
        Condition {
            name: "4 m from the sensor",
            person: |p| p.stand_z_m = 4.0,
            tracker: unchanged_tracker,
            tilt_deg: [0.0, 0.0],
        },
        Condition {
            name: "sensor 0.2 m above the floor",
            person: |p| p.sensor_height_m = 0.2,
            tracker: unchanged_tracker,
            tilt_deg: [0.0, 0.0],
        },
        Condition {
            name: "sensor 2.0 m above the floor",
            person: |p| p.sensor_height_m = 2.0,
            tracker: unchanged_tracker,
            tilt_deg: [0.0, 0.0],
        },
        Condition {
            name: "jitter ×2",
            person: unchanged_person,
            tracker: |t| t.jitter_scale *= 2.0,
            tilt_deg: [0.0, 0.0],
        },
        Condition {
            name: "jitter ×4 (beyond)",
            person: unchanged_person,
            tracker: |t| t.jitter_scale *= 4.0,
            tilt_deg: [0.0, 0.0],
        },
        Condition {
            name: "1 cm extra noise on every joint",
            person: unchanged_person,
            tracker: |t| t.extra_noise_m = 0.01,
            tilt_deg: [0.0, 0.0],
        },
        Condition {
            name: "hands jump 5× as often (occluded)",
            person: unchanged_person,
            tracker: |t| t.hand_jumps = 5.0,
            tilt_deg: [0.0, 0.0],
        },
        Condition {
            name: "2 % of joints lost (read 0, 0, 0)",
            person: unchanged_person,
            tracker: |t| t.drop_probability = 0.02,
            tilt_deg: [0.0, 0.0],
        },
        Condition {
            name: "body turned 90°, side on (beyond)",
            person: |p| p.facing_rad = 90f64.to_radians(),
            tracker: unchanged_tracker,
            tilt_deg: [0.0, 0.0],
        },
        Condition {
            name: "3 cm extra noise on every joint (beyond)",
            person: unchanged_person,
            tracker: |t| t.extra_noise_m = 0.03,
            tilt_deg: [0.0, 0.0],
        },
        Condition {
            name: "hands jump 30× as often (beyond)",
            person: unchanged_person,
            tracker: |t| t.hand_jumps = 30.0,
            tilt_deg: [0.0, 0.0],
        },
        Condition {
            name: "20 % of joints lost (beyond)",
            person: unchanged_person,
            tracker: |t| t.drop_probability = 0.2,
            tilt_deg: [0.0, 0.0],
        },
    ];
    let mut table = String::from("| condition | human | right |\n|---|---:|---:|\n");
    let mut failures = Vec::new();
    let mut seen_rows = String::from(
        "| condition | lost | torso roll, pitch ° | yaw ° | hip z m | floor y m | jitter × | hand jumps |\n",
    );
    let mut baseline = None;
    for (k, c) in conditions.iter().enumerate() {
        let (human, right, probe) = measure(&m, c, 2200 + k as u64);
        table += &format!(
            "| {} | {:.1} % | {:.1} % |\n",
            c.name,
            100.0 * human,
            100.0 * right
        );
        if !c.name.contains("beyond") && (human < 0.95 || right < 0.9) {
            failures.push(c.name.to_string());
        }
        let seen = probe.seen();
        seen_rows += &format!(
            "| {} | {:.4} | {:.1}, {:.1} | {:.1} | {:.2} | {:.2} | {:.2} | {:.4} |\n",
            c.name,
            seen.lost,
            seen.roll_deg,
            seen.pitch_deg,
            seen.yaw_deg,
            seen.hip_z_m,
            seen.floor_y_m,
            seen.jitter_ratio,
            seen.hand_jumps
        );
        let base = *baseline.get_or_insert(seen);
        failures.extend(setting_reached(c, &probe, &base));
    }
    println!("{table}\n{seen_rows}");
    assert!(failures.is_empty(), "{failures:?}\n{table}\n{seen_rows}");
}

// ---- in the vehicle -------------------------------------------------------------------

/// A vehicle with gestures on, a station that sends heartbeats and reads the downlink.
struct Bench {
    v: Vehicle,
    dec: Decoder,
    last: BTreeMap<TokenId, i32>,
    /// Every `oi` report with the vehicle time, in order (changes of `on`).
    gesture_inputs: Vec<(f64, GestureInput)>,
    hb: i32,
    buf: Vec<u8>,
    /// Every mode the firmware passed through, with the time it entered it.
    modes: Vec<(f64, FlightMode)>,
}

impl Bench {
    fn new(seed: u64) -> Bench {
        Bench::with_config(VehicleConfig {
            seed,
            ..VehicleConfig::default()
        })
    }

    fn with_config(config: VehicleConfig) -> Bench {
        let mut v = Vehicle::new(&config).expect("valid");
        v.enable_gestures(model());
        Bench {
            v,
            dec: Decoder::downlink(),
            last: BTreeMap::new(),
            gesture_inputs: Vec::new(),
            hb: 0,
            buf: Vec::new(),
            modes: vec![(0.0, FlightMode::Ground)],
        }
    }

    fn send(&mut self, id: TokenId, value: i32) {
        let mut b = Vec::new();
        push_token(&mut b, Link::Uplink, id, value, true).expect("valid command");
        self.v.receive(&b);
    }

    fn run(&mut self, seconds: f64) {
        let steps = (seconds * 1000.0).round() as u64;
        for _ in 0..steps {
            if self.v.now().0.is_multiple_of(100_000) {
                self.hb += 1;
                self.send(TokenId::Heartbeat, self.hb);
            }
            self.v.step();
            self.v.take_transmitted(&mut self.buf);
            let t = self.v.now().as_secs_f64();
            let (last, inputs) = (&mut self.last, &mut self.gesture_inputs);
            self.dec.feed(&self.buf, |r| {
                let Ok(tok) = r else { return };
                if tok.id == TokenId::GestureCount && last.get(&tok.id) != Some(&tok.value) {
                    let report = last.get(&TokenId::GestureInput).copied();
                    if let Some(g) = report.and_then(GestureInput::from_wire) {
                        inputs.push((t, g));
                    }
                }
                last.insert(tok.id, tok.value);
            });
            self.buf.clear();
            let mode = self.v.firmware().state();
            if self.modes.last().map(|m| m.1) != Some(mode) {
                self.modes.push((t, mode));
            }
        }
    }

    fn mode(&self) -> FlightMode {
        self.v.firmware().state()
    }

    fn gesture(&mut self, g: Gesture, then_s: f64) {
        assert!(self.v.perform_gesture(g));
        self.run(then_s);
    }

    fn counters(&self) -> Counts {
        counts(&self.v)
    }
}

/// The onboard computer's window counts beside the firmware's input counts.
#[derive(Debug, Clone, Copy)]
#[allow(dead_code)] // `not_human` is read in the failure messages only
struct Counts {
    windows: u32,
    not_human: u32,
    inputs: u32,
    refused: u32,
}

fn counts(v: &Vehicle) -> Counts {
    let r = v.onboard().gestures().expect("gestures on").counters;
    let g = v.firmware().gestures();
    Counts {
        windows: r.windows,
        not_human: r.not_human,
        inputs: g.inputs,
        refused: g.refused,
    }
}

/// Proceed and retreat on the ground, take off while landing is refused… whatever the
/// operator does, the vehicle only makes transitions the table allows, and reports
/// each refused gesture input as refused.
#[test]
fn a_gesture_never_does_what_the_table_refuses_in_that_state() {
    let mut b = Bench::new(21);
    b.run(3.0);
    // On the ground: proceed and retreat are refused (wrong state), nothing moves.
    for g in [Gesture::Proceed, Gesture::Retreat] {
        b.gesture(g, 4.0);
        assert_eq!(b.mode(), FlightMode::Ground);
    }
    let c = b.counters();
    assert_eq!((c.inputs, c.refused), (2, 2), "{c:?}");
    b.run(1.0);
    let refused: Vec<_> = b
        .gesture_inputs
        .iter()
        .map(|(_, g)| (g.input, g.refused))
        .collect();
    use hexa_protocol::fsm::Input;
    assert_eq!(
        refused,
        vec![(Input::Proceed, true), (Input::Retreat, true)]
    );
    // Every mode change of the whole run is one the table allows for the input that
    // caused it: here there was none.
    assert_eq!(b.modes.len(), 1, "{:?}", b.modes);
    // Kill never comes from a gesture: no class maps to it in any state.
    for c in GestureClass::ALL {
        for m in [
            FlightMode::Ground,
            FlightMode::Preflight,
            FlightMode::Tracking,
            FlightMode::Landing,
            FlightMode::Manual,
        ] {
            assert_ne!(c.input(m), Some(Input::Kill));
        }
    }
}

/// Without a heartbeat the table refuses take-off (precondition); a take-off gesture
/// then changes nothing.
#[test]
fn a_take_off_gesture_without_the_preconditions_is_refused() {
    let config = VehicleConfig {
        seed: 22,
        ..VehicleConfig::default()
    };
    let mut v = Vehicle::new(&config).expect("valid");
    v.enable_gestures(model());
    for _ in 0..3000 {
        v.step();
    }
    assert!(v.perform_gesture(Gesture::TakeoffLanding));
    for _ in 0..5000 {
        v.step();
    }
    assert_eq!(v.firmware().state(), FlightMode::Ground);
    let c = counts(&v);
    assert_eq!((c.inputs, c.refused), (1, 1), "{c:?}");
}

/// An operator standing idle for a minute, several people: the idle class never
/// becomes an input and the vehicle stays on the ground.
#[test]
fn an_idle_operator_never_commands() {
    for seed in [31, 32, 33] {
        let mut b = Bench::new(seed);
        b.run(60.0);
        let c = b.counters();
        assert!(c.windows > 150, "{c:?}");
        assert_eq!(c.inputs, 0, "seed {seed}: {c:?}");
        assert_eq!(b.mode(), FlightMode::Ground);
    }
}

/// With the skeleton-noise fault on the tracker sees only clutter: whatever the
/// operator does behind it, no window is human and no input is produced.
#[test]
fn noise_skeletons_never_produce_an_input() {
    for seed in [41, 42, 43, 44] {
        let mut b = Bench::new(seed);
        b.v.apply_fault(Fault::SkeletonNoise(60.0));
        b.run(2.0);
        for g in [
            Gesture::TakeoffLanding,
            Gesture::Proceed,
            Gesture::Retreat,
            Gesture::TakeoffLanding,
        ] {
            b.gesture(g, 5.0);
        }
        let c = b.counters();
        assert!(c.windows > 50, "{c:?}");
        assert_eq!(c.inputs, 0, "seed {seed}: {c:?}");
        assert!(
            c.not_human as f64 >= 0.95 * c.windows as f64,
            "seed {seed}: {c:?}"
        );
        assert_eq!(b.mode(), FlightMode::Ground);
        assert_eq!(b.last.get(&TokenId::GestureHuman), Some(&0));
    }
}

/// The mission of `mission.txt` flown by the operator's gestures alone, headless: take
/// off, track, proceed twice, retreat, land — and the distance setpoint follows.
#[test]
fn a_scripted_mission_is_flown_by_gestures_alone() {
    let text = include_str!("../../assets/scenarios/gesture_mission.txt");
    let lines = script::parse("gesture_mission.txt", text).expect("valid script");
    assert!(
        lines
            .iter()
            .all(|l| !matches!(l.action, script::Action::Send(_))),
        "no uplink command in the script"
    );
    let config = VehicleConfig {
        seed: 7,
        ..VehicleConfig::default()
    };
    let mut v = Vehicle::new(&config).expect("valid");
    let mut csv = Vec::new();
    script::run(&mut v, &lines, &mut csv).expect("runs");
    let text = String::from_utf8(csv).expect("utf-8");
    let mut rows = text.lines();
    let header: Vec<&str> = rows.next().expect("header").split(',').collect();
    let col = |n: &str| header.iter().position(|h| *h == n).expect(n);
    let (t_c, mode_c, z_c) = (col("t_s"), col("mode"), col("z_m"));
    let mut modes: Vec<String> = Vec::new();
    let mut max_height: f64 = 0.0;
    for r in rows {
        let f: Vec<&str> = r.split(',').collect();
        let mode = f[mode_c].to_string();
        if modes.last() != Some(&mode) {
            modes.push(mode);
        }
        let _t: f64 = f[t_c].parse().expect("t");
        max_height = max_height.max(-f[z_c].parse::<f64>().expect("z"));
    }
    let c = counts(&v);
    println!("modes {modes:?}, counters {c:?}, max height {max_height:.2} m");
    assert_eq!(
        modes,
        ["0", "1", "2", "3", "0"],
        "Ground, Preflight, Tracking, Landing, Ground (mode codes): {c:?}"
    );
    assert!(max_height > 0.5);
    // Take off, proceed, proceed, retreat, land: five inputs, all accepted.
    assert_eq!((c.inputs, c.refused), (5, 0), "{c:?}");
    assert_eq!(v.firmware().state(), FlightMode::Ground);
}

/// During the mission's tracking phase each proceed and retreat moves the distance
/// setpoint by one step (0.25 m) and nothing else happens.
#[test]
fn proceed_and_retreat_gestures_move_the_distance_setpoint() {
    let mut b = Bench::new(8);
    b.run(2.0);
    b.gesture(Gesture::TakeoffLanding, 12.0);
    assert_eq!(b.mode(), FlightMode::Tracking, "{:?}", b.modes);
    let distance = |b: &Bench| b.v.firmware().distance_setpoint_m();
    let d0 = distance(&b);
    b.gesture(Gesture::Proceed, 5.0);
    let d1 = distance(&b);
    assert!((d1 - (d0 - 0.25)).abs() < 1e-9, "{d0} → {d1}");
    b.gesture(Gesture::Retreat, 5.0);
    b.gesture(Gesture::Retreat, 5.0);
    let d2 = distance(&b);
    assert!((d2 - (d0 + 0.25)).abs() < 1e-9, "{d0} → {d2}");
    assert_eq!(b.mode(), FlightMode::Tracking);
    b.gesture(Gesture::TakeoffLanding, 3.0);
    assert!(
        matches!(b.mode(), FlightMode::Landing | FlightMode::Ground),
        "{:?}",
        b.modes
    );
    let c = b.counters();
    assert_eq!((c.inputs, c.refused), (5, 0), "{c:?}");
}

/// At 9600 baud the link has no room for the verdict on the schedule, but a gesture's
/// input is answered at once like a command: the station still sees it, in time.
#[test]
fn at_9600_baud_a_gesture_input_still_reaches_the_station() {
    let mut b = Bench::with_config(VehicleConfig {
        seed: 51,
        link: LinkConfig {
            baud: 9600,
            ..LinkConfig::default()
        },
        ..VehicleConfig::default()
    });
    assert_eq!(b.v.firmware().plan().optional_every, None);
    b.run(2.0);
    b.gesture(Gesture::TakeoffLanding, 4.0);
    assert_eq!(b.counters().inputs, 1);
    use hexa_protocol::fsm::Input;
    let got: Vec<_> = b
        .gesture_inputs
        .iter()
        .map(|(_, g)| (g.input, g.refused))
        .collect();
    assert_eq!(got, vec![(Input::TakeOff, false)]);
    // Not on the schedule: no verdict token arrived.
    assert_eq!(b.last.get(&TokenId::GestureClass), None);
}

/// In flight the vehicle leans to hold position and its camera leans with it (the
/// tracking hold flies at a few degrees of pitch). Both classifiers read the skeleton in
/// the person's own axes, so a leaning camera changes nothing even before the firmware
/// levels the frame with its attitude estimate (`features::level`, which it still does:
/// the skeleton it hands on is what a level Kinect would report). Held-out people seen
/// from a camera at −12° pitch, 6° roll and any heading: as many pass the human check as
/// seen as levelled, and the gestures are recognised either way. Since the classifiers
/// cannot tell, the levelling itself is checked on the skeleton: each window's torso axis
/// once levelled is within 1° of the one the level camera saw, and as seen it is not
/// (the lean is 13.4° from vertical, acos(cos 6° · cos 12°)); a levelling turned the
/// wrong way would double the lean.
#[test]
fn a_leaning_camera_still_sees_the_operator_once_the_skeleton_is_levelled() {
    use hexa_sim::hal::{SkeletonFrame, body_to_kinect, kinect_to_body};
    use hexa_sim::onboard::gestures::features::level;
    use nalgebra::{Rotation3, Vector3};

    let m = model();
    let (roll, pitch, heading) = (6f64.to_radians(), (-12f64).to_radians(), 30f64.to_radians());
    let body_to_ned = *Rotation3::from_euler_angles(roll, pitch, heading).matrix();
    // What the leaning camera sees of what a level one at the same heading saw.
    let lean = *Rotation3::from_euler_angles(roll, pitch, 0.0).matrix();
    let leaning = |f: &SkeletonFrame| {
        let mut out = *f;
        for (j, p) in out.joints.iter_mut().enumerate() {
            if f.tracked(j) {
                let k = Vector3::new(p[0].into(), p[1].into(), p[2].into());
                let b = body_to_kinect(&(lean.transpose() * kinect_to_body(&k)));
                *p = [b.x as f32, b.y as f32, b.z as f32];
            }
        }
        out
    };
    let (mut windows, mut human_raw, mut human_levelled, mut correct) = (0, 0, 0, 0);
    // Worst levelled and least raw angle of a window's torso axis from the level camera's.
    let (mut worst_levelled, mut least_raw) = (0f64, f64::INFINITY);
    for w in skeleton_csv::synth_windows(10, HELD_OUT_SEEDS[0]) {
        let Some(label) = w.label.as_deref().filter(|l| *l != NOISE_LABEL) else {
            continue;
        };
        let tilted: Vec<SkeletonFrame> = w.frames.iter().map(leaning).collect();
        let levelled: Vec<SkeletonFrame> = tilted.iter().map(|f| level(f, &body_to_ned)).collect();
        let seen_level = torso_axis(&w.frames);
        worst_levelled = worst_levelled.max(angle_deg(&torso_axis(&levelled), &seen_level));
        least_raw = least_raw.min(angle_deg(&torso_axis(&tilted), &seen_level));
        let raw = m.classify(&tilted).expect("30 frames");
        let fixed = m.classify(&levelled).expect("30 frames");
        windows += 1;
        human_raw += usize::from(raw.human);
        human_levelled += usize::from(fixed.human);
        correct += usize::from(fixed.human && m.label(fixed.class) == label);
    }
    let pct = |n: usize| 100.0 * n as f64 / windows as f64;
    println!(
        "{windows} windows at −12° pitch, 6° roll: human {:.1} % as seen, {:.1} % levelled; \
         levelled and correctly classified {:.1} %",
        pct(human_raw),
        pct(human_levelled),
        pct(correct)
    );
    println!(
        "torso axis against the level camera's: levelled at most {worst_levelled:.3}°, \
         as seen at least {least_raw:.2}°"
    );
    assert!(
        worst_levelled < 1.0,
        "levelled torso {worst_levelled:.2}° off"
    );
    assert!(
        least_raw > 10.0,
        "the lean reached the frames: {least_raw:.2}°"
    );
    assert!(pct(human_raw) >= 99.0);
    assert!(pct(human_levelled) >= 99.0);
    assert!(pct(correct) >= 97.0);
}
