//! The synthetic operator in front of the Kinect, and what the SDK's body tracker
//! reports of them: [`SkeletonFrame`]s at 30 Hz with joint noise, lost joints and the
//! vehicle's own motion moving the whole skeleton in the frame; and the noise
//! skeletons clutter makes. docs/GESTURES.md defines the motions.

pub mod gesture;
pub mod noise;
pub mod person;

use std::f64::consts::TAU;

use nalgebra::{Rotation3, UnitQuaternion, Vector3};
use rand::Rng;
use rand_distr::StandardNormal;

pub use gesture::Gesture;
pub use noise::NoiseKind;
pub use person::Person;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::hal::{JOINTS, SKELETON_RATE_HZ, SkeletonFrame, body_to_kinect, kinect_to_body};
use crate::skeleton_csv::{NOISE_LABEL, SkeletonWindow, WINDOW_ROWS};

/// Frames in one classification window (1 s at 30 Hz, SPEC §9).
pub const WINDOW_FRAMES: usize = 30;

/// Tracker noise on every joint, m (1σ per axis; the SDK's jitter on a still person).
pub const JOINT_NOISE_M: f64 = 0.01;
/// Chance that a joint is lost in a frame (reads 0, 0, 0).
pub const JOINT_DROP_PROBABILITY: f64 = 0.02;

/// Three independent normals of deviation `s`.
pub fn gaussian3(rng: &mut (impl Rng + ?Sized), s: f64) -> Vector3<f64> {
    let mut n = || s * rng.sample::<f64, _>(StandardNormal);
    Vector3::new(n(), n(), n())
}

/// The camera's wobble on the flying vehicle: a small rotation and translation of
/// the whole scene, sinusoidal in time with a random phase per axis.
#[derive(Debug, Clone, PartialEq)]
pub struct CameraMotion {
    amplitude_rad: Vector3<f64>,
    amplitude_m: Vector3<f64>,
    freq_hz: f64,
    phase: [f64; 6],
}

impl CameraMotion {
    /// Hovering: up to 3° and 4 cm, at 0.3 … 2.5 Hz.
    pub fn random(rng: &mut impl Rng) -> CameraMotion {
        let mut amp = |max: f64| rng.random_range(0.0..max);
        let amplitude_rad = Vector3::new(amp(0.05), amp(0.05), amp(0.05));
        let amplitude_m = Vector3::new(amp(0.04), amp(0.04), amp(0.04));
        CameraMotion {
            amplitude_rad,
            amplitude_m,
            freq_hz: rng.random_range(0.3..2.5),
            phase: std::array::from_fn(|_| rng.random_range(0.0..TAU)),
        }
    }

    /// Still camera (the vehicle on the ground).
    pub fn still() -> CameraMotion {
        CameraMotion {
            amplitude_rad: Vector3::zeros(),
            amplitude_m: Vector3::zeros(),
            freq_hz: 1.0,
            phase: [0.0; 6],
        }
    }

    fn apply(&self, t_s: f64, p: &Vector3<f64>) -> Vector3<f64> {
        let w = |i: usize| (TAU * self.freq_hz * t_s + self.phase[i]).sin();
        let r = self.amplitude_rad;
        let rot = Rotation3::from_euler_angles(r.x * w(0), r.y * w(1), r.z * w(2));
        let m = self.amplitude_m;
        rot * p + Vector3::new(m.x * w(3), m.y * w(4), m.z * w(5))
    }
}

/// Where the Kinect on the vehicle's nose is: position (earth frame, NED, m) and
/// attitude (body → earth). The optical axis is body x, image right body y, image down
/// body z (SPEC §8); Kinect skeleton space has x to the sensor's left, y up, z along the
/// optical axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CameraPose {
    pub position: Vector3<f64>,
    pub attitude: UnitQuaternion<f64>,
}

impl CameraPose {
    /// A point the camera at `self` sees at `p` (Kinect space), as the camera at `now`
    /// sees it: the vehicle's motion moves the whole skeleton in the frame.
    pub fn reproject(&self, now: &CameraPose, p: &Vector3<f64>) -> Vector3<f64> {
        let world = self.attitude * kinect_to_body(p) + self.position;
        body_to_kinect(&(now.attitude.inverse() * (world - now.position)))
    }
}

