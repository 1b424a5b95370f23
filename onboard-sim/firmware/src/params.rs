//! The flight software's parameters, with the thesis's (or SPEC's) values as defaults,
//! and their validation. Plant and scene parameters live with the plant (`hexa-sim`);
//! each group is checked where it lives, and every problem is reported, not only the
//! first.

use crate::real::{Real, wide};

/// A parameter that cannot be flown: its name, its value and why.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
#[error("parameter `{name}` = {value}: {why}")]
pub struct ParamError {
    pub name: &'static str,
    /// The value as given (`f64` on every build: reporting only).
    pub value: f64,
    pub why: &'static str,
}

/// Checks that report each failure to a sink, so a caller sees all of them.
pub struct Check<'a> {
    sink: &'a mut dyn FnMut(ParamError),
}

impl<'a> Check<'a> {
    pub fn new(sink: &'a mut dyn FnMut(ParamError)) -> Check<'a> {
        Check { sink }
    }

    pub fn fail(&mut self, name: &'static str, value: f64, why: &'static str) {
        (self.sink)(ParamError { name, value, why });
    }

    pub fn positive(&mut self, name: &'static str, v: Real) {
        let v = wide(v);
        if !(v.is_finite() && v > 0.0) {
            self.fail(name, v, "must be a positive finite number");
        }
    }

    pub fn non_negative(&mut self, name: &'static str, v: Real) {
        let v = wide(v);
        if !(v.is_finite() && v >= 0.0) {
            self.fail(name, v, "must be a finite number ≥ 0");
        }
    }

    pub fn finite(&mut self, name: &'static str, v: Real) {
        let v = wide(v);
        if !v.is_finite() {
            self.fail(name, v, "must be finite");
        }
    }

    pub fn between(&mut self, name: &'static str, v: Real, lo: Real, hi: Real) {
        let (v, lo, hi) = (wide(v), wide(lo), wide(hi));
        if !(v.is_finite() && v >= lo && v <= hi) {
            self.fail(name, v, "outside its physical range");
        }
    }
}

/// The longest accelerometer moving average the firmware has room for, samples.
pub const MAX_ACCEL_AVERAGE_LEN: usize = 64;

/// PID gains of one loop. Units: attitude loops µs per degree (P), µs per degree·s (I),
/// µs per °/s (D); x/y: degrees of attitude reference per metre, per metre·s, per m/s;
/// z: µs of collective per metre, per metre·s, per m/s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Gains {
    pub p: Real,
    pub i: Real,
    pub d: Real,
}

