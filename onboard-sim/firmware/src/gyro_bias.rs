//! Gyro bias estimated at rest and in motion, by one small Kalman filter.
//!
//! At rest the low-passed raw rate is the bias, measured directly. In motion the bias
//! shows in the accelerometer's inclination corrections: a bias error δb (body frame)
//! makes the strapdown attitude drift at R·δb in the earth frame, and the correction,
//! which follows the low-passed gravity direction, then turns back at
//! c ≈ −LP(R·δb). With b the true bias and b̂ the estimate already removed,
//! LP(R)·b ≈ LP(R·b̂) − c: a measurement of the horizontal components of the bias in the
//! earth frame, with LP the accelerometer's own low-pass. What is not horizontal is
//! not observed; a very weak pull keeps its variance from growing without bound.
//!
//! Each noise figure is a standard deviation, and the measurement noise is chosen so
//! that the estimate's variance settles at it: for P⁻ = P + V and P = P⁻W/(P⁻+W), the
//! fixed point P = p needs W = p²/V + p. V lets the variance grow from 0 to
//! (0.1 °/s)² over the forgetting time, so a bias that moves is followed again.

use crate::real::{self as math, Real};

fn sq(x: Real) -> Real {
    x * x
}
use nalgebra::{Matrix3, Vector3};

use super::lowpass2::LowPass2;
use crate::params::InertialParams;

#[derive(Debug, Clone)]
pub struct GyroBias {
    /// rad/s, body frame.
    bias: Vector3<Real>,
    /// Covariance, (rad/s)².
    p: Matrix3<Real>,
    r_lp: LowPass2<9>,
    rb_lp: LowPass2<2>,
}

/// What the bias is measured by this step.
pub enum BiasEvidence<'a> {
    /// At rest: the low-passed raw rate, rad/s.
    Rest(&'a Vector3<Real>),
    /// In motion: the inclination correction applied this step as a rotation vector in
    /// the earth frame (rad).
    Correction(&'a Vector3<Real>),
}

impl GyroBias {
    pub fn new(p: &InertialParams) -> GyroBias {
        let s0 = p.bias_sigma_init_dps.to_radians();
        GyroBias {
            bias: Vector3::zeros(),
            p: Matrix3::from_diagonal_element(s0 * s0),
            r_lp: LowPass2::new(p.tau_acc_s),
            rb_lp: LowPass2::new(p.tau_acc_s),
        }
    }

    pub fn bias(&self) -> Vector3<Real> {
        self.bias
    }

    /// Standard deviation of the estimate, rad/s (the largest axis).
    pub fn sigma(&self) -> Real {
        math::sqrt(self.p.diagonal().max().max(0.0))
    }

    /// One step of `dt` seconds. `r`: the attitude (body → earth) the accelerometer
    /// correction was made in; `evidence`: `None` when this step tells nothing.
    pub fn update(
        &mut self,
        p: &InertialParams,
        r: &Matrix3<Real>,
        evidence: Option<BiasEvidence>,
        dt: Real,
    ) {
        if dt <= 0.0 {
            return;
        }
        let rb = r * self.bias;
        let r_lp = Matrix3::from_row_slice(&self.r_lp.update(row_major(r), dt));
        let rb_lp = self.rb_lp.update([rb.x, rb.y], dt);

        let s0 = p.bias_sigma_init_dps.to_radians();
        let forget = sq((0.1 as Real).to_radians()) * dt / p.bias_forgetting_s.max(1e-6);
        for i in 0..3 {
            if self.p[(i, i)] < s0 * s0 {
                self.p[(i, i)] += forget;
            }
        }
        let w_for = |sigma_dps: Real| {
            let v = sq(sigma_dps.to_radians());
            v * v / forget + v
        };
        let Some(evidence) = evidence else {
            return;
        };
        let (h, e, w) = match evidence {
            BiasEvidence::Rest(gyro_lp) => {
                let w = w_for(p.bias_sigma_rest_dps);
                (Matrix3::identity(), gyro_lp - self.bias, Vector3::repeat(w))
            }
            BiasEvidence::Correction(angle) => {
                let c = angle / dt;
                let hb = r_lp * self.bias;
                let e = Vector3::new(rb_lp[0] - c.x - hb.x, rb_lp[1] - c.y - hb.y, -hb.z);
                let w = w_for(p.bias_sigma_motion_dps);
                (
                    r_lp,
                    e,
                    Vector3::new(w, w, w / p.bias_vertical_forgetting.max(1e-10)),
                )
            }
        };
        let clip = p.bias_clip_dps.to_radians();
        let e = e.map(|x| x.clamp(-clip, clip));
        let s = Matrix3::from_diagonal(&w) + h * self.p * h.transpose();
        let Some(s_inv) = s.try_inverse() else {
            return;
        };
        let k = self.p * h.transpose() * s_inv;
        self.bias = (self.bias + k * e).map(|x| x.clamp(-clip, clip));
        self.p -= k * h * self.p;
    }
}

fn row_major(r: &Matrix3<Real>) -> [Real; 9] {
    [
        r[(0, 0)],
        r[(0, 1)],
        r[(0, 2)],
        r[(1, 0)],
        r[(1, 1)],
        r[(1, 2)],
        r[(2, 0)],
        r[(2, 1)],
        r[(2, 2)],
    ]
}
