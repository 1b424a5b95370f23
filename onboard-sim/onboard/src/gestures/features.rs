//! Features of skeleton frames: what the two classifiers see. Both are taken in the
//! person's own frame (docs/GESTURES.md, "Features"), so that where they stand, how
//! they lean or turn, and how the sensor is tilted change nothing:
//!
//! - Human/noise (thesis §4.3.1): head, spine, shoulders and hips relative to the
//!   centre shoulder, in the frame's own body axes, divided by its torso length, and the
//!   torso length itself: 17 numbers per frame.
//! - Gesture (§4.3.2): elbows, wrists and hands relative to their shoulders, in the
//!   torso axes over the window, divided by the torso length, the more active arm
//!   first (mirrored if it is the left): ten samples of the window, and per coordinate
//!   its mean, spread, extremes and speed — 270 numbers.

use nalgebra::{Matrix3, Vector3};

use crate::kinect::{JOINTS, SkeletonFrame, body_to_kinect, joint, kinect_to_body};

/// Frames in a window (the contract's one number).
pub const WINDOW: usize = hexa_protocol::gesture::WINDOW_FRAMES;
/// Torso joints the human/noise classifier reads, relative to the centre shoulder: all
/// three coordinates of each, but only x of the right shoulder — the body's right axis
/// runs along the shoulder line, so the two shoulders' y and z are the same number.
const BODY: [usize; 5] = [
    joint::SPINE,
    joint::HEAD,
    joint::SHOULDER_LEFT,
    joint::HIP_LEFT,
    joint::HIP_RIGHT,
];
/// Numbers per frame for the human/noise classifier: the torso joints, the right
/// shoulder's x, the torso length.
pub const HUMAN_FEATURES: usize = 3 * BODY.len() + 2;
/// The arm joints the gesture network reads, per arm: relative to that arm's shoulder.
const ARM: [[usize; 4]; 2] = [
    [
        joint::SHOULDER_LEFT,
        joint::ELBOW_LEFT,
        joint::WRIST_LEFT,
        joint::HAND_LEFT,
    ],
    [
        joint::SHOULDER_RIGHT,
        joint::ELBOW_RIGHT,
        joint::WRIST_RIGHT,
        joint::HAND_RIGHT,
    ],
];
/// Arm coordinates per frame: 2 arms × 3 joints × 3.
const ARM_COORDS: usize = 18;
/// Samples of the window the network sees in time order (each the mean of 3 frames).
pub const TIME_SAMPLES: usize = 10;
/// Per-coordinate window statistics: mean, SD, minimum, maximum, mean speed.
const STATS: usize = 5;
/// Inputs of the gesture network.
pub const GESTURE_FEATURES: usize = ARM_COORDS * (TIME_SAMPLES + STATS);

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

/// Torso length of an average adult as the Kinect reports it (shoulder centre to hip
/// centre, m; the MSRC-12 median): the human/noise features carry the torso length
/// divided by it.
pub const NOMINAL_TORSO_M: f64 = 0.418;

/// Body axes from one frame's joints (rows: right, up, back) and the torso length;
/// `None` for a degenerate body (collapsed clutter).
fn body_axes(j: &Joints) -> Option<(Matrix3<f64>, f64)> {
    axes(
        j[joint::SHOULDER_RIGHT] - j[joint::SHOULDER_LEFT],
        j[joint::SHOULDER_CENTER] - j[joint::HIP_CENTER],
    )
}

fn axes(across: Vector3<f64>, up: Vector3<f64>) -> Option<(Matrix3<f64>, f64)> {
    let length = up.norm();
    let right = across.try_normalize(1e-3)?;
    let up_axis = (up - right * right.dot(&up)).try_normalize(1e-3)?;
    let back = right.cross(&up_axis);
    (length > 0.05).then(|| {
        (
            Matrix3::from_rows(&[right.transpose(), up_axis.transpose(), back.transpose()]),
            length,
        )
    })
}

