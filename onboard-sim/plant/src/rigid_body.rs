//! 6-DOF rigid body: position and velocity in NED, attitude as a unit quaternion
//! (body → earth), angular rate in the body frame.

use nalgebra::{UnitQuaternion, Vector3};

#[derive(Debug, Clone, PartialEq)]
pub struct RigidBody {
    pub position: Vector3<f64>,
    pub velocity: Vector3<f64>,
    pub attitude: UnitQuaternion<f64>,
    pub omega: Vector3<f64>,
}

impl RigidBody {
    pub fn at_rest() -> RigidBody {
        RigidBody {
            position: Vector3::zeros(),
            velocity: Vector3::zeros(),
            attitude: UnitQuaternion::identity(),
            omega: Vector3::zeros(),
        }
    }

    /// Semi-implicit Euler for the translation (velocity first, then position), Euler's
    /// equations for the rotation, and the exact exponential map for the attitude over
    /// the step, renormalised: stable at 1 kHz for any attitude.
    pub fn integrate(
        &mut self,
        dt: f64,
        force_earth: &Vector3<f64>,
        torque_body: &Vector3<f64>,
        mass: f64,
        inertia: &[f64; 3],
    ) {
        self.velocity += force_earth * (dt / mass);
        self.position += self.velocity * dt;
        let w = self.omega;
        let iw = Vector3::new(inertia[0] * w.x, inertia[1] * w.y, inertia[2] * w.z);
        let gyroscopic = w.cross(&iw);
        let net = torque_body - gyroscopic;
        self.omega += Vector3::new(net.x / inertia[0], net.y / inertia[1], net.z / inertia[2]) * dt;
        let delta = UnitQuaternion::from_scaled_axis(self.omega * dt);
        self.attitude = UnitQuaternion::new_normalize((self.attitude * delta).into_inner());
    }

    /// Roll, pitch, yaw (ZYX), radians.
    pub fn euler(&self) -> (f64, f64, f64) {
        self.attitude.euler_angles()
    }
}
