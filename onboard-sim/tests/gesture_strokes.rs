//! Gestures at a real person's tempo (issue 30): held-out generated people repeat each
//! flight gesture as real people do (one stroke of about two seconds every period of
//! theirs, rest between) through the vehicle's recogniser exactly as in flight; the rule
//! that sets the spotter's run length, measured on held-out people of the training
//! families; and family C, the near misses, which must never command.
//!
//! `HEXA_GESTURE_MODEL=FILE` evaluates another model file instead of the shipped one.

mod support;
use support::people::median;

use hexa_sim::gesture_stream::{self, Judged};
use hexa_sim::hal::SkeletonFrame;
use hexa_sim::onboard::gestures::GestureModel;
use hexa_sim::onboard::gestures::recogniser::{CONSECUTIVE, MIN_CONFIDENCE};
use hexa_sim::plant::operator::tempo::lift_arms;
use hexa_sim::plant::operator::{
    self, CameraMotion, CameraView, Gesture, Motion, NearMiss, Person, Tracker,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn model() -> GestureModel {
    match std::env::var_os("HEXA_GESTURE_MODEL") {
        Some(path) => GestureModel::load(std::path::Path::new(&path)).expect("the model loads"),
        None => GestureModel::shipped().expect("the shipped model loads"),
    }
}

const FLIGHT: [Gesture; 3] = [Gesture::TakeoffLanding, Gesture::Proceed, Gesture::Retreat];

/// Idle before the first stroke, s.
const LEAD_IN_S: f64 = 3.0;

/// A recording of `person`: idle for the lead-in, then `acts`.
fn record(
    rng: &mut ChaCha8Rng,
    person: &Person,
    acts: &[(Motion, f64)],
) -> Vec<(f64, SkeletonFrame)> {
    let mut all = vec![(Motion::Gesture(Gesture::Idle), LEAD_IN_S)];
    all.extend_from_slice(acts);
    support::people::record(rng, person, &all)
}

/// Stroke `k`'s span (envelope up through, and back down through, the stroke level: a
/// lift's 45°) in a recording where the strokes start after the lead-in, s.
fn stroke_span(person: &Person, g: Gesture, k: u64) -> (f64, f64) {
    let start = LEAD_IN_S + k as f64 * person.tempo.period_s(g);
    let (up, down) = person.tempo.stroke(g, k).span_s();
    (start + up, start + down)
}

/// What one gesture's repetitions gave over many people.
#[derive(Debug, Default)]
struct Tally {
    people: usize,
    fired_at_all: usize,
    /// A fire by the second stroke, within 1 s of its end.
    by_second: usize,
    strokes: usize,
    /// Strokes with a fire of their own (from its start to 1 s past its end).
    strokes_fired: usize,
    /// More than one fire in one stroke's span.
    doubles: usize,
    /// Fires of another input, or outside every stroke.
    wrong: usize,
    /// Fire time − stroke end, s.
    delays: Vec<f64>,
}

const REPETITIONS: u64 = 10;

fn repeat_strokes(m: &GestureModel, seed: u64, people: usize) -> Vec<(Gesture, Tally)> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out: Vec<(Gesture, Tally)> = FLIGHT.iter().map(|&g| (g, Tally::default())).collect();
    for _ in 0..people {
        let person = Person::random(&mut rng);
        for (g, tally) in &mut out {
            let g = *g;
            let period = person.tempo.period_s(g);
            let acts = [
                (Motion::Gesture(g), REPETITIONS as f64 * period),
                (Motion::Gesture(Gesture::Idle), 2.0),
            ];
            let frames = record(&mut rng, &person, &acts);
            let events = gesture_stream::events(m.clone(), &frames, [0.0, 0.0]);
            let spans: Vec<_> = (0..REPETITIONS)
                .map(|k| stroke_span(&person, g, k))
                .collect();
            tally.people += 1;
            tally.strokes += spans.len();
            let mut any = false;
            for (i, &(from, to)) in spans.iter().enumerate() {
                let hits: Vec<_> = events
                    .iter()
                    .filter(|e| e.input == g.label() && e.t_s >= from && e.t_s <= to + 1.0)
                    .collect();
                if let Some(first) = hits.first() {
                    tally.strokes_fired += 1;
                    tally.delays.push(first.t_s - to);
                    if !any && i <= 1 {
                        tally.by_second += 1;
                    }
                    any = true;
                }
                tally.doubles += hits.len().saturating_sub(1);
            }
            tally.fired_at_all += usize::from(any);
            tally.wrong += events
                .iter()
                .filter(|e| {
                    e.input != g.label()
                        || !spans
                            .iter()
                            .any(|&(from, to)| e.t_s >= from && e.t_s <= to + 1.0)
                })
                .count();
        }
    }
    out
}

