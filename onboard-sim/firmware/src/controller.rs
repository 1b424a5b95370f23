//! The flight controller: estimation (IMU preprocessing, DCM, position estimator) and
//! control (attitude and position PIDs, mixer) for the [`ControlMode`] the state
//! machine chooses.

use crate::real::{self as math, Real, wide};
use nalgebra::Vector3;

use super::ahrs::AttitudeFilter;
use super::attitude_pid::{AttitudePid, AttitudeTarget};
use super::imu::Imu;
use super::mixer::Mixer;
use super::pid;
use super::position_estimator::PositionEstimator;
use super::position_pid::PositionPid;
use super::vision::{self, AttitudeHistory};
use crate::clock::{Micros, Rate};
use crate::hal::{PWM_OFF, Pwm, Sample};
use crate::params::FirmwareParams;

/// Standard gravity, m/s² (the firmware's own constant).
const G: Real = 9.80665;

/// How the outputs are computed. The flight state machine (next layer up) chooses.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ControlMode {
    /// Motors stopped, controllers reset.
    Off,
    /// Attitude PID on, references given directly (Manual, Preflight ramp).
    Attitude(AttitudeCommand),
    /// Attitude and position PID on: hold a point relative to the target.
    Hold(HoldSetpoint),
    /// Motor test: outputs as given, no controller.
    Direct(Pwm),
}

/// A direct attitude command.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttitudeCommand {
    pub roll_deg: Real,
    pub pitch_deg: Real,
    /// The yaw setpoint integrates this rate.
    pub yaw_rate_dps: Real,
    pub collective_us: Real,
}

/// Where to hold: horizontally relative to the target (NED, m), vertically above the
/// floor (m). SPEC §4's default: 1.5 m behind (south of) the target, 1.0 m up.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HoldSetpoint {
    pub north_m: Real,
    pub east_m: Real,
    pub height_m: Real,
    /// How fast the height setpoint moves towards `height_m`, m/s (capped by the
    /// firmware's climb limit).
    pub vertical_rate_mps: Real,
}

impl Default for HoldSetpoint {
    fn default() -> HoldSetpoint {
        HoldSetpoint {
            north_m: -1.5,
            east_m: 0.0,
            height_m: 1.0,
            vertical_rate_mps: Real::INFINITY,
        }
    }
}

/// What the firmware knows and did, for telemetry and tests.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Status {
    pub time: Micros,
    /// Estimated roll, pitch, yaw, degrees.
    pub attitude_deg: [Real; 3],
    /// Attitude reference given to the inner loop, degrees.
    pub reference_deg: [Real; 3],
    /// Averaged body rates, °/s.
    pub gyro_dps: [Real; 3],
    /// Smoothed specific force, g.
    pub accel_g: [Real; 3],
    /// Hard-iron corrected field, µT.
    pub field_ut: [Real; 3],
    /// Estimated vehicle position relative to the target, NED, m.
    pub relative_m: [Real; 3],
    /// Setpoint in the same frame (z: the relative z at which the height setpoint is met).
    pub setpoint_m: [Real; 3],
    pub vision_detected: bool,
    /// The relative position was measured within [`VISION_TIMEOUT_S`]; otherwise it is
    /// unknown and held, not integrated (`pv`).
    ///
    /// [`VISION_TIMEOUT_S`]: super::position_estimator::VISION_TIMEOUT_S
    pub vision_valid: bool,
    /// Area of the blob in the last frame, px (0: none) (`va`).
    pub vision_area_px: u32,
    /// Distance to the target the last frame gave the estimator, m (`vr`).
    pub vision_depth_m: Option<Real>,
    /// Last ultrasonic range, m (`None`: no echo).
    pub ultrasonic_m: Option<Real>,
    pub height_m: Real,
    pub height_setpoint_m: Real,
    pub collective_us: Real,
    pub pwm: Pwm,
    pub cells_v: [Real; 6],
}

/// The loops one tick ran, and what each cost by the stopwatch the tick was given
/// ([`Controller::tick_timed`]; 0 without one).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct LoopsRun {
    /// Attitude estimate, position prediction, attitude PID and mixer (150 Hz).
    pub attitude: Option<u32>,
    /// Position PID (30 Hz).
    pub position: Option<u32>,
}

