//! The DCM complementary filter in the thesis's structure (eq 3.11–3.25):
//! propagate R with the gyro, orthogonalise and renormalise, form the roll/pitch error
//! from the accelerometer and the yaw error from the magnetometer in the earth frame,
//! and correct the rate with a PI controller.
//!
//! R maps body vectors to the earth frame (NED). The correction is applied as
//! ω ← ω_gyro + Kp·e_body + ∫Ki·e_body dt (the Mahony/Premerlani form of eq 3.23–3.25,
//! whose printed signs only converge with the opposite error sign; see the tests).

use crate::real::{self as math, Real};
use nalgebra::{Matrix3, Vector3};

use crate::clock::Micros;

#[derive(Debug, Clone)]
pub struct Dcm {
    r: Matrix3<Real>,
    integral: Vector3<Real>,
    kp: Real,
    ki: Real,
    kp_rest: Real,
    ki_rest: Real,
    at_rest: bool,
    last: Option<Micros>,
    initialised: bool,
}

/// The accelerometer's weight falls linearly to zero as |a| moves this far from 1 g:
/// away from 1 g it measures motion as much as gravity.
const ACCEL_TRUST_BAND_G: Real = 0.15;

impl Dcm {
    /// `kp`/`ki` in flight; `kp_rest`/`ki_rest` while the vehicle stands still with the
    /// motors off, when the accelerometer sees nothing but gravity and the integrator
    /// can learn the gyro bias quickly.
    pub fn new(kp: Real, ki: Real, kp_rest: Real, ki_rest: Real) -> Dcm {
        Dcm {
            r: Matrix3::identity(),
            integral: Vector3::zeros(),
            kp,
            ki,
            kp_rest,
            ki_rest,
            at_rest: false,
            last: None,
            initialised: false,
        }
    }

    /// Whether the vehicle is known to stand still (motors off, no rotation).
    pub fn set_at_rest(&mut self, at_rest: bool) {
        self.at_rest = at_rest;
    }

    pub fn is_initialised(&self) -> bool {
        self.initialised
    }

    /// Start from the attitude the accelerometer and magnetometer see (thesis §3.4.1:
    /// the vehicle is at rest at boot).
    pub fn initialise(
        &mut self,
        accel_g: &Vector3<Real>,
        mag_ut: Option<&Vector3<Real>>,
        t: Micros,
    ) {
        let roll = math::atan2(-accel_g.y, -accel_g.z);
        let pitch = math::atan2(
            accel_g.x,
            math::sqrt(accel_g.y * accel_g.y + accel_g.z * accel_g.z),
        );
        let level = rotation_zyx(roll, pitch, 0.0);
        let yaw = match mag_ut {
            Some(m) => {
                let h = level * m;
                math::atan2(-h.y, h.x)
            }
            None => 0.0,
        };
        self.r = rotation_zyx(roll, pitch, yaw);
        self.integral = Vector3::zeros();
        self.last = Some(t);
        self.initialised = true;
    }

