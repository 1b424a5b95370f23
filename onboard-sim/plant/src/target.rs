//! The coloured target the Kinect tracks: a point moving at a constant velocity.

use nalgebra::Vector3;

#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    pub position: Vector3<f64>,
    pub velocity: Vector3<f64>,
}

impl Default for Target {
    /// SPEC §4: 1.5 m north of the take-off point, 1.0 m above the floor.
    fn default() -> Target {
        Target {
            position: Vector3::new(1.5, 0.0, -1.0),
            velocity: Vector3::zeros(),
        }
    }
}

impl Target {
    pub fn step(&mut self, dt: f64) {
        self.position += self.velocity * dt;
    }
}
