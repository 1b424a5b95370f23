//! What the two-arm strokes are, by their definitions rather than by a model — the shape
//! the network's verdict must be backed by before the input fires (docs/GESTURES.md,
//! "Spotting strokes"): take-off/land, both straight arms up out to the side in a V over
//! the head; retreat, both hands drawn in to the chest, then pushed out to straight arms
//! ahead.
//!
//! The network learns the class from examples and answers for any motion; a near miss it
//! never saw (both arms raised in front, a stretch with the hands together overhead, a
//! half-raise, both arms waving overhead) can look to it like a lift. The check here is
//! geometry, measured as the real figures were (`gesture_dynamics.json`: each arm's
//! shoulder → wrist against the torso's down axis, and the plane it rises in), with
//! thresholds set from those figures' spread and a margin, not fitted to any family.

use nalgebra::Vector3;

use crate::kinect::{SkeletonFrame, joint};

type V3 = Vector3<f64>;

/// The lower arm must reach this elevation, °: real lifts peak at 126° at their 10th
/// percentile (MSRC-12), less a margin for the tracker's wobble of a raised wrist.
pub const MIN_PEAK_DEG: f64 = 110.0;
/// Each arm must rise in a plane no further in front than this, ° (0 out to the side, 90
/// straight ahead, beyond 90 across the body): real lifts' plane at the peak is 26° at
/// the median and 54° at the 90th percentile; a normal through those puts the 97.5th
/// near 70°. (65° was tried first: it refused the land of a generated operator who
/// lifts at 67°, one stroke in twenty-five by that same curve.)
pub const MAX_PLANE_DEG: f64 = 70.0;
/// Neither arm higher than this, °: a V over the head, not the arms straight up (a
/// stretch, waving overhead). The real lifts' higher arm peaks at 155° at its 90th
/// percentile, plus a margin.
pub const MAX_ARM_DEG: f64 = 165.0;
/// A straight arm: shoulder → wrist at least this share of the upper arm and forearm
/// laid end to end (an elbow bent by no more than about 70°).
pub const STRAIGHT: f64 = 0.8;
/// A drawn-in arm (a push's start): shoulder → wrist at most this share (an elbow bent
/// by about 90° or more).
pub const DRAWN_IN: f64 = 0.72;
/// A push's end: each arm straight, at least this far in front of the side, °, and
/// between these elevations (from below level to a little above).
pub const PUSH_MIN_PLANE_DEG: f64 = 45.0;
pub const PUSH_ELEVATION_DEG: [f64; 2] = [40.0, 125.0];
/// Frames looked back over, 1.5 s: from a lift's peak to its arms back below level takes
/// real people about 0.7 s (the median curve around the peak), and the run of agreeing
/// windows covers 39 frames.
pub const LOOKBACK_FRAMES: usize = 45;

/// One arm in a frame, in the torso's own axes.
#[derive(Debug, Clone, Copy)]
struct Arm {
    /// Shoulder → wrist against the torso's down axis, °.
    elevation: f64,
    /// The plane it is raised in, ° (0 out to the side, 90 ahead, beyond 90 across).
    plane: f64,
    /// Shoulder → wrist over shoulder → elbow + elbow → wrist.
    reach: f64,
}

fn v3(f: &SkeletonFrame, j: usize) -> V3 {
    V3::new(
        f.joints[j][0].into(),
        f.joints[j][1].into(),
        f.joints[j][2].into(),
    )
}

/// The joints the shapes are read from: a frame that lost one of them is no evidence
/// (the legs may be out of the camera's view in flight; they are not needed).
const SHAPE_JOINTS: [usize; 8] = [
    joint::HIP_CENTER,
    joint::SHOULDER_CENTER,
    joint::SHOULDER_LEFT,
    joint::ELBOW_LEFT,
    joint::WRIST_LEFT,
    joint::SHOULDER_RIGHT,
    joint::ELBOW_RIGHT,
    joint::WRIST_RIGHT,
];