#[derive(Debug, Clone)]
pub struct Controller {
    params: FirmwareParams,
    imu: Imu,
    ahrs: AttitudeFilter,
    history: AttitudeHistory,
    estimator: PositionEstimator,
    attitude_pid: AttitudePid,
    position_pid: PositionPid,
    mixer: Mixer,
    attitude_rate: Rate,
    position_rate: Rate,
    last_attitude: Option<Micros>,
    loops_run: LoopsRun,
    last_position: Option<Micros>,
    mode: ControlMode,
    target: AttitudeTarget,
    height_set: Real,
    /// A step test in progress: the loop and what is added to its setpoint (degrees
    /// for attitude, metres for position, up positive for height).
    step: Option<(hexa_protocol::LoopAxis, Real)>,
    status: Status,
}

impl Controller {
    pub fn new(params: &FirmwareParams) -> Controller {
        Controller {
            imu: Imu::new(
                params.accel_average_len,
                params.mag_lpf_tau_s,
                params.mag_hard_iron_counts,
            ),
            ahrs: AttitudeFilter::new(params, crate::hal::IMU_RANGE),
            history: AttitudeHistory::new(48),
            estimator: PositionEstimator::new(params.vision_filter_hz, params.height_filter_hz),
            attitude_pid: AttitudePid::new(params),
            position_pid: PositionPid::new(params),
            mixer: Mixer::new(params.pwm_min_flying, params.pwm_max),
            attitude_rate: Rate::new(wide(params.attitude_hz)),
            position_rate: Rate::with_offset(wide(params.position_hz), Micros(500)),
            last_attitude: None,
            loops_run: LoopsRun::default(),
            last_position: None,
            mode: ControlMode::Off,
            target: AttitudeTarget::default(),
            height_set: 0.0,
            step: None,
            status: Status {
                pwm: PWM_OFF,
                ..Status::default()
            },
            params: params.clone(),
        }
    }

    pub fn params(&self) -> &FirmwareParams {
        &self.params
    }

    pub fn mode(&self) -> ControlMode {
        self.mode
    }

    pub fn status(&self) -> &Status {
        &self.status
    }

    pub fn ahrs(&self) -> &AttitudeFilter {
        &self.ahrs
    }

    pub fn attitude_pid_mut(&mut self) -> &mut AttitudePid {
        &mut self.attitude_pid
    }

    pub fn position_pid_mut(&mut self) -> &mut PositionPid {
        &mut self.position_pid
    }

    /// Start (`Some`) or end (`None`) a step test.
    pub fn set_step(&mut self, step: Option<(hexa_protocol::LoopAxis, Real)>) {
        self.step = step;
    }

    pub fn step(&self) -> Option<(hexa_protocol::LoopAxis, Real)> {
        self.step
    }

    /// Gains now in effect per loop: roll, pitch, yaw, x, y, z.
    pub fn gains(&mut self) -> [crate::params::Gains; 6] {
        [
            self.attitude_pid.roll.gains,
            self.attitude_pid.pitch.gains,
            self.attitude_pid.yaw.gains,
            self.position_pid.x.gains,
            self.position_pid.y.gains,
            self.position_pid.z.gains,
        ]
    }

    /// Change how outputs are computed. Entering a flying mode from a non-flying one
    /// starts the controllers fresh and holds the current heading.
    pub fn set_mode(&mut self, mode: ControlMode) {
        let flying = |m: &ControlMode| matches!(m, ControlMode::Attitude(_) | ControlMode::Hold(_));
        if flying(&mode) && !flying(&self.mode) {
            self.attitude_pid.reset();
            self.position_pid.reset();
            self.target.yaw_deg = self.status.attitude_deg[2];
            self.target.collective_us = self.status.collective_us.max(self.params.pwm_min_flying);
        }
        if matches!(mode, ControlMode::Hold(_)) && !matches!(self.mode, ControlMode::Hold(_)) {
            self.position_pid.reset();
            self.height_set = self.estimator.height();
        }
        self.mode = mode;
        if matches!(mode, ControlMode::Off) {
            self.status.pwm = PWM_OFF;
            self.status.collective_us = 1000.0;
        }
    }

