//! The flight attitude filter: the structure of VQF (D. Laidig, T. Seel, "VQF: Highly
//! accurate IMU orientation estimation with bias estimation and magnetic disturbance
//! rejection", Information Fusion 91, 2023), written for this firmware in NED.
//!
//! The attitude is split in three: body → I by the gyro alone (an almost-inertial
//! frame that only drifts slowly), I → E' a tilt correction from the accelerometer,
//! and a heading offset δ about the vertical from the magnetometer. R = Rz(δ)·R_acc·R_gyr.
//!
//! - The specific force is rotated into I and low-passed there (τ_acc). Gravity is
//!   constant in I; the vehicle's own acceleration is the derivative of a velocity that
//!   stays bounded, so over τ_acc it averages out instead of tilting the estimate. The
//!   tilt correction then turns the low-passed vector fully onto the vertical: the
//!   low-pass, not a small gain, sets how fast the accelerometer is believed.
//! - The gyro bias is estimated at rest and in motion (`gyro_bias`).
//! - The magnetometer only moves δ, with time constant τ_mag, and not while the field's
//!   norm or dip departs from the accepted reference (`mag_reference`); after a long
//!   disturbance it is used again at a reduced gain, so heading recovers without a jump.
//! - When the gyro cannot have told the whole rotation — a reading at the end of its
//!   range, or samples missing for longer than `REACQUIRE_GAP_S` — the attitude is
//!   re-acquired: the accelerometer's low-pass starts afresh from the next samples and
//!   heading is taken again from the field, instead of waiting out τ_acc and τ_mag
//!   with a wrong attitude. A clipped accelerometer reading is not used at all.

use crate::real::{self as math, PI, Real};
use nalgebra::{Matrix3, Unit, UnitQuaternion, Vector3};

use super::gyro_bias::{BiasEvidence, GyroBias};
use super::lowpass2::{LowPass2, gain_from_tau};
use super::mag_reference::MagReference;
use super::rest_detector::RestDetector;
use crate::clock::Micros;
pub use crate::hal::SensorRange;
use crate::params::InertialParams;

/// Longest step integrated as one (s): a longer gap in the samples is integrated as
/// this long, since the rate inside it is unknown.
const MAX_STEP_S: Real = 0.5;

/// A step this much longer than samples ever come means samples were lost (s).
const REACQUIRE_GAP_S: Real = 0.05;
/// A reading within this fraction of the range's end is taken as clipped.
const CLIPPED: Real = 0.995;

/// Specific force "up" in NED, as the accelerometer reads it at rest.
const UP: Vector3<Real> = Vector3::new(0.0, 0.0, -1.0);

#[derive(Debug, Clone)]
pub struct InertialFilter {
    p: InertialParams,
    range: SensorRange,
    /// Bias evidence is not taken until this much time has passed after a
    /// re-acquisition (the corrections then are the attitude being found, not bias), s.
    bias_hold_s: Real,
    reacquisitions: u32,
    q_gyr: UnitQuaternion<Real>,
    q_acc: UnitQuaternion<Real>,
    /// Heading correction about NED down, rad.
    delta: Real,
    accel_lp: LowPass2<3>,
    bias: GyroBias,
    rest: RestDetector,
    mag: MagReference,
    /// Gain of the first heading updates (a running mean until it falls to the normal
    /// gain), so the first readings set heading at once.
    k_mag_init: Real,
    /// Seconds the field has been rejected (starts full: until a reference is found,
    /// the field is used at the reduced gain).
    rejected_s: Real,
    last: Option<Micros>,
    initialised: bool,
    r: Matrix3<Real>,
}

impl InertialFilter {
    pub fn new(p: &InertialParams, range: SensorRange) -> InertialFilter {
        InertialFilter {
            p: p.clone(),
            range,
            bias_hold_s: 0.0,
            reacquisitions: 0,
            q_gyr: UnitQuaternion::identity(),
            q_acc: UnitQuaternion::identity(),
            delta: 0.0,
            accel_lp: LowPass2::new(p.tau_acc_s),
            bias: GyroBias::new(p),
            rest: RestDetector::new(p),
            mag: MagReference::new(p),
            k_mag_init: 1.0,
            rejected_s: p.mag_max_rejection_s,
            last: None,
            initialised: false,
            r: Matrix3::identity(),
        }
    }

