//! Position and velocity between vision frames.
//!
//! Vision arrives at 30 Hz, 60 ms late; the accelerometer at 130 Hz. Each axis runs a
//! second-order complementary filter: the state is propagated with the earth-frame
//! acceleration and pulled towards each measurement, compared with the state *at the
//! moment the frame was exposed* (a short history), so the latency costs no phase.
//! Height above the floor comes the same way from the tilt-compensated ultrasonic range.

use crate::real::{PI, Real};
use nalgebra::Vector3;

use crate::clock::Micros;

/// One axis: position and velocity, corrected by measurements with gains `l1`
/// (1/s) and `l2` (1/s²) — natural frequency √l2, damping l1 / (2√l2).
#[derive(Debug, Clone, Copy)]
struct Axis {
    p: Real,
    v: Real,
    l1: Real,
    l2: Real,
}

impl Axis {
    fn new(natural_hz: Real, damping: Real) -> Axis {
        let w = 2.0 * PI * natural_hz;
        Axis {
            p: 0.0,
            v: 0.0,
            l1: 2.0 * damping * w,
            l2: w * w,
        }
    }

    fn predict(&mut self, a: Real, dt: Real) {
        self.p += self.v * dt + 0.5 * a * dt * dt;
        self.v += a * dt;
    }

    /// Apply an innovation measured over an interval `dt_meas`; returns the position shift.
    fn correct(&mut self, innovation: Real, dt_meas: Real) -> Real {
        let k1 = (self.l1 * dt_meas).min(1.0);
        let dp = k1 * innovation;
        self.p += dp;
        self.v += self.l2 * dt_meas * innovation;
        dp
    }
}

const HISTORY: usize = 64;

/// Relative position (vehicle − target, NED) and height above the floor.
#[derive(Debug, Clone)]
pub struct PositionEstimator {
    rel: [Axis; 3],
    height: Axis,
    /// (time, relative position) after each prediction, for delayed fusion.
    history: heapless::Vec<(Micros, Vector3<Real>), HISTORY>,
    next: usize,
    last_vision: Option<Micros>,
    last_height: Option<Micros>,
    vision_valid: bool,
}

/// Seconds since the last frame's exposure before the relative position is unknown.
/// 15 frames at 30 fps: a few dropped or missed frames are bridged by the accelerometer
/// (with 2 mg of residual bias the coast errs by 2.5 mm in 0.5 s), and it is well inside
/// the vision-lost failsafe's 1 s, so the failsafe acts on an honest flag.
pub const VISION_TIMEOUT_S: Real = 0.5;

impl PositionEstimator {
    /// Filters of the given bandwidths, Hz.
    pub fn new(vision_hz: Real, height_hz: Real) -> PositionEstimator {
        PositionEstimator {
            rel: [Axis::new(vision_hz, 0.8); 3],
            height: Axis::new(height_hz, 0.9),
            history: heapless::Vec::new(),
            next: 0,
            last_vision: None,
            last_height: None,
            vision_valid: false,
        }
    }

    /// Propagate with the earth-frame acceleration (m/s², NED, gravity removed).
    ///
    /// The relative position coasts on the accelerometer only while the last frame is
    /// fresh. Past the timeout nobody has measured it: integrating on would walk a
    /// vehicle standing on the ground to the ±10 m clamp within half an hour (the
    /// accelerometer's residual bias, twice integrated), so it is held where it was last
    /// seen, with no velocity, and reported unknown until the next frame.
    pub fn predict(&mut self, t: Micros, accel_ned: &Vector3<Real>, dt: Real) {
        if let Some(t0) = self.last_vision {
            self.vision_valid = t.secs_since(t0) < VISION_TIMEOUT_S;
        }
        if self.vision_valid {
            for (axis, a) in self.rel.iter_mut().zip(accel_ned.iter()) {
                axis.predict(*a, dt);
            }
        } else {
            for axis in self.rel.iter_mut() {
                axis.v = 0.0;
            }
        }
        self.height.predict(-accel_ned.z, dt);
        let entry = (t, self.relative());
        if self.history.len() < HISTORY {
            // Below HISTORY, the capacity: there is room.
            let _ = self.history.push(entry);
        } else {
            self.history[self.next] = entry;
            self.next = (self.next + 1) % HISTORY;
        }
    }

    /// A vision measurement of the relative position, taken at `exposed`.
    pub fn on_vision(&mut self, exposed: Micros, measured: &Vector3<Real>) {
        let dt_meas = match self.last_vision {
            Some(t0) => exposed.secs_since(t0).clamp(0.0, 0.2),
            None => 0.0,
        };
        let first = !self.vision_valid;
        self.last_vision = Some(exposed);
        if first {
            // (Re)acquisition: jump to the measurement rather than swing towards it.
            for (axis, m) in self.rel.iter_mut().zip(measured.iter()) {
                axis.p = *m;
                axis.v = 0.0;
            }
            for h in self.history.iter_mut() {
                h.1 = *measured;
            }
            self.vision_valid = true;
            return;
        }
        let then = self
            .history
            .iter()
            .min_by_key(|(t, _)| t.0.abs_diff(exposed.0))
            .map(|(_, p)| *p)
            .unwrap_or_else(|| self.relative());
        let innovation = measured - then;
        let mut shift = Vector3::zeros();
        for k in 0..3 {
            shift[k] = self.rel[k].correct(innovation[k], dt_meas);
        }
        // Later history entries move with the state, so the next frame compares fairly.
        for h in self.history.iter_mut().filter(|h| h.0 >= exposed) {
            h.1 += shift;
        }
    }

    /// Height above the floor from the ultrasonic range along body z and the tilt.
    pub fn on_height(&mut self, t: Micros, height_m: Real) {
        let dt_meas = match self.last_height {
            Some(t0) => t.secs_since(t0).clamp(0.0, 0.2),
            None => 0.05,
        };
        self.last_height = Some(t);
        let innovation = height_m - self.height.p;
        self.height.correct(innovation, dt_meas);
    }

    /// On the ground with motors off the height is zero, whatever the sensors say.
    pub fn on_ground(&mut self) {
        self.height.p = 0.0;
        self.height.v = 0.0;
    }

    pub fn relative(&self) -> Vector3<Real> {
        Vector3::new(self.rel[0].p, self.rel[1].p, self.rel[2].p)
    }

    pub fn relative_velocity(&self) -> Vector3<Real> {
        Vector3::new(self.rel[0].v, self.rel[1].v, self.rel[2].v)
    }

    pub fn height(&self) -> Real {
        self.height.p
    }

    pub fn climb_rate(&self) -> Real {
        self.height.v
    }

    pub fn vision_valid(&self) -> bool {
        self.vision_valid
    }

    pub fn last_vision(&self) -> Option<Micros> {
        self.last_vision
    }
}
