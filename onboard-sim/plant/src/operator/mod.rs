//! The synthetic operator in front of the Kinect, and what the SDK's body tracker
//! reports of them: [`SkeletonFrame`]s at 30 Hz from a body drawn from real people's
//! figures ([`person`], [`kinect_figures`]), with the tracker's habits ([`tracker`]) and
//! the vehicle's own motion moving the whole skeleton in the frame; motions outside the
//! vocabulary in two separate families ([`other`] for training, [`everyday`] held out);
//! and the noise skeletons clutter makes. docs/GESTURES.md defines the motions.

pub mod everyday;
pub mod gesture;
pub mod kinect_figures;
pub mod near_miss;
pub mod noise;
pub mod other;
pub mod person;
pub mod tempo;
pub mod tracker;

use std::f64::consts::TAU;

use nalgebra::{Rotation3, UnitQuaternion, Vector3};
use rand::Rng;
use rand_distr::StandardNormal;

pub use everyday::Everyday;
pub use gesture::Gesture;
pub use near_miss::NearMiss;
pub use noise::NoiseKind;
pub use other::Wander;
pub use person::Person;
pub use tracker::Tracker;

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use crate::hal::{JOINTS, SKELETON_RATE_HZ, SkeletonFrame, body_to_kinect, kinect_to_body};

/// Frames in one classification window (1 s at 30 Hz, SPEC §9).
pub const WINDOW_FRAMES: usize = hexa_protocol::gesture::WINDOW_FRAMES;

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
    pub(crate) fn apply(&self, t_s: f64, p: &Vector3<f64>) -> Vector3<f64> {
        match self {
            CameraView::Wobble(m) => m.apply(t_s, p),
            CameraView::Vehicle { reference, now } => reference.reproject(now, p),
        }
    }
}

/// What a body does over time: a flight gesture at the person's own period, or a
/// motion outside the vocabulary from one of the two families.
#[derive(Debug, Clone, PartialEq)]
pub enum Motion {
    /// A flight gesture (`Other` stands at rest: use a family instead).
    Gesture(Gesture),
    /// Family A, what training calls "other".
    Wander(Wander),
    /// Family B, held out from training.
    Everyday(Everyday),
    /// Family C, the near misses: held out from training and from the recogniser's
    /// parameters.
    NearMiss(NearMiss),
}

impl Motion {
    /// The motion a class is made of: for `Other`, a fresh wander of `duration_s`.
    pub fn of(rng: &mut impl Rng, g: Gesture, duration_s: f64) -> Motion {
        match g {
            Gesture::Other => Motion::Wander(Wander::random(rng, duration_s)),
            g => Motion::Gesture(g),
        }
    }

    /// The class a window of this motion is labelled with.
    pub fn class(&self) -> Gesture {
        match self {
            Motion::Gesture(g) => *g,
            Motion::Wander(_) | Motion::Everyday(_) | Motion::NearMiss(_) => Gesture::Other,
        }
    }

    /// The pose `t_s` into the motion (a flight gesture: its strokes at the person's
    /// tempo, the first starting at 0).
    pub fn pose(&self, p: &Person, t_s: f64) -> person::Pose {
        match self {
            Motion::Gesture(g) => gesture::pose(p, *g, t_s),
            Motion::Wander(w) => w.pose(p, t_s),
            Motion::Everyday(e) => e.pose(p, t_s),
            Motion::NearMiss(n) => n.pose(p, t_s),
        }
    }
}

/// One window of `person` making `g`: one that shows a stroke of it as the recogniser
/// must name it ([`stroke_window_start`]; idle and other from anywhere), a new camera
/// wobble, a fresh tracker.
pub fn gesture_window(rng: &mut impl Rng, person: &Person, g: Gesture) -> Vec<SkeletonFrame> {
    let motion = Motion::of(rng, g, 4.0);
    let camera = CameraView::Wobble(CameraMotion::random(rng));
    let mut tracker = Tracker::new(rng, person.jitter_scale);
    motion_window(rng, person, &motion, &camera, &mut tracker)
}

