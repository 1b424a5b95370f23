//! The vehicle's sensors: turn plant state into the samples the firmware reads.
//!
//! Every noise source draws from one seeded ChaCha RNG in a fixed order, so a seed
//! fixes every sample bit for bit.

use std::collections::VecDeque;
use std::sync::Arc;

use nalgebra::{UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use super::camera::{CameraPose, CameraRenderer, RenderTruth, SceneFaults, SceneParamError};
use super::{G, Plant};
use crate::hal::{
    Detection, FOV_H_DEG, FOV_V_DEG, IMAGE_HEIGHT, IMAGE_WIDTH, IMU_RANGE, MAG_UT_PER_COUNT,
    Reading, RgbdFrame, Sample,
};
use crate::params::{CameraMode, SensorParams};
use hexa_firmware::clock::{Micros, Rate};

/// Sensor faults (the CLI's `--fault`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct SensorFaults {
    /// Extra gyro bias on every axis of both boards, °/s.
    pub gyro_bias_dps: f64,
    /// Accelerometer noise multiplier (1 = nominal).
    pub accel_noise_scale: f64,
    /// No camera detections until this time.
    pub vision_blind_until: Micros,
}

#[derive(Debug, Clone)]
pub struct SensorSuite {
    p: SensorParams,
    rng: ChaCha8Rng,
    gyro_rate: [Rate; 2],
    accel_rate: [Rate; 2],
    mag_rate: Rate,
    ultrasonic_rate: Rate,
    camera_rate: Rate,
    battery_rate: Rate,
    gyro_bias: [[f64; 3]; 2],
    /// Per-sample standard deviations derived from the noise densities.
    gyro_sigma: f64,
    accel_sigma: f64,
    /// Frames taken but not yet delivered (latency).
    camera_queue: VecDeque<Reading>,
    /// `None`: the detection model (`--camera model`).
    kinect: Option<Box<RenderedKinect>>,
    pub faults: SensorFaults,
    hover_thrust_n: f64,
}

/// Frames in flight at once: one in the latency queue per 33 ms of latency, the one the
/// onboard computer holds, one being drawn. More are allocated if a user holds on to
/// frames (the station's Camera panel), but not kept.
const FRAME_POOL: usize = 6;
/// Truths kept for tests that compare the pipeline's result with what was drawn.
const TRUTHS_KEPT: usize = 8;

/// The rendered Kinect: the renderer and the frames it draws into, reused once nobody
/// holds them (a frame is 1.2 MB; 30 allocations a second would be the simulator's
/// largest cost after the drawing itself).
#[derive(Debug, Clone)]
struct RenderedKinect {
    renderer: CameraRenderer,
    pool: Vec<Arc<RgbdFrame>>,
    truths: VecDeque<(Micros, RenderTruth)>,
}

impl RenderedKinect {
    /// A frame nobody else holds, to draw into.
    fn free_frame(&mut self) -> Arc<RgbdFrame> {
        if let Some(i) = self.pool.iter().position(|f| Arc::strong_count(f) == 1) {
            let mut f = self.pool.swap_remove(i);
            if Arc::get_mut(&mut f).is_some() {
                return f;
            }
        }
        Arc::new(RgbdFrame::kinect())
    }

    /// Expose one frame at `now` from the body's true pose; a covered lens (the
    /// `vision-drop` fault) gives a black frame without depth.
    fn expose(&mut self, now: Micros, plant: &Plant, covered: bool) -> Arc<RgbdFrame> {
        let mut arc = self.free_frame();
        if let Some(frame) = Arc::get_mut(&mut arc) {
            if covered {
                frame.rgb.fill(0);
                frame.depth_mm.fill(0);
            } else {
                let pose = CameraPose::of_body(&plant.body);
                let truth =
                    self.renderer
                        .render(&pose, plant.target.position, now.as_secs_f64(), frame);
                if self.truths.len() == TRUTHS_KEPT {
                    self.truths.pop_front();
                }
                self.truths.push_back((now, truth));
            }
        }
        if self.pool.len() < FRAME_POOL {
            self.pool.push(arc.clone());
        }
        arc
    }
}

