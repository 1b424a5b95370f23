//! The flight controller's software (SPEC §11). It sees only [`hal::Sample`]s, the
//! uplink's bytes and the time, and writes six PWM values and downlink frames. It is
//! `no_std` with no heap, so it builds for a Cortex-M4F (`hexa-fc`) as it does for the
//! simulator, and the crate graph keeps the plant out of reach: this crate depends on
//! the protocol and on embedded-friendly maths only.
//!
//! - [`controller`]: estimation and control for a [`ControlMode`];
//! - [`fsm`]: the flight state (the table is the protocol's, `hexa_protocol::fsm`);
//! - [`commands`]: uplink commands → state machine, counters, acknowledgements;
//! - [`failsafe`]: what the vehicle decides on its own; [`battery`]: the battery as a
//!   take-off precondition;
//! - [`telemetry`]: the downlink schedule; [`downlink`]: its queues and load, and each
//!   token's value; [`uart`]: the serial port's transmitter at the link's baud rate;
//! - [`step_test`], [`touchdown`]: the step test's timing, the landing's range history;
//! - [`pil`]: the processor-in-the-loop exchange (samples in, outputs back), shared by
//!   `hexa-fc` and the host;
//! - [`real`]: the number type (`f32` on the MCU) and `libm`'s maths.

#![no_std]

#[cfg(test)]
extern crate std;

pub mod clock;
pub mod hal;
pub mod link_config;
pub mod params;
pub mod pil;
pub mod real;
pub mod uart;

pub mod ahrs;
pub mod attitude_pid;
pub mod battery;
pub mod commands;
pub mod controller;
pub mod dcm;
pub mod dcm_filter;
pub mod downlink;
pub mod failsafe;
pub mod fsm;
pub mod gyro_bias;
pub mod imu;
pub mod inertial_filter;
pub mod lowpass2;
pub mod mag_reference;
pub mod mixer;
pub mod pid;
pub mod position_estimator;
pub mod position_pid;
pub mod rest_detector;
pub mod step_test;
pub mod telemetry;
pub mod touchdown;
pub mod vision;

pub use controller::{AttitudeCommand, ControlMode, Controller, HoldSetpoint, Status};

use hexa_protocol::fsm::Preconditions;
use hexa_protocol::gesture::GestureInput;
use hexa_protocol::{
    ChecksumPolicy, Decoder, Failsafe, FlightMode, MotorState, Readiness, TokenId,
};

use crate::clock::Micros;
use crate::hal::{GestureReport, Pwm, Sample};
pub use crate::link_config::LinkConfig;
use crate::params::FirmwareParams;
use crate::real::{self as math, Real};
use battery::BatteryGauge;
use commands::Commands;
use downlink::Downlink;
use failsafe::Monitor;
use fsm::Fsm;
use step_test::StepTest;
use telemetry::{Plan, Tier};
use touchdown::Touchdown;

/// Manual references as last received, with their time.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct ManualRefs {
    pub roll_deg: Real,
    pub pitch_deg: Real,
    pub yaw_rate_dps: Real,
    pub throttle_us: Option<Real>,
    pub last: Option<Micros>,
}

/// Motor test state.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct MotorTest {
    pub enabled: bool,
    pub outputs: [u16; 6],
    pub last_command: Option<Micros>,
}

/// The climb counts as done within this of the tracking height, m.
const CLIMB_DONE_M: Real = 0.05;

/// Outputs fall back to 1000 µs this long after the last `M` command, s.
pub const MOTOR_TEST_HOLD_S: Real = 0.5;
/// Armed without a take-off for this long disarms by itself, s (SPEC §4): idling motors
/// nobody is about to use are a hazard to the hands near them.
pub const ARMED_TIMEOUT_S: Real = 10.0;

#[derive(Debug, Clone)]
pub struct Firmware {
    params: FirmwareParams,
    link: LinkConfig,
    controller: Controller,
    fsm: Fsm,
    monitor: Monitor,
    commands: Commands,
    decoder: Decoder,
    /// Engineering hook: drive the controller directly, the state machine suspended.
    override_mode: Option<ControlMode>,
    distance_m: Real,
    manual: ManualRefs,
    motor_test: MotorTest,
    flags: Failsafe,
    killed: bool,
    last_imu: Option<Micros>,
    battery: BatteryGauge,
    touchdown: Touchdown,
    /// The target has been seen since Tracking was entered.
    vision_seen: bool,
    pub(crate) step_test: StepTest,
    downlink: Downlink,
    uart: crate::uart::Uart,
    now: Micros,
    /// What the onboard computer's gesture recogniser reported, and what came of it.
    gestures: Gestures,
}