/// How far past a stroke's end (its envelope back below [`tempo::STROKE_LEVEL`], the lift
/// below 45°) a window still counts as showing it, s: its last third is rest, the rest
/// of it the stroke coming down.
pub const STROKE_WINDOW_AFTER_S: f64 = 0.4;

/// Where a window of a flight gesture's stroke starts, s into the motion: repetition `k`
/// (drawn here, among the first eight), the window ending between the stroke's peak and
/// [`STROKE_WINDOW_AFTER_S`] after its end — the windows a recogniser sees while it
/// should be calling the stroke, and none of the rest between strokes (which is idle).
pub fn stroke_window_start(rng: &mut impl Rng, person: &Person, g: Gesture) -> f64 {
    let k = rng.random_range(0..8u64);
    let stroke = person.tempo.stroke(g, k);
    let (_, end) = stroke.span_s();
    let from = stroke.peak_s() - 0.1;
    let last = rng.random_range(from..end + STROKE_WINDOW_AFTER_S);
    let window_s = (WINDOW_FRAMES - 1) as f64 / SKELETON_RATE_HZ;
    k as f64 * person.tempo.period_s(g) + last - window_s
}

/// One window of `motion` seen from `camera` through `tracker`: of a flight gesture, a
/// stroke ([`stroke_window_start`]); of anything else, from a random start.
pub fn motion_window(
    rng: &mut impl Rng,
    person: &Person,
    motion: &Motion,
    camera: &CameraView,
    tracker: &mut Tracker,
) -> Vec<SkeletonFrame> {
    let start = match motion {
        Motion::Gesture(g) if g.commands() => stroke_window_start(rng, person, *g),
        _ => rng.random_range(0.0..person.period_s.max(2.0)),
    };
    let t0 = rng.random_range(0.0..10.0);
    (0..WINDOW_FRAMES)
        .map(|k| {
            let dt = k as f64 / SKELETON_RATE_HZ;
            let local = person::joints_local(person, &motion.pose(person, start + dt));
            let body = person::to_sensor(person, &local, t0 + dt);
            tracker.observe(rng, &body, t0 + dt, camera)
        })
        .collect()
}

/// One window of noise skeletons of `kind`.
pub fn noise_window(rng: &mut impl Rng, kind: NoiseKind) -> Vec<SkeletonFrame> {
    let camera = CameraView::Wobble(CameraMotion::random(rng));
    let mut tracker = Tracker::new(rng, 1.0);
    tracker.extra_noise_m = 0.01;
    noise::noise_track(rng, kind, WINDOW_FRAMES)
        .iter()
        .enumerate()
        .map(|(k, body)| tracker.observe(rng, body, k as f64 / SKELETON_RATE_HZ, &camera))
        .collect()
}

/// Windows per flight class per synthetic person (and noise windows with each) ...
pub const WINDOWS_PER_CLASS: usize = 25;
/// ... and of "other" motions, twice as many: the family is wide, and a wrong command
/// costs more than a missed one.
pub const OTHER_WINDOWS: usize = 2 * WINDOWS_PER_CLASS;

/// What a synthetic window shows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WindowLabel {
    /// A person performing this class (`Other`: a motion of family A).
    Gesture(Gesture),
    /// Noise skeletons: the tracker fitting a body to clutter.
    Noise,
}

/// One window of [`WINDOW_FRAMES`] skeleton frames at 30 Hz, who performed it and what
/// it shows.
#[derive(Debug, Clone, PartialEq)]
pub struct SynthWindow {
    /// The synthetic person's name (`s<seed>p<n>`), `clutter` for noise.
    pub person: String,
    pub label: WindowLabel,
    pub frames: Vec<SkeletonFrame>,
}

