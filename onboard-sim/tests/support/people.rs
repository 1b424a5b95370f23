//! Generated people's recordings for the gesture tests.

#![allow(dead_code)]

use hexa_sim::hal::SkeletonFrame;
use hexa_sim::plant::operator::{self, CameraMotion, CameraView, Motion, Person, Tracker};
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