/// The operator's gestures as the firmware knows them: the recogniser's last report
/// (from the onboard computer) and the inputs they gave the state machine.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Gestures {
    /// The onboard computer has reported at least once (gestures are on).
    pub on: bool,
    /// The last report's verdict.
    pub verdict: Option<crate::hal::GestureVerdict>,
    /// The last input a gesture produced, and whether the table refused it.
    pub last_input: Option<GestureInput>,
    /// Inputs handed to the state machine, and how many it refused.
    pub inputs: u32,
    pub refused: u32,
}

impl Firmware {
    pub fn new(params: &FirmwareParams, link: LinkConfig) -> Firmware {
        // Not strict: the thesis's bare commands work, as SPEC §2 wants; `--strict` is the
        // safe choice with a station, which always sends checksums.
        let policy = if link.strict {
            ChecksumPolicy::Required
        } else {
            ChecksumPolicy::Optional
        };
        Firmware {
            controller: Controller::new(params),
            fsm: Fsm::default(),
            monitor: Monitor::default(),
            commands: Commands::default(),
            decoder: Decoder::uplink().with_policy(policy),
            override_mode: None,
            distance_m: params.tracking_distance_m,
            manual: ManualRefs::default(),
            motor_test: MotorTest::default(),
            flags: Failsafe::empty(),
            killed: false,
            last_imu: None,
            battery: BatteryGauge::default(),
            touchdown: Touchdown::default(),
            vision_seen: false,
            step_test: StepTest::default(),
            downlink: Downlink::new(link),
            uart: crate::uart::Uart::new(link.baud),
            now: Micros::ZERO,
            gestures: Gestures::default(),
            link,
            params: params.clone(),
        }
    }

    pub fn controller(&self) -> &Controller {
        &self.controller
    }

    pub fn controller_mut(&mut self) -> &mut Controller {
        &mut self.controller
    }

    /// The estimator/controller status (shorthand for `controller().status()`).
    pub fn status(&self) -> &Status {
        self.controller.status()
    }

    pub fn state(&self) -> FlightMode {
        self.fsm.state()
    }

    pub fn failsafe(&self) -> Failsafe {
        self.flags
    }

    pub fn commands(&self) -> &Commands {
        &self.commands
    }

    pub fn plan(&self) -> &Plan {
        self.downlink.plan()
    }

    /// Let `dt` seconds of the ground link's line time pass: the UART sends what it
    /// can of the queued frames, acknowledgements first, handing the bytes to `wire`.
    /// Generic, not `dyn`, so each caller's `wire` is compiled into the UART's loop: the
    /// simulator's appends a few bytes to a `Vec` at every step, a copy rather than an
    /// indirect call (docs/PERFORMANCE.md, issue 33).
    pub fn transmit(&mut self, dt: Real, wire: &mut impl FnMut(&[u8])) {
        let d = &mut self.downlink;
        self.uart.step(dt, &mut d.urgent, &mut d.telemetry, wire);
    }

    /// Downlink frames dropped: stale telemetry the UART could not send in time, and
    /// frames that found a queue full.
    pub fn dropped_frames(&self) -> u64 {
        self.uart.dropped_frames + self.downlink.overflowed
    }

    pub fn distance_setpoint_m(&self) -> Real {
        self.distance_m
    }

    pub fn motor_test(&self) -> &MotorTest {
        &self.motor_test
    }

    pub fn link_config(&self) -> LinkConfig {
        self.link
    }

    pub fn uplink_counters(&self) -> &hexa_protocol::Counters {
        self.decoder.counters()
    }

    /// Drive the controller directly with `mode` (the library's "hold 1 m, 1.5 m from
    /// the target" without the state machine), or give control back with `None`.
    /// A kill still stops the motors and clears the override.
    pub fn set_override(&mut self, mode: Option<ControlMode>) {
        self.override_mode = mode;
        if let Some(m) = mode {
            self.controller.set_mode(m);
        }
    }

