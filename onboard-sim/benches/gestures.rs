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
//! - `train_default_model`: `GestureModel::train` on the default model's 7 000 windows
//!   (`gestures synth --persons 40 --seed 1`: 6 000 gesture and 1 000 noise windows).

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use hexa_sim::onboard::gestures::GestureModel;
use hexa_sim::onboard::gestures::kernel_scorer::KernelScorer;
use hexa_sim::plant::operator;
use hexa_sim::skeleton_csv::training_sets;

fn bench(c: &mut Criterion) {
    let model = GestureModel::shipped().expect("the shipped model loads");
    let train = operator::synth_windows(40, 1);
    let test = operator::synth_windows(2, 901);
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
