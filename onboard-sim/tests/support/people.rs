//! Generated people's recordings for the gesture tests.

#![allow(dead_code)]

use hexa_sim::hal::SkeletonFrame;
use hexa_sim::plant::operator::{self, CameraMotion, CameraView, Motion, Person, Tracker};
use nalgebra::Vector3;
use rand_chacha::ChaCha8Rng;

/// A recording of one person: `acts` one after another, through one tracker, a still
/// camera (the vehicle on the ground).
pub fn record(
    rng: &mut ChaCha8Rng,
    person: &Person,
    acts: &[(Motion, f64)],
) -> Vec<(f64, SkeletonFrame)> {
    let mut tracker = Tracker::new(&mut *rng, person.jitter_scale);
    let camera = CameraView::Wobble(CameraMotion::still());
    operator::session(rng, person, acts, &camera, &mut tracker)
}

/// The median (the upper one of an even count); NaN of nothing.
pub fn median(xs: &mut [f64]) -> f64 {
    xs.sort_by(f64::total_cmp);
    if xs.is_empty() {
        f64::NAN
    } else {
        xs[xs.len() / 2]
    }
}

/// The torso's axis over `frames` (centre hip to centre shoulder, summed over the frames
/// where both are tracked), Kinect space: a body's "up" as the sensor saw it.
pub fn torso_axis<'a>(frames: impl IntoIterator<Item = &'a SkeletonFrame>) -> Vector3<f64> {
    use hexa_sim::hal::joint;
    let at = |f: &SkeletonFrame, k: usize| {
        let p = f.joints[k];
        Vector3::new(p[0].into(), p[1].into(), p[2].into())
    };
    frames
        .into_iter()
        .filter(|f| f.tracked(joint::SHOULDER_CENTER) && f.tracked(joint::HIP_CENTER))
        .map(|f| at(f, joint::SHOULDER_CENTER) - at(f, joint::HIP_CENTER))
        .sum()
}

/// The angle between two directions, degrees.
pub fn angle_deg(a: &Vector3<f64>, b: &Vector3<f64>) -> f64 {
    a.angle(b).to_degrees()
}