    /// One filter step at time `t` with the body rate (rad/s), and the accelerometer
    /// (g) and magnetometer (µT) readings when they are to be used.
    pub fn update(
        &mut self,
        t: Micros,
        gyro_radps: &Vector3<Real>,
        accel_g: Option<&Vector3<Real>>,
        mag_ut: Option<&Vector3<Real>>,
    ) {
        let dt = match self.last {
            Some(t0) => t.secs_since(t0).clamp(0.0, 0.1),
            None => 0.0,
        };
        self.last = Some(t);
        let mut e_earth = Vector3::zeros();
        if let Some(a) = accel_g {
            let norm = a.norm();
            let weight = (1.0 - (norm - 1.0).abs() / ACCEL_TRUST_BAND_G).max(0.0);
            if norm > 1e-6 && weight > 0.0 {
                // eq 3.20: earth-frame specific force × gravity direction (up, −z).
                let u = self.r * a / norm;
                e_earth += u.cross(&Vector3::new(0.0, 0.0, -1.0)) * weight;
            }
        }
        if let Some(m) = mag_ut {
            // eq 3.21: horizontal earth-frame field × north; only its z part is yaw.
            let me = self.r * m;
            let h = math::sqrt(me.x * me.x + me.y * me.y);
            if h > 1e-6 {
                e_earth.z += -me.y / h;
            }
        }
        let e_body = self.r.transpose() * e_earth;
        let (kp, ki) = if self.at_rest {
            (self.kp_rest, self.ki_rest)
        } else {
            (self.kp, self.ki)
        };
        self.integral += e_body * (ki * dt);
        let w = gyro_radps + e_body * kp + self.integral;
        // eq 3.11: R ← R (I + [ω]× Δt), with the rotation over the step taken exactly
        // (Rodrigues: I + sin θ [u]× + (1 − cos θ) [u]×²). The first-order form loses
        // (ωΔt)²/2 of every step, which at the 500 °/s of a fast hand-held rotation and
        // 285 Hz sampling adds up to tens of degrees; the exact step costs a sin and a cos.
        let angle = w.norm() * dt;
        let skew = Matrix3::new(0.0, -w.z, w.y, w.z, 0.0, -w.x, -w.y, w.x, 0.0);
        let step = if angle > 1e-9 {
            let k = skew / w.norm();
            Matrix3::identity() + k * math::sin(angle) + k * k * (1.0 - math::cos(angle))
        } else {
            Matrix3::identity() + skew * dt
        };
        self.r *= step;
        self.orthonormalise();
    }

    /// eq 3.12–3.19 (SPEC §5): share the orthogonality error between the first two rows,
    /// rebuild the third as their cross product, renormalise each row by ½(3 − v·v)v.
    fn orthonormalise(&mut self) {
        let x = self.r.row(0).transpose();
        let y = self.r.row(1).transpose();
        let err = x.dot(&y);
        let xo = x - y * (err / 2.0);
        let yo = y - x * (err / 2.0);
        let zo = xo.cross(&yo);
        for (i, v) in [xo, yo, zo].into_iter().enumerate() {
            let n = v * (0.5 * (3.0 - v.dot(&v)));
            self.r.set_row(i, &n.transpose());
        }
    }

    pub fn rotation(&self) -> &Matrix3<Real> {
        &self.r
    }

    /// Roll, pitch, yaw (ZYX), radians.
    pub fn euler(&self) -> (Real, Real, Real) {
        euler_zyx(&self.r)
    }

    /// The integrator's estimate of the gyro bias, rad/s (it cancels the bias).
    pub fn bias_estimate(&self) -> Vector3<Real> {
        -self.integral
    }

    /// ‖R Rᵀ − I‖ (Frobenius): how far R is from a rotation.
    pub fn orthonormality_error(&self) -> Real {
        (self.r * self.r.transpose() - Matrix3::identity()).norm()
    }
}

/// Roll, pitch, yaw (ZYX) of a body → NED rotation, radians: the inverse of
/// [`rotation_zyx`]. Here, not in `ahrs`, so both filters' modules reach it without a
/// circle (`ahrs` uses `dcm` and `dcm_filter`, which use `dcm`).
pub fn euler_zyx(r: &Matrix3<Real>) -> (Real, Real, Real) {
    let pitch = math::asin((-r[(2, 0)]).clamp(-1.0, 1.0));
    let roll = math::atan2(r[(2, 1)], r[(2, 2)]);
    let yaw = math::atan2(r[(1, 0)], r[(0, 0)]);
    (roll, pitch, yaw)
}

/// R = Rz(yaw) Ry(pitch) Rx(roll) (eq 3.7).
pub fn rotation_zyx(roll: Real, pitch: Real, yaw: Real) -> Matrix3<Real> {
    let (sr, cr) = (math::sin(roll), math::cos(roll));
    let (sp, cp) = (math::sin(pitch), math::cos(pitch));
    let (sy, cy) = (math::sin(yaw), math::cos(yaw));
    Matrix3::new(
        cp * cy,
        sr * sp * cy - cr * sy,
        cr * sp * cy + sr * sy,
        cp * sy,
        sr * sp * sy + cr * cy,
        cr * sp * sy - sr * cy,
        -sp,
        sr * cp,
        cr * cp,
    )
}
