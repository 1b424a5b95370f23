//! What the SDK's body tracker makes of true joint positions, frame after frame: the
//! jitter measured on real people standing still ([`super::kinect_figures`]), growing
//! with distance; a slow drift of every joint's estimate over seconds (a real
//! skeleton's bones change length by a centimetre or two within one person, yet its
//! frame-to-frame jitter is under a millimetre: the error is slow); an error that wanders
//! as a limb moves; hands that jump for a few frames when they
//! pass in front of the body; and joints inferred — never dropped — when they cannot be
//! seen, unless a lost-joint rate is asked for (the robustness tests).

use nalgebra::Vector3;
use rand::Rng;

use super::kinect_figures::IDLE_JITTER_SECOND_DIFFERENCE_SD_M;
use super::{CameraView, gaussian3};
use crate::hal::{JOINTS, SkeletonFrame, joint};

type V3 = Vector3<f64>;

/// Distance at which the jitter figures were measured (the real set's mean), m.
const FIGURES_DISTANCE_M: f64 = 2.844;

/// Slow drift of each joint's estimate, m (1σ per axis), in the SDK's joint order: half
/// the real within-person spread of the bones it ends (MSRC-12, `kinect_figures`), as
/// two joints drifting apart change a bone by √2 of one.
const DRIFT_SD_M: [f64; JOINTS] = [
    0.002, 0.002, 0.006, 0.004, // hip centre, spine, shoulder centre, head
    0.006, 0.012, 0.010, 0.007, // left shoulder, elbow, wrist, hand
    0.006, 0.012, 0.010, 0.007, // right
    0.003, 0.010, 0.006, 0.005, // left hip, knee, ankle, foot
    0.003, 0.010, 0.006, 0.005, // right
];
/// The drift's frequencies, Hz: slow enough to leave the second difference alone.
const DRIFT_HZ: (f64, f64) = (0.05, 0.5);

/// The wandering error per metre a joint moves (1σ), and how fast it fades, per frame.
const MOTION_ERROR_PER_M: f64 = 0.05;
const MOTION_ERROR_KEEP: f64 = 0.93;

/// Chance per frame that a hand near the body starts a jump, and how far it jumps, m.
const HAND_JUMP_PROBABILITY: f64 = 0.012;
const HAND_JUMP_M: (f64, f64) = (0.02, 0.09);

/// A tracker following one person.
#[derive(Debug, Clone, PartialEq)]
pub struct Tracker {
    /// × the measured jitter.
    pub jitter_scale: f64,
    /// Chance that a joint reads lost (0, 0, 0) in a frame; the SDK itself infers
    /// joints instead (0 by default).
    pub drop_probability: f64,
    /// Extra noise on every joint, m (1σ); 0 by default.
    pub extra_noise_m: f64,
    /// The hands' jump probability, × the default.
    pub hand_jumps: f64,
    error: [V3; JOINTS],
    /// Per joint and axis: two sinusoids (amplitude m, frequency Hz, phase rad).
    drift: [[[f64; 3]; 2]; 3 * JOINTS],
    last_true: Option<[V3; JOINTS]>,
    /// A hand's jump: frames left and its offset, per hand (left, right).
    jump: [(u32, V3); 2],
}

impl Tracker {
    /// A tracker with its own slow drift, drawn from `rng`.
    pub fn new(rng: &mut impl Rng, jitter_scale: f64) -> Tracker {
        let mut t = Tracker::still(jitter_scale);
        for (i, d) in t.drift.iter_mut().enumerate() {
            for s in d.iter_mut() {
                // Two sinusoids of amplitude a: SD a (each a/√2).
                *s = [
                    DRIFT_SD_M[i / 3] * rng.random_range(0.5..1.5),
                    rng.random_range(DRIFT_HZ.0..DRIFT_HZ.1),
                    rng.random_range(0.0..std::f64::consts::TAU),
                ];
            }
        }
        t
    }