/// Both arms (right, left) of a frame whose arm and torso joints are tracked.
fn arms(f: &SkeletonFrame) -> Option<[Arm; 2]> {
    if !SHAPE_JOINTS.iter().all(|&j| f.tracked(j)) {
        return None;
    }
    let down = (v3(f, joint::HIP_CENTER) - v3(f, joint::SHOULDER_CENTER)).try_normalize(1e-6)?;
    let across = v3(f, joint::SHOULDER_RIGHT) - v3(f, joint::SHOULDER_LEFT);
    let right = (across - down * across.dot(&down)).try_normalize(1e-6)?;
    let ahead = down.cross(&right);
    let arm = |shoulder: usize, elbow: usize, wrist: usize, outward: V3| -> Option<Arm> {
        let (s, e, w) = (v3(f, shoulder), v3(f, elbow), v3(f, wrist));
        let bones = (e - s).norm() + (w - e).norm();
        let a = (w - s).try_normalize(1e-6)?;
        let flat = a - down * a.dot(&down);
        Some(Arm {
            elevation: a.dot(&down).clamp(-1.0, 1.0).acos().to_degrees(),
            plane: flat
                .dot(&ahead)
                .abs()
                .atan2(flat.dot(&outward))
                .to_degrees(),
            reach: (w - s).norm() / bones.max(1e-6),
        })
    };
    Some([
        arm(
            joint::SHOULDER_RIGHT,
            joint::ELBOW_RIGHT,
            joint::WRIST_RIGHT,
            right,
        )?,
        arm(
            joint::SHOULDER_LEFT,
            joint::ELBOW_LEFT,
            joint::WRIST_LEFT,
            -right,
        )?,
    ])
}

/// Both arms straight in a V over the head in this frame: each between [`MIN_PEAK_DEG`]
/// and [`MAX_ARM_DEG`] up, within [`MAX_PLANE_DEG`] of the side, [`STRAIGHT`]. A frame
/// with a lost joint is no evidence.
pub fn is_lift_peak(f: &SkeletonFrame) -> bool {
    arms(f).is_some_and(|a| {
        a.iter().all(|a| {
            (MIN_PEAK_DEG..=MAX_ARM_DEG).contains(&a.elevation)
                && a.plane <= MAX_PLANE_DEG
                && a.reach >= STRAIGHT
        })
    })
}

/// An arm above level and across the head (a hand over to the other side), or straight
/// up: what waving, stretching and hands over the head do and a lift never does.
fn crosses_over(f: &SkeletonFrame) -> bool {
    arms(f).is_some_and(|a| {
        a.iter()
            .any(|a| a.elevation > MAX_ARM_DEG || (a.elevation > 100.0 && a.plane > 100.0))
    })
}

/// Both arms back below level in this frame: the stroke is coming down.
fn is_coming_down(f: &SkeletonFrame) -> bool {
    arms(f).is_some_and(|a| a.iter().all(|a| a.elevation < 90.0))
}

/// `frames` (oldest first) end a lift: some frame is a lift's peak ([`is_lift_peak`]),
/// none brings an arm across or straight up over the head, and the newest has both
/// arms back below level — the stroke is up, out to the side, and straight back down.
pub fn shows_a_lift<'a>(frames: impl IntoIterator<Item = &'a SkeletonFrame>) -> bool {
    let mut peak = false;
    let mut newest = None;
    for f in frames {
        if crosses_over(f) {
            return false;
        }
        peak |= is_lift_peak(f);
        newest = Some(f);
    }
    peak && newest.is_some_and(is_coming_down)
}

/// Both arms pushed out straight ahead in this frame.
fn is_push_end(f: &SkeletonFrame) -> bool {
    arms(f).is_some_and(|a| {
        a.iter().all(|a| {
            a.reach >= STRAIGHT
                && a.plane >= PUSH_MIN_PLANE_DEG
                && (PUSH_ELEVATION_DEG[0]..=PUSH_ELEVATION_DEG[1]).contains(&a.elevation)
        })
    })
}

