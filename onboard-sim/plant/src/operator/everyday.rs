//! Motions outside the vocabulary, family B — held out from training: the everyday
//! things people do in front of a sensor (hands to the head, goggles, winding up,
//! ducking, bowing, throwing, kicking, pushing, shooting, waving, clapping, stretching…;
//! standing still with the arms crossed or on the hips is idle, not this;
//! the other gestures of MSRC-12 among them). The model never sees these: they measure
//! how often a motion it was not trained on becomes a command. Hands are placed by
//! targets (two-bone inverse kinematics), unlike family A's random arm angles.

use std::f64::consts::TAU;

use nalgebra::Vector3;
use rand::Rng;

use super::gesture::{reach, rest_arm, rest_pose, swing};
use super::person::{Person, Pose};

type V3 = Vector3<f64>;

/// An everyday motion.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Everyday {
    HandsOnHead,
    Goggles,
    WindUp,
    Duck,
    Bow,
    Throw,
    Kick,
    PushRight,
    Shoot,
    Wave,
    Clap,
    Scratch,
    PointSide,
    Stretch,
    ChangeWeapon,
    BeatBoth,
    Drink,
}

impl Everyday {
    pub const ALL: [Everyday; 17] = [
        Everyday::HandsOnHead,
        Everyday::Goggles,
        Everyday::WindUp,
        Everyday::Duck,
        Everyday::Bow,
        Everyday::Throw,
        Everyday::Kick,
        Everyday::PushRight,
        Everyday::Shoot,
        Everyday::Wave,
        Everyday::Clap,
        Everyday::Scratch,
        Everyday::PointSide,
        Everyday::Stretch,
        Everyday::ChangeWeapon,
        Everyday::BeatBoth,
        Everyday::Drink,
    ];

    pub fn random(rng: &mut impl Rng) -> Everyday {
        Everyday::ALL[rng.random_range(0..Everyday::ALL.len())]
    }

    /// How many of the person's gesture periods one cycle takes.
    fn periods(self) -> f64 {
        match self {
            Everyday::WindUp | Everyday::Clap | Everyday::BeatBoth | Everyday::Wave => 0.7,
            Everyday::Scratch => 0.5,
            Everyday::Throw | Everyday::PushRight | Everyday::Kick | Everyday::Shoot => 1.5,
            _ => 2.5,
        }
    }
}

use super::gesture::size;

/// Where the right hand is at rest, relative to its shoulder.
fn rest_hand(p: &Person, side: usize) -> V3 {
    let r = rest_arm(p, side, 0.0);
    r.upper * p.upper_arm_m + r.fore * (p.forearm_m + p.hand_m)
}

/// Go, hold, come back: 0 → 1 over the first quarter, 1 until three quarters, back.
fn hold(phase: f64) -> f64 {
    let u = phase.rem_euclid(1.0);
    let s = |x: f64| x * x * (3.0 - 2.0 * x);
    if u < 0.25 {
        s(u / 0.25)
    } else if u < 0.75 {
        1.0
    } else {
        s((1.0 - u) / 0.25)
    }
}

const ELBOW_DOWN_OUT: V3 = V3::new(0.7, -0.6, 0.3);

