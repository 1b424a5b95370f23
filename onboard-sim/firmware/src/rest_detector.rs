//! Rest detection for the attitude filter: the sensor is at rest when gyro and
//! accelerometer both stay close to their own short low-pass (no rotation, no shaking)
//! and the low-passed rate is small enough to be a bias, for long enough. Tested
//! against the signals' own mean rather than against 1 g and zero rate, so a sensor at
//! rest on a tilted or slightly miscalibrated mount still counts.

use crate::real::Real;
use nalgebra::Vector3;

use super::lowpass2::LowPass2;
use crate::params::InertialParams;

#[derive(Debug, Clone)]
pub struct RestDetector {
    gyro_lp: LowPass2<3>,
    accel_lp: LowPass2<3>,
    /// Seconds the signals have been quiet.
    quiet_s: Real,
    at_rest: bool,
}

impl RestDetector {
    pub fn new(p: &InertialParams) -> RestDetector {
        RestDetector {
            gyro_lp: LowPass2::new(p.rest_filter_tau_s),
            accel_lp: LowPass2::new(p.rest_filter_tau_s),
            quiet_s: 0.0,
            at_rest: false,
        }
    }

    pub fn at_rest(&self) -> bool {
        self.at_rest
    }

    /// The raw gyro rate low-passed (rad/s): at rest, this is the bias.
    pub fn gyro_lp(&self) -> Vector3<Real> {
        Vector3::from(self.gyro_lp.value())
    }

    /// One step with the raw rate (rad/s) and specific force (g). `allowed`: the
    /// vehicle may be still (on the vehicle: motors off).
    pub fn update(
        &mut self,
        p: &InertialParams,
        raw_gyro: &Vector3<Real>,
        accel_g: &Vector3<Real>,
        dt: Real,
        allowed: bool,
    ) {
        let g_lp = Vector3::from(self.gyro_lp.update((*raw_gyro).into(), dt));
        let a_lp = Vector3::from(self.accel_lp.update((*accel_g).into(), dt));
        let clip = p.bias_clip_dps.to_radians();
        let quiet = allowed
            && (raw_gyro - g_lp).norm() < p.rest_gyro_dps.to_radians()
            && g_lp.amax() <= clip
            && (accel_g - a_lp).norm() < p.rest_accel_g;
        if quiet {
            self.quiet_s += dt;
        } else {
            self.quiet_s = 0.0;
        }
        self.at_rest = quiet && self.quiet_s >= p.rest_min_s;
    }
}