    pub fn is_initialised(&self) -> bool {
        self.initialised
    }

    /// Body → NED.
    pub fn rotation(&self) -> &Matrix3<Real> {
        &self.r
    }

    pub fn bias_radps(&self) -> Vector3<Real> {
        self.bias.bias()
    }

    pub fn bias_sigma_radps(&self) -> Real {
        self.bias.sigma()
    }

    pub fn at_rest(&self) -> bool {
        self.rest.at_rest()
    }

    pub fn mag_disturbed(&self) -> bool {
        self.mag.disturbed()
    }

    /// How often the attitude was re-acquired (clipped gyro, lost samples).
    pub fn reacquisitions(&self) -> u32 {
        self.reacquisitions
    }

    fn reacquire(&mut self) {
        self.accel_lp.restart();
        // Heading is taken afresh only from a field known to be the undisturbed one;
        // otherwise it is corrected at the normal rate once the field is trusted.
        if !self.mag.disturbed() {
            self.k_mag_init = 1.0;
        }
        self.bias_hold_s = self.p.tau_acc_s;
        self.reacquisitions = self.reacquisitions.saturating_add(1);
    }

    /// One step: raw rate (rad/s), specific force (g), field (µT) when there is one.
    /// `rest_allowed`: the sensor may be standing still.
    pub fn update(
        &mut self,
        t: Micros,
        raw_gyro: &Vector3<Real>,
        accel_g: &Vector3<Real>,
        mag_ut: Option<&Vector3<Real>>,
        rest_allowed: bool,
    ) {
        let step = self.last.map_or(0.0, |t0| t.secs_since(t0).max(0.0));
        let dt = step.min(MAX_STEP_S);
        self.last = Some(t);
        let gyro_clipped = raw_gyro.amax().to_degrees() >= CLIPPED * self.range.gyro_dps;
        if self.p.reacquisition && self.initialised && (step > REACQUIRE_GAP_S || gyro_clipped) {
            self.reacquire();
        }
        self.bias_hold_s = (self.bias_hold_s - dt).max(0.0);
        let p = &self.p;

        self.rest.update(p, raw_gyro, accel_g, dt, rest_allowed);
        let omega = raw_gyro - self.bias.bias();
        let angle = omega * dt;
        if angle.norm() > 0.0 {
            self.q_gyr *= UnitQuaternion::from_scaled_axis(angle);
            // A product of unit quaternions drifts off the unit sphere by rounding,
            // fast in f32: pull it back every step, as VQF does.
            self.q_gyr.renormalize_fast();
        }

        let norm = accel_g.norm();
        let accel_clipped = accel_g.amax() >= CLIPPED * self.range.accel_g;
        if norm > 1e-6 && norm.is_finite() && !accel_clipped {
            let a_i = self.q_gyr * accel_g;
            let lp = Vector3::from(self.accel_lp.update(a_i.into(), dt));
            let correction = self.tilt_correction(&lp);
            let r6 = (self.q_acc * self.q_gyr).to_rotation_matrix().into_inner();
            let rest_lp = self.rest.gyro_lp();
            let evidence = if self.rest.at_rest() {
                self.p
                    .rest_bias_estimation
                    .then_some(BiasEvidence::Rest(&rest_lp))
            } else if self.p.motion_bias_estimation && self.bias_hold_s <= 0.0 {
                Some(BiasEvidence::Correction(&correction))
            } else {
                None
            };
            self.bias.update(&self.p, &r6, evidence, dt);
            self.initialised = true;
        }

        if let Some(m) = mag_ut {
            self.heading_update(m, dt);
        }
        let heading = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), self.delta);
        self.r = (heading * self.q_acc * self.q_gyr)
            .to_rotation_matrix()
            .into_inner();
    }

    /// Turn the low-passed specific force (in I) onto the vertical; returns the
    /// correction as a rotation vector in E'.
    fn tilt_correction(&mut self, lp_i: &Vector3<Real>) -> Vector3<Real> {
        let Some(a) = Unit::try_new(self.q_acc * lp_i, 1e-9) else {
            return Vector3::zeros();
        };
        let axis = a.cross(&UP);
        let cos = a.dot(&UP).clamp(-1.0, 1.0);
        // atan2(sin, cos), not acos(cos): in f32, acos cannot tell an angle below
        // 3.5e-4 rad from zero, and a step's correction is about 1e-6 rad.
        let sin = axis.norm();
        let correction = match Unit::try_new(axis, 1e-12) {
            Some(axis) => axis.into_inner() * math::atan2(sin, cos),
            // Exactly aligned, or exactly upside down (turn half a turn about north).
            None if cos > 0.0 => Vector3::zeros(),
            None => Vector3::x() * PI,
        };
        self.q_acc = UnitQuaternion::from_scaled_axis(correction) * self.q_acc;
        self.q_acc.renormalize_fast();
        correction
    }

    fn heading_update(&mut self, m: &Vector3<Real>, dt: Real) {
        let r6 = self.q_acc * self.q_gyr;
        let m_e = r6 * m;
        let norm = m_e.norm();
        if !(norm > 1e-6 && norm.is_finite()) {
            return;
        }
        let dip = math::asin((m_e.z / norm).clamp(-1.0, 1.0));
        let rate = self.rest.gyro_lp() - self.bias.bias();
        self.mag.update(&self.p, norm, dip, rate.norm(), dt);

        // The field should point north: δ turns its heading atan2(east, north) to 0.
        let error = wrap(-math::atan2(m_e.y, m_e.x) - self.delta);
        let k_mag = gain_from_tau(self.p.tau_mag_s, dt);
        let mut k = k_mag;
        if self.p.mag_disturbance_rejection {
            if self.mag.disturbed() {
                k = self.rejection_gain(k, dt);
            } else {
                self.rejected_s = (self.rejected_s - self.p.mag_rejection_factor * dt).max(0.0);
            }
        }
        if self.k_mag_init > 0.0 {
            k = k.max(self.k_mag_init);
            self.k_mag_init /= self.k_mag_init + 1.0;
            if self.k_mag_init < k_mag {
                self.k_mag_init = 0.0;
            }
        }
        self.delta = wrap(self.delta + k * error);
    }

    /// While disturbed, heading is held on the gyro alone — up to a limit, after which
    /// the field is trusted again at a reduced gain (a disturbance that never ends is
    /// the new field, and an unobserved heading would drift without bound).
    fn rejection_gain(&mut self, k: Real, dt: Real) -> Real {
        if self.rejected_s <= self.p.mag_max_rejection_s {
            self.rejected_s += dt;
            0.0
        } else {
            k / self.p.mag_rejection_factor
        }
    }
}

