//! The vehicle's sensors: turn plant state into the samples the firmware reads.
//!
//! Every noise source draws from one seeded ChaCha RNG in a fixed order, so a seed
//! fixes every sample bit for bit.

use std::collections::VecDeque;

use nalgebra::{UnitQuaternion, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

use super::{G, Plant};
use crate::clock::{Micros, Rate};
use crate::hal::{
    Detection, FOV_H_DEG, FOV_V_DEG, IMAGE_HEIGHT, IMAGE_WIDTH, IMU_RANGE, MAG_UT_PER_COUNT, Sample,
};
use crate::params::SensorParams;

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
    camera_queue: VecDeque<Sample>,
    pub faults: SensorFaults,
    hover_thrust_n: f64,
}

impl SensorSuite {
    pub fn new(p: &SensorParams, seed: u64, hover_thrust_n: f64) -> SensorSuite {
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
        SensorSuite {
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
            faults: SensorFaults {
                accel_noise_scale: 1.0,
                ..SensorFaults::default()
            },
            hover_thrust_n,
            rng,
            p: p.clone(),
        }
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
    pub fn sample(&mut self, now: Micros, plant: &Plant, out: &mut Vec<Sample>) {
        let body = &plant.body;
        let r_t = body.attitude.inverse();
        for board in 0..2u8 {
            if self.gyro_rate[board as usize].due(now) {
                let bias = Vector3::from(self.gyro_bias[board as usize])
                    .add_scalar(self.faults.gyro_bias_dps);
                let w = body.omega.map(f64::to_degrees) + bias + self.normal3(self.gyro_sigma);
                let dps = w.map(|v| v.clamp(-IMU_RANGE.gyro_dps, IMU_RANGE.gyro_dps));
                out.push(Sample::Gyro {
                    t: now,
                    board,
                    dps: dps.into(),
                });
            }
            if self.accel_rate[board as usize].due(now) {
                let (f, load) = self.specific_force_and_load(plant, &r_t);
                let vib = self.p.vibration_g_rms * load;
                let sigma = self.accel_sigma * self.faults.accel_noise_scale;
                let noisy = f + self.normal3(sigma) + self.normal3(vib);
                let g = noisy.map(|v| v.clamp(-IMU_RANGE.accel_g, IMU_RANGE.accel_g));
                out.push(Sample::Accel {
                    t: now,
                    board,
                    g: g.into(),
                });
            }
        }
        if self.mag_rate.due(now) {
            let b_body = r_t * Vector3::from(plant.params().earth_field_ut);
            let ut = b_body + self.normal3(self.p.mag_noise_ut);
            let counts = ut / MAG_UT_PER_COUNT + Vector3::from(self.p.mag_hard_iron_counts);
            out.push(Sample::Mag {
                t: now,
                counts: counts.into(),
            });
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
            out.push(Sample::Ultrasonic { t: now, range_m });
        }
        if self.camera_rate.due(now) {
            let detection = self.detect(now, plant);
            let t = now.saturating_add_secs(self.p.camera_latency_s);
            let area_px = detection.map_or(0, |d| model_blob_area_px(d.depth_m));
            self.camera_queue.push_back(Sample::Camera {
                t,
                exposed: now,
                detection,
                area_px,
            });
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
            out.push(Sample::Battery { t: now, cells });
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
