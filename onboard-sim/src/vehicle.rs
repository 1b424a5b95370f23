//! The vehicle: plant, onboard computer and flight controller joined at 1 kHz off one
//! clock.
//!
//! Each tick: the plant advances 1 ms with the last PWM, the sensors deliver whatever
//! readings are due, the onboard computer turns frames and skeletons into samples, the
//! flight controller consumes the samples and runs its due loops, and its PWM goes to
//! the motors for the next tick. The flight controller is the firmware in this process
//! ([`Vehicle::new`]) or any other [`FlightController`] ([`Vehicle::with_fc`]: the
//! `hexa-fc` image in QEMU).

use nalgebra::Vector3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use hexa_plant::camera::{SceneFault, SceneFaults};
use hexa_plant::hal::{PWM_OFF, Pwm, Reading, Sample, SkeletonFrame};
use hexa_plant::operator::{CameraPose, CameraView, Gesture, Operator};
use hexa_plant::sensors::SensorSuite;
use hexa_plant::{G, Plant};

use crate::clock::{Micros, SimClock};
use crate::faults::Fault;
use crate::fc::{FcReport, FlightController};
use crate::firmware::{ControlMode, Firmware, HoldSetpoint};
use crate::onboard::OnboardComputer;
use crate::params::{ParamErrors, VehicleConfig};

/// Link faults between the vehicle's UART and the station.
#[derive(Debug, Clone)]
struct Radio {
    drop_until: Micros,
    byte_error: f64,
    /// Separate from the sensors' RNG, so that injecting link faults does not change
    /// the sensor noise of a seeded run.
    rng: ChaCha8Rng,
    corrupted: u64,
}

impl Radio {
    /// Pass `bytes[from..]` through the radio at `now`: dropped while the link is down,
    /// corrupted byte by byte with the configured probability. In place, so the 1 kHz
    /// step allocates nothing.
    fn carry(&mut self, now: Micros, bytes: &mut Vec<u8>, from: usize) {
        if now < self.drop_until {
            bytes.truncate(from);
            return;
        }
        if self.byte_error > 0.0 {
            for b in bytes.iter_mut().skip(from) {
                if self.rng.random::<f64>() < self.byte_error {
                    *b ^= self.rng.random_range(1..=255u8);
                    self.corrupted += 1;
                }
            }
        }
    }
}

/// Plant step, µs (1 kHz).
pub const PLANT_STEP_US: u64 = 1000;

#[derive(Debug, Clone)]
pub struct Vehicle<F: FlightController = Firmware> {
    clock: SimClock,
    plant: Plant,
    sensors: SensorSuite,
    onboard: OnboardComputer,
    fc: F,
    /// The flight controller's report after the last step.
    report: FcReport,
    pwm: Pwm,
    readings: Vec<Reading>,
    samples: Vec<Sample>,
    radio: Radio,
    /// Bytes the UART put on the wire, after the radio, not yet taken.
    tx: Vec<u8>,
    /// The camera scene's faults injected so far (the rendered camera draws them).
    scene_faults: SceneFaults,
    /// The operator in front of the Kinect, when gestures are on.
    operator: Option<Box<OperatorFeed>>,
    /// The skeleton-noise fault: the tracker reports clutter until then (kept here so
    /// that a fault given before gestures are on still holds).
    skeleton_noise_until: Micros,
    seed: u64,
}

/// The body tracker's 30 Hz feed of the operator, with its own RNG so that turning
/// gestures on leaves the other sensors' noise as it was.
#[derive(Debug, Clone)]
struct OperatorFeed {
    operator: Operator,
    rng: ChaCha8Rng,
    /// The camera's pose the operator's positions are given from: the vehicle's when
    /// gestures went on, levelled (its heading kept). The vehicle's motion since then
    /// moves the skeleton in the frame.
    reference: CameraPose,
    next_frame: u64,
    /// The newest frame the tracker reported, and when.
    last: Option<(Micros, SkeletonFrame)>,
}

impl OperatorFeed {
    fn frame_time(k: u64) -> Micros {
        Micros(k * 1_000_000 / 30)
    }
}

