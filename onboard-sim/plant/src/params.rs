//! The plant's own parameters: every physical number of the airframe, the motors, the
//! battery, the room and the sensors, with the thesis's (or SPEC's) value as the
//! default. Each group checks itself into the firmware's [`Check`] (the names say
//! which group, `plant.mass_kg`, `sensors.gyro_hz`), so the simulator's configuration
//! reports every problem of the plant beside the firmware's.

use hexa_firmware::params::{Check, ParamError};

use crate::camera::SceneParamError;

/// An invalid camera scene, as a parameter error of `sensors.camera_scene` (the scene
/// has no single number to name).
impl From<SceneParamError> for ParamError {
    fn from(e: SceneParamError) -> ParamError {
        let SceneParamError::Invalid(why) = e;
        ParamError {
            name: "sensors.camera_scene",
            value: f64::NAN,
            why,
        }
    }
}

/// The airframe, motors, battery and room (SPEC §5).
#[derive(Debug, Clone, PartialEq)]
pub struct PlantParams {
    /// Total mass, kg (thesis Table 2.1: 3.5285 kgf).
    pub mass_kg: f64,
    /// Principal moments of inertia, kg·m². Not in the thesis: typical of a 680 mm hexa.
    pub inertia: [f64; 3],
    /// Centre to motor, m (695 mm frame diameter / 2).
    pub arm_m: f64,
    /// Thrust at the bottom of the linear range, kgf, and its PWM.
    pub thrust_low_kgf: f64,
    pub pwm_low: f64,
    /// Thrust at the top of the linear range (the motor's maximum), kgf, and its PWM.
    pub thrust_high_kgf: f64,
    pub pwm_high: f64,
    /// PWM at which the motor stops.
    pub pwm_stop: f64,
    /// Motor + propeller time constant, s.
    pub motor_tau_s: f64,
    /// Propeller drag torque per newton of thrust, m (yaw reaction).
    pub yaw_torque_per_thrust_m: f64,
    /// Linear translational drag, N per m/s.
    pub drag_n_per_mps: f64,
    /// Rotational damping, N·m per rad/s.
    pub rot_drag_nm_per_radps: f64,
    /// Battery capacity, Ah (thesis: 12 000 mAh 6S).
    pub battery_capacity_ah: f64,
    /// Pack internal resistance, Ω.
    pub battery_resistance_ohm: f64,
    /// Initial state of charge, 0 … 1.
    pub battery_initial_soc: f64,
    /// Current of one motor at its maximum thrust, A (current ∝ thrust^1.5).
    pub motor_current_at_max_a: f64,
    /// Avionics current, A.
    pub avionics_current_a: f64,
    /// Earth magnetic field, NED, µT.
    pub earth_field_ut: [f64; 3],
}

impl Default for PlantParams {
    fn default() -> PlantParams {
        PlantParams {
            mass_kg: 3.53,
            inertia: [0.08, 0.08, 0.15],
            arm_m: 0.3475,
            thrust_low_kgf: 0.2,
            pwm_low: 1400.0,
            thrust_high_kgf: 1.2,
            pwm_high: 1800.0,
            pwm_stop: 1000.0,
            motor_tau_s: 0.05,
            yaw_torque_per_thrust_m: 0.016,
            drag_n_per_mps: 0.35,
            rot_drag_nm_per_radps: 0.02,
            battery_capacity_ah: 12.0,
            battery_resistance_ohm: 0.018,
            battery_initial_soc: 1.0,
            motor_current_at_max_a: 17.0,
            avionics_current_a: 2.5,
            earth_field_ut: [20.0, 0.0, 45.0],
        }
    }
}

