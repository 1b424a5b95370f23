//! The hexa-X mixer (SPEC §5), with ArduPilot's matrix-mixer priorities: when the
//! demands do not fit between the lowest and highest output, collective gives way
//! first, then yaw, and roll/pitch are scaled down last, so the vehicle keeps its
//! attitude authority.

use crate::real::Real;
/// Roll, pitch and yaw factors per motor (SPEC §5), before normalisation.
const FACTORS: [[Real; 3]; 6] = [
    [-1.0, 0.0, -1.0],
    [1.0, 0.0, 1.0],
    [0.5, 0.866, -1.0],
    [-0.5, -0.866, 1.0],
    [-0.5, 0.866, 1.0],
    [0.5, -0.866, -1.0],
];

#[derive(Debug, Clone)]
pub struct Mixer {
    /// Normalised so the largest |factor| of each axis is 1, as ArduPilot does.
    factors: [[Real; 3]; 6],
    pub out_min: Real,
    pub out_max: Real,
}

/// Demands in µs: roll/pitch/yaw differential, collective absolute.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Demand {
    pub roll: Real,
    pub pitch: Real,
    pub yaw: Real,
    pub collective: Real,
}

/// What the mixer had to give up.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MixLimits {
    pub collective_moved: bool,
    pub yaw_limited: bool,
    pub roll_pitch_scaled: bool,
}

impl Mixer {
    pub fn new(out_min: Real, out_max: Real) -> Mixer {
        let mut max = [0.0 as Real; 3];
        for f in FACTORS {
            for a in 0..3 {
                max[a] = max[a].max(f[a].abs());
            }
        }
        let mut factors = FACTORS;
        for f in factors.iter_mut() {
            for a in 0..3 {
                f[a] /= max[a];
            }
        }
        Mixer {
            factors,
            out_min,
            out_max,
        }
    }

    pub fn factors(&self) -> &[[Real; 3]; 6] {
        &self.factors
    }

    pub fn mix(&self, d: Demand) -> ([Real; 6], MixLimits) {
        let range = self.out_max - self.out_min;
        let mut limits = MixLimits::default();
        let mut rp = [0.0; 6];
        let mut yaw = [0.0; 6];
        for i in 0..6 {
            rp[i] = self.factors[i][0] * d.roll + self.factors[i][1] * d.pitch;
            yaw[i] = self.factors[i][2] * d.yaw;
        }
        let (rp_lo, rp_hi) = min_max(&rp);
        // Roll/pitch alone do not fit: scale them down, no room for yaw.
        let mut rp_scale = 1.0;
        if rp_hi - rp_lo > range {
            rp_scale = range / (rp_hi - rp_lo);
            limits.roll_pitch_scaled = true;
        }
        // Yaw gets what is left around the roll/pitch spread.
        let rp_spread = (rp_hi - rp_lo) * rp_scale;
        let mut combined = [0.0; 6];
        for i in 0..6 {
            combined[i] = rp[i] * rp_scale + yaw[i];
        }
        let (lo, hi) = min_max(&combined);
        if hi - lo > range && d.yaw != 0.0 {
            let room = (range - rp_spread).max(0.0);
            let (y_lo, y_hi) = min_max(&yaw);
            let y_spread = y_hi - y_lo;
            let yaw_scale = if y_spread > 0.0 {
                (room / y_spread).min(1.0)
            } else {
                0.0
            };
            limits.yaw_limited = true;
            for i in 0..6 {
                combined[i] = rp[i] * rp_scale + yaw[i] * yaw_scale;
            }
        }
        let (lo, hi) = min_max(&combined);
        // Collective moves to keep every output inside the range.
        let lowest = self.out_min - lo;
        let highest = self.out_max - hi;
        let collective = if lowest <= highest {
            d.collective.clamp(lowest, highest)
        } else {
            (lowest + highest) / 2.0
        };
        if collective != d.collective {
            limits.collective_moved = true;
        }
        let mut out = [0.0; 6];
        for i in 0..6 {
            out[i] = (collective + combined[i]).clamp(self.out_min, self.out_max);
        }
        (out, limits)
    }
}

fn min_max(v: &[Real; 6]) -> (Real, Real) {
    v.iter()
        .fold((Real::INFINITY, Real::NEG_INFINITY), |(lo, hi), &x| {
            (lo.min(x), hi.max(x))
        })
}
