//! Vision → relative position (thesis eq 4.1–4.3, 5.8).
//!
//! The vision computer reports the blob's pixel centre and mean depth. The thesis maps
//! pixels to angles linearly (eq 4.2), takes the lateral offsets as sin(α)·depth
//! (eq 4.3) and the forward distance from the rest (eq 4.1); the result is in the
//! camera frame, which is the body frame (no gimbal). Eq 5.8 rotates it to the earth
//! frame with the attitude at the moment the frame was exposed.

use nalgebra::{Matrix3, Vector3};

use crate::clock::Micros;
use crate::hal::{Detection, FOV_H_DEG, FOV_V_DEG, IMAGE_HEIGHT, IMAGE_WIDTH};

/// Target position relative to the camera, body frame, m (eq 4.1–4.3).
pub fn target_in_body(d: &Detection) -> Vector3<f64> {
    let alpha_h =
        ((d.px - IMAGE_WIDTH / 2.0) / (IMAGE_WIDTH / 2.0)) * (FOV_H_DEG / 2.0).to_radians();
    let alpha_v =
        ((d.py - IMAGE_HEIGHT / 2.0) / (IMAGE_HEIGHT / 2.0)) * (FOV_V_DEG / 2.0).to_radians();
    let y = alpha_h.sin() * d.depth_m;
    let z = alpha_v.sin() * d.depth_m;
    let x = (d.depth_m * d.depth_m - y * y - z * z).max(0.0).sqrt();
    Vector3::new(x, y, z)
}

/// Recent attitude estimates, to rotate a frame with the attitude it was taken at.
#[derive(Debug, Clone)]
pub struct AttitudeHistory {
    ring: Vec<(Micros, Matrix3<f64>)>,
    next: usize,
}

impl AttitudeHistory {
    pub fn new(len: usize) -> AttitudeHistory {
        AttitudeHistory {
            ring: Vec::with_capacity(len.max(1)),
            next: 0,
        }
    }

    pub fn push(&mut self, t: Micros, r: Matrix3<f64>) {
        if self.ring.len() < self.ring.capacity() {
            self.ring.push((t, r));
        } else {
            self.ring[self.next] = (t, r);
            self.next = (self.next + 1) % self.ring.len();
        }
    }

    /// The estimate nearest to `t` (the newest if `t` is newer than all).
    pub fn at(&self, t: Micros) -> Option<Matrix3<f64>> {
        self.ring
            .iter()
            .min_by_key(|(ti, _)| ti.0.abs_diff(t.0))
            .map(|(_, r)| *r)
    }
}

/// Vehicle position relative to the target, earth frame (SPEC `px py pz`): eq 5.8,
/// negated because the camera measures the target relative to the vehicle.
pub fn vehicle_relative_to_target(d: &Detection, attitude: &Matrix3<f64>) -> Vector3<f64> {
    -(attitude * target_in_body(d))
}
