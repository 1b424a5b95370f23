//! How real people move through a gesture in time (issue 30): one stroke — the arms
//! rise, pass their peak, stay up a while and come straight down — repeated at a period,
//! with rest between. The figures are measured on real people's whole recordings of
//! MSRC-12 (S. Fothergill, H. M. Mentis, P. Kohli, S. Nowozin, "Instructing people for
//! training gestural interactive systems", CHI 2012; persons 1–20, each gesture repeated
//! about ten times), kept here as the 10th, 50th and 90th percentiles over repetitions;
//! the same figures with their definitions are `gesture_dynamics.json` beside the project
//! (`../shared/data/kinect/`), and `tests/operator_tempo.rs` measures generated people
//! against that file by its own definitions.
//!
//! Which real gesture times which flight gesture (docs/GESTURES.md, "In time"):
//! take off/land is MSRC-12's `lift_arms` outright (rest, peak, plane, rise, time above
//! level, period). Proceed and retreat have no counterpart in MSRC-12; both are arms
//! reaching towards the sensor, so they take the period, the rest and the peak elevation
//! of its one push (`push_right`, its higher arm), and the rise and time up of a lift (the
//! file has no times for a one-arm stroke that stays below level).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use super::gesture::Gesture;

/// A figure's 10th, 50th and 90th percentiles over real repetitions.
pub type Percentiles = [f64; 3];

/// MSRC-12 `lift_arms` (the take-off/land sign), lower arm unless named.
pub mod lift_arms {
    use super::Percentiles;
    /// Peak elevation of the lower arm, ° (0 hanging, 90 level, 180 overhead).
    pub const PEAK_ELEV_DEG: Percentiles = [126.366, 135.632, 148.282];
    /// The plane the arms rise in at the peak, ° (0 out to the side, 90 ahead).
    pub const PLANE_AT_PEAK_DEG: Percentiles = [11.982, 26.117, 54.417];
    /// Both arms above level, s.
    pub const S_ABOVE90: Percentiles = [0.785, 1.46, 3.219];
    /// Both arms above 45°, s.
    pub const STROKE_S_ABOVE45: Percentiles = [1.029, 1.889, 3.501];
    /// From the last moment below 45° to the peak, s.
    pub const RISE_S_45_TO_PEAK: Percentiles = [0.47, 0.768, 1.505];
    /// One repetition's action point to the next, s.
    pub const PERIOD_S: Percentiles = [2.607, 3.48, 6.344];
    /// Where the arms rest between strokes (the lower arm's 5th percentile), °.
    pub const REST_ELEV_DEG: Percentiles = [5.081, 6.773, 9.59];
}

/// MSRC-12 `push_right` (one arm pushed towards the sensor), its higher arm.
pub mod push_right {
    use super::Percentiles;
    pub const PEAK_ELEV_HIGHER_ARM_DEG: Percentiles = [57.885, 72.825, 89.623];
    pub const PERIOD_S: Percentiles = [2.303, 3.286, 4.371];
    pub const REST_ELEV_DEG: Percentiles = [4.946, 6.819, 8.813];
}

/// The value at standard-normal score `z` of a figure known by its 10th, 50th and 90th
/// percentiles: a split normal through the three (so a draw with `z` ~ N(0, 1)
/// reproduces them), in log space for durations (`log`), scores clamped at ±2.5.
pub fn at_score(p: Percentiles, z: f64, log: bool) -> f64 {
    const Z90: f64 = 1.281_551_565_545;
    let z = z.clamp(-2.5, 2.5);
    let f = |x: f64| if log { x.max(1e-3).ln() } else { x };
    let (lo, mid, hi) = (f(p[0]), f(p[1]), f(p[2]));
    let v = if z < 0.0 {
        mid + z * (mid - lo) / Z90
    } else {
        mid + z * (hi - mid) / Z90
    };
    if log { v.exp() } else { v }
}

/// The figures one stroke is made of that vary from repetition to repetition.
const FIGURES: usize = 5;
/// How much of a figure's real spread is the person's own (the rest varies stroke to
/// stroke): scores are `PERSON_SHARE · z_person + √(1 − PERSON_SHARE²) · z_stroke`, so
/// each draw keeps the real spread whatever the share. About half the variance each
/// (0.7² ≈ 0.49): the file gives only the pooled spread.
const PERSON_SHARE: f64 = 0.7;
/// After the peak the arms sag this far before they come down, °: the real median curve
/// is 10–15° below its peak 0.3 s either side of it.
const SAG_DEG: f64 = 12.0;

/// A person's tempo: their period for each flight gesture and their own scores for the
/// stroke's figures; each repetition draws the rest from `seed`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tempo {
    seed: u64,
    person_z: [f64; FIGURES],
    /// The repetition period, s: take off/land, then the pushes (proceed, retreat).
    lift_period_s: f64,
    push_period_s: f64,
    /// One curl of the person's beckon, s: a beckon holds up for at least one.
    curl_s: f64,
}

