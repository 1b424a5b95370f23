//! Features of skeleton frames: what the two classifiers see.
//!
//! - Human/noise (thesis §4.3.1): head, spine, hips and shoulders relative to the
//!   centre shoulder, metres, in the sensor's axes: 7 joints, 21 numbers per frame.
//! - Gesture (§4.3.2): both hands minus the spine over the window's 30 frames, 180
//!   numbers — here in the operator's own torso axes, divided by their torso length,
//!   the more active hand first (mirrored if it is the left): the same gesture gives
//!   the same numbers whoever makes it, with either hand, wherever they stand and
//!   however the camera is tilted (docs/GESTURES.md, "Preprocessing").

use nalgebra::{Matrix3, Vector3};

use crate::hal::{JOINTS, SkeletonFrame, body_to_kinect, joint, kinect_to_body};

/// Frames in a window.
pub const WINDOW: usize = 30;
/// Numbers per frame for the human/noise classifier.
pub const HUMAN_FEATURES: usize = 21;
/// Inputs of the gesture network.
pub const GESTURE_FEATURES: usize = 6 * WINDOW;

/// The joints the human/noise classifier reads, relative to the centre shoulder.
const BODY: [usize; 7] = [
    joint::HIP_CENTER,
    joint::SPINE,
    joint::HEAD,
    joint::SHOULDER_LEFT,
    joint::SHOULDER_RIGHT,
    joint::HIP_LEFT,
    joint::HIP_RIGHT,
];

pub type Joints = [Vector3<f64>; JOINTS];

/// The frames with each lost joint (reads 0, 0, 0) replaced by its nearest earlier
/// tracked position in the window (or the first later one): the tracker's "inferred"
/// position. A joint lost in every frame stays at zero.
pub fn fill_lost(frames: &[SkeletonFrame]) -> Vec<Joints> {
    let mut out: Vec<Joints> = frames
        .iter()
        .map(|f| {
            f.joints
                .map(|p| Vector3::new(p[0].into(), p[1].into(), p[2].into()))
        })
        .collect();
    // Before a joint is first tracked, its first tracked position stands in.
    let first: [Option<Vector3<f64>>; JOINTS] =
        std::array::from_fn(|j| frames.iter().position(|f| f.tracked(j)).map(|k| out[k][j]));
    let mut last = first;
    for (row, f) in out.iter_mut().zip(frames) {
        for (j, p) in row.iter_mut().enumerate() {
            if f.tracked(j) {
                last[j] = Some(*p);
            } else if let Some(v) = last[j] {
                *p = v;
            }
        }
    }
    out
}

/// The skeleton as a level camera at the same place would see it: each tracked joint
/// turned by the roll and pitch of `body_to_ned` (the attitude estimate; its heading is
/// left out, the operator stays where the camera looks). In flight the vehicle leans a
/// few degrees to hold position, and the human/noise kernel was trained on skeletons
/// seen from a level sensor (docs/GESTURES.md, "Tilt in flight"); a lost joint stays
/// (0, 0, 0).
pub fn level(frame: &SkeletonFrame, body_to_ned: &Matrix3<f64>) -> SkeletonFrame {
    let r = body_to_ned;
    let heading = r[(1, 0)].atan2(r[(0, 0)]);
    let tilt = *nalgebra::Rotation3::from_axis_angle(&Vector3::z_axis(), -heading).matrix() * r;
    let mut out = *frame;
    for (j, p) in out.joints.iter_mut().enumerate() {
        if frame.tracked(j) {
            let k = Vector3::new(p[0].into(), p[1].into(), p[2].into());
            let l = body_to_kinect(&(tilt * kinect_to_body(&k)));
            *p = [l.x as f32, l.y as f32, l.z as f32];
        }
    }
    out
}

/// Torso length the human/noise features are divided by, m (shoulder centre to hip
/// centre of an average adult).
pub const NOMINAL_TORSO_M: f64 = 0.5;

/// One frame's human/noise features: the body parts relative to the centre shoulder
/// (thesis §4.3.1), scaled to a [`NOMINAL_TORSO_M`] torso so that a tall or a short
/// operator looks like the people the kernel was trained on (docs/GESTURES.md,
/// "Preprocessing"). A torso shorter than 5 cm (collapsed clutter) is not scaled up.
pub fn human_features(j: &Joints) -> [f64; HUMAN_FEATURES] {
    let origin = j[joint::SHOULDER_CENTER];
    let torso = (j[joint::SHOULDER_CENTER] - j[joint::HIP_CENTER]).norm();
    let k = NOMINAL_TORSO_M / torso.max(0.05).max(NOMINAL_TORSO_M * 0.1);
    let mut x = [0.0; HUMAN_FEATURES];
    for (i, &b) in BODY.iter().enumerate() {
        let d = (j[b] - origin) * k;
        x[3 * i..3 * i + 3].copy_from_slice(d.as_slice());
    }
    x
}

