//! Motions outside the vocabulary, family C — the near misses (issue 30), held out from
//! training and from every choice of the recogniser's parameters: the motions closest to
//! a command that a person makes without meaning one, each performed at the tempo of a
//! real lift (one stroke of the person's, [`super::tempo`], rest between), so time does
//! not give them away. They measure the one thing a stroke spotter must not do: fire on a
//! motion that is almost a command.

use std::f64::consts::TAU;

use nalgebra::Vector3;
use rand::Rng;

use super::gesture::{Gesture, from_rest, lifted, reach, rest_arm, rest_pose, size};
use super::person::{Person, Pose};
use super::tempo::STROKE_LEVEL;

type V3 = Vector3<f64>;

/// A near miss of a flight gesture.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum NearMiss {
    /// Both straight arms raised in front of the body (not out to the side), to over the
    /// head and down: a lift in the wrong plane.
    RaiseFront,
    /// Both arms stretched straight up, the hands together over the head, held, down.
    Stretch,
    /// Both arms up over the head, waving side to side together.
    WaveBoth,
    /// Both hands to the top of the head, elbows out, held, down.
    HandsToHead,
    /// A lift that stops at or below level (60–95°): half a take-off.
    HalfRaise,
}

impl NearMiss {
    pub const ALL: [NearMiss; 5] = [
        NearMiss::RaiseFront,
        NearMiss::Stretch,
        NearMiss::WaveBoth,
        NearMiss::HandsToHead,
        NearMiss::HalfRaise,
    ];

    pub fn random(rng: &mut impl Rng) -> NearMiss {
        NearMiss::ALL[rng.random_range(0..NearMiss::ALL.len())]
    }

    pub fn label(self) -> &'static str {
        match self {
            NearMiss::RaiseFront => "both arms raised in front",
            NearMiss::Stretch => "stretching",
            NearMiss::WaveBoth => "waving both arms",
            NearMiss::HandsToHead => "hands to the head",
            NearMiss::HalfRaise => "a half-raise",
        }
    }

    /// The pose `t_s` into repeating the motion: one stroke of the person's lift tempo
    /// each period.
    pub fn pose(self, p: &Person, t_s: f64) -> Pose {
        let rest = rest_pose(p, t_s / p.period_s);
        let (k, u) = p.tempo.repetition_at(Gesture::TakeoffLanding, t_s);
        let stroke = p.tempo.stroke(Gesture::TakeoffLanding, k);
        let e = stroke.envelope(u);
        let w = e / STROKE_LEVEL;
        let s = size(p);
        let arm = |side: usize, target: V3, pole: V3| {
            from_rest(rest_arm(p, side, 0.0), reach(p, target * s, pole), w)
        };
        let (right, left) = match self {
            NearMiss::RaiseFront => {
                // In front: 75–100° from the frontal plane, per repetition.
                let plane = 75.0 + 25.0 * ((k as f64 * 0.618_034).fract());
                let deg = stroke.rest_deg + (stroke.peak_deg - stroke.rest_deg) * e;
                let a = from_rest(rest_arm(p, 1, 0.0), lifted(deg, plane, 0.1 * e), w);
                let b = from_rest(rest_arm(p, 0, 0.0), lifted(deg, plane, 0.1 * e), w);
                (a, b)
            }
            NearMiss::Stretch => {
                let up = V3::new(-0.17, 0.58, -0.04);
                (arm(1, up, V3::x()), arm(0, up, V3::x()))
            }
            NearMiss::WaveBoth => {
                // Both hands over the head swaying together to one side and the other.
                let sway = 0.22 * (TAU * u / (0.5 * p.period_s + 0.4)).sin();
                let at = |dx: f64| V3::new(0.12 + dx, 0.5, -0.06);
                (
                    arm(1, at(sway), V3::new(1.0, -0.2, 0.2)),
                    arm(0, at(-sway), V3::new(1.0, -0.2, 0.2)),
                )
            }
            NearMiss::HandsToHead => {
                let top = V3::new(-0.12, 0.38, 0.02);
                (
                    arm(1, top, V3::new(0.9, 0.3, 0.2)),
                    arm(0, top, V3::new(0.9, 0.3, 0.2)),
                )
            }
            NearMiss::HalfRaise => {
                let peak = 60.0 + 35.0 * ((k as f64 * 0.618_034 + 0.3).fract());
                let deg = stroke.rest_deg + (peak - stroke.rest_deg) * e;
                let a = from_rest(rest_arm(p, 1, 0.0), lifted(deg, stroke.plane_deg, 0.0), w);
                let b = from_rest(rest_arm(p, 0, 0.0), lifted(deg, stroke.plane_deg, 0.0), w);
                (a, b)
            }
        };
        Pose::arms(right, left.mirrored(), rest.sway)
    }
}
