//! The human/noise kernel as the flight computer evaluates it: the model's centres in
//! single precision, eight to a block and feature-major inside it, so that one vector
//! holds one feature of eight centres; eˣ by a branch-free polynomial in the same
//! lanes. Scoring a window's ten sampled frames is then 75 blocks × 10 frames of
//! straight vector arithmetic, against 6 000 calls of the C library's `exp` and as many
//! 17-term distance loops in double precision ([`KernelClassifier::score`], which stays
//! the reference and what training uses).
//!
//! Precision: features are within a few units and σ ≥ 0.1, so the f32 distances and
//! eˣ are good to about 10⁻⁶ of each weight; the sums are kept in f64. A score differs
//! from the reference by less than 10⁻⁵ of Σ|αᵢ| (tested below), far inside the eq 4.11
//! band's width.

use super::features::HUMAN_FEATURES;
use super::kernel::KernelClassifier;

/// Centres per block: one AVX2 vector of f32.
const LANES: usize = 8;

/// One block: feature k of centre j is `coords[k][j]`.
#[derive(Debug, Clone, PartialEq)]
struct Block {
    coords: [[f32; LANES]; HUMAN_FEATURES],
    alpha: [f32; LANES],
}

/// The blocked single-precision copy of a [`KernelClassifier`].
#[derive(Debug, Clone, Default, PartialEq)]
pub struct KernelScorer {
    blocks: Vec<Block>,
    centres: usize,
    /// −1 / 2σ².
    gain: f32,
}

impl KernelScorer {
    pub fn new(k: &KernelClassifier) -> KernelScorer {
        let blocks = k
            .centres
            .chunks(LANES)
            .zip(k.alpha.chunks(LANES))
            .map(|(cs, alphas)| {
                // Padding centres weigh nothing (their eˣ ≤ 1, so 0 · eˣ = 0).
                let mut b = Block {
                    coords: [[0.0; LANES]; HUMAN_FEATURES],
                    alpha: [0.0; LANES],
                };
                for (j, (c, &a)) in cs.iter().zip(alphas).enumerate() {
                    for (f, &x) in c.iter().enumerate() {
                        b.coords[f][j] = x as f32;
                    }
                    b.alpha[j] = a as f32;
                }
                b
            })
            .collect();
        KernelScorer {
            blocks,
            centres: k.centres.len().min(k.alpha.len()),
            gain: (-0.5 / (k.sigma * k.sigma)) as f32,
        }
    }

    /// Whether this is the scorer of `k` (same centres count and σ): a model put
    /// together without [`KernelScorer::new`] is scored by the reference instead.
    pub fn is_for(&self, k: &KernelClassifier) -> bool {
        self.centres == k.centres.len() && self.gain == (-0.5 / (k.sigma * k.sigma)) as f32
    }

    /// The kernel score f(x) = Σ αᵢ K(x, xᵢ) of each point.
    pub fn scores<const N: usize>(&self, xs: &[[f64; HUMAN_FEATURES]; N]) -> [f64; N] {
        scores_multiversioned(self, xs)
    }

    #[inline(always)]
    fn scores_any<const N: usize>(&self, xs: &[[f64; HUMAN_FEATURES]; N]) -> [f64; N] {
        // Plain loops, not `xs.map`: a closure would be compiled apart from this
        // function and miss its AVX2. Two points a pass over the blocks: each centre
        // vector is loaded once for both, and their two sums of squares are
        // independent chains of additions.
        let x: [[f32; HUMAN_FEATURES]; N] = xs.map(|x| x.map(|v| v as f32));
        let mut scores = [0.0; N];
        let mut i = 0;
        while i < N {
            let (a, b) = (&x[i], &x[(i + 1).min(N - 1)]);
            let mut acc = [[0.0f64; LANES]; 2];
            for blk in &self.blocks {
                let (mut da, mut db) = ([0.0f32; LANES], [0.0f32; LANES]);
                for ((col, &ak), &bk) in blk.coords.iter().zip(a).zip(b) {
                    for ((da, db), &c) in da.iter_mut().zip(db.iter_mut()).zip(col) {
                        *da += (ak - c) * (ak - c);
                        *db += (bk - c) * (bk - c);
                    }
                }
                for (j, &w) in blk.alpha.iter().enumerate() {
                    acc[0][j] += f64::from(w * exp_f32(self.gain * da[j]));
                    acc[1][j] += f64::from(w * exp_f32(self.gain * db[j]));
                }
            }
            scores[i] = acc[0].iter().sum();
            if i + 1 < N {
                scores[i + 1] = acc[1].iter().sum();
            }
            i += 2;
        }
        scores
    }
}

/// 1.5·2²³: added to a float of magnitude below 2²² it rounds it to an integer held in
/// the low mantissa bits.
const ROUND_MAGIC: f32 = 12_582_912.0;
/// ln 2 split so that k·LN2_HI is exact for the k that occur (|k| ≤ 127).
const LN2_HI: f32 = 0.693_359_4;
const LN2_LO: f32 = -2.121_944_4e-4;