/// Angle into (−π, π].
fn wrap(a: Real) -> Real {
    let two_pi = 2.0 * PI;
    let w = math::rem_euclid(a, two_pi);
    if w > PI { w - two_pi } else { w }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::println;

    const RATE_HZ: Real = 200.0;
    const FIELD_NED: Vector3<Real> = Vector3::new(19.0, 0.0, 45.0);

    /// Feed the filter a sensor whose true attitude is `attitude(t)` (body → NED),
    /// with a constant gyro bias and an optional linear acceleration (NED, g).
    fn fly(
        f: &mut InertialFilter,
        seconds: Real,
        t_start: Real,
        bias: Vector3<Real>,
        attitude: impl Fn(Real) -> UnitQuaternion<Real>,
        accel_ned: impl Fn(Real) -> Vector3<Real>,
    ) -> Real {
        let dt = 1.0 / RATE_HZ;
        let mut worst = 0.0f64;
        for k in 0..(seconds * RATE_HZ) as usize {
            let t = t_start + k as Real * dt;
            let q = attitude(t);
            let omega = (q.inverse() * attitude(t + dt)).scaled_axis() / dt;
            let specific = q.inverse() * (accel_ned(t) + UP);
            f.update(
                Micros::from_secs_f64(t),
                &(omega + bias),
                &specific,
                Some(&(q.inverse() * FIELD_NED)),
                true,
            );
            if t - t_start > seconds - 10.0 {
                let est = UnitQuaternion::from_matrix(f.rotation());
                worst = worst.max(est.angle_to(&q).to_degrees());
            }
        }
        worst
    }

    fn tumble(t: Real) -> UnitQuaternion<Real> {
        UnitQuaternion::from_euler_angles(0.5 * (0.4 * t).sin(), 0.4 * (0.3 * t).cos(), 0.6 * t)
    }

    #[test]
    fn learns_a_gyro_bias_at_rest() {
        let mut f = InertialFilter::new(&InertialParams::default(), SensorRange::UNLIMITED);
        let bias = Vector3::new(0.8, -0.5, 0.3).map(Real::to_radians);
        let level = |_| UnitQuaternion::from_euler_angles(0.1, -0.05, 1.0);
        fly(&mut f, 20.0, 0.0, bias, level, |_| Vector3::zeros());
        assert!(f.at_rest());
        let err = (f.bias_radps() - bias).norm().to_degrees();
        assert!(err < 0.02, "bias error at rest {err} °/s");
    }

    #[test]
    fn learns_the_horizontal_bias_in_motion_and_holds_attitude() {
        // Never at rest: the bias must come from the accelerometer's corrections.
        let mut f = InertialFilter::new(&InertialParams::default(), SensorRange::UNLIMITED);
        let bias = Vector3::new(0.6, -0.4, 0.5).map(Real::to_radians);
        let worst = fly(&mut f, 300.0, 0.0, bias, tumble, |_| Vector3::zeros());
        assert!(!f.at_rest());
        let err = (f.bias_radps() - bias).norm().to_degrees();
        println!("in motion: bias error {err:.4} °/s, attitude error {worst:.3}°");
        // Measured: 0.088 °/s left of 0.85 °/s (the estimate's noise in motion is set
        // to 0.1 °/s), attitude 0.74° (mostly heading, corrected at τ_mag = 9 s).
        // Without the estimate the bias would stay whole and the attitude drift.
        assert!(err < 0.12, "bias error in motion {err} °/s");
        assert!(worst < 1.0, "attitude error {worst}°");
    }

    #[test]
    fn linear_acceleration_averages_out() {
        // ±0.3 g back and forth at 0.5 Hz (a 0.3 m swing): bounded velocity, so the
        // tilt must not follow it.
        let mut f = InertialFilter::new(&InertialParams::default(), SensorRange::UNLIMITED);
        let level = |_| UnitQuaternion::identity();
        let shake = |t: Real| Vector3::new(0.3 * (PI * t).sin(), 0.0, 0.0);
        let worst = fly(&mut f, 60.0, 0.0, Vector3::zeros(), level, shake);
        assert!(worst < 0.6, "tilt under linear acceleration {worst}°");
    }

    #[test]
    fn a_gap_in_the_samples_reacquires_the_attitude() {
        let mut f = InertialFilter::new(&InertialParams::default(), SensorRange::UNLIMITED);
        fly(&mut f, 20.0, 0.0, Vector3::zeros(), tumble, |_| {
            Vector3::zeros()
        });
        // One second lost: 34° of rotation the gyro never saw.
        let worst = fly(&mut f, 15.0, 21.0, Vector3::zeros(), tumble, |_| {
            Vector3::zeros()
        });
        assert_eq!(f.reacquisitions(), 1);
        assert!(worst < 1.0, "attitude error 5–15 s after the gap {worst}°");
    }

    #[test]
    fn wrap_keeps_angles_in_one_turn() {
        for a in [-7.0, -3.2, 0.0, 3.0, 3.2, 10.0f64] {
            let w = wrap(a);
            assert!(w > -PI - 1e-12 && w <= PI);
            assert!(((w - a) / (2.0 * PI)).fract().abs() < 1e-9);
        }
    }
}
