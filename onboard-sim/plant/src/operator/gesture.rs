//! The flight gestures as motions of the arms (docs/GESTURES.md defines them), each
//! person making them in their own style. Person frame: x to the person's right, y up,
//! −z towards the sensor.

use std::f64::consts::TAU;

use nalgebra::Vector3;

use super::person::{ArmPose, IdleStyle, Person, Pose};

/// What the operator is doing: one of the classes both sides name
/// (`hexa_protocol::gesture`), so the plant's motions and the labels the model learns
/// are one list. `Other` is any motion outside the vocabulary ([`super::other`],
/// [`super::everyday`]).
pub use hexa_protocol::gesture::GestureClass as Gesture;

type V3 = Vector3<f64>;

pub(super) fn unit(x: f64, y: f64, z: f64) -> V3 {
    V3::new(x, y, z).normalize()
}

pub(super) fn lerp(a: V3, b: V3, c: f64) -> V3 {
    (a + (b - a) * c).try_normalize(1e-9).unwrap_or(b)
}

/// `fore` bent from `upper` by `rad` towards `towards` (any vector not along `upper`).
pub(super) fn bent(upper: V3, towards: V3, rad: f64) -> V3 {
    let perp = (towards - upper * upper.dot(&towards))
        .try_normalize(1e-6)
        .unwrap_or_else(|| {
            let alt = -V3::z();
            (alt - upper * upper.dot(&alt)).normalize()
        });
    upper * rad.cos() + perp * rad.sin()
}

/// Scale of a hand target for this person (the targets are for a 0.418 m torso).
pub(super) fn size(p: &Person) -> f64 {
    p.torso_m / super::kinect_figures::TORSO_M
}

/// The right arm reaching for `target` (relative to its shoulder, person frame, m), the
/// elbow towards `pole`: two-bone inverse kinematics, the hand continuing the forearm.
pub(super) fn reach(p: &Person, target: V3, pole: V3) -> ArmPose {
    let a = p.upper_arm_m;
    let b = p.forearm_m + p.hand_m;
    let d = target.try_normalize(1e-9).unwrap_or(-V3::y());
    let l = target.norm().clamp((a - b).abs() + 1e-3, a + b - 1e-3);
    let cos = ((a * a + l * l - b * b) / (2.0 * a * l)).clamp(-1.0, 1.0);
    let n = (pole - d * d.dot(&pole))
        .try_normalize(1e-6)
        .unwrap_or_else(V3::x);
    let upper = d * cos + n * (1.0 - cos * cos).sqrt();
    let fore = (d * l - upper * a).try_normalize(1e-9).unwrap_or(upper);
    ArmPose { upper, fore }
}

/// The right arm at rest for this person, `breath` (−1 … 1) swinging it a little.
pub(super) fn rest_arm(p: &Person, side: usize, breath: f64) -> ArmPose {
    let r = p.rest[side];
    let k = size(p);
    // Hand targets relative to the right shoulder, and where the elbow points.
    let (target, pole) = match p.idle_style {
        IdleStyle::Hanging => {
            return ArmPose {
                upper: (r.upper + V3::new(0.02 * breath, 0.0, 0.02 * breath)).normalize(),
                fore: r.fore,
            };
        }
        IdleStyle::ClaspedFront => (V3::new(-0.13, -0.36, -0.15), V3::new(0.6, -0.6, 0.4)),
        IdleStyle::HandsOnHips => (V3::new(-0.02, -0.38, 0.02), V3::new(1.0, 0.0, 0.3)),
        IdleStyle::ArmsCrossed => (V3::new(-0.32, -0.12, -0.15), V3::new(0.7, -0.6, 0.3)),
        IdleStyle::BehindBack => (V3::new(-0.12, -0.4, 0.12), V3::new(0.8, -0.2, 0.5)),
    };
    let sway = V3::new(0.0, 0.01 * breath, 0.0);
    reach(p, (target + sway) * k, pole)
}

/// Both arms at rest (the left one mirrored), and the breathing sway.
pub(super) fn rest_pose(p: &Person, phase: f64) -> Pose {
    let breath = (TAU * phase * 0.3).sin();
    let sway = V3::new(0.008 * breath, 0.0, 0.006 * (TAU * phase * 0.21).cos());
    Pose::arms(
        rest_arm(p, 1, breath),
        rest_arm(p, 0, -breath).mirrored(),
        sway,
    )
}

/// 0 → 1 → 0 over one cycle, smooth at both ends.
pub(super) fn swing(phase: f64) -> f64 {
    0.5 * (1.0 - (TAU * phase.rem_euclid(1.0)).cos())
}