/// `persons` synthetic people, every class (other from family A) and noise, in a
/// seeded order.
pub fn synth_windows(persons: u32, seed: u64) -> Vec<SynthWindow> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut out = Vec::new();
    for p in 0..persons {
        let person = Person::random(&mut rng);
        let name = format!("s{seed}p{p}");
        for k in 0..OTHER_WINDOWS {
            for g in Gesture::ALL {
                if g != Gesture::Other && k >= WINDOWS_PER_CLASS {
                    continue;
                }
                out.push(SynthWindow {
                    person: name.clone(),
                    label: WindowLabel::Gesture(g),
                    frames: gesture_window(&mut rng, &person, g),
                });
            }
            if k < WINDOWS_PER_CLASS {
                let kind = NoiseKind::ALL[k % NoiseKind::ALL.len()];
                out.push(SynthWindow {
                    person: "clutter".into(),
                    label: WindowLabel::Noise,
                    frames: noise_window(&mut rng, kind),
                });
            }
        }
    }
    out
}

/// A continuous recording of one person: `acts` performed one after the other (each a
/// motion and how long, s), every frame at 30 Hz with its time, one tracker throughout,
/// seen from `camera`. What a user records before flying, and what `gestures stream`
/// reads.
pub fn session(
    rng: &mut impl Rng,
    person: &Person,
    acts: &[(Motion, f64)],
    camera: &CameraView,
    tracker: &mut Tracker,
) -> Vec<(f64, SkeletonFrame)> {
    let mut out = Vec::new();
    let mut start = 0.0;
    let mut k = 0usize;
    for (motion, duration) in acts {
        let end = start + duration;
        loop {
            let t = k as f64 / SKELETON_RATE_HZ;
            if t >= end {
                break;
            }
            let local = person::joints_local(person, &motion.pose(person, t - start));
            let body = person::to_sensor(person, &local, t);
            out.push((t, tracker.observe(rng, &body, t, camera)));
            k += 1;
        }
        start = end;
    }
    out
}

/// How long a scripted other motion (an everyday one) goes on before the operator drops
/// back to idle, s. A flight gesture is one stroke, as long as that stroke is.
pub const OTHER_MOTION_S: f64 = 3.0;

/// The operator in a running simulation: idle unless a script line asks for a
/// gesture (one stroke of it at the person's tempo; `Other`: an everyday motion, family
/// B); with the noise fault on, the tracker sees clutter instead.
#[derive(Debug, Clone)]
pub struct Operator {
    pub person: Person,
    gesture: Gesture,
    motion: Motion,
    /// The gesture's start and the time it ends (idle again), s.
    since_s: f64,
    until_s: f64,
    /// Where in the person's repetitions of the gesture this one is, s: each
    /// performance is the next stroke of theirs, not the same one again.
    offset_s: f64,
    performed: u64,
    /// The tracker reports noise skeletons instead of the person.
    pub noise: bool,
    noise_kind: usize,
    noise_track: Vec<[Vector3<f64>; JOINTS]>,
    tracker: Tracker,
}

impl Operator {
    pub fn new(rng: &mut impl Rng) -> Operator {
        let person = Person::random(rng);
        let tracker = Tracker::new(rng, person.jitter_scale);
        Operator {
            person,
            gesture: Gesture::Idle,
            motion: Motion::Gesture(Gesture::Idle),
            since_s: 0.0,
            until_s: 0.0,
            offset_s: 0.0,
            performed: 0,
            noise: false,
            noise_kind: 0,
            noise_track: Vec::new(),
            tracker,
        }
    }

    /// Start performing `g` at `t_s`: one stroke of a flight gesture, or for
    /// [`OTHER_MOTION_S`] an everyday motion drawn from `rng` (`Other`).
    pub fn perform(&mut self, rng: &mut impl Rng, g: Gesture, t_s: f64) {
        self.gesture = g;
        self.since_s = t_s;
        (self.motion, self.offset_s, self.until_s) = match g {
            Gesture::Other => (
                Motion::Everyday(Everyday::random(rng)),
                0.0,
                t_s + OTHER_MOTION_S,
            ),
            Gesture::Idle => (Motion::Gesture(g), 0.0, t_s),
            g => {
                let k = self.performed;
                self.performed += 1;
                let stroke = self.person.tempo.stroke(g, k);
                let offset = k as f64 * self.person.tempo.period_s(g);
                (Motion::Gesture(g), offset, t_s + stroke.duration_s())
            }
        };
    }

