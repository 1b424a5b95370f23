//! Human/noise classifier (thesis §4.3.1): Gaussian-kernel regularised least squares,
//! α = (K + λnI)⁻¹y (eq 4.10) by Cholesky, labels +1 human / −1 noise; σ and λ by
//! k-fold cross-validation (Table A.1); a frame is human when its score lies in the
//! band around the human label +1 that the held-out folds place (eq 4.11's band, made
//! for people the fit has not seen: see [`human_band`]).

use nalgebra::{DMatrix, DVector};
use rand::Rng;
use rand::seq::SliceRandom;
use serde::{Deserialize, Serialize};

use super::features::HUMAN_FEATURES;

/// The trained classifier: the kernel's points and weights.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KernelClassifier {
    pub sigma: f64,
    pub lambda: f64,
    pub centres: Vec<[f64; HUMAN_FEATURES]>,
    pub alpha: Vec<f64>,
    /// The human band (eq 4.11's, placed by held-out scores: [`human_band`]): a score in
    /// [lo, hi] is human.
    pub band: [f64; 2],
}

/// Cross-validation result: correct held-out predictions for every σ (rows) and λ
/// (columns), out of `points`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CvTable {
    pub folds: usize,
    pub points: usize,
    pub sigmas: Vec<f64>,
    pub lambdas: Vec<f64>,
    /// `None` where K + λnI was not positive definite in some fold.
    pub correct: Vec<Vec<Option<usize>>>,
}

impl CvTable {
    /// The table as the thesis prints it (Table A.1).
    pub fn render(&self) -> String {
        let mut s = format!(
            "{}-fold cross-validation, {} points: correct held-out predictions\n{:>10}",
            self.folds, self.points, ""
        );
        for l in &self.lambdas {
            s += &format!(" {:>10}", format!("λ={l:.0e}"));
        }
        s.push('\n');
        for (sigma, row) in self.sigmas.iter().zip(&self.correct) {
            s += &format!("{:>10}", format!("σ={sigma}"));
            for c in row {
                s += &match c {
                    Some(n) => format!(" {n:>10}"),
                    None => format!(" {:>10}", "—"),
                };
            }
            s.push('\n');
        }
        s
    }
}

pub const SIGMAS: [f64; 5] = [0.1, 0.2, 0.4, 0.8, 1.6];
pub const LAMBDAS: [f64; 5] = [1e-2, 1e-4, 1e-6, 1e-8, 1e-10];
pub const FOLDS: usize = 5;
/// The held-out human scores' tail the band's low end stays below, and the held-out noise
/// scores' tail it stays above.
pub const BAND_TAIL: f64 = 0.005;

fn quantile(xs: &[f64], q: f64) -> f64 {
    let mut v = xs.to_vec();
    v.sort_by(f64::total_cmp);
    v.get(((v.len().max(1) - 1) as f64 * q).round() as usize)
        .copied()
        .unwrap_or(0.0)
}

/// The human band from the held-out scores of the cross-validation folds, people and
/// clutter the fit had not seen. The thesis's eq 4.11 takes μ ± 2.575 s of human scores:
/// 99 % of the people like those in training, but a real body the generator never made
/// scores lower (the kernel decays away from every centre it knows) and falls out of so
/// narrow a band, while noise scores near −1. So the low end sits halfway between the
/// humans' low tail and the noise's high tail (the widest margin to both), and the band
/// is symmetric about +1: a score above the label is no less human than one below.
pub fn human_band(human: &[f64], noise: &[f64]) -> [f64; 2] {
    let h = quantile(human, BAND_TAIL);
    let n = if noise.is_empty() {
        -1.0
    } else {
        quantile(noise, 1.0 - BAND_TAIL)
    };
    let lo = (0.5 * (h + n)).min(h);
    [lo, 2.0 - lo]
}

/// A fold for every point: persons shuffled and dealt round the folds when there are
/// at least [`FOLDS`] of them, points without a person (or all points, with fewer
/// persons) dealt at random.
fn assign_folds(group: &[Option<usize>], rng: &mut impl Rng) -> Vec<usize> {
    let mut persons: Vec<usize> = group.iter().flatten().copied().collect();
    persons.sort_unstable();
    persons.dedup();
    persons.shuffle(rng);
    let by_person = persons.len() >= FOLDS;
    let mut order: Vec<usize> = (0..group.len()).collect();
    order.shuffle(rng);
    let mut folds = vec![0; group.len()];
    for (k, &i) in order.iter().enumerate() {
        folds[i] = match group[i] {
            Some(p) if by_person => persons.iter().position(|&q| q == p).unwrap_or(0) % FOLDS,
            _ => k % FOLDS,
        };
    }
    folds
}