    /// Motor state for `fa`.
    pub fn motor_state(&self) -> MotorState {
        match (self.fsm.state(), self.motor_test.enabled) {
            (FlightMode::Ground, true) => MotorState::Test,
            (FlightMode::Ground, false) if self.override_mode.is_none() => MotorState::Off,
            _ => MotorState::Flying,
        }
    }

    pub fn on_sample(&mut self, s: &Sample) {
        match s {
            Sample::Gyro { t, .. } | Sample::Accel { t, .. } => self.last_imu = Some(*t),
            Sample::Ultrasonic { range_m, .. } => self.touchdown.observe(*range_m),
            Sample::Battery { t, cells } => self.battery.on_reading(*t, cells),
            Sample::Gesture { t, report } => {
                self.on_gesture(*t, report);
                return;
            }
            _ => {}
        }
        self.controller.on_sample(s);
    }

    /// The gestures as reported by the onboard computer and acted on here.
    pub fn gestures(&self) -> &Gestures {
        &self.gestures
    }

    /// A report from the gesture recogniser: a recognised gesture goes to the state
    /// machine like an uplink flight command (same table, same preconditions),
    /// unacknowledged.
    fn on_gesture(&mut self, t: Micros, report: &GestureReport) {
        self.gestures.on = true;
        self.gestures.verdict = report.verdict;
        let Some(class) = report.recognised else {
            return;
        };
        let Some(input) = class.input(self.fsm.state()) else {
            return;
        };
        let result = commands::gesture_input(self, input, t);
        let g = &mut self.gestures;
        g.inputs += 1;
        g.refused += u32::from(result.is_err());
        g.last_input = GestureInput::new(input, result.is_err());
        // The operator's command is answered at once, as the station's are: the
        // input and the new count, ahead of the schedule (SPEC §9; telemetry.rs).
        for id in [TokenId::GestureInput, TokenId::GestureCount] {
            let value = downlink::wire_value(self, id);
            self.ack(id, value);
        }
        log::debug!("gesture {} → {input:?}: {result:?}", class.label());
    }

    /// Bytes received from the station.
    pub fn on_uplink(&mut self, bytes: &[u8], now: Micros) {
        self.now = now;
        // `handle` needs all of the firmware while the decoder calls back: the decoder
        // steps out for the call (no command reads it; its counters are read between
        // calls) and comes back with its state and counters.
        let mut decoder = core::mem::replace(&mut self.decoder, Decoder::uplink());
        decoder.feed(bytes, |item| commands::handle(self, item, now));
        self.decoder = decoder;
    }

    /// Run everything due at `now`; returns the motor outputs.
    pub fn tick(&mut self, now: Micros) -> Pwm {
        self.tick_timed(now, &mut || 0)
    }

    /// As [`Firmware::tick`], timing the controller's loops with the board's stopwatch
    /// (`Controller::tick_timed`; read back with `controller().loops_run()`).
    pub fn tick_timed(&mut self, now: Micros, lap: &mut dyn FnMut() -> u32) -> Pwm {
        self.now = now;
        self.supervise(now);
        let pwm = self.controller.tick_timed(now, lap);
        if let Some(cycle) = self.downlink.cycle_due(now) {
            self.telemetry_cycle(cycle, now);
        }
        pwm
    }