/// Ground truth of the plant, for logs and tests (the firmware never sees it).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Truth {
    pub time: Micros,
    pub position: Vector3<f64>,
    pub velocity: Vector3<f64>,
    /// Roll, pitch, yaw, degrees.
    pub attitude_deg: [f64; 3],
    pub target: Vector3<f64>,
    pub pack_volts: f64,
}

impl Vehicle<Firmware> {
    /// A vehicle at rest on the floor at the origin, motors off, flown by the firmware
    /// in this process.
    pub fn new(config: &VehicleConfig) -> Result<Vehicle, ParamErrors> {
        Vehicle::with_fc(config, Firmware::new(&config.firmware, config.link))
    }

    pub fn firmware(&self) -> &Firmware {
        &self.fc
    }

    pub fn firmware_mut(&mut self) -> &mut Firmware {
        &mut self.fc
    }

    /// "Hold `height_m` above the floor, `distance_m` behind the target": the library
    /// shortcut for what Tracking does (the state machine sits above this).
    pub fn hold_behind_target(&mut self, distance_m: f64, height_m: f64) {
        self.fc.set_override(Some(ControlMode::Hold(HoldSetpoint {
            north_m: -distance_m,
            east_m: 0.0,
            height_m,
            ..HoldSetpoint::default()
        })));
    }
}

impl<F: FlightController> Vehicle<F> {
    /// A vehicle at rest on the floor at the origin, motors off, flown by `fc`.
    pub fn with_fc(config: &VehicleConfig, fc: F) -> Result<Vehicle<F>, ParamErrors> {
        config.validate()?;
        let plant = Plant::new(&config.plant);
        let hover = config.plant.mass_kg * G;
        // Validated above; a scene the renderer still refuses is the same error.
        let sensors = SensorSuite::new(&config.sensors, config.seed, hover)?;
        Ok(Vehicle {
            clock: SimClock::new(),
            sensors,
            onboard: OnboardComputer::new(),
            report: fc.report(),
            fc,
            plant,
            pwm: PWM_OFF,
            readings: Vec::with_capacity(16),
            samples: Vec::with_capacity(16),
            radio: Radio {
                drop_until: Micros::ZERO,
                byte_error: 0.0,
                rng: ChaCha8Rng::seed_from_u64(config.seed ^ 0x005E_ED0F_11CC),
                corrupted: 0,
            },
            tx: Vec::new(),
            operator: None,
            skeleton_noise_until: Micros::ZERO,
            seed: config.seed,
            scene_faults: SceneFaults::default(),
        })
    }

    /// Put an operator (drawn from the seed) in front of the Kinect and give the
    /// onboard computer `model`. The tracker feeds it at 30 Hz from now on.
    pub fn enable_gestures(&mut self, model: hexa_onboard::gestures::GestureModel) {
        let mut rng = ChaCha8Rng::seed_from_u64(self.seed ^ 0x6E57_0BE5);
        let operator = Operator::new(&mut rng);
        let (_, _, yaw) = self.plant.body.attitude.euler_angles();
        let reference = CameraPose {
            position: self.plant.body.position,
            attitude: nalgebra::UnitQuaternion::from_euler_angles(0.0, 0.0, yaw),
        };
        let now = self.clock.now().0;
        self.operator = Some(Box::new(OperatorFeed {
            operator,
            rng,
            reference,
            next_frame: now * 30 / 1_000_000 + 1,
            last: None,
        }));
        self.onboard.set_gesture_model(Some(model));
    }

    /// The operator starts `g` now (gestures must be on: see
    /// [`Vehicle::enable_gestures`]); false if they are not.
    pub fn perform_gesture(&mut self, g: Gesture) -> bool {
        let now = self.clock.now().as_secs_f64();
        match self.operator.as_mut() {
            Some(f) => {
                f.operator.perform(&mut f.rng, g, now);
                true
            }
            None => false,
        }
    }

    /// The operator, when gestures are on.
    pub fn operator(&self) -> Option<&Operator> {
        self.operator.as_deref().map(|f| &f.operator)
    }