/// Sensor rates, noise and biases (SPEC §5: "defaults no kinder than the parts").
#[derive(Debug, Clone, PartialEq)]
pub struct SensorParams {
    pub gyro_hz: f64,
    pub accel_hz: f64,
    pub mag_hz: f64,
    pub ultrasonic_hz: f64,
    pub camera_hz: f64,
    pub battery_hz: f64,
    /// Gyro white noise density, °/s/√Hz.
    pub gyro_noise_dps_rthz: f64,
    /// Largest gyro bias per axis and board, °/s (each drawn uniformly from ±this).
    pub gyro_bias_max_dps: f64,
    /// Accelerometer white noise density, g/√Hz.
    pub accel_noise_g_rthz: f64,
    /// Motor vibration on the accelerometer at hover thrust, g RMS per axis.
    pub vibration_g_rms: f64,
    /// Magnetometer noise, µT (1σ).
    pub mag_noise_ut: f64,
    /// Hard-iron offset, raw counts (thesis: 9, −167, 23).
    pub mag_hard_iron_counts: [f64; 3],
    /// Height of the ultrasonic sensor above the floor when the vehicle stands on it, m:
    /// below its 0.3 m minimum, so a landed vehicle reads no echo (SPEC §4).
    pub ultrasonic_mount_m: f64,
    /// Ultrasonic range limits, m, and noise, m (1σ).
    pub ultrasonic_min_m: f64,
    pub ultrasonic_max_m: f64,
    pub ultrasonic_noise_m: f64,
    /// Kinect maximum depth, m; depth noise as a fraction of the distance (1σ); pixel noise (1σ).
    pub camera_max_depth_m: f64,
    pub camera_depth_noise_frac: f64,
    pub camera_pixel_noise_px: f64,
    /// From exposure to the position estimate reaching the flight computer, s.
    pub camera_latency_s: f64,
    /// Cell voltage measurement noise, V (1σ).
    pub battery_noise_v: f64,
    /// Pixels through the vision pipeline, or the detection model's shortcut.
    pub camera: CameraMode,
    /// The room, target, clutter, light and Kinect noise the rendered camera draws.
    pub camera_scene: crate::camera::CameraSceneParams,
}

/// What the camera hands the onboard computer (docs/VEHICLE.md; the CLI's `--camera`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CameraMode {
    /// The plant renders 640×480 RGB-D frames and the firmware's vision pipeline finds
    /// the target in them (SPEC §8): the default everywhere.
    #[default]
    Rendered,
    /// The plant hands over the target's pixel centre and distance with noise, as the
    /// pipeline would report them: thousands of times faster than real time, for long
    /// headless runs and benchmarks.
    Model,
}

impl Default for SensorParams {
    fn default() -> SensorParams {
        SensorParams {
            gyro_hz: 175.0,
            accel_hz: 130.0,
            mag_hz: 10.0,
            ultrasonic_hz: 20.0,
            camera_hz: 30.0,
            battery_hz: 10.0,
            gyro_noise_dps_rthz: 0.01,
            gyro_bias_max_dps: 0.5,
            accel_noise_g_rthz: 300e-6,
            vibration_g_rms: 0.2,
            mag_noise_ut: 0.2,
            mag_hard_iron_counts: [9.0, -167.0, 23.0],
            ultrasonic_mount_m: 0.27,
            ultrasonic_min_m: 0.3,
            ultrasonic_max_m: 3.0,
            ultrasonic_noise_m: 0.01,
            camera_max_depth_m: 3.0,
            camera_depth_noise_frac: 0.015,
            camera_pixel_noise_px: 1.0,
            camera_latency_s: 0.060,
            battery_noise_v: 0.005,
            camera: CameraMode::Rendered,
            camera_scene: crate::camera::CameraSceneParams::default(),
        }
    }
}

impl SensorParams {
    /// Every noise source, bias and vibration off (for tests of pure dynamics).
    pub fn noiseless() -> SensorParams {
        SensorParams {
            gyro_noise_dps_rthz: 0.0,
            gyro_bias_max_dps: 0.0,
            accel_noise_g_rthz: 0.0,
            vibration_g_rms: 0.0,
            mag_noise_ut: 0.0,
            ultrasonic_noise_m: 0.0,
            camera_depth_noise_frac: 0.0,
            camera_pixel_noise_px: 0.0,
            battery_noise_v: 0.0,
            camera_scene: crate::camera::CameraSceneParams::clean(),
            ..SensorParams::default()
        }
    }
}

