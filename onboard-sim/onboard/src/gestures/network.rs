//! Gesture network (thesis §4.3.2): mapminmax to [−1, 1] (eq 4.16), one tanh hidden
//! layer (eq 4.12), softmax output (eq 4.13), trained by back-propagation on
//! cross-entropy — mini-batch gradient descent with momentum, seeded initialisation
//! and shuffling, so the same data and seed give the same weights bit for bit.

use nalgebra::{DMatrix, DVector};
use rand::Rng;
use rand::seq::SliceRandom;
use serde::{Deserialize, Serialize};

/// The trained network and its input scaling. Matrices row-major.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Network {
    pub classes: Vec<String>,
    pub inputs: usize,
    pub hidden: usize,
    /// mapminmax: per input, the training set's minimum and maximum.
    pub input_min: Vec<f64>,
    pub input_max: Vec<f64>,
    /// hidden × inputs, and hidden biases.
    pub w1: Vec<f64>,
    pub b1: Vec<f64>,
    /// classes × hidden, and output biases.
    pub w2: Vec<f64>,
    pub b2: Vec<f64>,
}

/// Training settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrainSettings {
    pub hidden: usize,
    pub epochs: usize,
    pub batch: usize,
    pub learning_rate: f64,
    pub momentum: f64,
    /// L2 penalty on the weights (not the biases).
    pub weight_decay: f64,
    /// Label smoothing ε: each target is 1 − ε on its class and ε / classes spread over
    /// all, so the network does not learn to be certain — its probability then means
    /// more on a motion it was never shown.
    pub label_smoothing: f64,
}

impl Default for TrainSettings {
    fn default() -> TrainSettings {
        TrainSettings {
            hidden: 32,
            epochs: 120,
            batch: 32,
            learning_rate: 0.05,
            momentum: 0.9,
            weight_decay: 1e-4,
            label_smoothing: 0.1,
        }
    }
}

/// mapminmax (eq 4.16) with the stored constants; a constant input maps to 0.
fn scale(x: f64, lo: f64, hi: f64) -> f64 {
    if hi > lo {
        2.0 * (x - lo) / (hi - lo) - 1.0
    } else {
        0.0
    }
}

fn softmax_in_place(z: &mut [f64]) {
    let m = z.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let mut sum = 0.0;
    for v in z.iter_mut() {
        *v = (*v - m).exp();
        sum += *v;
    }
    for v in z.iter_mut() {
        *v /= sum;
    }
}

/// Σ aᵢbᵢ in eight independent partial sums: one running sum is a chain of dependent
/// additions the compiler may not reorder (a float's sum depends on its order), eight
/// are lanes it can fill — 270 × 32 products a window went from about 25 µs to a few
/// (docs/PERFORMANCE.md).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; 8];
    let (a8, a_rest) = a.split_at(a.len() - a.len() % 8);
    let (b8, b_rest) = b.split_at(a8.len().min(b.len()));
    for (x, y) in a8.chunks_exact(8).zip(b8.chunks_exact(8)) {
        for i in 0..8 {
            acc[i] += x[i] * y[i];
        }
    }
    let rest: f64 = a_rest.iter().zip(b_rest).map(|(x, y)| x * y).sum();
    acc.iter().sum::<f64>() + rest
}

impl Network {
    /// Class probabilities for one raw input vector (length [`Network::inputs`]).
    pub fn probabilities(&self, x: &[f64]) -> Vec<f64> {
        // Scaled once, not once per hidden unit (the same numbers either way).
        let scaled: Vec<f64> = (0..self.inputs)
            .map(|i| scale(x[i], self.input_min[i], self.input_max[i]))
            .collect();
        let mut h = self.b1.clone();
        for (r, hr) in h.iter_mut().enumerate() {
            let row = &self.w1[r * self.inputs..(r + 1) * self.inputs];
            *hr = (*hr + dot(row, &scaled)).tanh();
        }
        let mut z = self.b2.clone();
        for (c, zc) in z.iter_mut().enumerate() {
            let row = &self.w2[c * self.hidden..(c + 1) * self.hidden];
            *zc += row.iter().zip(&h).map(|(w, v)| w * v).sum::<f64>();
        }
        softmax_in_place(&mut z);
        z
    }