/// 1/n! for n = 7 down to 0 (Horner's order): on |r| ≤ ln 2 / 2 the series' remainder
/// is below 6·10⁻⁹ of the result, under half an f32 ulp.
const TAYLOR: [f32; 8] = [
    1.0 / 5040.0,
    1.0 / 720.0,
    1.0 / 120.0,
    1.0 / 24.0,
    1.0 / 6.0,
    0.5,
    1.0,
    1.0,
];

/// eˣ in single precision, branch-free: x = k·ln 2 + r, eʳ by its series, 2ᵏ written
/// into the exponent bits. Arguments below −87 give e⁻⁸⁷ ≈ 1.6·10⁻³⁸ (a weight of
/// nothing, where eˣ would underflow); the kernel passes only x ≤ 0.
#[inline(always)]
fn exp_f32(x: f32) -> f32 {
    let x = x.clamp(-87.0, 88.0);
    let t = x * std::f32::consts::LOG2_E + ROUND_MAGIC;
    let k = t - ROUND_MAGIC;
    let r = (x - k * LN2_HI) - k * LN2_LO;
    let mut p = TAYLOR[0];
    for &c in &TAYLOR[1..] {
        p = p * r + c;
    }
    // t's low bits hold k (two's complement, offset by the magic): 2ᵏ is k + 127 in
    // the exponent field.
    let k_bits = t.to_bits().wrapping_sub(ROUND_MAGIC.to_bits());
    p * f32::from_bits(k_bits.wrapping_add(127) << 23)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn exp_is_within_two_f32_ulp_of_the_double_exp() {
        let mut worst = 0.0f64;
        let mut x = -87.0f32;
        while x <= 0.0 {
            let exact = f64::from(x).exp();
            worst = worst.max((f64::from(exp_f32(x)) - exact).abs() / exact);
            x += 0.000_37;
        }
        assert!(
            worst < 2.0 * f64::from(f32::EPSILON),
            "worst relative error {worst:e}"
        );
        assert_eq!(exp_f32(0.0), 1.0);
        assert!(exp_f32(-1e9) > 0.0 && exp_f32(-1e9) < 1e-37);
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

        /// The dispatched scores (AVX2 where the CPU has it) are bit for bit the
        /// baseline build's.
        #[test]
        fn both_builds_give_the_same_bits(seed: u64, centres in 1usize..40) {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let mut point = || -> [f64; HUMAN_FEATURES] {
                std::array::from_fn(|_| rng.random_range(-1.5..1.5))
            };
            let k = KernelClassifier {
                sigma: 0.8,
                lambda: 1e-4,
                centres: (0..centres).map(|_| point()).collect(),
                alpha: (0..centres).map(|i| 1.0 - (i % 3) as f64).collect(),
                band: [0.0, 1.0],
            };
            let xs: [[f64; HUMAN_FEATURES]; 10] = std::array::from_fn(|_| point());
            let s = KernelScorer::new(&k);
            prop_assert_eq!(s.scores(&xs).map(f64::to_bits), s.scores_any(&xs).map(f64::to_bits));
        }

        /// The blocked f32 scores are the reference f64 scores to within 10⁻⁵ of Σ|α|,
        /// for centre counts that do and do not fill the last block.
        #[test]
        fn blocked_scores_equal_the_reference(
            sigma in 0.1f64..2.0,
            seed: u64,
            centres in 1usize..60,
        ) {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let mut point = || -> [f64; HUMAN_FEATURES] {
                std::array::from_fn(|_| rng.random_range(-1.5..1.5))
            };
            let k = KernelClassifier {
                sigma,
                lambda: 1e-4,
                centres: (0..centres).map(|_| point()).collect(),
                alpha: (0..centres).map(|i| if i % 2 == 0 { 3.5 } else { -2.0 }).collect(),
                band: [0.0, 1.0],
            };
            let xs: [[f64; HUMAN_FEATURES]; 10] = std::array::from_fn(|_| point());
            let scorer = KernelScorer::new(&k);
            prop_assert!(scorer.is_for(&k));
            let scale: f64 = k.alpha.iter().map(|a| a.abs()).sum();
            for (x, fast) in xs.iter().zip(scorer.scores(&xs)) {
                let reference = k.score(x);
                prop_assert!((reference - fast).abs() <= 1e-5 * scale, "{reference} vs {fast}");
            }
        }
    }
}

/// [`KernelScorer::scores`] compiled for the x86-64 baseline and for AVX2 (eight lanes
/// instead of four), the CPU's pick at run time; no fused multiply-adds, so both give
/// the same numbers. A free function: `multiversion` cannot clone methods.
#[multiversion::multiversion(targets("x86_64+avx2"))]
fn scores_multiversioned<const N: usize>(
    scorer: &KernelScorer,
    xs: &[[f64; HUMAN_FEATURES]; N],
) -> [f64; N] {
    scorer.scores_any(xs)
}