    /// The newest skeleton frame the tracker reported (what the firmware got), and when.
    pub fn last_skeleton(&self) -> Option<(Micros, &SkeletonFrame)> {
        self.operator
            .as_deref()
            .and_then(|f| f.last.as_ref().map(|(t, fr)| (*t, fr)))
    }

    /// The skeleton-noise fault holds now.
    pub fn skeleton_noise(&self) -> bool {
        self.clock.now() < self.skeleton_noise_until
    }

    /// The skeleton frame due now, if one is.
    fn skeleton_reading(&mut self, now: Micros) -> Option<Reading> {
        let pose = CameraPose {
            position: self.plant.body.position,
            attitude: self.plant.body.attitude,
        };
        let noise = now < self.skeleton_noise_until;
        let f = self.operator.as_mut()?;
        if now < OperatorFeed::frame_time(f.next_frame) {
            return None;
        }
        f.next_frame += 1;
        f.operator.noise = noise;
        let camera = CameraView::Vehicle {
            reference: f.reference,
            now: pose,
        };
        let frame = f.operator.frame(&mut f.rng, now.as_secs_f64(), &camera);
        f.last = Some((now, frame));
        Some(Reading::Skeleton { t: now, frame })
    }

    pub fn now(&self) -> Micros {
        self.clock.now()
    }

    /// Advance one plant step (1 ms).
    pub fn step(&mut self) {
        self.clock.advance(PLANT_STEP_US);
        let now = self.clock.now();
        self.plant.step(PLANT_STEP_US as f64 * 1e-6, &self.pwm);
        self.sensors.sample(now, &self.plant, &mut self.readings);
        if let Some(r) = self.skeleton_reading(now) {
            self.readings.push(r);
        }
        // The onboard computer's results reach the flight controller in the order
        // the readings came, as over their serial link. Read in place, then cleared:
        // a reading is as large as a skeleton frame, and most are a small `Sample`.
        for r in &self.readings {
            let sample = match r {
                Reading::Fc(s) => Some(*s),
                Reading::Frame { t, exposed, frame } => {
                    Some(self.onboard.on_frame(*t, *exposed, frame))
                }
                Reading::Skeleton { t, frame } => {
                    self.onboard.on_skeleton(*t, frame, &self.report.attitude)
                }
            };
            self.samples.extend(sample);
        }
        self.readings.clear();
        let start = self.tx.len();
        self.pwm = self.fc.step(
            now,
            PLANT_STEP_US as f64 * 1e-6,
            &self.samples,
            &mut self.tx,
        );
        self.samples.clear();
        self.report = self.fc.report();
        self.radio.carry(now, &mut self.tx, start);
    }

    /// Bytes from the station arrive at the vehicle's UART now.
    pub fn receive(&mut self, bytes: &[u8]) {
        let mut b = bytes.to_vec();
        self.radio.carry(self.clock.now(), &mut b, 0);
        if !b.is_empty() {
            self.fc.receive(&b, self.clock.now());
        }
    }

    /// Move the bytes the vehicle has sent since the last call into `out`.
    pub fn take_transmitted(&mut self, out: &mut Vec<u8>) {
        out.append(&mut self.tx);
    }

    /// Bytes corrupted by the `byte-error` fault so far, both directions.
    pub fn corrupted_bytes(&self) -> u64 {
        self.radio.corrupted
    }

    /// Telemetry frames the UART dropped because its queue overflowed.
    pub fn dropped_frames(&self) -> u64 {
        self.fc.dropped_frames()
    }