    /// Train on `xs` (each `inputs` long) with class indices `ys` into `classes`.
    /// `None` with no data, mismatched lengths or an index out of range.
    pub fn train(
        xs: &[Vec<f64>],
        ys: &[usize],
        classes: Vec<String>,
        settings: &TrainSettings,
        rng: &mut impl Rng,
    ) -> Option<Network> {
        let n = xs.len();
        let d = xs.first()?.len();
        let c = classes.len();
        if n != ys.len() || xs.iter().any(|x| x.len() != d) || ys.iter().any(|&y| y >= c) {
            return None;
        }
        let mut input_min = vec![f64::INFINITY; d];
        let mut input_max = vec![f64::NEG_INFINITY; d];
        for x in xs {
            for i in 0..d {
                input_min[i] = input_min[i].min(x[i]);
                input_max[i] = input_max[i].max(x[i]);
            }
        }
        let scaled = DMatrix::from_fn(n, d, |k, i| scale(xs[k][i], input_min[i], input_max[i]));
        let hdim = settings.hidden;
        // Glorot-uniform initialisation.
        let mut init = |rows: usize, cols: usize| {
            let a = (6.0 / (rows + cols) as f64).sqrt();
            DMatrix::from_fn(rows, cols, |_, _| rng.random_range(-a..a))
        };
        let mut w1 = init(hdim, d);
        let mut w2 = init(c, hdim);
        let mut b1 = DVector::zeros(hdim);
        let mut b2 = DVector::zeros(c);
        let (mut vw1, mut vw2) = (DMatrix::zeros(hdim, d), DMatrix::zeros(c, hdim));
        let (mut vb1, mut vb2) = (DVector::zeros(hdim), DVector::zeros(c));
        let mut order: Vec<usize> = (0..n).collect();
        let batch = settings.batch.max(1);
        for _ in 0..settings.epochs {
            order.shuffle(rng);
            for chunk in order.chunks(batch) {
                let b = chunk.len();
                let x = DMatrix::from_fn(b, d, |r, i| scaled[(chunk[r], i)]);
                // Forward: H = tanh(X W1ᵀ + b1), P = softmax(H W2ᵀ + b2).
                let mut h = &x * w1.transpose();
                for mut row in h.row_iter_mut() {
                    row += b1.transpose();
                    row.apply(|v| *v = v.tanh());
                }
                let mut p = &h * w2.transpose();
                for mut row in p.row_iter_mut() {
                    row += b2.transpose();
                    let mut z: Vec<f64> = row.iter().copied().collect();
                    softmax_in_place(&mut z);
                    row.copy_from_slice(&z);
                }
                // Cross-entropy's gradient at the softmax input: P − Y, per sample, Y the
                // smoothed target.
                let eps = settings.label_smoothing;
                p.add_scalar_mut(-eps / c as f64);
                for (r, &k) in chunk.iter().enumerate() {
                    p[(r, ys[k])] -= 1.0 - eps;
                }
                p /= b as f64;
                let gw2 = p.transpose() * &h + &w2 * settings.weight_decay;
                let gb2 = p.row_sum().transpose();
                let mut dh = &p * &w2;
                dh.zip_apply(&h, |g, hv| *g *= 1.0 - hv * hv);
                let gw1 = dh.transpose() * &x + &w1 * settings.weight_decay;
                let gb1 = dh.row_sum().transpose();
                let (lr, mu) = (settings.learning_rate, settings.momentum);
                vw1 = &vw1 * mu - gw1 * lr;
                vw2 = &vw2 * mu - gw2 * lr;
                vb1 = &vb1 * mu - gb1 * lr;
                vb2 = &vb2 * mu - gb2 * lr;
                w1 += &vw1;
                w2 += &vw2;
                b1 += &vb1;
                b2 += &vb2;
            }
        }
        let row_major = |m: &DMatrix<f64>| m.transpose().as_slice().to_vec();
        Some(Network {
            classes,
            inputs: d,
            hidden: hdim,
            input_min,
            input_max,
            w1: row_major(&w1),
            b1: b1.as_slice().to_vec(),
            w2: row_major(&w2),
            b2: b2.as_slice().to_vec(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// Two separable blobs in 4-D: learnt, and the same seed gives the same weights.
    #[test]
    fn learns_separable_classes_deterministically() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for k in 0..200 {
            let c = k % 2;
            let centre = if c == 0 { -1.0 } else { 1.0 };
            xs.push(
                (0..4)
                    .map(|_| centre + rng.random_range(-0.8..0.8))
                    .collect(),
            );
            ys.push(c);
        }
        let s = TrainSettings {
            hidden: 6,
            epochs: 30,
            ..TrainSettings::default()
        };
        let classes = vec!["a".to_string(), "b".to_string()];
        let train = |seed| {
            Network::train(
                &xs,
                &ys,
                classes.clone(),
                &s,
                &mut ChaCha8Rng::seed_from_u64(seed),
            )
            .unwrap()
        };
        let net = train(1);
        assert_eq!(net, train(1));
        assert_ne!(net, train(2));
        let right = xs
            .iter()
            .zip(&ys)
            .filter(|&(x, &y)| {
                let p = net.probabilities(x);
                (p[1] > p[0]) == (y == 1)
            })
            .count();
        assert_eq!(right, 200);
        let p = net.probabilities(&xs[0]);
        assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }

    #[test]
    fn the_lane_sum_is_the_plain_sum() {
        for n in [0, 1, 7, 8, 9, 270] {
            let a: Vec<f64> = (0..n).map(|i| (i as f64 * 0.37).sin()).collect();
            let b: Vec<f64> = (0..n).map(|i| (i as f64 * 0.11).cos()).collect();
            let plain: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
            assert!((dot(&a, &b) - plain).abs() < 1e-12, "{n}");
        }
    }

    #[test]
    fn refuses_inconsistent_data() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let s = TrainSettings::default();
        let xs = vec![vec![0.0; 3], vec![1.0; 3]];
        assert!(Network::train(&xs, &[0, 2], vec!["a".into(), "b".into()], &s, &mut rng).is_none());
        assert!(Network::train(&[], &[], vec!["a".into()], &s, &mut rng).is_none());
        let ragged = vec![vec![0.0; 3], vec![1.0; 2]];
        assert!(
            Network::train(&ragged, &[0, 1], vec!["a".into(), "b".into()], &s, &mut rng).is_none()
        );
    }
}