/// One stroke of a gesture, times from its start, s, and the envelope's shape: the arms
/// go from rest (0) to the peak (1) over `rise_s`, sag to `1 − sag` over `hold_s`, and
/// back to rest over `fall_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stroke {
    pub rise_s: f64,
    pub hold_s: f64,
    pub fall_s: f64,
    pub sag: f64,
    /// Take off/land: lower arm's rest and peak elevation, the plane, °.
    pub rest_deg: f64,
    pub peak_deg: f64,
    pub plane_deg: f64,
}

/// The envelope's level that marks a stroke's start and end: where a lift passes 45°
/// (rest ≈ 7°, peak ≈ 136°: 7 + 0.3 · 129 ≈ 46°).
pub const STROKE_LEVEL: f64 = 0.3;

impl Stroke {
    pub fn duration_s(&self) -> f64 {
        self.rise_s + self.hold_s + self.fall_s
    }

    /// 0 at rest … 1 at the peak, `t_s` from the stroke's start.
    pub fn envelope(&self, t_s: f64) -> f64 {
        let ease = |s: f64| 0.5 * (1.0 - (std::f64::consts::PI * s.clamp(0.0, 1.0)).cos());
        if t_s <= 0.0 || t_s >= self.duration_s() {
            0.0
        } else if t_s < self.rise_s {
            ease(t_s / self.rise_s)
        } else if t_s < self.rise_s + self.hold_s {
            1.0 - self.sag * (t_s - self.rise_s) / self.hold_s.max(1e-9)
        } else {
            (1.0 - self.sag) * (1.0 - ease((t_s - self.rise_s - self.hold_s) / self.fall_s))
        }
    }

    /// When the envelope first passes [`STROKE_LEVEL`] rising, and last falls through it, s
    /// from the stroke's start: the stroke as the recogniser should see it.
    pub fn span_s(&self) -> (f64, f64) {
        // ease(s) = L  ⇔  s = acos(1 − 2L) / π.
        let s = |l: f64| (1.0 - 2.0 * l).clamp(-1.0, 1.0).acos() / std::f64::consts::PI;
        let up = self.rise_s * s(STROKE_LEVEL);
        let down_frac = 1.0 - s(1.0 - STROKE_LEVEL / (1.0 - self.sag));
        let down = self.rise_s + self.hold_s + self.fall_s * (1.0 - down_frac);
        (up, down)
    }

    /// The peak, s from the stroke's start.
    pub fn peak_s(&self) -> f64 {
        self.rise_s
    }
}

impl Tempo {
    /// A person's tempo; `curl_s`, one curl of their beckon.
    pub fn random(rng: &mut impl Rng, curl_s: f64) -> Tempo {
        let mut n = || rng.sample::<f64, _>(StandardNormal);
        let person_z: [f64; FIGURES] = std::array::from_fn(|_| n());
        // Who holds the arms up long repeats slowly: the period's score shares the
        // person's score for time above level (the real p90 of 3.2 s above level needs
        // a period over 4 s), keeping its own spread.
        let share = (1.0 - PERSON_SHARE * PERSON_SHARE).sqrt();
        let (zl, zp) = (
            PERSON_SHARE * person_z[4] + share * n(),
            PERSON_SHARE * person_z[4] + share * n(),
        );
        Tempo {
            seed: rng.random(),
            person_z,
            lift_period_s: at_score(lift_arms::PERIOD_S, zl, true),
            push_period_s: at_score(push_right::PERIOD_S, zp, true),
            curl_s,
        }
    }

    /// The period of `g`'s repetitions, s (never shorter than a stroke and a rest of
    /// 0.5 s: [`Tempo::stroke`] keeps every stroke within it).
    pub fn period_s(&self, g: Gesture) -> f64 {
        match g {
            Gesture::TakeoffLanding => self.lift_period_s,
            _ => self.push_period_s,
        }
    }