    /// A tracker without slow drift.
    pub fn still(jitter_scale: f64) -> Tracker {
        Tracker {
            jitter_scale,
            drop_probability: 0.0,
            extra_noise_m: 0.0,
            hand_jumps: 1.0,
            error: [V3::zeros(); JOINTS],
            drift: [[[0.0; 3]; 2]; 3 * JOINTS],
            last_true: None,
            jump: [(0, V3::zeros()); 2],
        }
    }

    /// The tracker's frame of true joint positions `joints` (Kinect space) at `t_s`,
    /// seen from a camera moving as `camera`.
    pub fn observe(
        &mut self,
        rng: &mut impl Rng,
        joints: &[V3; JOINTS],
        t_s: f64,
        camera: &CameraView,
    ) -> SkeletonFrame {
        let seen: [V3; JOINTS] = joints.map(|p| camera.apply(t_s, &p));
        let last = self.last_true.unwrap_or(seen);
        for (j, e) in self.error.iter_mut().enumerate() {
            let moved = (seen[j] - last[j]).norm();
            *e = *e * MOTION_ERROR_KEEP + gaussian3(rng, MOTION_ERROR_PER_M * moved);
        }
        self.last_true = Some(seen);
        // The hand joint sits on the wrist's blob: it errs with it.
        self.error[joint::HAND_LEFT] = self.error[joint::WRIST_LEFT];
        self.error[joint::HAND_RIGHT] = self.error[joint::WRIST_RIGHT];
        for (side, (hand, wrist)) in [
            (joint::HAND_LEFT, joint::WRIST_LEFT),
            (joint::HAND_RIGHT, joint::WRIST_RIGHT),
        ]
        .into_iter()
        .enumerate()
        {
            let (left, _) = &mut self.jump[side];
            if *left > 0 {
                *left -= 1;
                continue;
            }
            // In front of or beside the torso, the hand's depth is hard to tell from
            // the body's: the tracker snaps it for a few frames.
            let near_body = (seen[hand] - seen[joint::SPINE]).norm() < 0.35
                || (seen[hand] - seen[joint::HEAD]).norm() < 0.25;
            if near_body && rng.random_bool((HAND_JUMP_PROBABILITY * self.hand_jumps).min(1.0)) {
                let towards = (seen[wrist] - seen[hand])
                    .try_normalize(1e-6)
                    .unwrap_or(V3::y());
                let size = rng.random_range(HAND_JUMP_M.0..HAND_JUMP_M.1);
                let offset = (towards + gaussian3(rng, 0.5)).normalize() * size;
                self.jump[side] = (rng.random_range(2..8), offset);
            }
        }
        let mut frame = SkeletonFrame {
            joints: [[0.0; 3]; JOINTS],
        };
        for (j, out) in frame.joints.iter_mut().enumerate() {
            let sd = IDLE_JITTER_SECOND_DIFFERENCE_SD_M[j];
            let far = (seen[j].z / FIGURES_DISTANCE_M).max(0.3).powi(2);
            // White noise of SD s has a second difference of SD √6·s.
            let k = self.jitter_scale * far / 6f64.sqrt();
            let mut n = V3::new(sd[0], sd[1], sd[2]).component_mul(&gaussian3(rng, k));
            if self.extra_noise_m > 0.0 {
                n += gaussian3(rng, self.extra_noise_m);
            }
            let drift = |axis: usize| {
                self.drift[3 * j + axis]
                    .iter()
                    .map(|[a, f, ph]| a * (std::f64::consts::TAU * f * t_s + ph).sin())
                    .sum::<f64>()
            };
            let mut p = seen[j] + self.error[j] + n + V3::new(drift(0), drift(1), drift(2));
            for (side, hand) in [joint::HAND_LEFT, joint::HAND_RIGHT]
                .into_iter()
                .enumerate()
            {
                if j == hand && self.jump[side].0 > 0 {
                    p += self.jump[side].1;
                }
            }
            if self.drop_probability == 0.0 || !rng.random_bool(self.drop_probability.min(1.0)) {
                *out = [p.x as f32, p.y as f32, p.z as f32];
            }
        }
        frame
    }
}