    /// Failsafes and the automatic transitions, then the controller mode for the state.
    fn supervise(&mut self, now: Micros) {
        let status = self.controller.status();
        if self.fsm.state() == FlightMode::Tracking && status.vision_valid {
            self.vision_seen = true;
        }
        let min_cell = status
            .cells_v
            .iter()
            .copied()
            .filter(|v| *v > 0.0)
            .reduce(Real::min);
        let verdict = self.monitor.evaluate(&failsafe::Inputs {
            now,
            state: self.fsm.state(),
            last_uplink: self.commands.last_uplink,
            last_manual_ref: self.manual.last,
            min_cell_v: min_cell,
            vision_valid: status.vision_valid,
            vision_expected: self.vision_seen
                || status.height_setpoint_m >= self.params.tracking_height_m - CLIMB_DONE_M,
            last_imu: self.last_imu,
        });
        self.flags = verdict.flags;
        self.flags.set(Failsafe::KILLED, self.killed);
        if verdict.motor_test_off && self.motor_test.enabled {
            self.stop_motor_test();
        }
        if let Some(t) = self.motor_test.last_command
            && now.secs_since(t) > MOTOR_TEST_HOLD_S
        {
            self.motor_test.outputs = [1000; 6];
            self.motor_test.last_command = None;
        }
        if self.step_test.ends(now, self.fsm.state()) {
            self.controller.set_step(None);
        }
        if self.override_mode.is_some() {
            return;
        }
        let state = self.fsm.state();
        if verdict.land
            && matches!(
                state,
                FlightMode::Tracking
                    | FlightMode::Manual
                    | FlightMode::Preflight
                    | FlightMode::Armed
            )
        {
            // Still on the floor: stop there.
            let to = if matches!(state, FlightMode::Preflight | FlightMode::Armed) {
                FlightMode::Ground
            } else {
                FlightMode::Landing
            };
            self.enter(to, now);
        }
        let t_in = self.fsm.time_in_state(now.0);
        match self.fsm.state() {
            FlightMode::Ground => {
                let mode = if self.motor_test.enabled {
                    ControlMode::Direct(self.motor_test.outputs)
                } else {
                    ControlMode::Off
                };
                self.controller.set_mode(mode);
            }
            FlightMode::Armed => {
                // Idle: the lowest output at which every motor turns, no controller.
                let idle = math::round(self.params.pwm_min_flying).clamp(1000.0, 2000.0) as u16;
                self.controller.set_mode(ControlMode::Direct([idle; 6]));
                if t_in >= ARMED_TIMEOUT_S {
                    self.enter(FlightMode::Ground, now);
                }
            }
            FlightMode::Preflight => {
                let frac = (t_in / self.params.preflight_ramp_s).min(1.0);
                let collective = 1000.0 + (self.params.preflight_pwm - 1000.0) * frac;
                self.controller
                    .set_mode(ControlMode::Attitude(AttitudeCommand {
                        roll_deg: 0.0,
                        pitch_deg: 0.0,
                        yaw_rate_dps: 0.0,
                        collective_us: collective,
                    }));
                if frac >= 1.0 {
                    self.enter(FlightMode::Tracking, now);
                }
            }
            FlightMode::Tracking => self.controller.set_mode(ControlMode::Hold(HoldSetpoint {
                north_m: -self.distance_m,
                east_m: 0.0,
                height_m: self.params.tracking_height_m,
                vertical_rate_mps: Real::INFINITY,
            })),
            FlightMode::Landing => {
                self.controller.set_mode(ControlMode::Hold(HoldSetpoint {
                    north_m: -self.distance_m,
                    east_m: 0.0,
                    height_m: -0.5, // below the floor: keep descending until touchdown
                    vertical_rate_mps: self.params.landing_descent_mps,
                }));
                if self.touchdown.touched_down() {
                    self.enter(FlightMode::Ground, now);
                }
            }
            FlightMode::Manual => {
                let m = self.manual;
                let level = verdict.manual_level;
                let held = self.controller.status().collective_us;
                self.controller
                    .set_mode(ControlMode::Attitude(AttitudeCommand {
                        roll_deg: if level { 0.0 } else { m.roll_deg },
                        pitch_deg: if level { 0.0 } else { m.pitch_deg },
                        yaw_rate_dps: if level { 0.0 } else { m.yaw_rate_dps },
                        collective_us: if level {
                            held
                        } else {
                            m.throttle_us.unwrap_or(held)
                        },
                    }));
            }
        }
    }

    /// Enter a state with its entry action.
    pub(crate) fn enter(&mut self, to: FlightMode, now: Micros) {
        match to {
            FlightMode::Ground => {
                self.controller.set_mode(ControlMode::Off);
                self.touchdown.reset();
            }
            FlightMode::Preflight => {
                self.killed = false;
                self.distance_m = self.params.tracking_distance_m;
                self.touchdown.forget_range();
            }
            FlightMode::Manual | FlightMode::Armed => self.killed = false,
            FlightMode::Landing => {
                // Still the state landed from: a landing right after the take-off.
                let fresh = self.fsm.state() == FlightMode::Tracking
                    && self.fsm.time_in_state(now.0) < touchdown::FRESH_TRACKING_S;
                self.touchdown.restart_count(fresh);
            }
            FlightMode::Tracking => self.vision_seen = false,
        }
        self.fsm.force(to, now.0);
    }