/// Each flight gesture repeated ten times at the person's own real tempo by 20 held-out
/// people, as the real recordings were made: who fires at all, who by their second
/// stroke, how long after a stroke ends, and never a wrong input or two for one stroke.
/// Goals (issue 30, on real people): ≥ 9 of 10 fire at all, ≥ 8 of 10 by the second
/// stroke, median delay ≤ 0.5 s.
#[test]
fn strokes_at_a_real_tempo_fire_once_soon_after_they_end() {
    let m = model();
    let results = repeat_strokes(&m, 3001, 20);
    println!(
        "| gesture | people firing | by the 2nd stroke | strokes fired | median delay after the stroke's end | two fires in a stroke | wrong |"
    );
    println!("|---|---:|---:|---:|---:|---:|---:|");
    for (g, t) in &results {
        let mut d = t.delays.clone();
        println!(
            "| {} | {} of {} | {} of {} | {} of {} | {:.2} s | {} | {} |",
            g.label(),
            t.fired_at_all,
            t.people,
            t.by_second,
            t.people,
            t.strokes_fired,
            t.strokes,
            median(&mut d),
            t.doubles,
            t.wrong
        );
    }
    for (g, t) in &results {
        let mut d = t.delays.clone();
        assert!(10 * t.fired_at_all >= 9 * t.people, "{g:?}: {t:?}");
        assert!(10 * t.by_second >= 8 * t.people, "{g:?}: {t:?}");
        assert!(median(&mut d) <= 0.5, "{g:?}: {t:?}");
        assert_eq!(t.doubles, 0, "{g:?}");
        assert_eq!(t.wrong, 0, "{g:?}");
    }
}

/// The longest run of agreeing confident human windows of `g` in `rows`.
fn longest_run(rows: &[Judged], g: Gesture) -> usize {
    let mut best = 0;
    let mut run = 0;
    for j in rows {
        if j.human && j.confidence >= MIN_CONFIDENCE && j.class == g.label() {
            run += 1;
            best = best.max(run);
        } else {
            run = 0;
        }
    }
    best
}