/// A push's start: each wrist at least this far up from hanging, ° — at the chest, not
/// resting in front of the hips (hands clasped there sit near 30°).
pub const PUSH_START_MIN_DEG: f64 = 40.0;

/// Both hands drawn in to the chest (elbows bent), each in front of its own shoulder
/// rather than across the body (arms folded are no push's start), in this frame.
fn is_push_start(f: &SkeletonFrame) -> bool {
    arms(f).is_some_and(|a| {
        a.iter()
            .all(|a| a.reach <= DRAWN_IN && a.elevation >= PUSH_START_MIN_DEG && a.plane <= 120.0)
    })
}

/// A two-hand push moves both hands together: from drawn in to pushed out, the two
/// arms' elevations stay within this of each other, °. Hands circling in front of the
/// chest one up while the other goes down (winding up) part by twice as much.
pub const PUSH_TOGETHER_DEG: f64 = 20.0;

/// Both arms' elevation apart by more than [`PUSH_TOGETHER_DEG`] in this frame.
fn hands_apart(f: &SkeletonFrame) -> bool {
    arms(f).is_some_and(|[r, l]| (r.elevation - l.elevation).abs() > PUSH_TOGETHER_DEG)
}

/// Among `frames` (oldest first), a push: both hands drawn in, then, later, both arms
/// out straight ahead, the hands moving together all the way.
pub fn shows_a_push<'a>(frames: impl IntoIterator<Item = &'a SkeletonFrame>) -> bool {
    let mut drawn_in = false;
    for f in frames {
        if hands_apart(f) {
            drawn_in = false;
            continue;
        }
        if drawn_in && is_push_end(f) {
            return true;
        }
        drawn_in |= is_push_start(f);
    }
    false
}

/// A beckon's curl: the forearm folds by at least this share of the arm's reach
/// (shoulder → wrist over the two bones) while the arm is raised (an elbow swinging by
/// about 60° or more).
pub const CURL: f64 = 0.2;