impl SensorSuite {
    /// The sensors of a vehicle seeded with `seed`; an invalid camera scene is refused.
    pub fn new(
        p: &SensorParams,
        seed: u64,
        hover_thrust_n: f64,
    ) -> Result<SensorSuite, SceneParamError> {
        let kinect = match p.camera {
            CameraMode::Model => None,
            CameraMode::Rendered => Some(Box::new(RenderedKinect {
                renderer: CameraRenderer::new(&p.camera_scene, seed)?,
                pool: Vec::with_capacity(FRAME_POOL),
                truths: VecDeque::with_capacity(TRUTHS_KEPT),
            })),
        };
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut gyro_bias = [[0.0; 3]; 2];
        for b in gyro_bias.iter_mut().flatten() {
            *b = if p.gyro_bias_max_dps > 0.0 {
                rng.random_range(-p.gyro_bias_max_dps..=p.gyro_bias_max_dps)
            } else {
                0.0
            };
        }
        // The boards are read out of phase, as two separate I2C buses would be.
        let half = |hz: f64| Micros((0.5e6 / hz) as u64);
        Ok(SensorSuite {
            gyro_rate: [
                Rate::new(p.gyro_hz),
                Rate::with_offset(p.gyro_hz, half(p.gyro_hz)),
            ],
            accel_rate: [
                Rate::new(p.accel_hz),
                Rate::with_offset(p.accel_hz, half(p.accel_hz)),
            ],
            mag_rate: Rate::new(p.mag_hz),
            ultrasonic_rate: Rate::new(p.ultrasonic_hz),
            camera_rate: Rate::new(p.camera_hz),
            battery_rate: Rate::new(p.battery_hz),
            gyro_sigma: p.gyro_noise_dps_rthz * (p.gyro_hz / 2.0).sqrt(),
            accel_sigma: p.accel_noise_g_rthz * (p.accel_hz / 2.0).sqrt(),
            gyro_bias,
            camera_queue: VecDeque::new(),
            kinect,
            faults: SensorFaults {
                accel_noise_scale: 1.0,
                ..SensorFaults::default()
            },
            hover_thrust_n,
            rng,
            p: p.clone(),
        })
    }

    /// Which camera these sensors simulate.
    pub fn camera_mode(&self) -> CameraMode {
        if self.kinect.is_some() {
            CameraMode::Rendered
        } else {
            CameraMode::Model
        }
    }

    /// The rendered camera's scene faults (`None` with the detection model).
    pub fn scene_faults_mut(&mut self) -> Option<&mut SceneFaults> {
        self.kinect.as_mut().map(|k| &mut k.renderer.faults)
    }

    /// What the rendered camera drew in the frame exposed at `exposed`, if it is one of
    /// the last few (tests compare the pipeline's result with it; never the firmware).
    pub fn render_truth(&self, exposed: Micros) -> Option<RenderTruth> {
        let k = self.kinect.as_ref()?;
        k.truths
            .iter()
            .find(|(t, _)| *t == exposed)
            .map(|(_, r)| *r)
    }

    /// The biases drawn for this seed, °/s, per board.
    pub fn gyro_bias_dps(&self) -> [[f64; 3]; 2] {
        self.gyro_bias
    }

    fn normal(&mut self, sigma: f64) -> f64 {
        if sigma == 0.0 {
            return 0.0;
        }
        let z: f64 = StandardNormal.sample(&mut self.rng);
        z * sigma
    }

    fn normal3(&mut self, sigma: f64) -> Vector3<f64> {
        Vector3::new(self.normal(sigma), self.normal(sigma), self.normal(sigma))
    }

    /// Append every sample due at `now` to `out`.
    pub fn sample(&mut self, now: Micros, plant: &Plant, out: &mut Vec<Reading>) {
        let body = &plant.body;
        let r_t = body.attitude.inverse();
        for board in 0..2u8 {
            if self.gyro_rate[board as usize].due(now) {
                let bias = Vector3::from(self.gyro_bias[board as usize])
                    .add_scalar(self.faults.gyro_bias_dps);
                let w = body.omega.map(f64::to_degrees) + bias + self.normal3(self.gyro_sigma);
                let dps = w.map(|v| v.clamp(-IMU_RANGE.gyro_dps, IMU_RANGE.gyro_dps));
                out.push(Reading::Fc(Sample::Gyro {
                    t: now,
                    board,
                    dps: dps.into(),
                }));
            }
            if self.accel_rate[board as usize].due(now) {
                let (f, load) = self.specific_force_and_load(plant, &r_t);
                let vib = self.p.vibration_g_rms * load;
                let sigma = self.accel_sigma * self.faults.accel_noise_scale;
                let noisy = f + self.normal3(sigma) + self.normal3(vib);
                let g = noisy.map(|v| v.clamp(-IMU_RANGE.accel_g, IMU_RANGE.accel_g));
                out.push(Reading::Fc(Sample::Accel {
                    t: now,
                    board,
                    g: g.into(),
                }));
            }
        }
        if self.mag_rate.due(now) {
            let b_body = r_t * Vector3::from(plant.params().earth_field_ut);
            let ut = b_body + self.normal3(self.p.mag_noise_ut);
            let counts = ut / MAG_UT_PER_COUNT + Vector3::from(self.p.mag_hard_iron_counts);
            out.push(Reading::Fc(Sample::Mag {
                t: now,
                counts: counts.into(),
            }));
        }
        if self.ultrasonic_rate.due(now) {
            // Range along the body's down axis to the floor plane.
            let down = body.attitude * Vector3::z();
            let height = -body.position.z + self.p.ultrasonic_mount_m;
            let range = if down.z > 0.1 {
                height / down.z
            } else {
                f64::INFINITY
            };
            let noisy = range + self.normal(self.p.ultrasonic_noise_m);
            let range_m = (noisy >= self.p.ultrasonic_min_m && noisy <= self.p.ultrasonic_max_m)
                .then_some(noisy);
            out.push(Reading::Fc(Sample::Ultrasonic { t: now, range_m }));
        }
        if self.camera_rate.due(now) {
            let t = now.saturating_add_secs(self.p.camera_latency_s);
            let covered = now < self.faults.vision_blind_until;
            if self.kinect.is_some() {
                // The model's three draws are made here too, so that the other sensors'
                // noise is the same sequence whichever camera is chosen.
                let _ = (self.normal(1.0), self.normal(1.0), self.normal(1.0));
            }
            let sample = match self.kinect.as_mut() {
                Some(kinect) => Reading::Frame {
                    t,
                    exposed: now,
                    frame: kinect.expose(now, plant, covered),
                },
                None => {
                    let detection = self.detect(now, plant);
                    let area_px = detection.map_or(0, |d| model_blob_area_px(d.depth_m));
                    Reading::Fc(Sample::Camera {
                        t,
                        exposed: now,
                        detection,
                        area_px,
                    })
                }
            };
            self.camera_queue.push_back(sample);
        }
        while let Some(s) = self.camera_queue.front() {
            if s.time() > now {
                break;
            }
            if let Some(s) = self.camera_queue.pop_front() {
                out.push(s);
            }
        }
        if self.battery_rate.due(now) {
            let mut cells = plant.cell_volts();
            for c in cells.iter_mut() {
                *c += self.normal(self.p.battery_noise_v);
            }
            out.push(Reading::Fc(Sample::Battery { t: now, cells }));
        }
    }

