//! The world the vehicle flies in: rigid body, motors, battery, floor and target
//! ([`Plant`]), the sensors that read it ([`sensors`]), the Kinect's camera
//! ([`camera`]) and the operator in front of it ([`operator`]).
//!
//! The plant is the board side of the vehicle's hardware interfaces ([`hal`]), as
//! SITL is a backend of ArduPilot's AP_HAL: it takes PWM in and gives samples, RGB-D
//! frames and skeletons out, and knows the flight controller and the onboard computer
//! through those types only. Nothing here is visible to the firmware except through
//! [`sensors::SensorSuite`], which turns plant state into [`hal::Reading`]s. It takes
//! its own parameters ([`params`]) and knows nothing of the simulator that wires it
//! (`hexa-sim`: the vehicle, the CLI, its file formats and configuration).

pub mod battery;
pub mod camera;
pub mod hal;
pub mod motors;
pub mod operator;
pub mod params;
pub mod rigid_body;
pub mod sensors;
pub mod target;

use nalgebra::{UnitQuaternion, Vector3};

use crate::hal::Pwm;
use crate::params::PlantParams;
use battery::Battery;
use motors::Motors;
use rigid_body::RigidBody;
use target::Target;

/// Standard gravity, m/s².
pub const G: f64 = 9.80665;

/// Faults the plant can be put into (the CLI's `--fault`, the script's `fault`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PlantFaults {
    /// Motors that produce no thrust (index 0 = M1).
    pub motor_lost: [bool; 6],
    /// Force the pack voltage (volts), e.g. to exercise the battery failsafe.
    pub battery_volts: Option<f64>,
}

/// The physical vehicle, its battery, the floor and the target.
#[derive(Debug, Clone)]
pub struct Plant {
    pub body: RigidBody,
    pub motors: Motors,
    pub battery: Battery,
    pub target: Target,
    pub faults: PlantFaults,
    /// Velocity before and after the last step and its length: the earth-frame
    /// acceleration ([`Plant::accel_earth`]) is worked out from them when a sensor asks
    /// (260 times a second), not divided out at every 1 kHz step.
    last_step: (Vector3<f64>, Vector3<f64>, f64),
    /// Fastest downward speed at floor contact so far, m/s.
    pub max_impact_mps: f64,
    params: PlantParams,
    level: LevelMemo,
}

/// The attitude kept level with its yaw, `from_euler(0, 0, yaw(q))`, remembered for
/// the last input: standing with the motors off, the same attitude comes back every
/// step, and the round trip costs an `atan2`, an `asin`, a `sin` and a `cos`.
#[derive(Debug, Clone)]
struct LevelMemo {
    input: Option<[u64; 4]>,
    output: UnitQuaternion<f64>,
}

impl LevelMemo {
    fn new() -> LevelMemo {
        LevelMemo {
            input: None,
            output: UnitQuaternion::identity(),
        }
    }

    fn level(&mut self, q: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
        let c = &q.as_ref().coords;
        let bits = [c.x.to_bits(), c.y.to_bits(), c.z.to_bits(), c.w.to_bits()];
        if self.input != Some(bits) {
            let (_, _, yaw) = q.euler_angles();
            self.input = Some(bits);
            self.output = UnitQuaternion::from_euler_angles(0.0, 0.0, yaw);
        }
        self.output
    }
}

impl Plant {
    pub fn new(params: &PlantParams) -> Plant {
        Plant {
            body: RigidBody::at_rest(),
            motors: Motors::new(params),
            battery: Battery::new(params),
            target: Target::default(),
            faults: PlantFaults::default(),
            last_step: (Vector3::zeros(), Vector3::zeros(), 1.0),
            max_impact_mps: 0.0,
            params: params.clone(),
            level: LevelMemo::new(),
        }
    }

    pub fn params(&self) -> &PlantParams {
        &self.params
    }

    /// Advance the world by `dt` seconds with the motors commanded to `pwm`.
    pub fn step(&mut self, dt: f64, pwm: &Pwm) {
        self.motors.step(dt, pwm, &self.faults.motor_lost);
        let current = self.motors.current_a() + self.params.avionics_current_a;
        self.battery.step(dt, current);

        let p = &self.params;
        let thrust = self.motors.total_thrust_n();
        let torque = self.motors.torque_nm() - self.body.omega * p.rot_drag_nm_per_radps;
        let force_earth = self.body.attitude * Vector3::new(0.0, 0.0, -thrust)
            + Vector3::new(0.0, 0.0, p.mass_kg * G)
            - self.body.velocity * p.drag_n_per_mps;
        let v_before = self.body.velocity;
        self.body
            .integrate(dt, &force_earth, &torque, p.mass_kg, &p.inertia);

        // The floor (z = 0, NED): the vehicle stands on it and cannot pass through.
        if self.body.position.z >= 0.0 {
            self.body.position.z = 0.0;
            if self.body.velocity.z > 0.0 {
                self.max_impact_mps = self.max_impact_mps.max(self.body.velocity.z);
                self.body.velocity.z = 0.0;
            }
            let weight = p.mass_kg * G;
            if thrust < weight {
                // Resting on its legs: no sliding, no tipping; the yaw stays.
                self.body.velocity = Vector3::zeros();
                self.body.omega = Vector3::zeros();
                self.body.attitude = self.level.level(&self.body.attitude);
            }
        }
        self.last_step = (v_before, self.body.velocity, dt);
        self.target.step(dt);
    }

    /// Earth-frame acceleration over the last step, m/s² (what an accelerometer feels,
    /// plus gravity); zero before the first step.
    pub fn accel_earth(&self) -> Vector3<f64> {
        let (before, after, dt) = &self.last_step;
        (after - before) / *dt
    }

    pub fn on_floor(&self) -> bool {
        self.body.position.z >= 0.0
    }

    /// Pack voltage as the battery delivers it (or as a fault forces it).
    pub fn pack_volts(&self) -> f64 {
        self.faults
            .battery_volts
            .unwrap_or_else(|| self.battery.pack_volts())
    }

    /// Cell voltages (the fault splits the forced pack voltage evenly).
    pub fn cell_volts(&self) -> [f64; 6] {
        match self.faults.battery_volts {
            Some(v) => [v / 6.0; 6],
            None => self.battery.cell_volts(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The memo gives, bit for bit, what the round trip gives, for repeated and for
    /// changing attitudes (a stale answer would keep an old yaw on the floor).
    #[test]
    fn level_memo_is_the_round_trip() {
        let direct = |q: &UnitQuaternion<f64>| {
            let (_, _, yaw) = q.euler_angles();
            UnitQuaternion::from_euler_angles(0.0, 0.0, yaw)
        };
        let mut memo = LevelMemo::new();
        let attitudes = [
            UnitQuaternion::from_euler_angles(0.01, -0.02, 0.3),
            UnitQuaternion::from_euler_angles(0.01, -0.02, 0.3),
            UnitQuaternion::from_euler_angles(0.0, 0.0, -2.9),
            UnitQuaternion::identity(),
            UnitQuaternion::identity(),
            UnitQuaternion::from_euler_angles(0.2, 0.1, 1.0),
        ];
        for q in &attitudes {
            let got = memo.level(q);
            let want = direct(q);
            assert_eq!(
                got.as_ref().coords.map(f64::to_bits),
                want.as_ref().coords.map(f64::to_bits)
            );
        }
    }
}
