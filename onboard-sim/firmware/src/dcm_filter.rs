//! The thesis's attitude filter, kept as a mode for comparison (`AttitudeEstimator::Dcm`):
//! the DCM complementary filter plus what made it usable on real motion — gyro bias
//! learnt at rest, accelerometer trust that falls as |a| leaves 1 g, magnetometer
//! rejected when its norm or dip says it is disturbed, and a start from the first
//! samples. The flight default is `inertial_filter`; docs/IMU.md compares the two.

use crate::real::{self as math, Real};
use nalgebra::Vector3;

use super::dcm::Dcm;
use super::imu::RestBias;
use crate::clock::Micros;

/// Below this rate and within this of 1 g, for this long, the sensor is at rest.
pub const REST_RATE_DPS: Real = 3.0;
pub const REST_ACCEL_BAND_G: Real = 0.05;
pub const REST_HOLD_S: Real = 0.3;
/// Field norm and dip may differ this much from the reference before the magnetometer
/// is treated as disturbed (relative, degrees).
pub const MAG_NORM_TOLERANCE: Real = 0.10;
pub const MAG_DIP_TOLERANCE_DEG: Real = 6.0;

#[derive(Debug, Clone)]
pub struct DcmFilter {
    pub dcm: Dcm,
    pub rest_bias: RestBias,
    still_for: Real,
    last: Option<Micros>,
    /// Field norm (µT) and dip (rad) seen at rest: what an undisturbed field looks like.
    mag_reference: Option<(Real, Real)>,
    pub mag_rejected: bool,
    at_rest: bool,
}

impl DcmFilter {
    pub fn new(dcm: Dcm) -> DcmFilter {
        DcmFilter {
            dcm,
            rest_bias: RestBias::default(),
            still_for: 0.0,
            last: None,
            mag_reference: None,
            mag_rejected: false,
            at_rest: false,
        }
    }

    pub fn at_rest(&self) -> bool {
        self.at_rest
    }

    /// The gyro rate less the bias learnt at rest, °/s.
    pub fn corrected_dps(&self, raw_dps: &Vector3<Real>) -> Vector3<Real> {
        raw_dps - self.rest_bias.bias_dps()
    }

    /// One step. `rest_allowed`: the vehicle may be standing still (its motors are off).
    pub fn update(
        &mut self,
        t: Micros,
        raw_gyro_dps: &Vector3<Real>,
        accel_g: &Vector3<Real>,
        mag_ut: Option<&Vector3<Real>>,
        rest_allowed: bool,
    ) {
        let dt = self.last.map_or(0.0, |t0| t.secs_since(t0).clamp(0.0, 0.1));
        self.last = Some(t);
        if !self.dcm.is_initialised() {
            self.dcm.initialise(accel_g, mag_ut, t);
            return;
        }
        let gyro = self.corrected_dps(raw_gyro_dps);
        let quiet = rest_allowed
            && gyro.norm() < REST_RATE_DPS
            && (accel_g.norm() - 1.0).abs() < REST_ACCEL_BAND_G;
        self.still_for = if quiet { self.still_for + dt } else { 0.0 };
        self.at_rest = self.still_for >= REST_HOLD_S;
        if self.at_rest {
            self.rest_bias.learn(raw_gyro_dps, dt);
        }
        let mag = mag_ut.filter(|m| self.mag_trusted(m));
        self.mag_rejected = mag_ut.is_some() && mag.is_none();
        self.dcm.set_at_rest(self.at_rest);
        let gyro_rad = self.corrected_dps(raw_gyro_dps).map(Real::to_radians);
        self.dcm.update(t, &gyro_rad, Some(accel_g), mag);
    }

    /// Norm and dip of the field against what it was at rest.
    fn mag_trusted(&mut self, m: &Vector3<Real>) -> bool {
        let norm = m.norm();
        if norm < 1e-6 {
            return false;
        }
        let earth = self.dcm.rotation() * m;
        let dip = math::asin((earth.z / norm).clamp(-1.0, 1.0));
        match self.mag_reference {
            None => {
                if self.at_rest {
                    self.mag_reference = Some((norm, dip));
                }
                true
            }
            Some((n0, d0)) => {
                let ok = ((norm - n0) / n0).abs() <= MAG_NORM_TOLERANCE
                    && (dip - d0).abs().to_degrees() <= MAG_DIP_TOLERANCE_DEG;
                if ok && self.at_rest {
                    // Follow slow changes of the undisturbed field.
                    self.mag_reference = Some((n0 + 0.01 * (norm - n0), d0 + 0.01 * (dip - d0)));
                }
                ok
            }
        }
    }
}
