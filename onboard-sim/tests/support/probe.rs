//! What a condition of the robustness table did to the windows, measured on the
//! skeletons themselves: a row whose setting never reached the frames would only repeat
//! "as generated" and pass.

#![allow(dead_code)]

use hexa_sim::hal::{SkeletonFrame, joint};
use hexa_sim::plant::operator::kinect_figures::IDLE_JITTER_SECOND_DIFFERENCE_SD_M;
use hexa_sim::plant::operator::{Person, Tracker};
use nalgebra::Vector3;

/// Where the jitter figures were measured (the real set's mean distance), m: the
/// tracker's jitter grows with the square of the distance from there.
const FIGURES_DISTANCE_M: f64 = 2.844;
/// A second difference of a hand larger than this while standing still, nearer than
/// [`HAND_NEAR_M`], is a jump starting or ending: the jumps are 2–9 cm, the hand's own
/// jitter there under 1 cm (its second difference, 6 mm up and down at 2.8 m, grows
/// with the distance squared).
const HAND_JUMP_M: f64 = 0.03;
const HAND_NEAR_M: f64 = 2.5;

/// Sums over a condition's windows; [`Probe::seen`] makes the figures.
#[derive(Debug, Default, Clone)]
pub struct Probe {
    joints: usize,
    lost: usize,
    frames: usize,
    pitch_deg: f64,
    roll_deg: f64,
    yaw_deg: f64,
    hip_z_m: f64,
    floors: usize,
    floor_y_m: f64,
    jitter_measured: f64,
    jitter_expected: f64,
    hand_steps: usize,
    hand_jumps: usize,
}

/// A condition's windows, measured.
#[derive(Debug, Default, Clone, Copy)]
pub struct Seen {
    /// Share of joints that read lost (0, 0, 0).
    pub lost: f64,
    /// Mean torso pitch towards the sensor and roll, less what the person's own lean
    /// gives at their facing, degrees: what the camera's tilt adds.
    pub pitch_deg: f64,
    pub roll_deg: f64,
    /// Mean shoulder-line yaw (0 facing the sensor), degrees.
    pub yaw_deg: f64,
    /// Mean hip-centre distance from the sensor, m.
    pub hip_z_m: f64,
    /// Mean of the lowest foot's or ankle's y: the floor, at minus the sensor's height, m.
    pub floor_y_m: f64,
    /// Hip centre standing still: RMS of its second difference over what the tracker's
    /// settings give (its jitter at that distance, × its scale, and the extra noise).
    pub jitter_ratio: f64,
    /// Share of a standing person's hand steps that are a jump starting or ending, where
    /// the hand's jitter is small enough to tell (nearer than 2.5 m).
    pub hand_jumps: f64,
}

fn at(f: &SkeletonFrame, k: usize) -> Option<Vector3<f64>> {
    f.tracked(k)
        .then(|| Vector3::from(f.joints[k].map(f64::from)))
}

impl Probe {
    /// One window of `person` through a tracker asked to be `tracker` (its jitter scale
    /// and extra noise are what the window's jitter is expected to show); `standing`: an
    /// idle window.
    pub fn add(&mut self, w: &[SkeletonFrame], person: &Person, tracker: &Tracker, standing: bool) {
        let (lean_pitch, lean_roll, yaw) = (
            person.lean_pitch_rad,
            person.lean_roll_rad,
            person.facing_rad,
        );
        for f in w {
            self.joints += f.joints.len();
            self.lost += (0..f.joints.len()).filter(|&k| !f.tracked(k)).count();
            let (Some(hc), Some(sc), Some(sl), Some(sr)) = (
                at(f, joint::HIP_CENTER),
                at(f, joint::SHOULDER_CENTER),
                at(f, joint::SHOULDER_LEFT),
                at(f, joint::SHOULDER_RIGHT),
            ) else {
                continue;
            };
            let up = sc - hc;
            let across = sr - sl;
            // The person's lean turned by their facing (small angles).
            let own_pitch = lean_pitch * yaw.cos() - lean_roll * yaw.sin();
            let own_roll = lean_roll * yaw.cos() + lean_pitch * yaw.sin();
            self.frames += 1;
            self.pitch_deg += ((-up.z).atan2(up.y) - own_pitch).to_degrees();
            self.roll_deg += ((-up.x).atan2(up.y) - own_roll).to_degrees();
            self.yaw_deg += (-across.z).atan2(across.x).to_degrees();
            self.hip_z_m += hc.z;
            let floor = [
                joint::FOOT_LEFT,
                joint::FOOT_RIGHT,
                joint::ANKLE_LEFT,
                joint::ANKLE_RIGHT,
            ]
            .iter()
            .filter_map(|&k| at(f, k).map(|p| p.y))
            .reduce(f64::min);
            if let Some(y) = floor {
                self.floors += 1;
                self.floor_y_m += y;
            }
        }
        if !standing {
            return;
        }
        let sd = IDLE_JITTER_SECOND_DIFFERENCE_SD_M[joint::HIP_CENTER];
        for t in w.windows(3) {
            if let (Some(a), Some(b), Some(c)) = (
                at(&t[0], joint::HIP_CENTER),
                at(&t[1], joint::HIP_CENTER),
                at(&t[2], joint::HIP_CENTER),
            ) {
                let far = (b.z / FIGURES_DISTANCE_M).max(0.3).powi(2);
                let d2 = c - 2.0 * b + a;
                for (axis, s) in sd.iter().enumerate() {
                    self.jitter_measured += d2[axis] * d2[axis];
                    // White noise of SD σ has a second difference of SD √6·σ.
                    self.jitter_expected += (s * tracker.jitter_scale * far).powi(2)
                        + 6.0 * tracker.extra_noise_m.powi(2);
                }
            }
            if at(&t[1], joint::HIP_CENTER).is_none_or(|hip| hip.z > HAND_NEAR_M) {
                continue;
            }
            for hand in [joint::HAND_LEFT, joint::HAND_RIGHT] {
                if let (Some(a), Some(b), Some(c)) =
                    (at(&t[0], hand), at(&t[1], hand), at(&t[2], hand))
                {
                    self.hand_steps += 1;
                    self.hand_jumps += usize::from((c - 2.0 * b + a).norm() > HAND_JUMP_M);
                }
            }
        }
    }

    pub fn seen(&self) -> Seen {
        let per = |sum: f64, n: usize| sum / n.max(1) as f64;
        Seen {
            lost: self.lost as f64 / self.joints.max(1) as f64,
            pitch_deg: per(self.pitch_deg, self.frames),
            roll_deg: per(self.roll_deg, self.frames),
            yaw_deg: per(self.yaw_deg, self.frames),
            hip_z_m: per(self.hip_z_m, self.frames),
            floor_y_m: per(self.floor_y_m, self.floors),
            jitter_ratio: (self.jitter_measured / self.jitter_expected.max(1e-30)).sqrt(),
            hand_jumps: self.hand_jumps as f64 / self.hand_steps.max(1) as f64,
        }
    }

    /// Joints observed: the number of draws behind [`Seen::lost`].
    pub fn joints(&self) -> usize {
        self.joints
    }
}
