//! A synthetic operator's body as the Kinect SDK reports a real one: bone lengths,
//! where the SDK places each joint, stance, lean and turn, all drawn from the figures
//! measured on real people ([`super::kinect_figures`], MSRC-12) with their
//! person-to-person spread; and the forward kinematics that turn a [`Pose`] into the
//! SDK's 20 joints.
//!
//! Person frame: x to the person's right, y up the torso, z behind them (they face −z);
//! the origin is the hip centre. Facing the sensor, upright, these are the axes of
//! Kinect skeleton space (x to the sensor's left, y up, z away from it).

use nalgebra::{Rotation3, Vector3};
use rand::Rng;
use rand_distr::StandardNormal;

use super::kinect_figures::{self as fig, Spread, bone, idle};
use super::tempo::Tempo;
use crate::hal::{JOINTS, joint};

type V3 = Vector3<f64>;

/// Where an arm points: unit directions of upper arm and forearm (the hand continues
/// the forearm), person frame, for the right arm; the left arm's are given the same way
/// and mirrored by the caller ([`Pose`] holds them mirrored).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ArmPose {
    pub upper: V3,
    pub fore: V3,
}

impl ArmPose {
    /// The same pose on the other side of the body (x negated).
    pub fn mirrored(self) -> ArmPose {
        let m = |v: V3| V3::new(-v.x, v.y, v.z);
        ArmPose {
            upper: m(self.upper),
            fore: m(self.fore),
        }
    }
}

/// A whole-body pose: both arms (each in its own side's true directions), a small sway
/// of the upper body, a forward bend at the hips, a knee bend, and a kick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    pub right: ArmPose,
    pub left: ArmPose,
    /// m, person frame.
    pub sway: V3,
    /// Upper body bent forward about the hip centre, rad (bowing, ducking).
    pub bend_rad: f64,
    /// Both knees bent, rad (ducking): the body lowers, the feet stay on the floor.
    pub crouch_rad: f64,
    /// Each leg (left, right) swung forward at the hip, rad (kicking).
    pub kick_rad: [f64; 2],
}

impl Pose {
    pub fn arms(right: ArmPose, left: ArmPose, sway: V3) -> Pose {
        Pose {
            right,
            left,
            sway,
            bend_rad: 0.0,
            crouch_rad: 0.0,
            kick_rad: [0.0; 2],
        }
    }
}

/// How a person stands while idle: the real figures' idle wrists spread over a third of
/// a torso length up and down, so people do not all let their arms hang.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum IdleStyle {
    /// Arms hanging at the sides.
    Hanging,
    /// Hands loosely together in front of the hips.
    ClaspedFront,
    HandsOnHips,
    ArmsCrossed,
    /// Hands together behind the back.
    BehindBack,
}

/// How a person makes the flight gestures: the variety a population brings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Style {
    /// Take off/land: elbows bent this much, rad. (The plane the arms rise in, like the
    /// rest of a stroke's shape, is drawn per repetition: [`super::tempo`].)
    pub lift_elbow_rad: f64,
    /// Take off/land: the left arm lags the right by this much, s.
    pub lift_lag_s: f64,
    /// Proceed: reach direction offset (x, y), and the forearm's curl range, rad.
    pub beckon_reach: [f64; 2],
    pub beckon_curl_rad: f64,
    /// Retreat: how far out to the sides the hands push (how high is the stroke's peak).
    pub push_width: f64,
}