    /// A sensor sample arrived.
    pub fn on_sample(&mut self, s: &Sample) {
        match *s {
            Sample::Gyro { board, dps, .. } => self.imu.on_gyro(board, dps),
            Sample::Accel { board, g, .. } => self.imu.on_accel(board, g),
            Sample::Mag { t, counts } => self.imu.on_mag(t, counts),
            Sample::Ultrasonic { t, range_m } => {
                self.status.ultrasonic_m = range_m;
                if let Some(r) = range_m {
                    let down = self.ahrs.rotation()[(2, 2)];
                    if down > 0.5 {
                        self.estimator
                            .on_height(t, r * down - self.params.ultrasonic_mount_m);
                    }
                }
            }
            Sample::Camera {
                exposed,
                detection,
                area_px,
                ..
            } => {
                self.status.vision_detected = detection.is_some();
                self.status.vision_area_px = area_px;
                self.status.vision_depth_m = detection.map(|d| d.depth_m);
                if let (Some(d), Some(r)) = (detection, self.history.at(exposed)) {
                    let rel = vision::vehicle_relative_to_target(&d, &r);
                    self.estimator.on_vision(exposed, &rel);
                }
            }
            Sample::Battery { cells, .. } => self.status.cells_v = cells,
            // The operator's gestures are the state machine's, not the loops'.
            Sample::Gesture { .. } => {}
        }
    }

    /// Run the loops that are due at `now`; returns the motor outputs.
    pub fn tick(&mut self, now: Micros) -> Pwm {
        self.tick_timed(now, &mut || 0)
    }

    /// As [`Controller::tick`], timing each loop with `lap`: a stopwatch that returns
    /// the time since it was last read, in whatever unit the board counts (`hexa-fc`:
    /// SysTick counts). The firmware keeps no clock of its own for this.
    pub fn tick_timed(&mut self, now: Micros, lap: &mut dyn FnMut() -> u32) -> Pwm {
        self.loops_run = LoopsRun::default();
        if self.attitude_rate.due(now) {
            lap();
            self.attitude_step(now);
            self.loops_run.attitude = Some(lap());
        }
        if self.position_rate.due(now) {
            lap();
            self.position_step(now);
            self.loops_run.position = Some(lap());
        }
        self.status.pwm
    }

    /// Which loops the last [`Controller::tick`] ran (the MCU's loop-time figures).
    pub fn loops_run(&self) -> LoopsRun {
        self.loops_run
    }

    fn attitude_step(&mut self, now: Micros) {
        let dt = self.last_attitude.map_or(0.0, |t0| now.secs_since(t0));
        self.last_attitude = Some(now);
        self.status.time = now;
        let (Some(raw_gyro), Some(accel)) = (self.imu.gyro_dps(), self.imu.accel_g()) else {
            return; // sensors not up yet: outputs stay as they are (off at boot)
        };
        // The 10 Hz field is low-passed and held: used at every step, its correction
        // has the same time constant as the accelerometer's.
        let mag = self.imu.mag_ut();
        if !self.ahrs.is_initialised() && mag.is_none() {
            return; // start from accelerometer and magnetometer together
        }
        // The vehicle can only be standing still with its motors off.
        let rest_allowed = matches!(self.mode, ControlMode::Off);
        self.ahrs
            .update(now, &raw_gyro, &accel, mag.as_ref(), rest_allowed);
        let gyro = self.ahrs.corrected_dps(&raw_gyro);
        let r = *self.ahrs.rotation();
        self.history.push(now, r);
        let accel_ned = r * accel * G + Vector3::new(0.0, 0.0, G);
        self.estimator.predict(now, &accel_ned, dt);

        let (roll, pitch, yaw) = self.ahrs.euler();
        let est = (roll.to_degrees(), pitch.to_degrees(), yaw.to_degrees());
        self.status.attitude_deg = [est.0, est.1, est.2];
        self.status.gyro_dps = gyro.into();
        self.status.accel_g = accel.into();
        if let Some(m) = self.imu.mag_ut() {
            self.status.field_ut = m.into();
        }
        self.status.vision_valid = self.estimator.vision_valid();
        self.status.relative_m = self.estimator.relative().into();
        self.status.height_m = self.estimator.height();

        match self.mode {
            ControlMode::Off => {
                self.estimator.on_ground();
                self.status.pwm = PWM_OFF;
                self.status.collective_us = 1000.0;
            }
            ControlMode::Direct(pwm) => {
                self.estimator.on_ground();
                self.status.pwm = pwm;
            }
            ControlMode::Attitude(cmd) => {
                self.target.roll_deg = cmd.roll_deg;
                self.target.pitch_deg = cmd.pitch_deg;
                self.target.yaw_deg = pid::wrap_deg(self.target.yaw_deg + cmd.yaw_rate_dps * dt);
                self.target.collective_us = cmd.collective_us;
                self.fly(est, gyro.into(), dt);
            }
            ControlMode::Hold(_) => self.fly(est, gyro.into(), dt),
        }
    }

