//! A synthetic operator's body: segment lengths from the height (anthropometric
//! ratios, Drillis & Contini), varied per person, and the forward kinematics that
//! turn arm directions into the SDK's joints.

use nalgebra::Vector3;
use rand::Rng;

use crate::hal::{JOINTS, joint};

/// One person: size, proportions, style. Lengths in metres, in the person's own
/// frame: x to the person's right, y up, z towards the camera's side behind them
/// (the person faces −z, i.e. the sensor).
#[derive(Debug, Clone, PartialEq)]
pub struct Person {
    pub height_m: f64,
    pub upper_arm_m: f64,
    pub forearm_m: f64,
    /// Wrist to the SDK's hand joint (the middle of the palm).
    pub hand_m: f64,
    pub half_shoulder_m: f64,
    pub half_hip_m: f64,
    pub thigh_m: f64,
    pub shank_m: f64,
    /// Right-handed: the one-handed gesture is made with the right arm.
    pub right_handed: bool,
    /// One period of a periodic gesture, s.
    pub period_s: f64,
    /// Range of motion, as a fraction of the nominal gesture (0.75 … 1.1).
    pub amplitude: f64,
    /// Where the person stands: distance from the sensor (m) and offset to the
    /// sensor's left (m); the sensor's height above the floor (m).
    pub distance_m: f64,
    pub offset_m: f64,
    pub sensor_height_m: f64,
    /// Facing direction: rotation about the vertical, rad (0 = facing the sensor).
    pub facing_rad: f64,
}

impl Person {
    /// A person drawn from the population the synthetic data cover.
    pub fn random(rng: &mut impl Rng) -> Person {
        let h = rng.random_range(1.50..1.95);
        let arm = rng.random_range(0.93..1.07);
        let leg = rng.random_range(0.95..1.05);
        Person {
            height_m: h,
            upper_arm_m: 0.186 * h * arm,
            forearm_m: 0.146 * h * arm,
            hand_m: 0.05 * h * arm,
            half_shoulder_m: 0.129 * h * rng.random_range(0.9..1.1),
            half_hip_m: 0.095 * h * rng.random_range(0.9..1.1),
            thigh_m: 0.245 * h * leg,
            shank_m: 0.246 * h * leg,
            right_handed: rng.random_bool(0.85),
            period_s: rng.random_range(0.8..1.4),
            amplitude: rng.random_range(0.75..1.1),
            distance_m: rng.random_range(1.8..3.5),
            offset_m: rng.random_range(-0.5..0.5),
            sensor_height_m: rng.random_range(0.8..1.6),
            facing_rad: rng.random_range(-0.25..0.25),
        }
    }

    /// Hip centre height above the floor (the legs are straight).
    fn hip_height(&self) -> f64 {
        self.thigh_m + self.shank_m + 0.039 * self.height_m
    }
}

/// Where the arms point: unit directions of upper arm and forearm (forearm and hand
/// are one segment), person frame, for the right arm; the left arm's are given in
/// the same frame (x is not mirrored for it: the caller says what it means).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmPose {
    pub upper: Vector3<f64>,
    pub fore: Vector3<f64>,
}

/// A pose: both arms, and a small sway of the torso (m, person frame).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    pub right: ArmPose,
    pub left: ArmPose,
    pub sway: Vector3<f64>,
}

/// Joints in the person's frame, feet on the floor at y = 0.
pub fn joints_local(p: &Person, pose: &Pose) -> [Vector3<f64>; JOINTS] {
    let h = p.height_m;
    let hip_y = p.hip_height();
    let s = pose.sway;
    let mut j = [Vector3::zeros(); JOINTS];
    let hip_c = Vector3::new(0.0, hip_y, 0.0) + s * 0.3;
    j[joint::HIP_CENTER] = hip_c;
    j[joint::SPINE] = Vector3::new(0.0, 0.62 * h, 0.02) + s * 0.6;
    let shoulder_c = Vector3::new(0.0, 0.82 * h, 0.0) + s;
    j[joint::SHOULDER_CENTER] = shoulder_c;
    j[joint::HEAD] = Vector3::new(0.0, 0.94 * h, -0.01) + s * 1.1;
    let arm = |side: f64, a: &ArmPose| {
        let sh = shoulder_c + Vector3::new(side * p.half_shoulder_m, -0.02 * h, 0.0);
        let elbow = sh + a.upper * p.upper_arm_m;
        let wrist = elbow + a.fore * p.forearm_m;
        let hand = wrist + a.fore * p.hand_m;
        [sh, elbow, wrist, hand]
    };
    let right = arm(1.0, &pose.right);
    let left = arm(-1.0, &pose.left);
    j[joint::SHOULDER_RIGHT..=joint::HAND_RIGHT].copy_from_slice(&right);
    j[joint::SHOULDER_LEFT..=joint::HAND_LEFT].copy_from_slice(&left);
    let leg = |side: f64| {
        let hip = hip_c + Vector3::new(side * p.half_hip_m, -0.02 * h, 0.0);
        let knee = hip - Vector3::new(0.0, p.thigh_m, 0.0);
        let ankle = knee - Vector3::new(0.0, p.shank_m, 0.0);
        let foot = Vector3::new(ankle.x, 0.01, ankle.z - 0.08 * h);
        [hip, knee, ankle, foot]
    };
    j[joint::HIP_RIGHT..=joint::FOOT_RIGHT].copy_from_slice(&leg(1.0));
    j[joint::HIP_LEFT..=joint::FOOT_LEFT].copy_from_slice(&leg(-1.0));
    j
}

/// The person-frame joints in Kinect skeleton space (x to the sensor's left, y up,
/// z away from the sensor): the person stands `distance_m` in front of it, facing it.
/// The person's right is the sensor's left.
pub fn to_sensor(p: &Person, local: &[Vector3<f64>; JOINTS]) -> [Vector3<f64>; JOINTS] {
    let (sin, cos) = p.facing_rad.sin_cos();
    local.map(|v| {
        let x = cos * v.x + sin * v.z;
        let z = -sin * v.x + cos * v.z;
        Vector3::new(x + p.offset_m, v.y - p.sensor_height_m, p.distance_m + z)
    })
}