/// How the scene moves in the camera's view.
#[derive(Debug, Clone, PartialEq)]
pub enum CameraView {
    /// A synthetic wobble (training data: a hovering vehicle).
    Wobble(CameraMotion),
    /// The vehicle's own pose now, against the pose the operator's positions are
    /// given from (the vehicle on the floor when gestures went on).
    Vehicle {
        reference: CameraPose,
        now: CameraPose,
    },
}

impl CameraView {
    fn apply(&self, t_s: f64, p: &Vector3<f64>) -> Vector3<f64> {
        match self {
            CameraView::Wobble(m) => m.apply(t_s, p),
            CameraView::Vehicle { reference, now } => reference.reproject(now, p),
        }
    }
}

/// What the tracker reports of true joint positions at `t_s`: the camera's motion,
/// joint noise, lost joints.
pub fn observe(
    rng: &mut impl Rng,
    joints: &[Vector3<f64>; JOINTS],
    t_s: f64,
    camera: &CameraView,
) -> SkeletonFrame {
    let mut frame = SkeletonFrame {
        joints: [[0.0; 3]; JOINTS],
    };
    for (out, p) in frame.joints.iter_mut().zip(joints) {
        let seen = camera.apply(t_s, p) + gaussian3(rng, JOINT_NOISE_M);
        if !rng.random_bool(JOINT_DROP_PROBABILITY) {
            *out = [seen.x as f32, seen.y as f32, seen.z as f32];
        }
    }
    frame
}

/// True joint positions of `person` making `gesture` at `phase` (cycles).
pub fn body_at(person: &Person, g: Gesture, phase: f64) -> [Vector3<f64>; JOINTS] {
    person::to_sensor(
        person,
        &person::joints_local(person, &gesture::pose(person, g, phase)),
    )
}

/// One window of `person` making `g`: starting at a random point of the cycle, the
/// period varied ±10 % from the person's, a new camera wobble.
pub fn gesture_window(rng: &mut impl Rng, person: &Person, g: Gesture) -> Vec<SkeletonFrame> {
    let period = person.period_s * rng.random_range(0.9..1.1);
    let phase0: f64 = rng.random();
    let camera = CameraView::Wobble(CameraMotion::random(rng));
    let t0 = rng.random_range(0.0..10.0);
    (0..WINDOW_FRAMES)
        .map(|k| {
            let t = t0 + k as f64 / SKELETON_RATE_HZ;
            let body = body_at(person, g, phase0 + (t - t0) / period);
            observe(rng, &body, t, &camera)
        })
        .collect()
}

/// One window of noise skeletons of `kind`.
pub fn noise_window(rng: &mut impl Rng, kind: NoiseKind) -> Vec<SkeletonFrame> {
    let camera = CameraView::Wobble(CameraMotion::random(rng));
    noise::noise_track(rng, kind, WINDOW_FRAMES)
        .iter()
        .enumerate()
        .map(|(k, body)| observe(rng, body, k as f64 / SKELETON_RATE_HZ, &camera))
        .collect()
}

/// Windows per gesture class per synthetic person (and noise windows with each).
pub const WINDOWS_PER_CLASS: usize = 25;

fn window(id: usize, person: String, label: &str, frames: Vec<SkeletonFrame>) -> SkeletonWindow {
    SkeletonWindow {
        window: id as u64,
        person,
        label: Some(label.to_string()),
        times_s: (0..WINDOW_ROWS)
            .map(|k| id as f64 + k as f64 / SKELETON_RATE_HZ)
            .collect(),
        frames,
    }
}

