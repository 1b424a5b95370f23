//! Every physical number of the simulated vehicle, with the thesis's (or SPEC's) value as
//! the default. `validate` refuses what would make the simulation meaningless (negative
//! mass, zero rates, NaN) with an error that names the parameter.

/// A parameter that cannot be simulated.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("parameter `{name}` = {value}: {why}")]
pub struct ParamError {
    pub name: &'static str,
    pub value: f64,
    pub why: &'static str,
}

/// An invalid camera scene, as a parameter error of `sensors.camera_scene` (the scene
/// has no single number to name).
impl From<crate::plant::camera::SceneParamError> for ParamError {
    fn from(e: crate::plant::camera::SceneParamError) -> ParamError {
        let crate::plant::camera::SceneParamError::Invalid(why) = e;
        ParamError {
            name: "sensors.camera_scene",
            value: f64::NAN,
            why,
        }
    }
}

struct Check(Vec<ParamError>);

impl Check {
    fn positive(&mut self, name: &'static str, v: f64) {
        if !(v.is_finite() && v > 0.0) {
            self.0.push(ParamError {
                name,
                value: v,
                why: "must be a positive finite number",
            });
        }
    }
    fn non_negative(&mut self, name: &'static str, v: f64) {
        if !(v.is_finite() && v >= 0.0) {
            self.0.push(ParamError {
                name,
                value: v,
                why: "must be a finite number ≥ 0",
            });
        }
    }
    fn finite(&mut self, name: &'static str, v: f64) {
        if !v.is_finite() {
            self.0.push(ParamError {
                name,
                value: v,
                why: "must be finite",
            });
        }
    }
    fn between(&mut self, name: &'static str, v: f64, lo: f64, hi: f64) {
        if !(v.is_finite() && v >= lo && v <= hi) {
            self.0.push(ParamError {
                name,
                value: v,
                why: "outside its physical range",
            });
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
    pub camera_scene: crate::plant::camera::CameraSceneParams,
}

/// What the camera hands the onboard computer (`--camera`, docs/VEHICLE.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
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
            camera_scene: crate::plant::camera::CameraSceneParams::default(),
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
            camera_scene: crate::plant::camera::CameraSceneParams::clean(),
            ..SensorParams::default()
        }
    }
}

/// PID gains of one loop. Units: attitude loops µs per degree (P), µs per degree·s (I),
/// µs per °/s (D); x/y: degrees of attitude reference per metre, per metre·s, per m/s;
/// z: µs of collective per metre, per metre·s, per m/s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    pub p: f64,
    pub i: f64,
    pub d: f64,
}

/// Which attitude filter the firmware runs (docs/IMU.md compares them on real data).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, clap::ValueEnum)]
pub enum AttitudeEstimator {
    /// Accelerometer low-passed in an almost-inertial frame, bias estimated at rest and
    /// in motion, magnetometer for heading only (VQF's structure): the flight default.
    #[default]
    Inertial,
    /// The thesis's DCM complementary filter (eq 3.11 ff.), kept for comparison.
    Dcm,
}

/// The inertial attitude filter's parameters. One set for every vehicle and every
/// recording: the values are VQF's published defaults (Laidig & Seel 2023), which its
/// authors chose on the whole BROAD benchmark, not on the eight trials shipped here,
/// and each is a physical time or noise figure (docs/IMU.md says why each is what it is).
#[derive(Debug, Clone, PartialEq)]
pub struct InertialParams {
    /// Each design choice can be switched off, to measure what it buys
    /// (`hexa-sim imu-eval --ablation`); all are on in flight.
    pub motion_bias_estimation: bool,
    pub rest_bias_estimation: bool,
    pub mag_disturbance_rejection: bool,
    pub reacquisition: bool,
    /// Low-pass of the specific force in the almost-inertial frame, s.
    pub tau_acc_s: f64,
    /// Time constant of the heading correction, s.
    pub tau_mag_s: f64,
    /// Bias: initial uncertainty, the uncertainty in motion and at rest (°/s), the time
    /// over which a known bias is forgotten (s), the largest bias believed (°/s), and
    /// how weakly the unobservable vertical part is pulled (relative).
    pub bias_sigma_init_dps: f64,
    pub bias_sigma_motion_dps: f64,
    pub bias_sigma_rest_dps: f64,
    pub bias_forgetting_s: f64,
    pub bias_clip_dps: f64,
    pub bias_vertical_forgetting: f64,
    /// Rest: how long, the low-pass the signals are compared with (s), and how far the
    /// rate (°/s) and the specific force (g) may stray from it.
    pub rest_min_s: f64,
    pub rest_filter_tau_s: f64,
    pub rest_gyro_dps: f64,
    pub rest_accel_g: f64,
    /// Magnetic disturbance: low-pass of norm and dip (s), reference update (s),
    /// tolerated norm change (relative) and dip change (°).
    pub mag_current_tau_s: f64,
    pub mag_ref_tau_s: f64,
    pub mag_norm_threshold: f64,
    pub mag_dip_threshold_deg: f64,
    /// A new field is accepted after this long consistent while turning faster than
    /// `mag_new_min_rate_dps` (the first one sooner); the field must be back for
    /// `mag_min_undisturbed_s` before it is trusted again.
    pub mag_new_s: f64,
    pub mag_new_first_s: f64,
    pub mag_new_min_rate_dps: f64,
    pub mag_min_undisturbed_s: f64,
    /// After this long rejected the field is used again, at gain ÷ `mag_rejection_factor`.
    pub mag_max_rejection_s: f64,
    pub mag_rejection_factor: f64,
}

