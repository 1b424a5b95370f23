//! Stick axis mapping: calibration (range and centre), invert, deadband, expo.

use serde::{Deserialize, Serialize};

/// How one raw axis becomes a command in −1 … 1 (or 0 … 1 for throttle).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AxisMapping {
    /// Raw value at full deflection one way, at rest, and the other way.
    pub min: f32,
    pub centre: f32,
    pub max: f32,
    pub invert: bool,
    /// Fraction of the travel around the centre that reads as zero, 0 … 0.5.
    pub deadband: f32,
    /// 0 = linear, 1 = cubic: softer around the centre, full at the ends.
    pub expo: f32,
}

impl Default for AxisMapping {
    fn default() -> AxisMapping {
        AxisMapping {
            min: -1.0,
            centre: 0.0,
            max: 1.0,
            invert: false,
            deadband: 0.05,
            expo: 0.3,
        }
    }
}

/// Zero inside the deadband, then rescaled so the output still reaches ±1.
pub fn deadband(x: f32, band: f32) -> f32 {
    let band = band.clamp(0.0, 0.5);
    let a = x.abs().min(1.0);
    if a <= band {
        0.0
    } else {
        x.signum() * (a - band) / (1.0 - band)
    }
}

/// Expo: (1 − e)·x + e·x³. Keeps sign, keeps ±1 at the ends, monotonic for e in 0 … 1.
pub fn expo(x: f32, e: f32) -> f32 {
    let e = e.clamp(0.0, 1.0);
    let x = x.clamp(-1.0, 1.0);
    (1.0 - e) * x + e * x * x * x
}

impl AxisMapping {
    /// Raw → −1 … 1, centre at 0, each side scaled by its own half of the range.
    pub fn normalise(&self, raw: f32) -> f32 {
        if !raw.is_finite() {
            return 0.0;
        }
        let v = if raw >= self.centre {
            let span = self.max - self.centre;
            if span.abs() < f32::EPSILON {
                0.0
            } else {
                (raw - self.centre) / span
            }
        } else {
            let span = self.centre - self.min;
            if span.abs() < f32::EPSILON {
                0.0
            } else {
                (raw - self.centre) / span
            }
        };
        let v = v.clamp(-1.0, 1.0);
        if self.invert { -v } else { v }
    }

    /// The full chain: calibration, invert, deadband, expo.
    pub fn apply(&self, raw: f32) -> f32 {
        expo(deadband(self.normalise(raw), self.deadband), self.expo)
    }
}

/// Throttle: −1 … 1 from the stick → 0 … 1 (stick down = 0).
pub fn throttle_fraction(x: f32) -> f32 {
    ((x.clamp(-1.0, 1.0) + 1.0) / 2.0).clamp(0.0, 1.0)
}