/// The rule that sets [`CONSECUTIVE`], stated before family B or C were run with it: on
/// held-out people of the training families (seeds 901, 902), the strokes as short as
/// the real 10th percentile (their span, both arms above 45° for a lift, within ±10 % of
/// the real p10 of 1.03 s), each alone between idle spells; per flight gesture, the 10th
/// percentile of their longest run of agreeing confident windows; K is half the smallest
/// of the three, rounded down — nine short strokes in ten give at least twice the
/// evidence asked for. (A 1st-percentile rule was tried first: one odd stroke in a
/// hundred moved it between 2 and 6 from one retrain to the next.) Fails when a retrained
/// model moves it.
#[test]
fn the_run_length_follows_its_rule() {
    let m = model();
    let p10 = lift_arms::STROKE_S_ABOVE45[0];
    let mut runs = Vec::new();
    for seed in [901u64, 902] {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for _ in 0..20 {
            let person = Person::random(&mut rng);
            for g in FLIGHT {
                for k in 0..60u64 {
                    let stroke = person.tempo.stroke(g, k);
                    let (up, down) = stroke.span_s();
                    if ((down - up) - p10).abs() > 0.1 * p10 {
                        continue;
                    }
                    // Stroke k alone: from its own start, then rest.
                    let start = k as f64 * person.tempo.period_s(g);
                    let frames = {
                        let mut tracker = Tracker::new(&mut rng, person.jitter_scale);
                        let camera = CameraView::Wobble(CameraMotion::still());
                        let offset = Motion::Gesture(Gesture::Idle);
                        let mut f = operator::session(
                            &mut rng,
                            &person,
                            &[(offset, 2.0)],
                            &camera,
                            &mut tracker,
                        );
                        let t0 = f.len() as f64 / 30.0;
                        let d = stroke.duration_s() + 1.5;
                        let n = (d * 30.0) as usize;
                        for i in 0..n {
                            let t = i as f64 / 30.0;
                            let pose = Motion::Gesture(g).pose(&person, start + t);
                            let local = operator::person::joints_local(&person, &pose);
                            let body = operator::person::to_sensor(&person, &local, t0 + t);
                            f.push((t0 + t, tracker.observe(&mut rng, &body, t0 + t, &camera)));
                        }
                        f
                    };
                    let rows = gesture_stream::explain(m.clone(), &frames, [0.0, 0.0]);
                    runs.push((g, longest_run(&rows, g)));
                }
            }
        }
    }
    let n = runs.len();
    let mut rule = usize::MAX;
    for g in FLIGHT {
        let mut l: Vec<usize> = runs.iter().filter(|r| r.0 == g).map(|r| r.1).collect();
        l.sort_unstable();
        println!(
            "{}: {} short strokes, longest runs p1 {} p10 {} median {}",
            g.label(),
            l.len(),
            l[l.len() / 100],
            l[l.len() / 10],
            l[l.len() / 2]
        );
        rule = rule.min(l[l.len() / 10] / 2);
    }
    println!("{n} strokes; the rule gives {rule}, CONSECUTIVE is {CONSECUTIVE}");
    assert!(n >= 150, "{n} short strokes");
    assert_eq!(rule, CONSECUTIVE, "the rule gives {rule}");
}

/// Family C, the near misses — both arms raised in front, stretching, waving both arms,
/// hands to the head, a half-raise — at a real lift's tempo, by 30 held-out people, 10
/// repetitions of each: never a command. Which motion comes closest (the longest run of
/// confident command windows it gave) is printed for the table in docs/GESTURES.md.
#[test]
fn near_misses_never_command() {
    let m = model();
    let mut rng = ChaCha8Rng::seed_from_u64(3002);
    let mut minutes = 0.0;
    let mut rows = Vec::new();
    let mut by_input = std::collections::BTreeMap::<(String, &str), usize>::new();
    for miss in NearMiss::ALL {
        let mut fired = 0;
        let mut closest = 0;
        let mut min = 0.0;
        for _ in 0..30 {
            let person = Person::random(&mut rng);
            let period = person.tempo.period_s(Gesture::TakeoffLanding);
            let acts = [
                (Motion::NearMiss(miss), 10.0 * period),
                (Motion::Gesture(Gesture::Idle), 2.0),
            ];
            let frames = record(&mut rng, &person, &acts);
            min += frames.len() as f64 / 30.0 / 60.0;
            let judged = gesture_stream::explain(m.clone(), &frames, [0.0, 0.0]);
            for input in judged.iter().filter_map(|j| j.input) {
                fired += 1;
                *by_input
                    .entry((miss.label().to_string(), input))
                    .or_default() += 1;
            }
            for g in FLIGHT {
                closest = closest.max(longest_run(&judged, g));
            }
        }
        minutes += min;
        rows.push((miss, fired, closest, min));
    }
    println!(
        "| near miss | minutes | commands | longest run of confident command windows (fires at {CONSECUTIVE}) |"
    );
    println!("|---|---:|---:|---:|");
    for (miss, fired, closest, min) in &rows {
        println!("| {} | {min:.1} | {fired} | {closest} |", miss.label());
    }
    let total: usize = rows.iter().map(|r| r.1).sum();
    println!("family C: {total} commands in {minutes:.1} min; {by_input:?}");
    assert_eq!(total, 0, "{rows:?}");
}