/// Among `frames`, a beckon: one arm raised at least 30° from hanging whose forearm
/// curls and straightens by [`CURL`] of its reach.
pub fn shows_a_beckon<'a>(frames: impl IntoIterator<Item = &'a SkeletonFrame>) -> bool {
    let mut range = [(f64::INFINITY, f64::NEG_INFINITY); 2];
    for a in frames.into_iter().filter_map(arms) {
        for (r, a) in range.iter_mut().zip(a) {
            if a.elevation >= 30.0 {
                *r = (r.0.min(a.reach), r.1.max(a.reach));
            }
        }
    }
    range.iter().any(|r| r.1 - r.0 >= CURL)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A person facing the sensor (Kinect space: x to the sensor's left = the person's
    /// right, y up), the arms at `elevation` in `plane` (both mirrored).
    fn person(elevation: f64, plane: f64, inward: bool) -> SkeletonFrame {
        let mut joints = [[0.0f32, 0.0, 2.5]; 20];
        let mut set = |j: usize, v: V3| joints[j] = [v.x as f32, v.y as f32, v.z as f32];
        set(joint::HIP_CENTER, V3::new(0.0, 0.0, 2.5));
        set(joint::SHOULDER_CENTER, V3::new(0.0, 0.45, 2.5));
        let (e, a) = (elevation.to_radians(), plane.to_radians());
        let side = if inward { -1.0 } else { 1.0 };
        for (sign, shoulder, elbow, wrist) in [
            (
                1.0,
                joint::SHOULDER_RIGHT,
                joint::ELBOW_RIGHT,
                joint::WRIST_RIGHT,
            ),
            (
                -1.0,
                joint::SHOULDER_LEFT,
                joint::ELBOW_LEFT,
                joint::WRIST_LEFT,
            ),
        ] {
            let s = V3::new(0.2 * sign, 0.4, 2.5);
            // Out (x by side), up (−cos e), ahead (towards the sensor, −z).
            let arm = V3::new(
                sign * side * e.sin() * a.cos(),
                -e.cos(),
                -e.sin() * a.sin(),
            );
            set(shoulder, s);
            set(elbow, s + arm * 0.25);
            set(wrist, s + arm * 0.5);
        }
        SkeletonFrame { joints }
    }

    /// Both hands drawn in to the chest: upper arms hanging, forearms ahead.
    fn drawn_in() -> SkeletonFrame {
        let mut f = person(90.0, 90.0, false);
        for (sign, elbow, wrist) in [
            (1.0, joint::ELBOW_RIGHT, joint::WRIST_RIGHT),
            (-1.0, joint::ELBOW_LEFT, joint::WRIST_LEFT),
        ] {
            let e = V3::new(0.2 * sign, 0.15, 2.5);
            let w = e + V3::new(0.0, 0.0, -0.22);
            f.joints[elbow] = [e.x as f32, e.y as f32, e.z as f32];
            f.joints[wrist] = [w.x as f32, w.y as f32, w.z as f32];
        }
        f
    }

    /// A lift ends when the arms come back down after the V; an arm across the head in
    /// between (waving) or straight up (stretching) spoils it.
    #[test]
    fn a_lift_is_up_out_to_the_side_and_back_down() {
        let v = person(135.0, 25.0, false);
        let down = person(60.0, 25.0, false);
        assert!(shows_a_lift(&[down, v, v, down]));
        assert!(!shows_a_lift(&[down, v, v]), "still up");
        assert!(
            !shows_a_lift(&[down, v, person(150.0, 60.0, true), v, down]),
            "waving"
        );
        assert!(
            !shows_a_lift(&[down, v, person(172.0, 10.0, false), down]),
            "straight up"
        );
    }

    /// A push is drawn in, then straight out ahead, in that order; straight arms raised
    /// in front without drawing in first are not one.
    #[test]
    fn a_push_and_an_arms_raise_in_front() {
        let ahead = person(85.0, 85.0, false);
        assert!(shows_a_push(&[drawn_in(), drawn_in(), ahead]));
        assert!(!shows_a_push(&[ahead, drawn_in()]));
        // One hand up while the other goes down on the way out: no push.
        let mut apart = person(85.0, 85.0, false);
        let up = person(120.0, 85.0, false);
        apart.joints[joint::ELBOW_LEFT] = up.joints[joint::ELBOW_LEFT];
        apart.joints[joint::WRIST_LEFT] = up.joints[joint::WRIST_LEFT];
        assert!(!shows_a_push(&[drawn_in(), apart, ahead]));
        let hanging = person(8.0, 30.0, false);
        assert!(!shows_a_push(&[hanging, person(50.0, 85.0, false), ahead]));
    }

    /// Over the head out to the side is a peak; too low, too far in front, or leaning
    /// in over the head (hands together) is not.
    #[test]
    fn a_lift_s_peak_and_its_near_misses() {
        assert!(is_lift_peak(&person(135.0, 25.0, false)));
        assert!(is_lift_peak(&person(112.0, 60.0, false)));
        assert!(!is_lift_peak(&person(95.0, 20.0, false)), "a half-raise");
        assert!(
            !is_lift_peak(&person(135.0, 85.0, false)),
            "raised in front"
        );
        assert!(
            !is_lift_peak(&person(165.0, 10.0, true)),
            "hands together overhead"
        );
        assert!(
            !is_lift_peak(&person(170.0, 10.0, false)),
            "arms straight up"
        );
        assert!(!is_lift_peak(&SkeletonFrame {
            joints: [[0.0; 3]; 20]
        }));
    }
}
