//! The gesture recogniser's costs (docs/PERFORMANCE.md, "Gestures").
//!
//! `cargo bench -p hexa-sim --bench gestures`:
//! - `classify_window_shipped_model`: one 30-frame window through the shipped model —
//!   lost joints filled, the human/noise kernel on 10 frames against its 600 points in
//!   the flight computer's blocked single-precision layout (`KernelScorer`), the 270
//!   features, the network. Goal ≤ 0.1 ms.
//! - `classify_window_reference_kernel`: the same model and window with the kernel
//!   scored the obvious way, `KernelClassifier::score` in double precision with the C
//!   library's `exp` (the reference the fast scorer is tested against); everything else
//!   the same.
//! - `recogniser_one_second`: 30 frames of a person lifting their arms through the
//!   `Recogniser` as the onboard computer runs it: ten judged windows (a verdict every 3
//!   frames) and the stroke-shape checks — the onboard computer's whole gesture cost for
//!   one second of skeletons.
//! - `shape_checks_45_frames`: the three stroke-shape checks (lift, push, beckon) over
//!   the 45 frames the recogniser keeps: what a verdict adds to its classification.
//! - `train_default_model`: `GestureModel::train` on the default model's 7 000 windows
//!   (`gestures synth --persons 40 --seed 1`: 6 000 gesture and 1 000 noise windows).

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use hexa_sim::onboard::gestures::kernel_scorer::KernelScorer;
use hexa_sim::onboard::gestures::lift_shape::{shows_a_beckon, shows_a_lift, shows_a_push};
use hexa_sim::onboard::gestures::{GestureModel, Recogniser};
use hexa_sim::plant::operator::{self, CameraMotion, CameraView, Gesture, Motion, Person, Tracker};
use hexa_sim::skeleton_csv::{self, training_sets};
use rand::SeedableRng;

fn bench(c: &mut Criterion) {
    let model = GestureModel::shipped().expect("the shipped model loads");
    let train = skeleton_csv::synth_windows(40, 1);
    let test = skeleton_csv::synth_windows(2, 901);
    let mut k = 0;
    c.bench_function("classify_window_shipped_model", |b| {
        b.iter(|| {
            k = (k + 1) % test.len();
            black_box(model.classify(&test[k].frames))
        })
    });
    // Without its scorer the model falls back to the reference kernel.
    let reference = GestureModel {
        scorer: KernelScorer::default(),
        ..model.clone()
    };
    c.bench_function("classify_window_reference_kernel", |b| {
        b.iter(|| {
            k = (k + 1) % test.len();
            black_box(reference.classify(&test[k].frames))
        })
    });

    // A person lifting their arms, stroke after stroke, as a recording.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(903);
    let person = Person::random(&mut rng);
    let mut tracker = Tracker::new(&mut rng, person.jitter_scale);
    let camera = CameraView::Wobble(CameraMotion::still());
    let acts = [(Motion::Gesture(Gesture::TakeoffLanding), 60.0)];
    let session = operator::session(&mut rng, &person, &acts, &camera, &mut tracker);
    let mut recogniser = Recogniser::new(model.clone());
    let mut i = 0;
    c.bench_function("recogniser_one_second", |b| {
        b.iter(|| {
            for _ in 0..30 {
                // Times run on across the recording's loops: no gap, no step back.
                let (t, f) = session[i % session.len()];
                let lap = (i / session.len()) as f64 * (session.len() as f64 / 30.0);
                black_box(recogniser.on_frame(t + lap, f));
                i += 1;
            }
        })
    });
    let frames: Vec<_> = session.iter().map(|(_, f)| *f).collect();
    let mut j = 0;
    c.bench_function("shape_checks_45_frames", |b| {
        b.iter(|| {
            j = (j + 10) % (frames.len() - 45);
            let w = &frames[j..j + 45];
            black_box((shows_a_lift(w), shows_a_push(w), shows_a_beckon(w)))
        })
    });

    let (gestures, noise) = training_sets(&train);
    let mut g = c.benchmark_group("train");
    g.sample_size(10).measurement_time(Duration::from_secs(120));
    g.bench_function("train_default_model", |b| {
        b.iter(|| black_box(GestureModel::train(&gestures, &noise, 1).map(|m| m.kernel.sigma)))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
