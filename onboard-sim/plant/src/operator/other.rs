//! Motions outside the vocabulary, family A — what the model is trained to call
//! "other": the arms and body wander between random poses (any reachable arm
//! direction, any elbow bend, one arm or both, mirrored or not, a bow, a crouch, a
//! kick), moving at random speeds and holding some poses, or swinging back and forth
//! between two of them as a repeated motion does. Procedural on purpose: it
//! names no everyday motion, so the held-out family ([`super::everyday`]) tests what
//! the model learnt, not a list it memorised.

use nalgebra::Vector3;
use rand::Rng;

use super::gesture::{bent, rest_pose, unit};
use super::person::{ArmPose, Person, Pose};

type V3 = Vector3<f64>;

/// One key pose of the wander.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Key {
    t_s: f64,
    right: ArmPose,
    /// The left arm, as a right-arm pose (mirrored when used).
    left: ArmPose,
    bend_rad: f64,
    crouch_rad: f64,
    kick_rad: [f64; 2],
    /// Whether the arm is at rest (taken from the person's own rest pose).
    rest: [bool; 2],
}

/// A random wander through key poses, smoothly interpolated.
#[derive(Debug, Clone, PartialEq)]
pub struct Wander {
    keys: Vec<Key>,
}

/// A reachable direction for the right upper arm: anywhere from hanging to overhead,
/// from across the chest to out to the side, in front of the body or a little behind;
/// half the time in front of the chest, where the hands do most of what they do.
fn reachable(rng: &mut impl Rng) -> V3 {
    let front = rng.random_bool(0.5);
    let elevation: f64 = if front {
        rng.random_range(-1.0..0.7)
    } else {
        rng.random_range(-1.45..1.5)
    };
    // 0 = out to the side, π/2 = forward.
    let azimuth: f64 = if front {
        rng.random_range(0.8..2.1)
    } else {
        rng.random_range(-0.6..2.2)
    };
    let (se, ce) = elevation.sin_cos();
    let (sa, ca) = azimuth.sin_cos();
    unit(ce * ca, se, -ce * sa)
}

fn random_arm(rng: &mut impl Rng) -> ArmPose {
    let upper = reachable(rng);
    let towards = unit(
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
        rng.random_range(-1.0..1.0),
    );
    ArmPose {
        upper,
        fore: bent(upper, towards, rng.random_range(0.0..2.4)),
    }
}

impl Wander {
    /// `duration_s` of wandering.
    pub fn random(rng: &mut impl Rng, duration_s: f64) -> Wander {
        let mut keys = Vec::new();
        let mut t = -rng.random_range(0.0..1.0);
        let body_moves = rng.random_bool(0.35);
        let mirrored = rng.random_bool(0.45);
        let one_arm = !mirrored && rng.random_bool(0.35);
        // A repeated motion: back and forth between two key poses at a steady beat.
        let rhythm = rng.random_bool(0.4).then(|| rng.random_range(0.2..0.8));
        let mut prev: Option<Key> = None;
        let mut before: Option<Key> = None;
        while t < duration_s + 2.0 {
            let hold = prev.is_some() && rhythm.is_none() && rng.random_bool(0.25);
            let repeat = rhythm.is_some() && before.is_some();
            let key = match (prev, before) {
                (Some(k), _) if hold => Key { t_s: t, ..k },
                (_, Some(k)) if repeat => Key { t_s: t, ..k },
                _ => {
                    let right = random_arm(rng);
                    let left = if mirrored { right } else { random_arm(rng) };
                    let rest_left = one_arm && rng.random_bool(0.8);
                    let (bend_rad, crouch_rad, kick_rad) = if body_moves {
                        let kick = rng.random_bool(0.15);
                        (
                            if rng.random_bool(0.5) {
                                rng.random_range(0.0..0.9)
                            } else {
                                0.0
                            },
                            if rng.random_bool(0.3) {
                                rng.random_range(0.0..1.0)
                            } else {
                                0.0
                            },
                            if kick {
                                let side = usize::from(rng.random_bool(0.5));
                                let mut k = [0.0; 2];
                                k[side] = rng.random_range(0.3..1.2);
                                k
                            } else {
                                [0.0; 2]
                            },
                        )
                    } else {
                        (0.0, 0.0, [0.0; 2])
                    };
                    Key {
                        t_s: t,
                        right,
                        left,
                        bend_rad,
                        crouch_rad,
                        kick_rad,
                        rest: [rest_left, false],
                    }
                }
            };
            keys.push(key);
            before = prev;
            prev = Some(key);
            t += rhythm.unwrap_or_else(|| rng.random_range(0.25..1.3));
        }
        Wander { keys }
    }

    /// The pose at `t_s` from the wander's start.
    pub fn pose(&self, p: &Person, t_s: f64) -> Pose {
        let rest = rest_pose(p, t_s / p.period_s);
        let i = self
            .keys
            .partition_point(|k| k.t_s <= t_s)
            .clamp(1, self.keys.len().max(2) - 1);
        let (Some(a), Some(b)) = (self.keys.get(i - 1), self.keys.get(i)) else {
            return rest;
        };
        let u = ((t_s - a.t_s) / (b.t_s - a.t_s).max(1e-6)).clamp(0.0, 1.0);
        let u = u * u * (3.0 - 2.0 * u);
        let arm = |x: ArmPose, y: ArmPose| ArmPose {
            upper: super::gesture::lerp(x.upper, y.upper, u),
            fore: super::gesture::lerp(x.fore, y.fore, u),
        };
        let pick = |k: &Key, side: usize| match (side, k.rest[side]) {
            (_, true) if side == 0 => rest.left.mirrored(),
            (_, true) => rest.right,
            (0, false) => k.left,
            _ => k.right,
        };
        let mix = |x: f64, y: f64| x + (y - x) * u;
        Pose {
            right: arm(pick(a, 1), pick(b, 1)),
            left: arm(pick(a, 0), pick(b, 0)).mirrored(),
            sway: rest.sway,
            bend_rad: mix(a.bend_rad, b.bend_rad),
            crouch_rad: mix(a.crouch_rad, b.crouch_rad),
            kick_rad: [
                mix(a.kick_rad[0], b.kick_rad[0]),
                mix(a.kick_rad[1], b.kick_rad[1]),
            ],
        }
    }
}