/// `persons` synthetic people, every gesture and noise, in a seeded order.
pub fn synth_windows(persons: u32, seed: u64) -> Vec<SkeletonWindow> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::new();
    for p in 0..persons {
        let person = Person::random(&mut rng);
        let name = format!("s{seed}p{p}");
        for k in 0..WINDOWS_PER_CLASS {
            for g in Gesture::ALL {
                let frames = gesture_window(&mut rng, &person, g);
                out.push(window(out.len(), name.clone(), g.label(), frames));
            }
            let kind = NoiseKind::ALL[k % NoiseKind::ALL.len()];
            let frames = noise_window(&mut rng, kind);
            out.push(window(out.len(), "clutter".into(), NOISE_LABEL, frames));
        }
    }
    out
}

/// How long a scripted gesture is performed before the operator drops back to
/// idle, s: long enough for the recogniser's consecutive windows.
pub const PERFORM_S: f64 = 3.0;

/// The operator in a running simulation: idle unless a script line asks for a
/// gesture; with the noise fault on, the tracker sees clutter instead.
#[derive(Debug, Clone)]
pub struct Operator {
    pub person: Person,
    gesture: Gesture,
    /// Idle again from this time, s.
    until_s: f64,
    /// The tracker reports noise skeletons instead of the person.
    pub noise: bool,
    noise_kind: usize,
    noise_track: Vec<[Vector3<f64>; JOINTS]>,
}

impl Operator {
    pub fn new(rng: &mut impl Rng) -> Operator {
        Operator {
            person: Person::random(rng),
            gesture: Gesture::Idle,
            until_s: 0.0,
            noise: false,
            noise_kind: 0,
            noise_track: Vec::new(),
        }
    }

    /// Start performing `g` at `t_s` for [`PERFORM_S`].
    pub fn perform(&mut self, g: Gesture, t_s: f64) {
        self.gesture = g;
        self.until_s = t_s + PERFORM_S;
    }

    /// What the operator is doing at `t_s`.
    pub fn gesture_at(&self, t_s: f64) -> Gesture {
        if t_s < self.until_s {
            self.gesture
        } else {
            Gesture::Idle
        }
    }

    /// The tracker's frame at `t_s`, seen from a camera moving as `camera`.
    pub fn frame(&mut self, rng: &mut impl Rng, t_s: f64, camera: &CameraView) -> SkeletonFrame {
        if self.noise {
            if self.noise_track.is_empty() {
                let kind = NoiseKind::ALL[self.noise_kind % NoiseKind::ALL.len()];
                self.noise_kind += 1;
                self.noise_track = noise::noise_track(rng, kind, WINDOW_FRAMES * 3);
                self.noise_track.reverse();
            }
            if let Some(body) = self.noise_track.pop() {
                return observe(rng, &body, t_s, camera);
            }
        }
        let g = self.gesture_at(t_s);
        let body = body_at(&self.person, g, t_s / self.person.period_s);
        observe(rng, &body, t_s, camera)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hal::joint;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// The skeleton stands upright in front of the sensor, right side on the sensor's
    /// left, with lengths a person has.
    #[test]
    fn skeleton_is_a_person_in_kinect_space() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for _ in 0..50 {
            let p = Person::random(&mut rng);
            let b = body_at(&p, Gesture::Idle, 0.0);
            assert!(b[joint::HEAD].y > b[joint::SHOULDER_CENTER].y);
            assert!(b[joint::SHOULDER_CENTER].y > b[joint::SPINE].y);
            assert!(b[joint::SPINE].y > b[joint::HIP_CENTER].y);
            assert!(b[joint::HIP_CENTER].y > b[joint::FOOT_LEFT].y);
            let head_to_foot = b[joint::HEAD].y - b[joint::FOOT_RIGHT].y;
            assert!((1.3..1.9).contains(&head_to_foot), "{head_to_foot}");
            // Facing the sensor within ±15°: the right shoulder is on the sensor's left.
            assert!(b[joint::SHOULDER_RIGHT].x > b[joint::SHOULDER_LEFT].x);
            assert!(b[joint::SPINE].z > 1.5 && b[joint::SPINE].z < 3.7);
        }
    }

