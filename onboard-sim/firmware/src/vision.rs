//! Vision → relative position (thesis eq 4.1–4.3, 5.8).
//!
//! The vision pipeline ([`super::vision_pipeline`]) reports the blob's pixel centre and
//! the distance to the target's centre. The thesis maps pixels to angles linearly
//! (eq 4.2: α = offset / half-width · half-fov), takes the lateral offsets as sin(α)·depth
//! (eq 4.3) and the forward distance from the rest (eq 4.1). Eq 4.2 is a linear
//! approximation of the pinhole's arctangent that the thesis itself puts at up to 5 cm
//! error at 3 m, so this uses the exact back-projection with the same intrinsics
//! (`hal::camera_fx`, SPEC §8): the point lies along the ray (1, (u − cx)/fx,
//! (v − cy)/fy) at the reported distance. Eq 4.1 (x from the distance and the lateral
//! offsets) and eq 4.3 (the offsets scale with the distance) hold for it unchanged.
//! The result is in the camera frame, which is the body frame (no gimbal). Eq 5.8
//! rotates it to the earth frame with the attitude at the moment the frame was exposed.

use crate::real::Real;
use nalgebra::{Matrix3, Vector3};

use crate::clock::Micros;
use crate::hal::{CAMERA_CX, CAMERA_CY, Detection, camera_fx, camera_fy};

/// Target position relative to the camera, body frame, m (eq 4.1–4.3, exact pinhole).
pub fn target_in_body(d: &Detection) -> Vector3<Real> {
    // Eq 4.2's angles, exactly: tan α_h = (u − cx)/fx, tan α_v = (v − cy)/fy.
    let ray = Vector3::new(
        1.0,
        (d.px - CAMERA_CX) / camera_fx(),
        (d.py - CAMERA_CY) / camera_fy(),
    );
    // Eq 4.3 and 4.1: the point at the reported distance along the ray.
    ray * (d.depth_m / ray.norm())
}

/// Most attitude estimates the history keeps (1/3 s at 150 Hz).
pub const ATTITUDE_HISTORY: usize = 64;

/// Recent attitude estimates, to rotate a frame with the attitude it was taken at.
#[derive(Debug, Clone)]
pub struct AttitudeHistory {
    ring: heapless::Vec<(Micros, Matrix3<Real>), ATTITUDE_HISTORY>,
    len: usize,
    next: usize,
}

impl AttitudeHistory {
    pub fn new(len: usize) -> AttitudeHistory {
        AttitudeHistory {
            ring: heapless::Vec::new(),
            len: len.clamp(1, ATTITUDE_HISTORY),
            next: 0,
        }
    }

    pub fn push(&mut self, t: Micros, r: Matrix3<Real>) {
        if self.ring.len() < self.len {
            // Below `len` ≤ the capacity: there is room.
            let _ = self.ring.push((t, r));
        } else {
            self.ring[self.next] = (t, r);
            self.next = (self.next + 1) % self.ring.len();
        }
    }

    /// The estimate nearest to `t` (the newest if `t` is newer than all).
    pub fn at(&self, t: Micros) -> Option<Matrix3<Real>> {
        self.ring
            .iter()
            .min_by_key(|(ti, _)| ti.0.abs_diff(t.0))
            .map(|(_, r)| *r)
    }
}

/// Vehicle position relative to the target, earth frame (SPEC `px py pz`): eq 5.8,
/// negated because the camera measures the target relative to the vehicle.
pub fn vehicle_relative_to_target(d: &Detection, attitude: &Matrix3<Real>) -> Vector3<Real> {
    -(attitude * target_in_body(d))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hal::{FOV_H_DEG, IMAGE_WIDTH};

    #[test]
    fn a_point_projected_through_the_pinhole_comes_back_where_it_was() {
        for p in [
            Vector3::new(2.0, 0.0, 0.0),
            Vector3::new(3.0, 1.2, -0.8),
            Vector3::new(1.0, -0.5, 0.4),
        ] {
            let d = Detection {
                px: CAMERA_CX + camera_fx() * p.y / p.x,
                py: CAMERA_CY + camera_fy() * p.z / p.x,
                depth_m: p.norm(),
            };
            let back = target_in_body(&d);
            assert!((back - p).norm() < 1e-12, "{p} → {back}");
        }
    }

    #[test]
    fn the_image_edge_is_half_the_field_of_view_off_axis() {
        let d = Detection {
            px: IMAGE_WIDTH,
            py: CAMERA_CY,
            depth_m: 3.0,
        };
        let t = target_in_body(&d);
        let angle = t.y.atan2(t.x).to_degrees();
        assert!((angle - FOV_H_DEG / 2.0).abs() < 1e-9, "{angle}");
        assert!((t.norm() - 3.0).abs() < 1e-12);
    }
}