impl PlantParams {
    /// Report every parameter that would make the dynamics meaningless (negative mass,
    /// an empty thrust range, NaN) to `c`, in a fixed order.
    pub fn check(&self, c: &mut Check<'_>) {
        let p = self;
        c.positive("plant.mass_kg", p.mass_kg);
        for (n, v) in ["plant.inertia.x", "plant.inertia.y", "plant.inertia.z"]
            .iter()
            .zip(p.inertia)
        {
            c.positive(n, v);
        }
        c.positive("plant.arm_m", p.arm_m);
        c.positive("plant.thrust_low_kgf", p.thrust_low_kgf);
        c.positive("plant.thrust_high_kgf", p.thrust_high_kgf);
        c.between("plant.pwm_stop", p.pwm_stop, 800.0, 1200.0);
        c.between("plant.pwm_low", p.pwm_low, p.pwm_stop + 1.0, 2000.0);
        c.between("plant.pwm_high", p.pwm_high, p.pwm_low + 1.0, 2200.0);
        if p.thrust_high_kgf <= p.thrust_low_kgf {
            c.fail(
                "plant.thrust_high_kgf",
                p.thrust_high_kgf,
                "must exceed thrust_low_kgf",
            );
        }
        c.positive("plant.motor_tau_s", p.motor_tau_s);
        c.non_negative("plant.yaw_torque_per_thrust_m", p.yaw_torque_per_thrust_m);
        c.non_negative("plant.drag_n_per_mps", p.drag_n_per_mps);
        c.non_negative("plant.rot_drag_nm_per_radps", p.rot_drag_nm_per_radps);
        c.positive("plant.battery_capacity_ah", p.battery_capacity_ah);
        c.non_negative("plant.battery_resistance_ohm", p.battery_resistance_ohm);
        c.between("plant.battery_initial_soc", p.battery_initial_soc, 0.0, 1.0);
        c.non_negative("plant.motor_current_at_max_a", p.motor_current_at_max_a);
        c.non_negative("plant.avionics_current_a", p.avionics_current_a);
        for v in p.earth_field_ut {
            c.finite("plant.earth_field_ut", v);
        }
    }
}

impl SensorParams {
    /// Report every rate, noise or range that would make the sensors meaningless to
    /// `c`, in a fixed order; the camera scene's problems as `sensors.camera_scene`.
    pub fn check(&self, c: &mut Check<'_>) {
        let s = self;
        c.positive("sensors.gyro_hz", s.gyro_hz);
        c.positive("sensors.accel_hz", s.accel_hz);
        c.positive("sensors.mag_hz", s.mag_hz);
        c.positive("sensors.ultrasonic_hz", s.ultrasonic_hz);
        c.positive("sensors.camera_hz", s.camera_hz);
        c.positive("sensors.battery_hz", s.battery_hz);
        for (n, v) in [
            ("sensors.gyro_noise_dps_rthz", s.gyro_noise_dps_rthz),
            ("sensors.gyro_bias_max_dps", s.gyro_bias_max_dps),
            ("sensors.accel_noise_g_rthz", s.accel_noise_g_rthz),
            ("sensors.vibration_g_rms", s.vibration_g_rms),
            ("sensors.mag_noise_ut", s.mag_noise_ut),
            ("sensors.ultrasonic_noise_m", s.ultrasonic_noise_m),
            ("sensors.camera_depth_noise_frac", s.camera_depth_noise_frac),
            ("sensors.camera_pixel_noise_px", s.camera_pixel_noise_px),
            ("sensors.camera_latency_s", s.camera_latency_s),
            ("sensors.battery_noise_v", s.battery_noise_v),
        ] {
            c.non_negative(n, v);
        }
        for v in s.mag_hard_iron_counts {
            c.finite("sensors.mag_hard_iron_counts", v);
        }
        c.non_negative("sensors.ultrasonic_min_m", s.ultrasonic_min_m);
        c.non_negative("sensors.ultrasonic_mount_m", s.ultrasonic_mount_m);
        c.between(
            "sensors.ultrasonic_max_m",
            s.ultrasonic_max_m,
            s.ultrasonic_min_m,
            100.0,
        );
        c.positive("sensors.camera_max_depth_m", s.camera_max_depth_m);
        for why in s.camera_scene.problems() {
            c.fail("sensors.camera_scene", f64::NAN, why);
        }
    }
}