impl Default for InertialParams {
    fn default() -> InertialParams {
        InertialParams {
            motion_bias_estimation: true,
            rest_bias_estimation: true,
            mag_disturbance_rejection: true,
            reacquisition: true,
            tau_acc_s: 3.0,
            tau_mag_s: 9.0,
            bias_sigma_init_dps: 0.5,
            bias_sigma_motion_dps: 0.1,
            bias_sigma_rest_dps: 0.03,
            bias_forgetting_s: 100.0,
            bias_clip_dps: 2.0,
            bias_vertical_forgetting: 1e-4,
            rest_min_s: 1.5,
            rest_filter_tau_s: 0.5,
            rest_gyro_dps: 2.0,
            rest_accel_g: 0.5 / 9.81,
            mag_current_tau_s: 0.05,
            mag_ref_tau_s: 20.0,
            mag_norm_threshold: 0.1,
            mag_dip_threshold_deg: 10.0,
            mag_new_s: 20.0,
            mag_new_first_s: 5.0,
            mag_new_min_rate_dps: 20.0,
            mag_min_undisturbed_s: 0.5,
            mag_max_rejection_s: 60.0,
            mag_rejection_factor: 2.0,
        }
    }
}

/// The flight software's tunables.
#[derive(Debug, Clone, PartialEq)]
pub struct FirmwareParams {
    pub attitude_hz: f64,
    pub position_hz: f64,
    pub attitude_estimator: AttitudeEstimator,
    pub inertial: InertialParams,
    /// DCM PI correction gains in flight, 1/s and 1/s². Low: in flight the
    /// accelerometer sees thrust and manoeuvres as well as gravity.
    pub dcm_kp: f64,
    pub dcm_ki: f64,
    /// DCM gains while standing still with motors off (gyro bias learnt at rest).
    pub dcm_kp_rest: f64,
    pub dcm_ki_rest: f64,
    /// Bandwidth of the vision/accelerometer position filter, Hz, and of the
    /// ultrasonic/accelerometer height filter, Hz.
    pub vision_filter_hz: f64,
    pub height_filter_hz: f64,
    /// Accelerometer low-pass (moving average length, samples at 130 Hz).
    pub accel_average_len: usize,
    /// Magnetometer low-pass time constant, s.
    pub mag_lpf_tau_s: f64,
    /// Hard-iron calibration stored from the last calibration rotation, raw counts.
    pub mag_hard_iron_counts: [f64; 3],
    pub roll: Gains,
    pub pitch: Gains,
    pub yaw: Gains,
    pub x: Gains,
    pub y: Gains,
    pub z: Gains,
    /// Attitude loop output limit, µs, and integrator limit, µs.
    pub attitude_out_limit_us: f64,
    pub attitude_i_limit_us: f64,
    /// Largest roll/pitch reference the position loop may ask for, degrees.
    pub max_tilt_deg: f64,
    /// Position integrator limit, degrees (x/y) and µs (z).
    pub position_i_limit_deg: f64,
    pub z_i_limit_us: f64,
    /// Collective limit around hover, µs.
    pub z_out_limit_us: f64,
    /// Collective that hovers the vehicle (feed-forward), µs.
    pub hover_pwm: f64,
    /// Lowest output while flying (motors keep spinning), µs.
    pub pwm_min_flying: f64,
    /// Highest useful output: the top of the linear thrust range, µs.
    pub pwm_max: f64,
    /// Fastest climb or descent the height setpoint moves at, m/s.
    pub max_climb_mps: f64,
    /// The firmware's idea of the ultrasonic sensor's height when landed, m.
    pub ultrasonic_mount_m: f64,
    /// Preflight: collective ramped open-loop to this PWM (lift slightly below the
    /// weight), over this many seconds.
    pub preflight_pwm: f64,
    pub preflight_ramp_s: f64,
    /// Landing: controlled descent rate, m/s.
    pub landing_descent_mps: f64,
    /// Tracking: height above the floor, m; distance behind the target, m, its
    /// proceed/retreat step and limits, m.
    pub tracking_height_m: f64,
    pub tracking_distance_m: f64,
    pub distance_step_m: f64,
    pub distance_min_m: f64,
    pub distance_max_m: f64,
}

