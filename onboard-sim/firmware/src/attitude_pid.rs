//! The inner loop (150 Hz): roll, pitch and yaw PIDs from attitude error to differential
//! motor demand in µs. D acts on the gyro rate; the yaw error is wrapped to ±180°.

use crate::params::FirmwareParams;
use crate::real::Real;

use super::mixer::Demand;
use super::pid::{Pid, wrap_deg};

/// What the inner loop is asked to hold, degrees.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AttitudeTarget {
    pub roll_deg: Real,
    pub pitch_deg: Real,
    pub yaw_deg: Real,
    pub collective_us: Real,
}

#[derive(Debug, Clone)]
pub struct AttitudePid {
    pub roll: Pid,
    pub pitch: Pid,
    pub yaw: Pid,
}

/// Yaw has little authority on a hexa; it gets a smaller share of the output range.
const YAW_OUTPUT_SHARE: Real = 0.6;

impl AttitudePid {
    pub fn new(p: &FirmwareParams) -> AttitudePid {
        let lim = p.attitude_out_limit_us;
        let ilim = p.attitude_i_limit_us;
        AttitudePid {
            roll: Pid::new(p.roll, lim, ilim),
            pitch: Pid::new(p.pitch, lim, ilim),
            yaw: Pid::new(p.yaw, lim * YAW_OUTPUT_SHARE, ilim),
        }
    }

    /// `est` = (roll, pitch, yaw) estimate in degrees, `rate` = body rates in °/s.
    pub fn update(
        &mut self,
        target: &AttitudeTarget,
        est: (Real, Real, Real),
        rate: [Real; 3],
        dt: Real,
    ) -> Demand {
        Demand {
            roll: self.roll.update(target.roll_deg - est.0, rate[0], dt),
            pitch: self.pitch.update(target.pitch_deg - est.1, rate[1], dt),
            yaw: self
                .yaw
                .update(wrap_deg(target.yaw_deg - est.2), rate[2], dt),
            collective: target.collective_us,
        }
    }

    pub fn reset(&mut self) {
        self.roll.reset();
        self.pitch.reset();
        self.yaw.reset();
    }
}
