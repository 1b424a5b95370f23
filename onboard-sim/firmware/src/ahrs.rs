//! The attitude filter as the firmware runs it, whichever estimator the parameters
//! choose: [`InertialFilter`] (the default; VQF's structure) or the thesis's DCM filter
//! ([`DcmFilter`], kept for comparison). `hexa-sim imu-eval` runs exactly this.

use crate::real::Real;
use nalgebra::{Matrix3, Vector3};

use super::dcm::{Dcm, euler_zyx};
use super::dcm_filter::DcmFilter;
use super::inertial_filter::{InertialFilter, SensorRange};
use crate::clock::Micros;
use crate::params::{AttitudeEstimator, FirmwareParams};

// One lives in the controller, moved never: the variants' sizes do not matter.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone)]
pub enum AttitudeFilter {
    Inertial(InertialFilter),
    Dcm(DcmFilter),
}

impl AttitudeFilter {
    /// `range`: the IMU's measuring range (the DCM filter does not use it).
    pub fn new(params: &FirmwareParams, range: SensorRange) -> AttitudeFilter {
        match params.attitude_estimator {
            AttitudeEstimator::Inertial => {
                AttitudeFilter::Inertial(InertialFilter::new(&params.inertial, range))
            }
            AttitudeEstimator::Dcm => AttitudeFilter::Dcm(DcmFilter::new(Dcm::new(
                params.dcm_kp,
                params.dcm_ki,
                params.dcm_kp_rest,
                params.dcm_ki_rest,
            ))),
        }
    }

    /// One step: the averaged raw rate (°/s), specific force (g) and field (µT).
    /// `rest_allowed`: the vehicle may be standing still (its motors are off).
    pub fn update(
        &mut self,
        t: Micros,
        raw_gyro_dps: &Vector3<Real>,
        accel_g: &Vector3<Real>,
        mag_ut: Option<&Vector3<Real>>,
        rest_allowed: bool,
    ) {
        match self {
            AttitudeFilter::Inertial(f) => {
                let rad = raw_gyro_dps.map(Real::to_radians);
                f.update(t, &rad, accel_g, mag_ut, rest_allowed);
            }
            AttitudeFilter::Dcm(f) => f.update(t, raw_gyro_dps, accel_g, mag_ut, rest_allowed),
        }
    }

    pub fn is_initialised(&self) -> bool {
        match self {
            AttitudeFilter::Inertial(f) => f.is_initialised(),
            AttitudeFilter::Dcm(f) => f.dcm.is_initialised(),
        }
    }

    /// Body → NED.
    pub fn rotation(&self) -> &Matrix3<Real> {
        match self {
            AttitudeFilter::Inertial(f) => f.rotation(),
            AttitudeFilter::Dcm(f) => f.dcm.rotation(),
        }
    }

    /// Roll, pitch, yaw (ZYX), radians.
    pub fn euler(&self) -> (Real, Real, Real) {
        euler_zyx(self.rotation())
    }

    /// The estimated gyro bias, °/s.
    pub fn bias_dps(&self) -> Vector3<Real> {
        match self {
            AttitudeFilter::Inertial(f) => f.bias_radps().map(Real::to_degrees),
            AttitudeFilter::Dcm(f) => f.rest_bias.bias_dps(),
        }
    }

    /// The rate less the estimated bias, °/s.
    pub fn corrected_dps(&self, raw_dps: &Vector3<Real>) -> Vector3<Real> {
        raw_dps - self.bias_dps()
    }

    pub fn at_rest(&self) -> bool {
        match self {
            AttitudeFilter::Inertial(f) => f.at_rest(),
            AttitudeFilter::Dcm(f) => f.at_rest(),
        }
    }

    /// The magnetometer is not being used for heading now.
    pub fn mag_rejected(&self) -> bool {
        match self {
            AttitudeFilter::Inertial(f) => f.mag_disturbed(),
            AttitudeFilter::Dcm(f) => f.mag_rejected,
        }
    }

    /// ‖R Rᵀ − I‖ (Frobenius): how far R is from a rotation.
    pub fn orthonormality_error(&self) -> Real {
        let r = self.rotation();
        (r * r.transpose() - Matrix3::identity()).norm()
    }
}