    /// Inject a fault now.
    pub fn apply_fault(&mut self, fault: Fault) {
        let now = self.clock.now();
        match fault {
            Fault::LinkDrop(s) => self.radio.drop_until = now.saturating_add_secs(s),
            Fault::ByteError(p) => self.radio.byte_error = p,
            Fault::GyroBias(b) => self.sensors.faults.gyro_bias_dps = b,
            Fault::AccelNoise(k) => self.sensors.faults.accel_noise_scale = k,
            Fault::MotorLoss(n) => {
                if let Some(m) = self
                    .plant
                    .faults
                    .motor_lost
                    .get_mut(usize::from(n).saturating_sub(1))
                {
                    *m = true;
                }
            }
            Fault::Battery(v) => self.plant.faults.battery_volts = Some(v),
            Fault::VisionDrop(s) => {
                self.sensors.faults.vision_blind_until = now.saturating_add_secs(s)
            }
            Fault::SkeletonNoise(s) => self.skeleton_noise_until = now.saturating_add_secs(s),
            // The scene faults, in the plant's terms.
            Fault::Lighting(g) => self.change_scene(SceneFault::Lighting(g)),
            Fault::Distractor(on) => self.change_scene(SceneFault::Distractor(on)),
            Fault::CameraNoise(k) => self.change_scene(SceneFault::CameraNoise(k)),
            Fault::TargetOccluded(s) => self.change_scene(SceneFault::TargetOccluded(s)),
        }
    }

    /// A scene fault now: in the scene the vehicle reports, and in the one the camera
    /// draws if it draws.
    fn change_scene(&mut self, fault: SceneFault) {
        let now = self.clock.now();
        let now_s = now.as_secs_f64();
        self.scene_faults.apply(fault, now_s);
        match self.sensors.scene_faults_mut() {
            Some(drawn) => drawn.apply(fault, now_s),
            // The detection model has no pixels: an occluded target is simply not seen;
            // light, noise and distractor cannot reach it.
            None => {
                if let SceneFault::TargetOccluded(s) = fault {
                    self.sensors.faults.vision_blind_until = now.saturating_add_secs(s);
                } else {
                    log::debug!("{fault:?} has no effect with the model camera");
                }
            }
        }
    }

    /// Advance `seconds` of simulated time.
    pub fn run_for(&mut self, seconds: f64) {
        let end = self.clock.now().saturating_add_secs(seconds);
        while self.clock.now() < end {
            self.step();
        }
    }

    /// Run until `pred` holds or `timeout_s` passes; true if it held.
    pub fn run_until(&mut self, timeout_s: f64, mut pred: impl FnMut(&Vehicle<F>) -> bool) -> bool {
        let end = self.clock.now().saturating_add_secs(timeout_s);
        while self.clock.now() < end {
            self.step();
            if pred(self) {
                return true;
            }
        }
        false
    }

    /// The flight controller.
    pub fn fc(&self) -> &F {
        &self.fc
    }

    pub fn fc_mut(&mut self) -> &mut F {
        &mut self.fc
    }

    /// The flight controller's report after the last step.
    pub fn report(&self) -> &FcReport {
        &self.report
    }

    /// The onboard computer: vision and gestures.
    pub fn onboard(&self) -> &OnboardComputer {
        &self.onboard
    }

    pub fn plant(&self) -> &Plant {
        &self.plant
    }

    pub fn plant_mut(&mut self) -> &mut Plant {
        &mut self.plant
    }

    pub fn sensors(&self) -> &SensorSuite {
        &self.sensors
    }

    pub fn sensors_mut(&mut self) -> &mut SensorSuite {
        &mut self.sensors
    }

    /// The camera scene's faults injected so far.
    pub fn scene_faults(&self) -> &SceneFaults {
        &self.scene_faults
    }

    pub fn pwm(&self) -> Pwm {
        self.pwm
    }

    /// Move the target: position and velocity, NED, m and m/s.
    pub fn set_target(&mut self, position: Vector3<f64>, velocity: Vector3<f64>) {
        self.plant.target.position = position;
        self.plant.target.velocity = velocity;
    }

    pub fn truth(&self) -> Truth {
        let (r, p, y) = self.plant.body.euler();
        Truth {
            time: self.clock.now(),
            position: self.plant.body.position,
            velocity: self.plant.body.velocity,
            attitude_deg: [r.to_degrees(), p.to_degrees(), y.to_degrees()],
            target: self.plant.target.position,
            pack_volts: self.plant.pack_volts(),
        }
    }
}
