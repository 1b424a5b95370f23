//! The flight controller as the vehicle sees it: samples and uplink bytes in, PWM and
//! downlink bytes out, and a few values for the logs. Two implement it: the firmware
//! in this process ([`Firmware`]), and the `hexa-fc` image on an emulated Cortex-M4
//! ([`crate::pil::QemuFc`]), so `run`, `serve` and `pty` fly either.

use hexa_protocol::{Failsafe, FlightMode};
use nalgebra::Matrix3;

use crate::clock::Micros;
use crate::firmware::Firmware;
use crate::hal::{Pwm, Sample};

/// What the vehicle's logs and its onboard computer read off the flight controller
/// after a step (on hardware: what it tells the onboard computer over their link).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FcReport {
    pub state: FlightMode,
    pub failsafe: Failsafe,
    /// The attitude estimate: roll, pitch, yaw, degrees.
    pub attitude_deg: [f64; 3],
    /// The same as a rotation, body → NED (the gesture recogniser levels with it).
    pub attitude: Matrix3<f64>,
    /// Distance behind the target being held, m.
    pub distance_setpoint_m: f64,
}

impl Default for FcReport {
    fn default() -> FcReport {
        FcReport {
            state: FlightMode::Ground,
            failsafe: Failsafe::empty(),
            attitude_deg: [0.0; 3],
            attitude: Matrix3::identity(),
            distance_setpoint_m: 0.0,
        }
    }
}

pub trait FlightController {
    /// Bytes from the station reach the flight controller's UART at `now`.
    fn receive(&mut self, bytes: &[u8], now: Micros);

    /// One step ending at `now`, `dt` seconds long: `samples` arrive, the due loops
    /// run, and the ground UART sends for `dt`, appending its bytes to `tx`. Returns
    /// the motor outputs for the next step.
    fn step(&mut self, now: Micros, dt: f64, samples: &[Sample], tx: &mut Vec<u8>) -> Pwm;

    /// State, failsafes and estimates as of the last step.
    fn report(&self) -> FcReport;

    /// Downlink frames dropped by the UART's queues so far.
    fn dropped_frames(&self) -> u64;

    /// Why the flight controller stopped answering, if it did (an emulator that
    /// exited, a link that broke): its outputs are then [`crate::hal::PWM_OFF`].
    fn failure(&self) -> Option<String> {
        None
    }
}

impl FlightController for Firmware {
    fn receive(&mut self, bytes: &[u8], now: Micros) {
        self.on_uplink(bytes, now);
    }

    fn step(&mut self, now: Micros, dt: f64, samples: &[Sample], tx: &mut Vec<u8>) -> Pwm {
        for s in samples {
            self.on_sample(s);
        }
        let pwm = self.tick(now);
        self.transmit(dt, &mut |b| tx.extend_from_slice(b));
        pwm
    }

    fn report(&self) -> FcReport {
        FcReport {
            state: self.state(),
            failsafe: self.failsafe(),
            attitude_deg: self.status().attitude_deg,
            attitude: *self.controller().ahrs().rotation(),
            distance_setpoint_m: self.distance_setpoint_m(),
        }
    }

    fn dropped_frames(&self) -> u64 {
        Firmware::dropped_frames(self)
    }
}