/// One person: size, proportions, where the SDK puts their joints, stance, style.
#[derive(Debug, Clone, PartialEq)]
pub struct Person {
    /// Shoulder centre to hip centre, m.
    pub torso_m: f64,
    /// Relative to the hip centre: the spine joint; relative to the centre shoulder:
    /// the head and the shoulders (left, right); relative to the hip centre: the hips.
    pub spine: V3,
    pub head: V3,
    pub shoulders: [V3; 2],
    pub hips: [V3; 2],
    pub upper_arm_m: f64,
    pub forearm_m: f64,
    /// Wrist to the SDK's hand joint.
    pub hand_m: f64,
    pub thigh_m: f64,
    pub shank_m: f64,
    pub foot_m: f64,
    /// Rest directions of each leg (left, right): hip → knee, knee → ankle, ankle → foot.
    pub legs: [[V3; 3]; 2],
    /// The right arm's rest pose (the left mirrors it, with its own variation).
    pub rest: [ArmPose; 2],
    pub idle_style: IdleStyle,
    pub style: Style,
    /// Right-handed: the one-handed gesture is made with the right arm.
    pub right_handed: bool,
    /// One cycle of a repeated motion within a gesture (a beckon's curl) and of the other
    /// motions' beats, s.
    pub period_s: f64,
    /// Range of motion, as a fraction of the nominal gesture (0.75 … 1.1).
    pub amplitude: f64,
    /// Where the hip centre stands in Kinect space: x (to the sensor's left) and z
    /// (distance), m; the sensor's height above the floor, m.
    pub stand_x_m: f64,
    pub stand_z_m: f64,
    pub sensor_height_m: f64,
    /// The whole body's lean towards the sensor and sideways, rad.
    pub lean_pitch_rad: f64,
    pub lean_roll_rad: f64,
    /// Facing: turn about the vertical, rad (0 = facing the sensor), and a slow turn
    /// about it while they stand there (amplitude rad, frequency Hz, phase rad).
    pub facing_rad: f64,
    pub turn: [f64; 3],
    /// The tracker's jitter on this person, × the measured figures.
    pub jitter_scale: f64,
    /// How they move through a flight gesture in time: strokes at real people's tempo.
    pub tempo: Tempo,
}

fn normal(rng: &mut impl Rng) -> f64 {
    rng.sample(StandardNormal)
}

fn draw(rng: &mut impl Rng, s: Spread) -> f64 {
    // Clamped at 3σ: no bone of zero or negative length.
    s.median + s.across_persons_sd * normal(rng).clamp(-3.0, 3.0)
}