impl Default for FirmwareParams {
    fn default() -> FirmwareParams {
        FirmwareParams {
            attitude_hz: 150.0,
            position_hz: 30.0,
            attitude_estimator: AttitudeEstimator::default(),
            inertial: InertialParams::default(),
            dcm_kp: 0.08,
            dcm_ki: 0.002,
            dcm_kp_rest: 3.0,
            dcm_ki_rest: 1.0,
            vision_filter_hz: 1.5,
            height_filter_hz: 0.6,
            accel_average_len: 10,
            mag_lpf_tau_s: 0.2,
            mag_hard_iron_counts: [9.0, -167.0, 23.0],
            roll: Gains {
                p: 4.5,
                i: 2.0,
                d: 0.8,
            },
            pitch: Gains {
                p: 4.5,
                i: 2.0,
                d: 0.8,
            },
            yaw: Gains {
                p: 4.0,
                i: 0.5,
                d: 1.0,
            },
            x: Gains {
                p: 14.0,
                i: 2.0,
                d: 14.0,
            },
            y: Gains {
                p: 14.0,
                i: 2.0,
                d: 14.0,
            },
            z: Gains {
                p: 150.0,
                i: 40.0,
                d: 110.0,
            },
            attitude_out_limit_us: 250.0,
            attitude_i_limit_us: 60.0,
            max_tilt_deg: 15.0,
            position_i_limit_deg: 5.0,
            z_i_limit_us: 120.0,
            z_out_limit_us: 220.0,
            hover_pwm: 1555.0,
            pwm_min_flying: 1150.0,
            pwm_max: 1800.0,
            max_climb_mps: 0.5,
            ultrasonic_mount_m: 0.27,
            preflight_pwm: 1520.0,
            preflight_ramp_s: 2.0,
            landing_descent_mps: 0.3,
            tracking_height_m: 1.0,
            tracking_distance_m: 1.5,
            distance_step_m: 0.25,
            distance_min_m: 0.8,
            distance_max_m: 2.5,
        }
    }
}

/// Everything needed to build a [`crate::Vehicle`].
#[derive(Debug, Clone, PartialEq, Default)]
pub struct VehicleConfig {
    pub plant: PlantParams,
    pub sensors: SensorParams,
    pub firmware: FirmwareParams,
    /// Baud, strictness and checksums of the serial link.
    pub link: crate::link_config::LinkConfig,
    /// Seed of every noise source.
    pub seed: u64,
}