impl Everyday {
    /// The pose at `t_s` into the motion.
    pub fn pose(self, p: &Person, t_s: f64) -> Pose {
        let phase = t_s / (p.period_s * self.periods());
        let rest = rest_pose(p, t_s / p.period_s);
        let k = size(p);
        let v = |x: f64, y: f64, z: f64| V3::new(x, y, z) * k;
        let c = swing(phase);
        let h = hold(phase);
        let to = |side: usize, target: V3, u: f64, pole: V3| {
            let from = rest_hand(p, side);
            reach(p, from + (target - from) * u, pole)
        };
        // Right arm and left arm (as a right-arm pose), then mirrored into the pose.
        let (right, left) = match self {
            Everyday::HandsOnHead => {
                let t = v(-0.1, 0.36, 0.0);
                (
                    to(1, t, h, V3::new(0.8, 0.2, 0.2)),
                    to(0, t, h, V3::new(0.8, 0.2, 0.2)),
                )
            }
            Everyday::Goggles => {
                let t = v(-0.12, 0.29, -0.15);
                (to(1, t, h, ELBOW_DOWN_OUT), to(0, t, h, ELBOW_DOWN_OUT))
            }
            Everyday::Drink => (
                to(1, v(-0.13, 0.22, -0.15), h, ELBOW_DOWN_OUT),
                rest_arm(p, 0, 0.0),
            ),
            Everyday::WindUp => {
                let th = TAU * phase;
                let circle =
                    |sgn: f64| v(-0.1, -0.05 + 0.12 * th.sin() * sgn, -0.3 + 0.12 * th.cos());
                (
                    reach(p, circle(1.0), ELBOW_DOWN_OUT),
                    reach(p, circle(-1.0), ELBOW_DOWN_OUT),
                )
            }
            Everyday::Duck => {
                let mut pose = rest;
                pose.crouch_rad = 1.1 * h;
                pose.bend_rad = 0.5 * h;
                return pose;
            }
            Everyday::Bow => {
                let mut pose = rest;
                pose.bend_rad = 0.8 * h;
                return pose;
            }
            Everyday::Kick => {
                let mut pose = rest;
                let side = usize::from(p.right_handed);
                pose.kick_rad[side] = 1.1 * c * c;
                return pose;
            }
            Everyday::Throw => {
                // Cocked behind the head, then fast forward and down.
                let u = phase.rem_euclid(1.0);
                let back = v(0.05, 0.3, 0.18);
                let front = v(0.0, -0.1, -0.5);
                let t = if u < 0.6 {
                    rest_hand(p, 1) + (back - rest_hand(p, 1)) * swing(u / 1.2)
                } else {
                    back + (front - back) * ((u - 0.6) / 0.4).powf(0.5)
                };
                (reach(p, t, V3::new(0.8, 0.3, 0.3)), rest_arm(p, 0, 0.0))
            }
            Everyday::PushRight => {
                let t = v(-0.35 + 0.7 * c, -0.05, -0.3);
                (reach(p, t, ELBOW_DOWN_OUT), rest_arm(p, 0, 0.0))
            }
            Everyday::Shoot => {
                let recoil = (1.0 - phase.rem_euclid(1.0) * 4.0).max(0.0);
                let t = v(-0.1, 0.05 + 0.08 * recoil, -0.55);
                (
                    to(1, t, h.max(0.8), ELBOW_DOWN_OUT),
                    to(0, t, h.max(0.8), ELBOW_DOWN_OUT),
                )
            }
            Everyday::Wave => {
                let sweep = (TAU * phase).sin();
                let t = v(0.2 + 0.15 * sweep, 0.45, -0.08);
                (reach(p, t, V3::new(1.0, -0.3, 0.2)), rest_arm(p, 0, 0.0))
            }
            Everyday::Clap => {
                let t = v(-0.14 + 0.2 * (1.0 - c), 0.0, -0.3);
                (reach(p, t, ELBOW_DOWN_OUT), reach(p, t, ELBOW_DOWN_OUT))
            }
            Everyday::Scratch => {
                let t = v(-0.04 + 0.02 * (TAU * phase).sin(), 0.3, 0.02);
                (reach(p, t, V3::new(1.0, 0.2, 0.0)), rest_arm(p, 0, 0.0))
            }
            Everyday::PointSide => (
                to(1, v(0.55, 0.02, -0.05), h, -V3::y()),
                rest_arm(p, 0, 0.0),
            ),
            Everyday::Stretch => {
                let t = v(-0.05, 0.52, -0.12);
                (
                    to(1, t, h, V3::new(1.0, 0.0, 0.0)),
                    to(0, t, h, V3::new(1.0, 0.0, 0.0)),
                )
            }
            Everyday::ChangeWeapon => (
                to(1, v(-0.05, 0.2, 0.15), c, V3::new(0.6, 0.3, -0.6)),
                rest_arm(p, 0, 0.0),
            ),
            Everyday::BeatBoth => {
                let d = 0.1 * (TAU * phase).sin();
                (
                    reach(p, v(-0.1, -0.3 + d, -0.35), ELBOW_DOWN_OUT),
                    reach(p, v(-0.1, -0.3 - d, -0.35), ELBOW_DOWN_OUT),
                )
            }
        };
        // The one-handed motions with the person's own hand.
        let (right, left) = if p.right_handed {
            (right, left)
        } else {
            (left, right)
        };
        Pose::arms(right, left.mirrored(), rest.sway)
    }
}
