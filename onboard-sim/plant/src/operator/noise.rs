//! Noise skeletons: what the SDK's body tracker makes of clutter seen from a moving
//! camera — joints scattered over a blob, a body's joints scrambled, or all joints
//! collapsed onto a point or a line.

use nalgebra::Vector3;
use rand::Rng;
use rand::seq::SliceRandom;

use super::gaussian3 as jitter;
use super::gesture::{Gesture, pose};
use super::person::{Person, joints_local, to_sensor};
use crate::hal::JOINTS;

/// The kind of clutter a noise window comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NoiseKind {
    Scattered,
    Scrambled,
    CollapsedPoint,
    CollapsedLine,
}

impl NoiseKind {
    pub const ALL: [NoiseKind; 4] = [
        NoiseKind::Scattered,
        NoiseKind::Scrambled,
        NoiseKind::CollapsedPoint,
        NoiseKind::CollapsedLine,
    ];
}

/// A noise track: `frames` skeletons, Kinect space, m. Consecutive frames are
/// correlated (the clutter is the same object from one frame to the next).
pub fn noise_track(
    rng: &mut impl Rng,
    kind: NoiseKind,
    frames: usize,
) -> Vec<[Vector3<f64>; JOINTS]> {
    let centre = Vector3::new(
        rng.random_range(-1.0..1.0),
        rng.random_range(-0.8..0.8),
        rng.random_range(1.2..4.0),
    );
    match kind {
        NoiseKind::Scattered => {
            let spread = rng.random_range(0.3..1.2);
            let mut base = [Vector3::zeros(); JOINTS];
            for b in &mut base {
                *b = centre + jitter(rng, spread);
            }
            (0..frames)
                .map(|_| {
                    for b in &mut base {
                        *b += jitter(rng, 0.05 * spread);
                    }
                    base
                })
                .collect()
        }
        NoiseKind::Scrambled => {
            let person = Person::random(rng);
            let g = Gesture::ALL[rng.random_range(0..Gesture::ALL.len())];
            let mut order: Vec<usize> = (0..JOINTS).collect();
            order.shuffle(rng);
            let phase0: f64 = rng.random();
            (0..frames)
                .map(|k| {
                    let phase = phase0 + k as f64 / 30.0 / person.period_s;
                    let body = to_sensor(
                        &person,
                        &joints_local(&person, &pose(&person, g, phase)),
                        k as f64 / 30.0,
                    );
                    let mut out = [Vector3::zeros(); JOINTS];
                    for (o, &src) in out.iter_mut().zip(&order) {
                        *o = body[src] + jitter(rng, 0.02);
                    }
                    out
                })
                .collect()
        }
        NoiseKind::CollapsedPoint => {
            let radius = rng.random_range(0.02..0.15);
            (0..frames)
                .map(|_| {
                    let mut out = [Vector3::zeros(); JOINTS];
                    for o in &mut out {
                        *o = centre + jitter(rng, radius);
                    }
                    out
                })
                .collect()
        }
        NoiseKind::CollapsedLine => {
            let dir = jitter(rng, 1.0).try_normalize(1e-9).unwrap_or(Vector3::y());
            let length = rng.random_range(0.3..1.8);
            let along: Vec<f64> = (0..JOINTS).map(|_| rng.random_range(-0.5..0.5)).collect();
            (0..frames)
                .map(|_| {
                    let mut out = [Vector3::zeros(); JOINTS];
                    for (o, s) in out.iter_mut().zip(&along) {
                        *o = centre + dir * (s * length) + jitter(rng, 0.02);
                    }
                    out
                })
                .collect()
        }
    }
}
