//! The outer loop (30 Hz): x → pitch reference, y → roll reference, height →
//! collective (SPEC §5). Errors are formed in the earth frame and turned into the
//! vehicle's heading frame; D acts on the estimated velocity.

use crate::real::{self as math, Real};
use nalgebra::Vector3;

use crate::params::FirmwareParams;

use super::pid::Pid;

#[derive(Debug, Clone)]
pub struct PositionPid {
    pub x: Pid,
    pub y: Pid,
    pub z: Pid,
    max_tilt_deg: Real,
    hover_pwm: Real,
}

/// The outer loop's output: attitude references and collective.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PositionOutput {
    pub roll_deg: Real,
    pub pitch_deg: Real,
    pub collective_us: Real,
}

impl PositionPid {
    pub fn new(p: &FirmwareParams) -> PositionPid {
        PositionPid {
            x: Pid::new(p.x, p.max_tilt_deg, p.position_i_limit_deg),
            y: Pid::new(p.y, p.max_tilt_deg, p.position_i_limit_deg),
            z: Pid::new(p.z, p.z_out_limit_us, p.z_i_limit_us),
            max_tilt_deg: p.max_tilt_deg,
            hover_pwm: p.hover_pwm,
        }
    }

    /// Horizontal: `rel`/`vel` are the estimated position/velocity relative to the
    /// target (NED), `set` the setpoint; `None` when vision is not valid (hold level).
    /// Vertical: height above the floor and its setpoint, metres, up positive.
    #[allow(clippy::too_many_arguments)]
    pub fn update(
        &mut self,
        horizontal: Option<(&Vector3<Real>, &Vector3<Real>, &Vector3<Real>)>,
        yaw_rad: Real,
        height: Real,
        climb_rate: Real,
        height_set: Real,
        dt: Real,
    ) -> PositionOutput {
        let (roll_deg, pitch_deg) = match horizontal {
            Some((rel, vel, set)) => {
                let un = self.x.update(set.x - rel.x, vel.x, dt);
                let ue = self.y.update(set.y - rel.y, vel.y, dt);
                // Earth (north, east) demand → heading frame (forward, right).
                let (s, c) = (math::sin(yaw_rad), math::cos(yaw_rad));
                let forward = c * un + s * ue;
                let right = -s * un + c * ue;
                // Forward acceleration needs nose down (negative pitch).
                let lim = self.max_tilt_deg;
                ((right).clamp(-lim, lim), (-forward).clamp(-lim, lim))
            }
            None => (0.0, 0.0),
        };
        let uz = self.z.update(height_set - height, climb_rate, dt);
        PositionOutput {
            roll_deg,
            pitch_deg,
            collective_us: self.hover_pwm + uz,
        }
    }

    pub fn reset(&mut self) {
        self.x.reset();
        self.y.reset();
        self.z.reset();
    }
}
