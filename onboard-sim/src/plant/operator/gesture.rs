//! The four flight gestures as motions of the arms (docs/GESTURES.md defines them).
//! Person frame: x to the person's right, y up, −z towards the sensor.

use std::f64::consts::TAU;

use nalgebra::Vector3;

use super::person::{ArmPose, Person, Pose};

/// What the operator is doing: one of the flight classes both sides name
/// (`hexa_protocol::gesture`), so the plant's motions and the labels the model learns
/// are one list.
pub use hexa_protocol::gesture::GestureClass as Gesture;

fn unit(x: f64, y: f64, z: f64) -> Vector3<f64> {
    Vector3::new(x, y, z).normalize()
}

/// The right arm's direction mirrored onto the left arm.
fn mirror(a: ArmPose) -> ArmPose {
    let m = |v: Vector3<f64>| Vector3::new(-v.x, v.y, v.z);
    ArmPose {
        upper: m(a.upper),
        fore: m(a.fore),
    }
}

/// Arm hanging at the side, elbow slightly bent, `breath` (−1 … 1) swinging it a little.
fn hanging(breath: f64) -> ArmPose {
    ArmPose {
        upper: unit(0.12 + 0.02 * breath, -1.0, 0.02 * breath),
        fore: unit(0.08, -1.0, -0.15),
    }
}

/// Straight arm raised sideways in the frontal plane, `deg` from hanging.
fn raised_sideways(deg: f64) -> ArmPose {
    let (s, c) = deg.to_radians().sin_cos();
    let d = unit(s, -c, -0.12);
    ArmPose { upper: d, fore: d }
}

fn lerp(a: Vector3<f64>, b: Vector3<f64>, c: f64) -> Vector3<f64> {
    (a + (b - a) * c).normalize()
}

/// The pose at `phase` (cycles, any real: the motion repeats every 1.0).
pub fn pose(p: &Person, g: Gesture, phase: f64) -> Pose {
    let cycle = phase.rem_euclid(1.0);
    // 0 → 1 → 0 over one period, smooth at both ends.
    let c = 0.5 * (1.0 - (TAU * cycle).cos());
    let breath = (TAU * phase * 0.3).sin();
    let sway = Vector3::new(0.008 * breath, 0.0, 0.006 * (TAU * phase * 0.21).cos());
    let a = p.amplitude;
    let rest = hanging(breath);
    let (dominant, other) = match g {
        Gesture::Idle => (rest, rest),
        // Both straight arms swing up sideways from the hips to over the head and back.
        Gesture::TakeoffLanding => {
            let arm = raised_sideways(20.0 + (150.0 * a).min(158.0) * c);
            (arm, arm)
        }
        // Beckoning: the dominant arm reaches towards the sensor and the forearm curls
        // back towards the shoulder ("come closer").
        Gesture::Proceed => {
            let upper = unit(0.2, -0.35, -0.9);
            let up = Vector3::y();
            let perp = (up - upper * upper.dot(&up)).normalize();
            let flex = (10.0 + 110.0 * a * c).to_radians();
            let fore = upper * flex.cos() + perp * flex.sin();
            (ArmPose { upper, fore }, rest)
        }
        // Pushing away: both hands go from in front of the chest to straight arms
        // towards the sensor ("back off").
        Gesture::Retreat => {
            let k = (c * a).min(1.0);
            let upper = lerp(
                Vector3::new(0.35, -0.75, -0.3),
                Vector3::new(0.1, -0.12, -1.0),
                k,
            );
            let fore = lerp(
                Vector3::new(-0.35, 0.5, -0.8),
                Vector3::new(0.02, -0.08, -1.0),
                k,
            );
            let arm = ArmPose { upper, fore };
            (arm, arm)
        }
    };
    let (right, left) = if p.right_handed {
        (dominant, other)
    } else {
        (other, dominant)
    };
    Pose {
        right,
        left: mirror(left),
        sway,
    }
}