/// One frame's human/noise features: the torso's joints relative to the centre shoulder
/// in that frame's own body axes (right along the shoulders, up along the torso),
/// divided by the torso length, and the torso length over [`NOMINAL_TORSO_M`] — a
/// person's shape whoever they are, however they lean or turn and however the sensor
/// is tilted. A body with no axes (collapsed clutter) reads as the sensor's axes at its
/// own tiny scale: nothing a person looks like.
pub fn human_features(j: &Joints) -> [f64; HUMAN_FEATURES] {
    let origin = j[joint::SHOULDER_CENTER];
    let torso = (j[joint::SHOULDER_CENTER] - j[joint::HIP_CENTER]).norm();
    let (r, scale) = body_axes(j).unwrap_or((Matrix3::identity(), NOMINAL_TORSO_M));
    let mut x = [0.0; HUMAN_FEATURES];
    for (i, &b) in BODY.iter().enumerate() {
        let d = r * (j[b] - origin) / scale;
        x[3 * i..3 * i + 3].copy_from_slice(d.as_slice());
    }
    x[HUMAN_FEATURES - 2] = (r * (j[joint::SHOULDER_RIGHT] - origin) / scale).x;
    x[HUMAN_FEATURES - 1] = torso / NOMINAL_TORSO_M;
    x
}

/// The operator's torso axes over the window (rows: right, up, back) and torso
/// length (centre shoulder to centre hip), m. Falls back to the sensor's axes and
/// the nominal torso for a degenerate body (only noise is that small).
fn torso(frames: &[Joints]) -> (Matrix3<f64>, f64) {
    let n = frames.len().max(1) as f64;
    let mean = |a: usize, b: usize| frames.iter().map(|j| j[a] - j[b]).sum::<Vector3<f64>>() / n;
    axes(
        mean(joint::SHOULDER_RIGHT, joint::SHOULDER_LEFT),
        mean(joint::SHOULDER_CENTER, joint::HIP_CENTER),
    )
    .unwrap_or((Matrix3::identity(), NOMINAL_TORSO_M))
}

/// The gesture network's inputs for one window ([`WINDOW`] filled frames): per frame
/// the elbows, wrists and hands relative to their shoulders in the window's torso axes
/// over the torso length, the more active arm first and mirrored if it is the left;
/// then [`TIME_SAMPLES`] means of consecutive frames in time order, and per coordinate
/// the window's mean, SD, minimum, maximum and mean speed (torso lengths a second).
pub fn gesture_features(frames: &[Joints]) -> [f64; GESTURE_FEATURES] {
    let (axes, length) = torso(frames);
    let energy = |side: usize| {
        frames
            .windows(2)
            .map(|w| (w[1][ARM[side][3]] - w[0][ARM[side][3]]).norm_squared())
            .sum::<f64>()
    };
    let left_leads = energy(0) > energy(1);
    let (first, second) = if left_leads { (0, 1) } else { (1, 0) };
    // Mirrored (x negated) when the left arm leads: a left-handed beckon reads as a
    // right-handed one.
    let sign = if left_leads { -1.0 } else { 1.0 };
    let coords: Vec<[f64; ARM_COORDS]> = frames
        .iter()
        .take(WINDOW)
        .map(|j| {
            let mut c = [0.0; ARM_COORDS];
            for (a, side) in [first, second].into_iter().enumerate() {
                let [shoulder, rest @ ..] = ARM[side];
                for (k, &joint) in rest.iter().enumerate() {
                    let d = axes * (j[joint] - j[shoulder]) / length;
                    let i = 9 * a + 3 * k;
                    c[i..i + 3].copy_from_slice(&[sign * d.x, d.y, d.z]);
                }
            }
            c
        })
        .collect();
    let mut x = [0.0; GESTURE_FEATURES];
    let n = coords.len().max(1);
    let per_sample = n.div_ceil(TIME_SAMPLES).max(1);
    for (s, chunk) in coords.chunks(per_sample).take(TIME_SAMPLES).enumerate() {
        for i in 0..ARM_COORDS {
            x[s * ARM_COORDS + i] = chunk.iter().map(|c| c[i]).sum::<f64>() / chunk.len() as f64;
        }
    }
    let stats = &mut x[TIME_SAMPLES * ARM_COORDS..];
    for i in 0..ARM_COORDS {
        let v = coords.iter().map(|c| c[i]);
        let mean = v.clone().sum::<f64>() / n as f64;
        let sd = (v.clone().map(|y| (y - mean) * (y - mean)).sum::<f64>() / n as f64).sqrt();
        let lo = v.clone().fold(f64::INFINITY, f64::min);
        let hi = v.fold(f64::NEG_INFINITY, f64::max);
        let speed = coords
            .windows(2)
            .map(|w| (w[1][i] - w[0][i]).abs())
            .sum::<f64>()
            * crate::kinect::SKELETON_RATE_HZ
            / (n.max(2) - 1) as f64;
        let (lo, hi) = if coords.is_empty() {
            (0.0, 0.0)
        } else {
            (lo, hi)
        };
        stats[i * STATS..i * STATS + STATS].copy_from_slice(&[mean, sd, lo, hi, speed]);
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
