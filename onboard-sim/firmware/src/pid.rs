//! The thesis's PID (Table 5.3) with SPEC's reading: output = P − D + I, the derivative
//! taken on the measurement (so a setpoint step does not kick the output), the
//! integral clamped (anti-windup) and frozen while the output saturates in the same
//! direction, and the output limited.

use crate::params::Gains;
use crate::real::{self as math, Real};

#[derive(Debug, Clone, PartialEq)]
pub struct Pid {
    pub gains: Gains,
    pub out_limit: Real,
    pub i_limit: Real,
    integral: Real,
}

impl Pid {
    pub fn new(gains: Gains, out_limit: Real, i_limit: Real) -> Pid {
        Pid {
            gains,
            out_limit,
            i_limit,
            integral: 0.0,
        }
    }

    /// One step: `error` = setpoint − measurement, `rate` = d(measurement)/dt.
    pub fn update(&mut self, error: Real, rate: Real, dt: Real) -> Real {
        let g = self.gains;
        let unclamped = g.p * error - g.d * rate + self.integral;
        // Integrate only when that does not push a saturated output further out.
        let saturated_same_way = (unclamped >= self.out_limit && error > 0.0)
            || (unclamped <= -self.out_limit && error < 0.0);
        if !saturated_same_way {
            self.integral = (self.integral + g.i * error * dt).clamp(-self.i_limit, self.i_limit);
        }
        (g.p * error - g.d * rate + self.integral).clamp(-self.out_limit, self.out_limit)
    }

    pub fn integral(&self) -> Real {
        self.integral
    }

    pub fn reset(&mut self) {
        self.integral = 0.0;
    }
}

/// Wrap an angle difference in degrees to (−180, 180] (thesis §5.2: −358 → 2).
pub fn wrap_deg(a: Real) -> Real {
    let w = math::rem_euclid(a + 180.0, 360.0) - 180.0;
    if w == -180.0 { 180.0 } else { w }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn yaw_wrap_matches_the_thesis_example() {
        assert!((wrap_deg(-179.0 - 179.0) - 2.0).abs() < 1e-12);
        assert!((wrap_deg(350.0) + 10.0).abs() < 1e-12);
        assert_eq!(wrap_deg(180.0), 180.0);
        assert_eq!(wrap_deg(-180.0), 180.0);
    }

    #[test]
    fn derivative_is_on_the_measurement_and_integral_is_bounded() {
        let mut pid = Pid::new(
            Gains {
                p: 2.0,
                i: 10.0,
                d: 1.0,
            },
            100.0,
            5.0,
        );
        // A setpoint step changes only P (and I), not D: no derivative kick.
        assert_eq!(pid.update(1.0, 0.0, 0.0), 2.0);
        assert_eq!(pid.update(1.0, 3.0, 0.0), -1.0);
        for _ in 0..1000 {
            pid.update(1.0, 0.0, 0.01);
        }
        assert_eq!(pid.integral(), 5.0);
        let mut sat = Pid::new(
            Gains {
                p: 1000.0,
                i: 1.0,
                d: 0.0,
            },
            10.0,
            50.0,
        );
        for _ in 0..100 {
            assert_eq!(sat.update(1.0, 0.0, 0.1), 10.0);
        }
        assert_eq!(sat.integral(), 0.0, "no wind-up while saturated");
    }
}