/// Which attitude filter the firmware runs (docs/IMU.md compares them on real data).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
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
    pub tau_acc_s: Real,
    /// Time constant of the heading correction, s.
    pub tau_mag_s: Real,
    /// Bias: initial uncertainty, the uncertainty in motion and at rest (°/s), the time
    /// over which a known bias is forgotten (s), the largest bias believed (°/s), and
    /// how weakly the unobservable vertical part is pulled (relative).
    pub bias_sigma_init_dps: Real,
    pub bias_sigma_motion_dps: Real,
    pub bias_sigma_rest_dps: Real,
    pub bias_forgetting_s: Real,
    pub bias_clip_dps: Real,
    pub bias_vertical_forgetting: Real,
    /// Rest: how long, the low-pass the signals are compared with (s), and how far the
    /// rate (°/s) and the specific force (g) may stray from it.
    pub rest_min_s: Real,
    pub rest_filter_tau_s: Real,
    pub rest_gyro_dps: Real,
    pub rest_accel_g: Real,
    /// Magnetic disturbance: low-pass of norm and dip (s), reference update (s),
    /// tolerated norm change (relative) and dip change (°).
    pub mag_current_tau_s: Real,
    pub mag_ref_tau_s: Real,
    pub mag_norm_threshold: Real,
    pub mag_dip_threshold_deg: Real,
    /// A new field is accepted after this long consistent while turning faster than
    /// `mag_new_min_rate_dps` (the first one sooner); the field must be back for
    /// `mag_min_undisturbed_s` before it is trusted again.
    pub mag_new_s: Real,
    pub mag_new_first_s: Real,
    pub mag_new_min_rate_dps: Real,
    pub mag_min_undisturbed_s: Real,
    /// After this long rejected the field is used again, at gain ÷ `mag_rejection_factor`.
    pub mag_max_rejection_s: Real,
    pub mag_rejection_factor: Real,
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
    pub attitude_hz: Real,
    pub position_hz: Real,
    pub attitude_estimator: AttitudeEstimator,
    pub inertial: InertialParams,
    /// DCM PI correction gains in flight, 1/s and 1/s². Low: in flight the
    /// accelerometer sees thrust and manoeuvres as well as gravity.
    pub dcm_kp: Real,
    pub dcm_ki: Real,
    /// DCM gains while standing still with motors off (gyro bias learnt at rest).
    pub dcm_kp_rest: Real,
    pub dcm_ki_rest: Real,
    /// Bandwidth of the vision/accelerometer position filter, Hz, and of the
    /// ultrasonic/accelerometer height filter, Hz.
    pub vision_filter_hz: Real,
    pub height_filter_hz: Real,
    /// Accelerometer low-pass (moving average length, samples at 130 Hz).
    pub accel_average_len: usize,
    /// Magnetometer low-pass time constant, s.
    pub mag_lpf_tau_s: Real,
    /// Hard-iron calibration stored from the last calibration rotation, raw counts.
    pub mag_hard_iron_counts: [Real; 3],
    pub roll: Gains,
    pub pitch: Gains,
    pub yaw: Gains,
    pub x: Gains,
    pub y: Gains,
    pub z: Gains,
    /// Attitude loop output limit, µs, and integrator limit, µs.
    pub attitude_out_limit_us: Real,
    pub attitude_i_limit_us: Real,
    /// Largest roll/pitch reference the position loop may ask for, degrees.
    pub max_tilt_deg: Real,
    /// Position integrator limit, degrees (x/y) and µs (z).
    pub position_i_limit_deg: Real,
    pub z_i_limit_us: Real,
    /// Collective limit around hover, µs.
    pub z_out_limit_us: Real,
    /// Collective that hovers the vehicle (feed-forward), µs.
    pub hover_pwm: Real,
    /// Lowest output while flying (motors keep spinning), µs.
    pub pwm_min_flying: Real,
    /// Highest useful output: the top of the linear thrust range, µs.
    pub pwm_max: Real,
    /// Fastest climb or descent the height setpoint moves at, m/s.
    pub max_climb_mps: Real,
    /// The firmware's idea of the ultrasonic sensor's height when landed, m.
    pub ultrasonic_mount_m: Real,
    /// Preflight: collective ramped open-loop to this PWM (lift slightly below the
    /// weight), over this many seconds.
    pub preflight_pwm: Real,
    pub preflight_ramp_s: Real,
    /// Landing: controlled descent rate, m/s.
    pub landing_descent_mps: Real,
    /// Tracking: height above the floor, m; distance behind the target, m, its
    /// proceed/retreat step and limits, m.
    pub tracking_height_m: Real,
    pub tracking_distance_m: Real,
    pub distance_step_m: Real,
    pub distance_min_m: Real,
    pub distance_max_m: Real,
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

impl FirmwareParams {
    /// Report every parameter the firmware cannot fly with to `c`.
    pub fn check(&self, c: &mut Check<'_>) {
        let f = self;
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
            c.fail("firmware.accel_average_len", 0.0, "must be at least 1");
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
        if self.accel_average_len > MAX_ACCEL_AVERAGE_LEN {
            c.fail(
                "firmware.accel_average_len",
                self.accel_average_len as f64,
                "longer than the firmware's buffer (64)",
            );
        }
    }
}