/// The operator's torso axes over the window (rows: right, up, back) and torso
/// length (centre shoulder to centre hip), m. Falls back to the sensor's axes and
/// 0.5 m for a degenerate body (only noise is that small).
fn torso(frames: &[Joints]) -> (Matrix3<f64>, f64) {
    let n = frames.len().max(1) as f64;
    let mean = |a: usize, b: usize| frames.iter().map(|j| j[a] - j[b]).sum::<Vector3<f64>>() / n;
    let across = mean(joint::SHOULDER_RIGHT, joint::SHOULDER_LEFT);
    let up = mean(joint::SHOULDER_CENTER, joint::HIP_CENTER);
    let length = up.norm();
    let right = across.try_normalize(1e-3);
    let up_axis = right.and_then(|r| (up - r * r.dot(&up)).try_normalize(1e-3));
    match (right, up_axis) {
        (Some(r), Some(u)) if length > 0.05 => {
            let back = r.cross(&u);
            (
                Matrix3::from_rows(&[r.transpose(), u.transpose(), back.transpose()]),
                length,
            )
        }
        _ => (Matrix3::identity(), 0.5),
    }
}

/// The gesture network's 180 inputs for one window ([`WINDOW`] filled frames).
pub fn gesture_features(frames: &[Joints]) -> [f64; GESTURE_FEATURES] {
    let (axes, length) = torso(frames);
    let rel = |j: &Joints, hand: usize| axes * (j[hand] - j[joint::SPINE]) / length;
    let energy = |hand: usize| {
        frames
            .windows(2)
            .map(|w| (w[1][hand] - w[0][hand]).norm_squared())
            .sum::<f64>()
    };
    let left_leads = energy(joint::HAND_LEFT) > energy(joint::HAND_RIGHT);
    let (first, second) = if left_leads {
        (joint::HAND_LEFT, joint::HAND_RIGHT)
    } else {
        (joint::HAND_RIGHT, joint::HAND_LEFT)
    };
    // Mirrored (x negated) when the left hand leads: a left-handed beckon reads as a
    // right-handed one.
    let sign = if left_leads { -1.0 } else { 1.0 };
    let mut x = [0.0; GESTURE_FEATURES];
    for (k, j) in frames.iter().take(WINDOW).enumerate() {
        let a = rel(j, first);
        let b = rel(j, second);
        x[6 * k..6 * k + 6].copy_from_slice(&[sign * a.x, a.y, a.z, sign * b.x, b.y, b.z]);
    }
    x
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;

    fn frame() -> SkeletonFrame {
        let mut f = SkeletonFrame {
            joints: std::array::from_fn(|j| [0.1 * j as f32 - 0.5, 0.05 * j as f32, 2.0]),
        };
        f.joints[joint::HAND_LEFT] = [0.0; 3]; // lost
        f
    }

    #[test]
    fn a_level_camera_at_any_heading_changes_nothing_and_lost_joints_stay_lost() {
        let f = frame();
        for heading in [0.0, 1.0, -2.5] {
            let r = *Rotation3::from_euler_angles(0.0, 0.0, heading).matrix();
            let l = level(&f, &r);
            for (a, b) in f.joints.iter().zip(&l.joints) {
                for (x, y) in a.iter().zip(b) {
                    assert!((x - y).abs() < 1e-6, "{a:?} → {b:?}");
                }
            }
            assert_eq!(l.joints[joint::HAND_LEFT], [0.0; 3]);
        }
    }

    #[test]
    fn a_pitched_camera_sees_the_floor_level_again() {
        // Nose down 10°: a point straight ahead at the lens's height appears above the
        // image centre (Kinect y up); levelled, it is back at y = 0.
        let r = *Rotation3::from_euler_angles(0.0, (-10f64).to_radians(), 0.4).matrix();
        let ahead = Vector3::new(3.0, 0.0, 0.0); // body = level frame here
        let seen = body_to_kinect(
            &(r.transpose() * Rotation3::from_euler_angles(0.0, 0.0, 0.4).matrix() * ahead),
        );
        assert!(seen.y > 0.4, "{seen:?}");
        let mut f = frame();
        f.joints[0] = [seen.x as f32, seen.y as f32, seen.z as f32];
        let l = level(&f, &r);
        assert!(
            l.joints[0][1].abs() < 1e-5 && (l.joints[0][2] - 3.0).abs() < 1e-5,
            "{:?}",
            l.joints[0]
        );
    }
}