/// A direction near `mean` (torso units), each coordinate varied by `sd` × `k`.
fn direction(rng: &mut impl Rng, mean: [f64; 3], sd: [f64; 3], k: f64) -> V3 {
    let v = V3::new(
        mean[0] + k * sd[0] * normal(rng),
        mean[1] + k * sd[1] * normal(rng),
        mean[2] + k * sd[2] * normal(rng),
    );
    v.try_normalize(1e-9).unwrap_or(-V3::y())
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn mirror(v: V3) -> V3 {
    V3::new(-v.x, v.y, v.z)
}

/// Per-person spread of a joint's direction, as a fraction of the idle figures' SD (which
/// also hold the frame-to-frame motion of a person standing still).
const PLACEMENT_SPREAD: f64 = 0.6;

impl Person {
    /// A person drawn from the real figures' population (docs/GESTURES.md, "The
    /// synthetic operator"): where the real set is one lab's narrow range (distance,
    /// sensor height, lean, turn), the range is widened to where an operator of this
    /// vehicle may stand, and said so there.
    pub fn random(rng: &mut impl Rng) -> Person {
        let torso = fig::TORSO_M * (1.0 + 0.045 * normal(rng).clamp(-3.0, 3.0));
        let t = torso / fig::TORSO_M;
        let hc = [0.0, -1.0, 0.0];
        let k = PLACEMENT_SPREAD;
        let spine = direction(rng, sub(idle::SPINE.0, hc), idle::SPINE.1, k)
            * draw(rng, bone::HIP_CENTER_SPINE)
            * t;
        let head =
            direction(rng, idle::HEAD.0, idle::HEAD.1, k) * draw(rng, bone::SHOULDER_CENTER_HEAD);
        let shoulder_len = draw(rng, bone::SHOULDER_CENTER_SHOULDER);
        let shoulder_l = direction(rng, idle::SHOULDER.0, idle::SHOULDER.1, k) * shoulder_len;
        let shoulder_r =
            mirror(direction(rng, idle::SHOULDER.0, idle::SHOULDER.1, k)) * shoulder_len;
        let hip_len = draw(rng, bone::HIP_CENTER_HIP);
        let hip_l = direction(rng, sub(idle::HIP.0, hc), idle::HIP.1, k) * hip_len;
        let hip_r = mirror(direction(rng, sub(idle::HIP.0, hc), idle::HIP.1, k)) * hip_len;
        let mut leg = || {
            let l = 0.3;
            [
                direction(rng, sub(idle::KNEE.0, idle::HIP.0), idle::KNEE.1, l),
                direction(rng, sub(idle::ANKLE.0, idle::KNEE.0), idle::ANKLE.1, l),
                direction(rng, sub(idle::FOOT.0, idle::ANKLE.0), idle::FOOT.1, l),
            ]
        };
        let left_leg = leg();
        let right_leg = leg().map(mirror);
        // The right arm's rest directions (the left side's figures, mirrored).
        let mut rest_arm = || ArmPose {
            upper: mirror(direction(
                rng,
                sub(idle::ELBOW.0, idle::SHOULDER.0),
                idle::ELBOW.1,
                0.25,
            )),
            fore: mirror(direction(
                rng,
                sub(idle::WRIST.0, idle::ELBOW.0),
                idle::WRIST.1,
                0.25,
            )),
        };
        let rest = [rest_arm(), rest_arm()];
        let pct = |p: [f64; 3]| (p[0], fig::sd_of_p5_p95(p));
        let (pitch, pitch_sd) = pct(fig::TORSO_PITCH_DEG);
        let (roll, roll_sd) = pct(fig::TORSO_ROLL_DEG);
        let (yaw, yaw_sd) = pct(fig::SHOULDER_YAW_DEG);
        let style = Style {
            lift_elbow_rad: rng.random_range(0.0..0.35),
            lift_lag_s: rng.random_range(-0.12..0.12),
            beckon_reach: [rng.random_range(-0.25..0.25), rng.random_range(-0.25..0.35)],
            beckon_curl_rad: rng.random_range(1.4..2.2),
            push_width: rng.random_range(-0.1..0.25),
        };
        let period_s = rng.random_range(0.8..1.4);
        Person {
            torso_m: torso,
            spine,
            head,
            shoulders: [shoulder_l, shoulder_r],
            hips: [hip_l, hip_r],
            upper_arm_m: draw(rng, bone::UPPER_ARM),
            forearm_m: draw(rng, bone::FOREARM),
            hand_m: draw(rng, bone::WRIST_HAND),
            thigh_m: draw(rng, bone::THIGH),
            shank_m: draw(rng, bone::SHANK),
            foot_m: draw(rng, bone::ANKLE_FOOT),
            legs: [left_leg, right_leg],
            rest,
            idle_style: match rng.random_range(0..10) {
                0..5 => IdleStyle::Hanging,
                5..7 => IdleStyle::ClaspedFront,
                7 => IdleStyle::HandsOnHips,
                8 => IdleStyle::ArmsCrossed,
                _ => IdleStyle::BehindBack,
            },
            style,
            right_handed: rng.random_bool(0.85),
            period_s,
            amplitude: rng.random_range(0.75..1.1),
            // The real set: 2.0–3.25 m away, ±0.36 m to the side, the sensor 0.8–1.07 m
            // up. This vehicle's Kinect sees its operator from the floor (before take-off)
            // up to its tracking height, from 1.5 to 4 m.
            stand_x_m: rng.random_range(-0.6..0.6),
            stand_z_m: rng.random_range(1.5..4.0),
            sensor_height_m: rng.random_range(0.2..1.6),
            // Lean and turn: the real spread, doubled (another room, another sensor
            // mount, an operator watching a vehicle rather than a screen).
            lean_pitch_rad: (pitch + 2.0 * pitch_sd * normal(rng).clamp(-3.0, 3.0)).to_radians(),
            lean_roll_rad: (roll + 2.0 * roll_sd * normal(rng).clamp(-3.0, 3.0)).to_radians(),
            facing_rad: (yaw + 2.0 * yaw_sd * normal(rng).clamp(-2.5, 2.5)).to_radians(),
            turn: [
                rng.random_range(0.0..6f64.to_radians()),
                rng.random_range(0.03..0.3),
                rng.random_range(0.0..std::f64::consts::TAU),
            ],
            jitter_scale: rng.random_range(0.7..1.6),
            tempo: Tempo::random(rng, period_s),
        }
    }

    /// The centre shoulder, person frame.
    fn shoulder_center(&self) -> V3 {
        V3::new(0.0, self.torso_m, 0.0)
    }

    /// Joints in the person frame for `pose`, hip centre at the origin before the feet
    /// are put back on the floor.
    fn skeleton(&self, pose: &Pose) -> [V3; JOINTS] {
        let mut j = [V3::zeros(); JOINTS];
        let s = pose.sway;
        // Forward bend: the upper body turns about the hip centre's x axis, its top
        // towards −z (towards the sensor).
        let bend = Rotation3::from_axis_angle(&V3::x_axis(), -pose.bend_rad);
        let hc = s * 0.3;
        let sc = hc + bend * self.shoulder_center() + s;
        j[joint::HIP_CENTER] = hc;
        j[joint::SPINE] = hc + bend * self.spine + s * 0.6;
        j[joint::SHOULDER_CENTER] = sc;
        j[joint::HEAD] = sc + bend * self.head + s * 0.2;
        let arm = |side: usize, a: &ArmPose| {
            let sh = sc + bend * self.shoulders[side];
            let elbow = sh + bend * a.upper * self.upper_arm_m;
            let wrist = elbow + bend * a.fore * self.forearm_m;
            let hand = wrist + bend * a.fore * self.hand_m;
            [sh, elbow, wrist, hand]
        };
        j[joint::SHOULDER_LEFT..=joint::HAND_LEFT].copy_from_slice(&arm(0, &pose.left));
        j[joint::SHOULDER_RIGHT..=joint::HAND_RIGHT].copy_from_slice(&arm(1, &pose.right));
        let leg = |side: usize| {
            let [thigh, shank, foot] = self.legs[side];
            // Knee bend: the thigh swings forward by the crouch (and the kick), the shank
            // back by the crouch, so the foot stays under the body.
            // About x, +θ turns −y (down) towards −z (in front of the person).
            let hip_swing =
                Rotation3::from_axis_angle(&V3::x_axis(), pose.crouch_rad + pose.kick_rad[side]);
            // The shank: back by the crouch, forward with a kick (a straight-legged one).
            let knee_bend =
                Rotation3::from_axis_angle(&V3::x_axis(), pose.kick_rad[side] - pose.crouch_rad);
            let hip = hc + self.hips[side];
            let knee = hip + hip_swing * thigh * self.thigh_m;
            let ankle = knee + knee_bend * shank * self.shank_m;
            let foot = ankle + foot * self.foot_m;
            [hip, knee, ankle, foot]
        };
        j[joint::HIP_LEFT..=joint::FOOT_LEFT].copy_from_slice(&leg(0));
        j[joint::HIP_RIGHT..=joint::FOOT_RIGHT].copy_from_slice(&leg(1));
        j
    }
}

/// Joints in the person's frame for `pose`, the lower foot on the floor at y = 0.
pub fn joints_local(p: &Person, pose: &Pose) -> [V3; JOINTS] {
    let mut j = p.skeleton(pose);
    let lowest = [
        joint::FOOT_LEFT,
        joint::FOOT_RIGHT,
        joint::ANKLE_LEFT,
        joint::ANKLE_RIGHT,
    ]
    .iter()
    .map(|&k| j[k].y)
    .fold(f64::INFINITY, f64::min);
    // A kick lifts one foot, a crouch both towards the hips: the body moves down so the
    // lowest stays on the floor.
    for v in &mut j {
        v.y -= lowest;
    }
    j
}

/// The person-frame joints in Kinect skeleton space at `t_s`: leaning, turned (facing
/// plus the slow turn), standing where the person stands.
pub fn to_sensor(p: &Person, local: &[V3; JOINTS], t_s: f64) -> [V3; JOINTS] {
    let [amp, freq, phase] = p.turn;
    let yaw = p.facing_rad + amp * (std::f64::consts::TAU * freq * t_s + phase).sin();
    // Lean about the feet's floor point under the hip centre (y = 0 locally).
    let r = Rotation3::from_axis_angle(&V3::y_axis(), yaw)
        * Rotation3::from_axis_angle(&V3::x_axis(), -p.lean_pitch_rad)
        * Rotation3::from_axis_angle(&V3::z_axis(), p.lean_roll_rad);
    let at = V3::new(p.stand_x_m, -p.sensor_height_m, p.stand_z_m);
    local.map(|v| r * v + at)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// The SDK's odd body: the spine joint a few centimetres above the hip centre, the
    /// hips ~10 cm either side, the shoulders ~20 cm; the upper arm longer than the
    /// forearm — as the real figures say, not as an anatomy book does.
    #[test]
    fn a_person_has_the_sdk_s_proportions() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for _ in 0..200 {
            let p = Person::random(&mut rng);
            let rest = Pose::arms(p.rest[1], p.rest[0].mirrored(), V3::zeros());
            let j = joints_local(&p, &rest);
            let d = |a: usize, b: usize| (j[a] - j[b]).norm();
            assert!((0.05..0.1).contains(&d(joint::HIP_CENTER, joint::SPINE)));
            assert!((0.08..0.13).contains(&d(joint::HIP_CENTER, joint::HIP_LEFT)));
            assert!((0.16..0.23).contains(&d(joint::SHOULDER_CENTER, joint::SHOULDER_RIGHT)));
            assert!((0.36..0.48).contains(&d(joint::SHOULDER_CENTER, joint::HIP_CENTER)));
            // Feet on the floor: the lowest at 0, the other within a relaxed knee of it.
            let low = |a: usize, b: usize| j[a].y.min(j[b].y);
            let (l, r) = (
                low(joint::FOOT_LEFT, joint::ANKLE_LEFT),
                low(joint::FOOT_RIGHT, joint::ANKLE_RIGHT),
            );
            assert!(l.min(r).abs() < 1e-9 && l.max(r) < 0.12, "{l} {r}");
            assert!(
                j[joint::HEAD].y > 1.2 && j[joint::HEAD].y < 1.95,
                "{}",
                j[joint::HEAD].y
            );
        }
    }

    /// Ducking lowers the hips with the feet still on the floor; a kick lifts one foot.
    #[test]
    fn crouch_and_kick_keep_a_foot_on_the_floor() {
        let mut rng = ChaCha8Rng::seed_from_u64(12);
        let p = Person::random(&mut rng);
        let mut pose = Pose::arms(p.rest[1], p.rest[0].mirrored(), V3::zeros());
        let stand = joints_local(&p, &pose);
        pose.crouch_rad = 0.8;
        let duck = joints_local(&p, &pose);
        assert!(duck[joint::HIP_CENTER].y < stand[joint::HIP_CENTER].y - 0.1);
        let floor = |j: &[V3; JOINTS]| j[joint::FOOT_LEFT].y.min(j[joint::ANKLE_LEFT].y);
        assert!(floor(&duck).abs() < 0.03, "{}", floor(&duck));
        pose.crouch_rad = 0.0;
        pose.kick_rad = [0.0, 1.0];
        let kick = joints_local(&p, &pose);
        assert!(kick[joint::FOOT_RIGHT].y > 0.2);
        assert!(kick[joint::FOOT_RIGHT].z < stand[joint::FOOT_RIGHT].z - 0.3);
    }
}