fn sq_dist(a: &[f64; HUMAN_FEATURES], b: &[f64; HUMAN_FEATURES]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

fn gram(points: &[&[f64; HUMAN_FEATURES]], sigma: f64) -> DMatrix<f64> {
    let g = -0.5 / (sigma * sigma);
    let n = points.len();
    DMatrix::from_fn(n, n, |i, j| (g * sq_dist(points[i], points[j])).exp())
}

/// α = (K + λnI)⁻¹y, `None` if the matrix is not positive definite in floating point.
fn solve(k: &DMatrix<f64>, y: &DVector<f64>, lambda: f64) -> Option<DVector<f64>> {
    let n = k.nrows();
    let a = k + DMatrix::identity(n, n) * (lambda * n as f64);
    a.cholesky().map(|c| c.solve(y))
}

fn score_with<'a>(
    x: &[f64; HUMAN_FEATURES],
    centres: impl IntoIterator<Item = &'a [f64; HUMAN_FEATURES]>,
    alpha: &[f64],
    sigma: f64,
) -> f64 {
    let g = -0.5 / (sigma * sigma);
    centres
        .into_iter()
        .zip(alpha)
        .map(|(c, a)| a * (g * sq_dist(x, c)).exp())
        .sum()
}

impl KernelClassifier {
    /// f(x) = Σ αᵢ K(x, xᵢ): near +1 for a human, near −1 for noise.
    pub fn score(&self, x: &[f64; HUMAN_FEATURES]) -> f64 {
        score_with(x, &self.centres, &self.alpha, self.sigma)
    }

    pub fn is_human(&self, score: f64) -> bool {
        score >= self.band[0] && score <= self.band[1]
    }

    /// Train on labelled points (+1 human, −1 noise), choosing σ and λ by
    /// [`FOLDS`]-fold cross-validation over [`SIGMAS`] × [`LAMBDAS`]. `group[i]` is
    /// point i's person (`None`: no person, e.g. clutter): a person's points all go
    /// to one fold, so held-out scores are those of people the fit has not seen —
    /// the band is then as wide as a new operator needs. `None` if no pair could be
    /// solved or there are fewer points than folds.
    pub fn train(
        points: &[([f64; HUMAN_FEATURES], f64)],
        group: &[Option<usize>],
        rng: &mut impl Rng,
    ) -> Option<(KernelClassifier, CvTable)> {
        let n = points.len();
        if n < FOLDS * 2 || group.len() != n {
            return None;
        }
        let folds = assign_folds(group, rng);
        let fold_of = |i: usize| folds[i];
        let order: Vec<usize> = (0..n).collect();
        let mut correct = vec![vec![Some(0usize); LAMBDAS.len()]; SIGMAS.len()];
        // Held-out human and noise scores per (σ, λ): the band.
        let mut held_human = vec![vec![Vec::new(); LAMBDAS.len()]; SIGMAS.len()];
        let mut held_noise = vec![vec![Vec::new(); LAMBDAS.len()]; SIGMAS.len()];
        for fold in 0..FOLDS {
            let train: Vec<usize> = (0..n)
                .filter(|&i| fold_of(i) != fold)
                .map(|i| order[i])
                .collect();
            let test: Vec<usize> = (0..n)
                .filter(|&i| fold_of(i) == fold)
                .map(|i| order[i])
                .collect();
            let tp: Vec<&[f64; HUMAN_FEATURES]> = train.iter().map(|&i| &points[i].0).collect();
            let y = DVector::from_iterator(train.len(), train.iter().map(|&i| points[i].1));
            for (si, &sigma) in SIGMAS.iter().enumerate() {
                let k = gram(&tp, sigma);
                for (li, &lambda) in LAMBDAS.iter().enumerate() {
                    let Some(alpha) = solve(&k, &y, lambda) else {
                        correct[si][li] = None;
                        continue;
                    };
                    for &i in &test {
                        let (x, label) = &points[i];
                        let s = score_with(x, tp.iter().copied(), alpha.as_slice(), sigma);
                        if let Some(c) = correct[si][li].as_mut() {
                            *c += usize::from((s >= 0.0) == (*label > 0.0));
                        }
                        if *label > 0.0 {
                            held_human[si][li].push(s);
                        } else {
                            held_noise[si][li].push(s);
                        }
                    }
                }
            }
        }
        // Best score; ties go to the larger λ, then the larger σ (the smoother fit).
        let mut best: Option<(usize, usize, usize)> = None;
        for (si, row) in correct.iter().enumerate() {
            for (li, c) in row.iter().enumerate() {
                let Some(c) = *c else { continue };
                let better = match best {
                    None => true,
                    Some((bc, bs, bl)) => c > bc || (c == bc && (li < bl || (li == bl && si > bs))),
                };
                if better {
                    best = Some((c, si, li));
                }
            }
        }
        let (_, si, li) = best?;
        let (sigma, lambda) = (SIGMAS[si], LAMBDAS[li]);
        let all: Vec<&[f64; HUMAN_FEATURES]> = points.iter().map(|p| &p.0).collect();
        let y = DVector::from_iterator(n, points.iter().map(|p| p.1));
        let alpha = solve(&gram(&all, sigma), &y, lambda)?;
        let band = human_band(&held_human[si][li], &held_noise[si][li]);
        let model = KernelClassifier {
            sigma,
            lambda,
            centres: points.iter().map(|p| p.0).collect(),
            alpha: alpha.iter().copied().collect(),
            band,
        };
        let table = CvTable {
            folds: FOLDS,
            points: n,
            sigmas: SIGMAS.to_vec(),
            lambdas: LAMBDAS.to_vec(),
            correct,
        };
        Some((model, table))
    }
}