    /// What the accelerometers feel (g, body frame) and the motor load (fraction of
    /// hover thrust, at most 2). Out of line on purpose: inlined, the compiler hoisted
    /// the rotation and the two divisions above the `due` checks, so every tick paid for
    /// them (15 % of `sample`) although the accelerometers read at 130 Hz.
    #[inline(never)]
    fn specific_force_and_load(
        &self,
        plant: &Plant,
        r_t: &UnitQuaternion<f64>,
    ) -> (Vector3<f64>, f64) {
        let f = r_t * (plant.accel_earth() - Vector3::new(0.0, 0.0, G)) / G;
        let load = (plant.motors.total_thrust_n() / self.hover_thrust_n).min(2.0);
        (f, load)
    }

    /// A pinhole camera fixed to the body (optical axis = body x, image right = body y,
    /// image down = body z).
    fn detect(&mut self, now: Micros, plant: &Plant) -> Option<Detection> {
        // Draw the noise first so the RNG sequence does not depend on visibility.
        let (nx, ny, nd) = (self.normal(1.0), self.normal(1.0), self.normal(1.0));
        if now < self.faults.vision_blind_until {
            return None;
        }
        let rel = plant.body.attitude.inverse() * (plant.target.position - plant.body.position);
        let dist = rel.norm();
        if rel.x <= 0.05 || dist > self.p.camera_max_depth_m {
            return None;
        }
        let fx = (IMAGE_WIDTH / 2.0) / (FOV_H_DEG / 2.0).to_radians().tan();
        let fy = (IMAGE_HEIGHT / 2.0) / (FOV_V_DEG / 2.0).to_radians().tan();
        let px = IMAGE_WIDTH / 2.0 + fx * rel.y / rel.x + nx * self.p.camera_pixel_noise_px;
        let py = IMAGE_HEIGHT / 2.0 + fy * rel.z / rel.x + ny * self.p.camera_pixel_noise_px;
        if !(0.0..=IMAGE_WIDTH).contains(&px) || !(0.0..=IMAGE_HEIGHT).contains(&py) {
            return None;
        }
        let depth_m = dist * (1.0 + nd * self.p.camera_depth_noise_frac);
        Some(Detection { px, py, depth_m })
    }
}

/// Radius of the target sphere, m (SPEC §8: 0.20 m across).
const TARGET_RADIUS_M: f64 = 0.10;

/// What the detection model reports as the blob's area: the sphere's image, a disc of
/// radius f·r/d on the pinhole grid, so the station sees the area shrink as the target
/// moves away. The rendered camera measures it instead.
fn model_blob_area_px(depth_m: f64) -> u32 {
    let fx = (IMAGE_WIDTH / 2.0) / (FOV_H_DEG / 2.0).to_radians().tan();
    let fy = (IMAGE_HEIGHT / 2.0) / (FOV_V_DEG / 2.0).to_radians().tan();
    let d = depth_m.max(TARGET_RADIUS_M);
    let area = std::f64::consts::PI * (fx * TARGET_RADIUS_M / d) * (fy * TARGET_RADIUS_M / d);
    area.min(IMAGE_WIDTH * IMAGE_HEIGHT) as u32
}