impl VehicleConfig {
    /// The first problem found, if any.
    pub fn validate(&self) -> Result<(), ParamError> {
        let mut c = Check(Vec::new());
        let p = &self.plant;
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
            c.0.push(ParamError {
                name: "plant.thrust_high_kgf",
                value: p.thrust_high_kgf,
                why: "must exceed thrust_low_kgf",
            });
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
        let s = &self.sensors;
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
        if let Err(e) = s.camera_scene.validate() {
            c.0.push(e.into());
        }
        let f = &self.firmware;
        c.positive("firmware.attitude_hz", f.attitude_hz);
        c.positive("firmware.position_hz", f.position_hz);
        c.non_negative("firmware.dcm_kp", f.dcm_kp);
        c.non_negative("firmware.dcm_ki", f.dcm_ki);
        c.non_negative("firmware.dcm_kp_rest", f.dcm_kp_rest);
        c.non_negative("firmware.dcm_ki_rest", f.dcm_ki_rest);
        let i = &f.inertial;
        for (name, v) in [
            ("firmware.inertial.tau_acc_s", i.tau_acc_s),
            ("firmware.inertial.tau_mag_s", i.tau_mag_s),
            (
                "firmware.inertial.bias_sigma_init_dps",
                i.bias_sigma_init_dps,
            ),
            (
                "firmware.inertial.bias_sigma_motion_dps",
                i.bias_sigma_motion_dps,
            ),
            (
                "firmware.inertial.bias_sigma_rest_dps",
                i.bias_sigma_rest_dps,
            ),
            ("firmware.inertial.bias_forgetting_s", i.bias_forgetting_s),
            ("firmware.inertial.bias_clip_dps", i.bias_clip_dps),
            (
                "firmware.inertial.bias_vertical_forgetting",
                i.bias_vertical_forgetting,
            ),
            ("firmware.inertial.rest_gyro_dps", i.rest_gyro_dps),
            ("firmware.inertial.rest_accel_g", i.rest_accel_g),
            ("firmware.inertial.mag_norm_threshold", i.mag_norm_threshold),
            (
                "firmware.inertial.mag_dip_threshold_deg",
                i.mag_dip_threshold_deg,
            ),
            (
                "firmware.inertial.mag_rejection_factor",
                i.mag_rejection_factor,
            ),
        ] {
            c.positive(name, v);
        }
        for (name, v) in [
            ("firmware.inertial.rest_min_s", i.rest_min_s),
            ("firmware.inertial.rest_filter_tau_s", i.rest_filter_tau_s),
            ("firmware.inertial.mag_current_tau_s", i.mag_current_tau_s),
            ("firmware.inertial.mag_ref_tau_s", i.mag_ref_tau_s),
            ("firmware.inertial.mag_new_s", i.mag_new_s),
            ("firmware.inertial.mag_new_first_s", i.mag_new_first_s),
            (
                "firmware.inertial.mag_new_min_rate_dps",
                i.mag_new_min_rate_dps,
            ),
            (
                "firmware.inertial.mag_min_undisturbed_s",
                i.mag_min_undisturbed_s,
            ),
            (
                "firmware.inertial.mag_max_rejection_s",
                i.mag_max_rejection_s,
            ),
        ] {
            c.non_negative(name, v);
        }
        if f.accel_average_len == 0 {
            c.0.push(ParamError {
                name: "firmware.accel_average_len",
                value: 0.0,
                why: "must be at least 1",
            });
        }
        c.positive("firmware.mag_lpf_tau_s", f.mag_lpf_tau_s);
        c.between("firmware.vision_filter_hz", f.vision_filter_hz, 0.01, 15.0);
        c.between("firmware.height_filter_hz", f.height_filter_hz, 0.01, 10.0);
        for v in f.mag_hard_iron_counts {
            c.finite("firmware.mag_hard_iron_counts", v);
        }
        for (n, g) in [
            ("firmware.roll", f.roll),
            ("firmware.pitch", f.pitch),
            ("firmware.yaw", f.yaw),
            ("firmware.x", f.x),
            ("firmware.y", f.y),
            ("firmware.z", f.z),
        ] {
            c.non_negative(n, g.p);
            c.non_negative(n, g.i);
            c.non_negative(n, g.d);
        }
        c.positive("firmware.attitude_out_limit_us", f.attitude_out_limit_us);
        c.non_negative("firmware.attitude_i_limit_us", f.attitude_i_limit_us);
        c.between("firmware.max_tilt_deg", f.max_tilt_deg, 0.0, 60.0);
        c.non_negative("firmware.position_i_limit_deg", f.position_i_limit_deg);
        c.non_negative("firmware.z_i_limit_us", f.z_i_limit_us);
        c.positive("firmware.z_out_limit_us", f.z_out_limit_us);
        c.between("firmware.hover_pwm", f.hover_pwm, 1000.0, 2000.0);
        c.between(
            "firmware.pwm_min_flying",
            f.pwm_min_flying,
            1000.0,
            f.hover_pwm,
        );
        c.between("firmware.pwm_max", f.pwm_max, f.hover_pwm, 2000.0);
        c.positive("firmware.max_climb_mps", f.max_climb_mps);
        c.between("link.baud", f64::from(self.link.baud), 300.0, 4_000_000.0);
        c.non_negative("firmware.ultrasonic_mount_m", f.ultrasonic_mount_m);
        c.between(
            "firmware.preflight_pwm",
            f.preflight_pwm,
            1000.0,
            f.hover_pwm,
        );
        c.positive("firmware.preflight_ramp_s", f.preflight_ramp_s);
        c.positive("firmware.landing_descent_mps", f.landing_descent_mps);
        c.between("firmware.tracking_height_m", f.tracking_height_m, 0.3, 3.0);
        c.positive("firmware.distance_step_m", f.distance_step_m);
        c.positive("firmware.distance_min_m", f.distance_min_m);
        c.between(
            "firmware.distance_max_m",
            f.distance_max_m,
            f.distance_min_m,
            3.0,
        );
        c.between(
            "firmware.tracking_distance_m",
            f.tracking_distance_m,
            f.distance_min_m,
            f.distance_max_m,
        );
        match c.0.into_iter().next() {
            Some(e) => Err(e),
            None => Ok(()),
        }
    }
}
