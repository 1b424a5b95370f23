//! Sensor preprocessing (thesis §3.3, Fig 3.12 tiers 1–2): the two MPU9250 boards are
//! averaged, the accelerometer is smoothed by an average filter, the magnetometer's
//! hard iron is removed by min/max centring and the field is low-pass filtered.

use crate::params::MAX_ACCEL_AVERAGE_LEN;
use crate::real::Real;
use nalgebra::Vector3;

use crate::clock::Micros;
use crate::hal::{Board, MAG_UT_PER_COUNT};

/// Latest reading of each board, averaged.
#[derive(Debug, Clone, Default)]
pub struct BoardPair {
    latest: [Option<Vector3<Real>>; 2],
}

impl BoardPair {
    pub fn put(&mut self, board: Board, v: Vector3<Real>) {
        if let Some(slot) = self.latest.get_mut(usize::from(board)) {
            *slot = Some(v);
        }
    }

    /// Mean of the boards that have reported (one board keeps the vehicle flying).
    pub fn mean(&self) -> Option<Vector3<Real>> {
        match self.latest {
            [Some(a), Some(b)] => Some((a + b) * 0.5),
            [Some(a), None] | [None, Some(a)] => Some(a),
            [None, None] => None,
        }
    }
}

/// Moving average of the last `len` averaged accelerometer readings.
#[derive(Debug, Clone)]
pub struct AverageFilter {
    ring: heapless::Vec<Vector3<Real>, MAX_ACCEL_AVERAGE_LEN>,
    next: usize,
    filled: usize,
    sum: Vector3<Real>,
}

impl AverageFilter {
    pub fn new(len: usize) -> AverageFilter {
        AverageFilter {
            ring: (0..len.clamp(1, MAX_ACCEL_AVERAGE_LEN))
                .map(|_| Vector3::zeros())
                .collect(),
            next: 0,
            filled: 0,
            sum: Vector3::zeros(),
        }
    }

    pub fn push(&mut self, v: Vector3<Real>) {
        self.sum -= self.ring[self.next];
        self.ring[self.next] = v;
        self.sum += v;
        self.next = (self.next + 1) % self.ring.len();
        self.filled = (self.filled + 1).min(self.ring.len());
        // Re-sum now and then so rounding in the running sum cannot accumulate.
        if self.next == 0 {
            self.sum = self.ring.iter().sum();
        }
    }

    pub fn value(&self) -> Option<Vector3<Real>> {
        (self.filled > 0).then(|| self.sum / self.filled as Real)
    }
}

/// Hard-iron removal by min/max centring (thesis §3.3.2). Starts from the stored
/// calibration and switches to its own once every axis has seen a full turn.
#[derive(Debug, Clone)]
pub struct HardIron {
    stored: Vector3<Real>,
    min: Vector3<Real>,
    max: Vector3<Real>,
}

/// Span (counts) every axis must cover before the live estimate replaces the stored
/// one: about 1.2× the Earth's field, i.e. most of a turn about each axis.
const CALIBRATION_SPAN_COUNTS: Real = 650.0;

impl HardIron {
    pub fn new(stored_counts: [Real; 3]) -> HardIron {
        HardIron {
            stored: Vector3::from(stored_counts),
            min: Vector3::repeat(Real::INFINITY),
            max: Vector3::repeat(Real::NEG_INFINITY),
        }
    }

    pub fn observe(&mut self, raw: &Vector3<Real>) {
        self.min = self.min.inf(raw);
        self.max = self.max.sup(raw);
    }

    pub fn offset(&self) -> Vector3<Real> {
        let span = self.max - self.min;
        if span.min() >= CALIBRATION_SPAN_COUNTS {
            (self.max + self.min) * 0.5
        } else {
            self.stored
        }
    }
}

/// First-order low-pass filter with the time step taken from sample stamps.
#[derive(Debug, Clone)]
pub struct LowPass {
    tau: Real,
    state: Option<(Micros, Vector3<Real>)>,
}

impl LowPass {
    pub fn new(tau_s: Real) -> LowPass {
        LowPass {
            tau: tau_s,
            state: None,
        }
    }

    pub fn update(&mut self, t: Micros, v: Vector3<Real>) -> Vector3<Real> {
        let out = match self.state {
            Some((t0, y)) => {
                let dt = t.secs_since(t0).max(0.0);
                let a = dt / (self.tau + dt);
                y + (v - y) * a
            }
            None => v,
        };
        self.state = Some((t, out));
        out
    }

    pub fn value(&self) -> Option<Vector3<Real>> {
        self.state.map(|(_, v)| v)
    }
}

/// Gyro bias learnt while the vehicle stands still: the mean rate at rest is the bias.
/// An exponential average with a time constant of `RESTING_BIAS_TAU_S`; frozen in
/// flight, where the attitude filter's integrator takes over what is left.
#[derive(Debug, Clone, Default)]
pub struct RestBias {
    bias: Vector3<Real>,
    weight: Real,
}

const RESTING_BIAS_TAU_S: Real = 2.0;

impl RestBias {
    /// A raw averaged gyro reading (°/s) taken at rest, `dt` seconds after the last.
    pub fn learn(&mut self, raw_dps: &Vector3<Real>, dt: Real) {
        // Running mean at first, then an exponential average.
        self.weight = (self.weight + dt).min(RESTING_BIAS_TAU_S);
        let a = if self.weight > 0.0 {
            dt / self.weight
        } else {
            1.0
        };
        self.bias += (raw_dps - self.bias) * a.min(1.0);
    }

    pub fn bias_dps(&self) -> Vector3<Real> {
        self.bias
    }
}

/// Tier 1–2 of the thesis's software: raw samples in, filtered physical values out.
#[derive(Debug, Clone)]
pub struct Imu {
    pub gyro: BoardPair,
    accel_raw: BoardPair,
    accel: AverageFilter,
    hard_iron: HardIron,
    mag: LowPass,
}

impl Imu {
    pub fn new(accel_len: usize, mag_tau_s: Real, hard_iron_counts: [Real; 3]) -> Imu {
        Imu {
            gyro: BoardPair::default(),
            accel_raw: BoardPair::default(),
            accel: AverageFilter::new(accel_len),
            hard_iron: HardIron::new(hard_iron_counts),
            mag: LowPass::new(mag_tau_s),
        }
    }

    pub fn on_gyro(&mut self, board: Board, dps: [Real; 3]) {
        self.gyro.put(board, Vector3::from(dps));
    }

    pub fn on_accel(&mut self, board: Board, g: [Real; 3]) {
        self.accel_raw.put(board, Vector3::from(g));
        if let Some(mean) = self.accel_raw.mean() {
            self.accel.push(mean);
        }
    }

    pub fn on_mag(&mut self, t: Micros, counts: [Real; 3]) {
        let raw = Vector3::from(counts);
        self.hard_iron.observe(&raw);
        let ut = (raw - self.hard_iron.offset()) * MAG_UT_PER_COUNT;
        self.mag.update(t, ut);
    }

    /// Body rate as the boards report it (averaged), °/s; the attitude filter removes
    /// the bias it learnt at rest.
    pub fn gyro_dps(&self) -> Option<Vector3<Real>> {
        self.gyro.mean()
    }

    /// Smoothed specific force, g.
    pub fn accel_g(&self) -> Option<Vector3<Real>> {
        self.accel.value()
    }

    /// Hard-iron corrected, low-passed field, µT.
    pub fn mag_ut(&self) -> Option<Vector3<Real>> {
        self.mag.value()
    }

    pub fn hard_iron_offset(&self) -> Vector3<Real> {
        self.hard_iron.offset()
    }
}