    /// When the gesture under way ends (the operator idle again), s.
    pub fn until_s(&self) -> f64 {
        self.until_s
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
                return self.tracker.observe(rng, &body, t_s, camera);
            }
        }
        let pose = if t_s < self.until_s {
            self.motion
                .pose(&self.person, t_s - self.since_s + self.offset_s)
        } else {
            gesture::pose(&self.person, Gesture::Idle, t_s)
        };
        let body = person::to_sensor(
            &self.person,
            &person::joints_local(&self.person, &pose),
            t_s,
        );
        self.tracker.observe(rng, &body, t_s, camera)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hal::joint;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// True joint positions of `person` `t_s` into making `g`, at time 0 of their slow
    /// turn.
    fn body_at(person: &Person, g: Gesture, t_s: f64) -> [Vector3<f64>; JOINTS] {
        person::to_sensor(
            person,
            &person::joints_local(person, &gesture::pose(person, g, t_s)),
            0.0,
        )
    }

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
            // Facing the sensor: the right shoulder is on the sensor's left.
            assert!(b[joint::SHOULDER_RIGHT].x > b[joint::SHOULDER_LEFT].x);
            assert!(b[joint::SPINE].z > 1.2 && b[joint::SPINE].z < 4.4);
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
        let at = |g, t| body_at(&p, g, t);
        let peak = |g| p.tempo.stroke(g, 0).peak_s();
        // At a stroke's peak: the extreme of the motion (a push at the real push's
        // elevation, 58–90°, so the hands come 0.3 m or more forward); before it starts and
        // between strokes, rest.
        let up = at(Gesture::TakeoffLanding, peak(Gesture::TakeoffLanding));
        assert!(up[joint::HAND_LEFT].y > up[joint::HEAD].y);
        assert!(up[joint::HAND_RIGHT].y > up[joint::HEAD].y);
        let down = at(Gesture::TakeoffLanding, 0.0);
        assert!(down[joint::HAND_RIGHT].y < down[joint::HIP_CENTER].y + 0.1);
        let between = at(
            Gesture::TakeoffLanding,
            p.tempo.period_s(Gesture::TakeoffLanding) - 0.2,
        );
        assert!(between[joint::HAND_RIGHT].y < between[joint::HIP_CENTER].y + 0.1);
        let stroke = p.tempo.stroke(Gesture::Retreat, 0);
        let push = at(Gesture::Retreat, stroke.peak_s());
        let chest = push[joint::SHOULDER_CENTER].z;
        assert!(push[joint::HAND_RIGHT].z < chest - 0.3);
        assert!(push[joint::HAND_LEFT].z < chest - 0.3);
        // The beckon: the hand reaches out towards the sensor and the forearm curls back
        // (the elbow's angle swings by over 40°) while the stroke is up.
        let stroke = p.tempo.stroke(Gesture::Proceed, 0);
        let rest_z = at(Gesture::Idle, 0.0)[joint::HAND_RIGHT].z;
        let (mut nearest, mut bend) = (f64::INFINITY, (f64::INFINITY, f64::NEG_INFINITY));
        for k in 0..200 {
            let t = stroke.duration_s() * k as f64 / 200.0;
            let b = at(Gesture::Proceed, t);
            nearest = nearest.min(b[joint::HAND_RIGHT].z);
            if stroke.envelope(t) > 0.9 {
                let upper = b[joint::ELBOW_RIGHT] - b[joint::SHOULDER_RIGHT];
                let fore = b[joint::WRIST_RIGHT] - b[joint::ELBOW_RIGHT];
                let angle = upper.angle(&fore);
                bend = (bend.0.min(angle), bend.1.max(angle));
            }
        }
        assert!(nearest < rest_z - 0.15, "{nearest} {rest_z}");
        assert!(bend.1 - bend.0 > 40f64.to_radians(), "{bend:?}");
        let curl = at(Gesture::Proceed, stroke.peak_s());
        let idle = at(Gesture::Idle, 0.3);
        assert!(idle[joint::HAND_RIGHT].y < idle[joint::HIP_CENTER].y + 0.1);
        // Proceed is one-handed: the other hand stays down.
        assert!(curl[joint::HAND_LEFT].y < curl[joint::HIP_CENTER].y + 0.1);
    }

    /// Same seed, same frames; the SDK infers joints (none reads zero) unless a
    /// lost-joint rate is asked for, and then about that many do.
    #[test]
    fn windows_are_seeded_and_joints_are_inferred() {
        let make = |seed| {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let p = Person::random(&mut rng);
            gesture_window(&mut rng, &p, Gesture::Proceed)
        };
        assert_eq!(make(7), make(7));
        assert_ne!(make(7), make(8));
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let p = Person::random(&mut rng);
        let lost_rate = |tracker: &mut Tracker, rng: &mut ChaCha8Rng| {
            let camera = CameraView::Wobble(CameraMotion::still());
            let frames: Vec<_> = (0..100)
                .flat_map(|_| {
                    motion_window(rng, &p, &Motion::Gesture(Gesture::Idle), &camera, tracker)
                })
                .collect();
            let lost = frames
                .iter()
                .flat_map(|f| (0..JOINTS).map(move |j| !f.tracked(j)))
                .filter(|&l| l)
                .count();
            lost as f64 / (frames.len() * JOINTS) as f64
        };
        let mut t = Tracker::new(&mut rng, 1.0);
        assert_eq!(lost_rate(&mut t, &mut rng), 0.0);
        t.drop_probability = 0.02;
        let rate = lost_rate(&mut t, &mut rng);
        assert!((0.015..0.025).contains(&rate), "{rate}");
    }

    /// Other motions of both families move the arms; none is a flight gesture's label.
    #[test]
    fn other_motions_move_and_are_labelled_other() {
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let p = Person::random(&mut rng);
        let hand_travel = |m: &Motion| {
            let at =
                |t: f64| person::joints_local(&p, &m.pose(&p, t))[crate::hal::joint::HAND_RIGHT];
            (0..60)
                .map(|k| (at((k + 1) as f64 / 30.0) - at(k as f64 / 30.0)).norm())
                .sum::<f64>()
        };
        let mut moving = 0;
        for e in Everyday::ALL {
            let m = Motion::Everyday(e);
            assert_eq!(m.class(), Gesture::Other);
            moving += usize::from(hand_travel(&m) > 0.05);
        }
        // Ducking, bowing and kicking move the body, not the hand relative to it much.
        assert!(moving >= Everyday::ALL.len() - 4, "{moving}");
        let w = Motion::of(&mut rng, Gesture::Other, 4.0);
        assert!(matches!(w, Motion::Wander(_)));
        assert!(hand_travel(&w) > 0.1);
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

    /// A scripted flight gesture is one stroke of the person's, then the operator is idle
    /// again; the next performance is their next stroke, not the same one.
    #[test]
    fn operator_performs_one_stroke_then_idles() {
        let mut rng = ChaCha8Rng::seed_from_u64(4);
        let mut op = Operator::new(&mut rng);
        assert_eq!(op.gesture_at(1.0), Gesture::Idle);
        op.perform(&mut rng, Gesture::Retreat, 2.0);
        let first = op.until_s() - 2.0;
        let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
        assert!(close(
            first,
            op.person.tempo.stroke(Gesture::Retreat, 0).duration_s()
        ));
        assert!((1.0..6.0).contains(&first), "{first}");
        assert_eq!(op.gesture_at(2.5), Gesture::Retreat);
        assert_eq!(op.gesture_at(op.until_s() + 0.01), Gesture::Idle);
        op.perform(&mut rng, Gesture::Retreat, 20.0);
        let second = op.until_s() - 20.0;
        assert!(close(
            second,
            op.person.tempo.stroke(Gesture::Retreat, 1).duration_s()
        ));
        assert!(!close(first, second));
        op.perform(&mut rng, Gesture::Other, 30.0);
        assert_eq!(op.until_s(), 30.0 + OTHER_MOTION_S);
    }
}