/// A straight arm raised `deg` from hanging, in the plane turned `plane_deg` from the
/// frontal plane towards the sensor, the elbow bent `elbow_rad` upwards within that
/// plane (so the wrist rises in the plane the arm does, as the real figures measure it).
pub(super) fn lifted(deg: f64, plane_deg: f64, elbow_rad: f64) -> ArmPose {
    let (s, c) = deg.to_radians().sin_cos();
    let (sp, cp) = plane_deg.to_radians().sin_cos();
    let upper = V3::new(s * cp, -c, -s * sp).normalize();
    ArmPose {
        upper,
        fore: bent(upper, V3::y(), elbow_rad),
    }
}

/// `arm` blended in from the rest pose `rest` by `w` (0 … 1).
pub(super) fn from_rest(rest: ArmPose, arm: ArmPose, w: f64) -> ArmPose {
    let w = w.clamp(0.0, 1.0);
    let w = w * w * (3.0 - 2.0 * w);
    ArmPose {
        upper: lerp(rest.upper, arm.upper, w),
        fore: lerp(rest.fore, arm.fore, w),
    }
}

/// The pose of a flight gesture `t_s` after the person began repeating it: one stroke
/// every period of theirs ([`super::tempo`]), rest between. `Other` has no motion of its
/// own here (it is many: see [`super::Motion`]); it stands at rest, as idle does.
pub fn pose(p: &Person, g: Gesture, t_s: f64) -> Pose {
    let rest = rest_pose(p, t_s / p.period_s);
    if matches!(g, Gesture::Idle | Gesture::Other) {
        return rest;
    }
    let (k, u) = p.tempo.repetition_at(g, t_s);
    let stroke = p.tempo.stroke(g, k);
    let e = stroke.envelope(u);
    let a = p.amplitude;
    let st = &p.style;
    let side = |right: bool| usize::from(right);
    // Each arm's rest pose, as a right arm (the left one is mirrored by `Pose::arms`).
    let rest_of = |s: usize| rest_arm(p, s, 0.0);
    // The dominant arm's pose and whether the other arm mirrors it.
    let (dominant, both) = match g {
        Gesture::Idle | Gesture::Other => return rest,
        // Both straight arms rise out to the side (or partly in front) from rest to over
        // the head, stay up a while and come straight down: MSRC-12's lift.
        Gesture::TakeoffLanding => {
            let arm = |e: f64, s: usize| {
                let deg = stroke.rest_deg + (stroke.peak_deg - stroke.rest_deg) * e;
                let up = lifted(deg, stroke.plane_deg, st.lift_elbow_rad * e);
                from_rest(rest_of(s), up, e / super::tempo::STROKE_LEVEL)
            };
            let lead = arm(e, side(p.right_handed));
            let lag = arm(stroke.envelope(u - st.lift_lag_s), side(!p.right_handed));
            let (r, l) = if p.right_handed {
                (lead, lag)
            } else {
                (lag, lead)
            };
            return Pose::arms(r, l.mirrored(), rest.sway);
        }
        // Beckoning: the dominant arm comes up towards the sensor and the forearm curls
        // back towards the shoulder ("come closer"), a curl or two, then down.
        Gesture::Proceed => {
            let upper = unit(0.2 + st.beckon_reach[0], -0.35 + st.beckon_reach[1], -0.9);
            let w = e / super::tempo::STROKE_LEVEL;
            let curl = swing((u - 0.5 * stroke.rise_s) / p.period_s) * w.min(1.0);
            let flex = 0.17 + st.beckon_curl_rad * a * curl;
            let reach = ArmPose {
                upper,
                fore: bent(upper, V3::y(), flex),
            };
            (from_rest(rest_of(side(p.right_handed)), reach, w), false)
        }
        // Pushing away: both hands come up in front of the chest and push out to straight
        // arms towards the sensor, as high as the stroke's peak ("back off").
        Gesture::Retreat => {
            let k = ((e - 0.4) / 0.6).clamp(0.0, 1.0) * a.min(1.0);
            let el = stroke.peak_deg.to_radians();
            let full = V3::new(0.1 + st.push_width, -el.cos(), -el.sin());
            let upper = lerp(V3::new(0.35 + st.push_width, -0.75, -0.3), full, k);
            let fore = lerp(
                V3::new(-0.35, 0.5, -0.8),
                full + V3::new(-0.08, 0.04, 0.0),
                k,
            );
            let arm = from_rest(rest_of(1), ArmPose { upper, fore }, e / 0.4);
            (arm, true)
        }
    };
    let other = if both {
        dominant
    } else {
        rest_of(side(!p.right_handed))
    };
    let (right, left) = if p.right_handed {
        (dominant, other)
    } else {
        (other, dominant)
    };
    Pose::arms(right, left.mirrored(), rest.sway)
}