    /// Repetition `k` of `g` for this person.
    pub fn stroke(&self, g: Gesture, k: u64) -> Stroke {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed ^ k.wrapping_mul(0x9E37_79B9_7F4A_7C15));
        let share = (1.0 - PERSON_SHARE * PERSON_SHARE).sqrt();
        let z: [f64; FIGURES] = std::array::from_fn(|i| {
            PERSON_SHARE * self.person_z[i] + share * rng.sample::<f64, _>(StandardNormal)
        });
        let (rest, peak) = match g {
            Gesture::TakeoffLanding => (
                at_score(lift_arms::REST_ELEV_DEG, z[0], false),
                at_score(lift_arms::PEAK_ELEV_DEG, z[1], false),
            ),
            _ => (
                at_score(push_right::REST_ELEV_DEG, z[0], false),
                at_score(push_right::PEAK_ELEV_HIGHER_ARM_DEG, z[1], false),
            ),
        };
        let plane = at_score(lift_arms::PLANE_AT_PEAK_DEG, z[2], false).clamp(0.0, 90.0);
        let rise_45 = at_score(lift_arms::RISE_S_45_TO_PEAK, z[3], true);
        let above_90 = at_score(lift_arms::S_ABOVE90, z[4], true);
        // The lift's own geometry, used for the timing of every gesture (see the module
        // doc): a cosine rise from rest to the lift's peak reaches 45° at s45 of the way.
        let lift_rest = lift_arms::REST_ELEV_DEG[1];
        let lift_peak = if g == Gesture::TakeoffLanding {
            peak
        } else {
            lift_arms::PEAK_ELEV_DEG[1]
        };
        let frac = |level: f64, from: f64, to: f64| {
            (1.0 - 2.0 * ((level - from) / (to - from)).clamp(0.0, 1.0)).acos()
                / std::f64::consts::PI
        };
        let s45 = frac(45.0, lift_rest, lift_peak);
        let mut rise_s = rise_45 / (1.0 - s45).max(0.2);
        // The fall mirrors the rise (the real curve around the peak is near-symmetric).
        let mut fall_s = rise_s;
        // Every stroke fits its period with half a second of rest: a slow rise in a
        // short period is made quicker, not cut off.
        let room = self.period_s(g) - 0.5;
        if rise_s + fall_s + 0.05 > room {
            let k = (room - 0.05) / (rise_s + fall_s);
            rise_s *= k;
            fall_s *= k;
        }
        let sag_deg = SAG_DEG.min(0.5 * (lift_peak - 90.0).max(0.0));
        let held = lift_peak - sag_deg;
        let up_above_90 = rise_s * (1.0 - frac(90.0, lift_rest, lift_peak));
        let down_above_90 = fall_s * (1.0 - frac(90.0, held, lift_rest).min(1.0));
        let mut hold_s = (above_90 - up_above_90 - down_above_90).max(0.05);
        if g == Gesture::Proceed {
            hold_s = hold_s.max(self.curl_s);
        }
        hold_s = hold_s.min(room - rise_s - fall_s).max(0.05);
        Stroke {
            rise_s,
            hold_s,
            fall_s,
            sag: sag_deg / (lift_peak - lift_rest),
            rest_deg: rest,
            peak_deg: peak,
            plane_deg: plane,
        }
    }

    /// Which repetition of `g` is under way at `t_s` (from the first one's start), and
    /// how far into it, s.
    pub fn repetition_at(&self, g: Gesture, t_s: f64) -> (u64, f64) {
        let period = self.period_s(g);
        let t = t_s.max(0.0);
        let k = (t / period).floor();
        (k as u64, t - k * period)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A draw at the 10th, 50th and 90th percentile scores gives the figure's own
    /// percentiles, linear or in log space.
    #[test]
    fn scores_land_on_the_percentiles() {
        let p = [1.0, 2.0, 5.0];
        for log in [false, true] {
            assert!((at_score(p, 0.0, log) - 2.0).abs() < 1e-9);
            assert!((at_score(p, -1.281_551_565_545, log) - 1.0).abs() < 1e-9);
            assert!((at_score(p, 1.281_551_565_545, log) - 5.0).abs() < 1e-9);
        }
    }

    /// The envelope is 0 at both ends, 1 at the peak, continuous, and its span lies
    /// where it crosses the stroke level.
    #[test]
    fn a_stroke_rises_peaks_and_falls() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for _ in 0..50 {
            let tempo = Tempo::random(&mut rng, 1.0);
            for g in [Gesture::TakeoffLanding, Gesture::Retreat, Gesture::Proceed] {
                let s = tempo.stroke(g, rng.random_range(0..20));
                assert!(s.duration_s() + 0.5 <= tempo.period_s(g) + 1e-9);
                assert_eq!(s.envelope(0.0), 0.0);
                assert!((s.envelope(s.peak_s()) - 1.0).abs() < 1e-9);
                assert!(s.envelope(s.duration_s() - 1e-6) < 1e-3);
                let (up, down) = s.span_s();
                assert!((s.envelope(up) - STROKE_LEVEL).abs() < 1e-6, "{up}");
                assert!((s.envelope(down) - STROKE_LEVEL).abs() < 1e-6, "{down}");
                let mut last = 0.0;
                for k in 1..1000 {
                    let e = s.envelope(s.duration_s() * k as f64 / 1000.0);
                    assert!((e - last).abs() < 0.02, "a jump in the envelope");
                    last = e;
                }
            }
        }
    }
}