    /// Each gesture moves the hands where its definition says.
    #[test]
    fn gestures_move_the_hands_as_defined() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let mut p = Person::random(&mut rng);
        p.right_handed = true;
        p.amplitude = 1.0;
        p.facing_rad = 0.0;
        let at = |g, phase| body_at(&p, g, phase);
        // Half a cycle: the extreme of the motion.
        let up = at(Gesture::TakeoffLanding, 0.5);
        assert!(up[joint::HAND_LEFT].y > up[joint::HEAD].y);
        assert!(up[joint::HAND_RIGHT].y > up[joint::HEAD].y);
        let push = at(Gesture::Retreat, 0.5);
        let chest = push[joint::SHOULDER_CENTER].z;
        assert!(push[joint::HAND_RIGHT].z < chest - 0.4);
        assert!(push[joint::HAND_LEFT].z < chest - 0.4);
        let reach = at(Gesture::Proceed, 0.0);
        let curl = at(Gesture::Proceed, 0.5);
        assert!(reach[joint::HAND_RIGHT].z < curl[joint::HAND_RIGHT].z - 0.15);
        let idle = at(Gesture::Idle, 0.3);
        assert!(idle[joint::HAND_RIGHT].y < idle[joint::HIP_CENTER].y + 0.1);
        // Proceed is one-handed: the other hand stays down.
        assert!(curl[joint::HAND_LEFT].y < curl[joint::HIP_CENTER].y + 0.1);
    }

    /// Same seed, same frames; lost joints read zero at about the stated rate.
    #[test]
    fn windows_are_seeded_and_lose_joints() {
        let make = |seed| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let p = Person::random(&mut rng);
            gesture_window(&mut rng, &p, Gesture::Proceed)
        };
        assert_eq!(make(7), make(7));
        assert_ne!(make(7), make(8));
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let p = Person::random(&mut rng);
        let frames: Vec<_> = (0..100)
            .flat_map(|_| gesture_window(&mut rng, &p, Gesture::Idle))
            .collect();
        let lost = frames
            .iter()
            .flat_map(|f| (0..JOINTS).map(move |j| !f.tracked(j)))
            .filter(|&l| l)
            .count();
        let rate = lost as f64 / (frames.len() * JOINTS) as f64;
        assert!((0.015..0.025).contains(&rate), "{rate}");
    }

    /// The camera pitched nose-up by 10° sees a point straight ahead lower in the
    /// frame; moved 1 m forward, closer; unmoved, where it was.
    #[test]
    fn the_vehicle_s_motion_moves_the_skeleton_in_the_frame() {
        let reference = CameraPose {
            position: Vector3::zeros(),
            attitude: UnitQuaternion::identity(),
        };
        let p = Vector3::new(0.3, 0.2, 2.5);
        assert!((reference.reproject(&reference, &p) - p).norm() < 1e-12);
        let pitched = CameraPose {
            attitude: UnitQuaternion::from_euler_angles(0.0, 10f64.to_radians(), 0.0),
            ..reference
        };
        let q = reference.reproject(&pitched, &Vector3::new(0.0, 0.0, 2.5));
        assert!(q.y < -0.4 && (q.norm() - 2.5).abs() < 1e-9, "{q}");
        let forward = CameraPose {
            position: Vector3::new(1.0, 0.0, 0.0),
            ..reference
        };
        let q = reference.reproject(&forward, &p);
        assert!((q - Vector3::new(0.3, 0.2, 1.5)).norm() < 1e-12, "{q}");
        // Up 1 m (NED z −1): the person is 1 m lower in the frame.
        let up = CameraPose {
            position: Vector3::new(0.0, 0.0, -1.0),
            ..reference
        };
        let q = reference.reproject(&up, &p);
        assert!((q - Vector3::new(0.3, -0.8, 2.5)).norm() < 1e-12, "{q}");
    }

    /// A scripted gesture lasts PERFORM_S, then the operator is idle again.
    #[test]
    fn operator_performs_then_idles() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let mut op = Operator::new(&mut rng);
        assert_eq!(op.gesture_at(1.0), Gesture::Idle);
        op.perform(Gesture::Retreat, 2.0);
        assert_eq!(op.gesture_at(2.5), Gesture::Retreat);
        assert_eq!(op.gesture_at(2.0 + PERFORM_S + 0.01), Gesture::Idle);
    }
}