    fn fly(&mut self, est: (Real, Real, Real), gyro: [Real; 3], dt: Real) {
        use hexa_protocol::LoopAxis;
        let mut target = self.target;
        match self.step {
            Some((LoopAxis::Roll, d)) => target.roll_deg += d,
            Some((LoopAxis::Pitch, d)) => target.pitch_deg += d,
            Some((LoopAxis::Yaw, d)) => target.yaw_deg = pid::wrap_deg(target.yaw_deg + d),
            _ => {}
        }
        let demand = self.attitude_pid.update(&target, est, gyro, dt);
        let (out, _) = self.mixer.mix(demand);
        let mut pwm = [1000u16; 6];
        for (p, o) in pwm.iter_mut().zip(out) {
            *p = math::round(o).clamp(1000.0, 2000.0) as u16;
        }
        self.status.pwm = pwm;
        self.status.collective_us = demand.collective;
        // The reference as flown, step included, so telemetry shows what was asked.
        self.status.reference_deg = [target.roll_deg, target.pitch_deg, target.yaw_deg];
    }

    fn position_step(&mut self, now: Micros) {
        let dt = self.last_position.map_or(0.0, |t0| now.secs_since(t0));
        self.last_position = Some(now);
        let ControlMode::Hold(sp) = self.mode else {
            return;
        };
        // The height setpoint moves towards its goal at the climb limit.
        let step = self.params.max_climb_mps.min(sp.vertical_rate_mps) * dt;
        self.height_set += (sp.height_m - self.height_set).clamp(-step, step);
        let rel = self.estimator.relative();
        let vel = self.estimator.relative_velocity();
        let (dx, dy, dz) = match self.step {
            Some((hexa_protocol::LoopAxis::X, d)) => (d, 0.0, 0.0),
            Some((hexa_protocol::LoopAxis::Y, d)) => (0.0, d, 0.0),
            Some((hexa_protocol::LoopAxis::Z, d)) => (0.0, 0.0, d),
            _ => (0.0, 0.0, 0.0),
        };
        let set = Vector3::new(sp.north_m + dx, sp.east_m + dy, rel.z);
        // During an attitude step the horizontal loop is held where it was (not run, so
        // it neither fights the step being measured nor winds up); height keeps being held.
        let attitude_step = matches!(
            self.step,
            Some((
                hexa_protocol::LoopAxis::Roll
                    | hexa_protocol::LoopAxis::Pitch
                    | hexa_protocol::LoopAxis::Yaw,
                _
            ))
        );
        let horizontal =
            (self.estimator.vision_valid() && !attitude_step).then_some((&rel, &vel, &set));
        let (_, _, yaw) = self.ahrs.euler();
        let out = self.position_pid.update(
            horizontal,
            yaw,
            self.estimator.height(),
            self.estimator.climb_rate(),
            self.height_set + dz,
            dt,
        );
        if !attitude_step {
            self.target.roll_deg = out.roll_deg;
            self.target.pitch_deg = out.pitch_deg;
        }
        self.target.collective_us = out.collective_us;
        self.status.height_setpoint_m = self.height_set + dz;
        self.status.setpoint_m = [
            set.x,
            set.y,
            rel.z + (self.estimator.height() - self.height_set - dz),
        ];
    }
}