    pub(crate) fn kill(&mut self, now: Micros) {
        self.override_mode = None;
        self.killed = true;
        self.stop_motor_test();
        self.enter(FlightMode::Ground, now);
    }

    pub(crate) fn stop_motor_test(&mut self) {
        self.motor_test = MotorTest::default();
    }

    /// Push an acknowledgement ahead of the telemetry.
    pub(crate) fn ack(&mut self, id: TokenId, value: i32) {
        self.downlink.ack(id, value, self.now);
    }

    /// Measured downlink load over the last second, percent of capacity.
    pub fn load_pct(&self) -> f64 {
        self.downlink.load_pct()
    }

    fn telemetry_cycle(&mut self, cycle: u64, now: Micros) {
        self.downlink.push_telemetry(
            TokenId::Clock,
            (now.as_millis() % (i32::MAX as u64)) as i32,
            now,
        );
        let plan = self.downlink.plan().clone();
        for tier in Tier::ALL {
            if !cycle.is_multiple_of(u64::from(plan.every[tier as usize])) {
                continue;
            }
            for id in telemetry::tokens(tier) {
                // One at a time: `tl` counts the frames queued before it in this cycle.
                let v = downlink::wire_value(self, id);
                self.downlink.push_telemetry(id, v, now);
            }
        }
        // Last: what the link has left after the tiers.
        if plan
            .optional_every
            .is_some_and(|e| cycle.is_multiple_of(u64::from(e)))
        {
            for id in telemetry::optional() {
                let v = downlink::wire_value(self, id);
                self.downlink.push_telemetry(id, v, now);
            }
        }
    }

    pub fn manual_refs(&self) -> &ManualRefs {
        &self.manual
    }

    pub(crate) fn manual_mut(&mut self) -> &mut ManualRefs {
        &mut self.manual
    }

    pub(crate) fn motor_test_mut(&mut self) -> &mut MotorTest {
        &mut self.motor_test
    }

    pub(crate) fn set_distance(&mut self, d: Real) {
        self.distance_m = d.clamp(self.params.distance_min_m, self.params.distance_max_m);
    }

    pub(crate) fn fsm(&self) -> &Fsm {
        &self.fsm
    }

    /// What the vehicle judges its commands on, now; reported in `fp`. Every bit needs
    /// a valid, fresh measurement: nothing is assumed at boot.
    pub fn readiness(&self) -> Readiness {
        let now = self.now;
        let flags = self.flags;
        let battery = self.battery.ok_to_start(now)
            && !flags.contains(Failsafe::BATTERY_LOW)
            && !flags.contains(Failsafe::BATTERY_CRITICAL);
        let imu_fresh = self
            .last_imu
            .is_some_and(|t| now.secs_since(t) <= failsafe::SENSOR_TIMEOUT_S);
        let sensors = imu_fresh
            && self.controller.ahrs().is_initialised()
            && !flags.contains(Failsafe::SENSOR_FAULT);
        let heartbeat = self
            .commands
            .last_heartbeat
            .is_some_and(|t| now.secs_since(t) <= failsafe::LINK_TIMEOUT_S);
        Readiness::empty()
            .with(Readiness::BATTERY_OK, battery)
            .with(Readiness::SENSORS_OK, sensors)
            .with(Readiness::HEARTBEAT, heartbeat)
            .with(Readiness::MOTORS_IDLE, !self.motor_test.enabled)
            .with(Readiness::TARGET, self.controller.status().vision_valid)
    }

    /// The preconditions of the command contract, from [`Firmware::readiness`] — the
    /// same function the station applies to the `fp` it receives.
    pub fn preconditions(&self) -> Preconditions {
        Preconditions::judge(Some(self.readiness()), true)
    }

    pub(crate) fn params_ref(&self) -> &FirmwareParams {
        &self.params
    }
}
