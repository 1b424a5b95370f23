//! What the MCU reports of its own work: SysTick counts per loop, turned into guest
//! instructions (under `-icount shift=0` one instruction is a nanosecond of virtual
//! time, so a count is 10⁹ / core_hz instructions: 40 on the mps2, about 6 on the
//! F405), and the wall time the exchange took.

use std::time::Duration;

use crate::vehicle::PLANT_STEP_US;

/// Counts of one kind of work on the MCU: how often, in all, and the dearest.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Cost {
    pub n: u64,
    pub counts: u64,
    pub max: u32,
}

impl Cost {
    pub(crate) fn add(&mut self, counts: u32) {
        self.n += 1;
        self.counts += u64::from(counts);
        self.max = self.max.max(counts);
    }
}

/// Loop costs measured on the emulated MCU, in SysTick counts.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LoopCosts {
    /// Guest instructions per SysTick count (from the core clock the MCU reported).
    pub instructions_per_count: f64,
    /// The 150 Hz attitude step: estimator, position prediction, attitude PID, mixer.
    pub attitude: Cost,
    /// The 30 Hz position step: the position PID.
    pub position: Cost,
    /// Whole ticks: supervision, the loops due, the telemetry schedule.
    pub tick: Cost,
    /// Samples handed over, and the counts spent taking them in (per tick).
    pub samples: u64,
    pub sample_counts: u64,
    /// Deepest stack the MCU reported, bytes.
    pub stack_peak: u32,
    /// Ticks exchanged, and the wall time they took (send, the MCU's step, answer).
    pub exchanged: u64,
    pub wall: Duration,
    /// Bytes the exchange moved each way (frames whole).
    pub bytes_to_fc: u64,
    pub bytes_from_fc: u64,
}

impl LoopCosts {
    /// Mean instructions per occurrence (`None` if it never ran).
    pub fn mean_instructions(&self, c: &Cost) -> Option<f64> {
        (c.n > 0).then(|| c.counts as f64 * self.instructions_per_count / c.n as f64)
    }

    /// The dearest occurrence, instructions.
    pub fn max_instructions(&self, c: &Cost) -> u64 {
        (f64::from(c.max) * self.instructions_per_count).round() as u64
    }

    /// Instructions to take in one sample.
    pub fn sample_instructions(&self) -> Option<f64> {
        (self.samples > 0)
            .then(|| self.sample_counts as f64 * self.instructions_per_count / self.samples as f64)
    }

    /// Simulated seconds per wall second of exchange.
    pub fn real_time_factor(&self) -> f64 {
        let sim = self.exchanged as f64 * PLANT_STEP_US as f64 * 1e-6;
        sim / self.wall.as_secs_f64().max(1e-9)
    }

    /// Mean wall time of one exchange.
    pub fn wall_per_tick(&self) -> Duration {
        self.wall / u32::try_from(self.exchanged.max(1)).unwrap_or(u32::MAX)
    }
}
