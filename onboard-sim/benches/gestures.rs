//! The gesture recogniser's costs (docs/PERFORMANCE.md, "Gestures").
//!
//! `cargo bench -p hexa-sim --bench gestures`:
//! - `classify_window_shipped_model`: one 30-frame window through the shipped model —
//!   lost joints filled, the human/noise kernel on 10 frames against its 800 points,
//!   the 180 features, the network. Goal ≤ 0.1 ms.
//! - `classify_window_naive_baseline`: the same decision made the naive way — the
//!   human/noise kernel on all 30 frames against every frame of the training windows
//!   (the thesis's α over the whole recorded set, here 150 000 frames), and the gesture
//!   by the nearest training window (1-NN over the 180 features).
//! - `train_default_model`: `GestureModel::train` on the default model's 5 000 windows
//!   (`gestures synth --persons 40 --seed 1`: 4 000 gesture and 1 000 noise windows).

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use hexa_sim::firmware::gestures::GestureModel;
use hexa_sim::firmware::gestures::features::{
    GESTURE_FEATURES, HUMAN_FEATURES, fill_lost, gesture_features, human_features,
};
use hexa_sim::hal::SkeletonFrame;
use hexa_sim::plant::operator;
use hexa_sim::skeleton_csv::{NOISE_LABEL, SkeletonWindow, training_sets};

/// The naive classifier: every training frame a kernel point, 1-NN for the gesture.
struct Naive {
    sigma: f64,
    frames: Vec<[f64; HUMAN_FEATURES]>,
    /// Weights of the frames; equal weights (±1 / n) stand in for α: the cost is the
    /// same, a solve over 150 000 points is not (that is the point of choosing points).
    weights: Vec<f64>,
    windows: Vec<([f64; GESTURE_FEATURES], usize)>,
}

impl Naive {
    fn new(train: &[SkeletonWindow], classes: &[String], sigma: f64) -> Naive {
        let mut frames = Vec::new();
        let mut weights = Vec::new();
        let mut windows = Vec::new();
        for w in train {
            let filled = fill_lost(&w.frames);
            let noise = w.label.as_deref() == Some(NOISE_LABEL);
            for j in &filled {
                frames.push(human_features(j));
                weights.push(if noise { -1.0 } else { 1.0 });
            }
            if let Some(c) = classes
                .iter()
                .position(|c| Some(c.as_str()) == w.label.as_deref())
            {
                windows.push((gesture_features(&filled), c));
            }
        }
        let n = weights.len() as f64;
        weights.iter_mut().for_each(|w| *w /= n);
        Naive {
            sigma,
            frames,
            weights,
            windows,
        }
    }

    fn classify(&self, frames: &[SkeletonFrame]) -> (usize, usize) {
        let filled = fill_lost(frames);
        let g = -0.5 / (self.sigma * self.sigma);
        let human = filled
            .iter()
            .filter(|j| {
                let x = human_features(j);
                let s: f64 = self
                    .frames
                    .iter()
                    .zip(&self.weights)
                    .map(|(c, a)| {
                        let d: f64 = x.iter().zip(c).map(|(p, q)| (p - q) * (p - q)).sum();
                        a * (g * d).exp()
                    })
                    .sum();
                s > 0.0
            })
            .count();
        let x = gesture_features(&filled);
        let class = self
            .windows
            .iter()
            .map(|(w, c)| {
                let d: f64 = x.iter().zip(w).map(|(p, q)| (p - q) * (p - q)).sum();
                (d, *c)
            })
            .fold((f64::INFINITY, 0), |b, v| if v.0 < b.0 { v } else { b })
            .1;
        (class, human)
    }
}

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
    let naive = Naive::new(&train, &model.network.classes, model.kernel.sigma);
    let mut slow = c.benchmark_group("naive");
    slow.sample_size(10)
        .measurement_time(Duration::from_secs(20));
    slow.bench_function("classify_window_naive_baseline", |b| {
        b.iter(|| {
            k = (k + 1) % test.len();
            black_box(naive.classify(&test[k].frames))
        })
    });
    slow.finish();

    let (gestures, noise) = training_sets(&train);
    let mut g = c.benchmark_group("train");
    g.sample_size(10).measurement_time(Duration::from_secs(60));
    g.bench_function("train_default_model", |b| {
        b.iter(|| black_box(GestureModel::train(&gestures, &noise, 1).map(|m| m.kernel.sigma)))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
