//! Second-order Butterworth low-pass over `N` channels, for a time constant τ.
//!
//! The cut-off is √2/(2πτ), so that slow signals pass as through a first-order filter of
//! time constant τ while fast ones fall off at −40 dB/decade instead of −20: the
//! attitude filter leans on that slope to average linear acceleration out. The
//! coefficients (bilinear transform) follow the step length, so stamps may jitter.
//! For the first τ seconds the output is the running mean of the input, and the filter
//! then starts in steady state at that mean: a noisy first sample cannot ring.

use crate::real::{Real, narrow, wide};

/// The filter's own arithmetic. `f64` on the MCU too: with τ = 3 s at 150 Hz its poles
/// sit 10⁻⁵ from the unit circle, where `f32` coefficients and state err by percent in
/// the DC gain (VQF keeps these states in double in its float build for the same
/// reason). Fourteen channels at 150 Hz: the cost is measured in docs/PERFORMANCE.md.
type Acc = f64;

const PI: Acc = core::f64::consts::PI;
const SQRT_2: Acc = core::f64::consts::SQRT_2;
/// How far the step may move before the coefficients are computed again (relative).
const DT_TOLERANCE: Acc = 0.01;

#[derive(Debug, Clone)]
pub struct LowPass2<const N: usize> {
    tau: Acc,
    coeffs: Option<Coeffs>,
    state: [[Acc; 2]; N],
    warmup: Option<Warmup<N>>,
    out: [Acc; N],
}

#[derive(Debug, Clone, Copy)]
struct Coeffs {
    dt: Acc,
    b: [Acc; 3],
    a: [Acc; 2],
}

#[derive(Debug, Clone, Copy)]
struct Warmup<const N: usize> {
    elapsed: Acc,
    sum: [Acc; N],
    count: u32,
}

impl<const N: usize> LowPass2<N> {
    /// τ ≤ 0 passes the input through unchanged.
    pub fn new(tau_s: Real) -> LowPass2<N> {
        LowPass2 {
            tau: wide(tau_s),
            coeffs: None,
            state: [[0.0; 2]; N],
            warmup: Some(Warmup {
                elapsed: 0.0,
                sum: [0.0; N],
                count: 0,
            }),
            out: [0.0; N],
        }
    }

    /// Forget the past: the next inputs are averaged afresh, as after `new`.
    pub fn restart(&mut self) {
        self.warmup = Some(Warmup {
            elapsed: 0.0,
            sum: [0.0; N],
            count: 0,
        });
    }

    /// The latest output (zeros before the first input).
    pub fn value(&self) -> [Real; N] {
        self.out.map(narrow)
    }

    /// Feed one sample taken `dt` seconds after the previous one.
    pub fn update(&mut self, x: [Real; N], dt: Real) -> [Real; N] {
        let (x, dt) = (x.map(wide), wide(dt));
        if self.tau <= 0.0 {
            self.out = x;
            return self.value();
        }
        if let Some(w) = &mut self.warmup {
            w.elapsed += dt.max(0.0);
            w.count += 1;
            for (s, v) in w.sum.iter_mut().zip(x) {
                *s += v;
            }
            let mean = w.sum.map(|s| s / Acc::from(w.count));
            self.out = mean;
            if w.elapsed >= self.tau {
                self.warmup = None;
                self.start_at(mean, dt);
            }
            return self.value();
        }
        let Some(c) = self.coeffs_for(dt) else {
            return self.value(); // a zero step changes nothing
        };
        for ((s, v), y) in self.state.iter_mut().zip(x).zip(self.out.iter_mut()) {
            // Direct form II transposed.
            let out = c.b[0] * v + s[0];
            s[0] = c.b[1] * v - c.a[0] * out + s[1];
            s[1] = c.b[2] * v - c.a[1] * out;
            *y = out;
        }
        self.value()
    }

    /// Put the filter in steady state at `x` (output `x` for a constant input `x`).
    fn start_at(&mut self, x: [Acc; N], dt: Acc) {
        let Some(c) = self.coeffs_for(dt.max(1e-4)) else {
            return;
        };
        for (s, v) in self.state.iter_mut().zip(x) {
            s[1] = (c.b[2] - c.a[1]) * v;
            s[0] = (c.b[1] - c.a[0]) * v + s[1];
        }
        self.out = x;
    }

    fn coeffs_for(&mut self, dt: Acc) -> Option<Coeffs> {
        if dt <= 0.0 || !dt.is_finite() {
            return None;
        }
        match self.coeffs {
            Some(c) if (dt - c.dt).abs() <= DT_TOLERANCE * c.dt => Some(c),
            _ => {
                let c = butterworth(self.tau, dt);
                self.coeffs = Some(c);
                Some(c)
            }
        }
    }
}

fn butterworth(tau: Acc, dt: Acc) -> Coeffs {
    let fc = SQRT_2 / (2.0 * PI * tau);
    // Pre-warped: keep the cut-off below Nyquist even for long steps.
    let c = libm::tan(PI * (fc * dt).min(0.49));
    let d = c * c + SQRT_2 * c + 1.0;
    let b0 = c * c / d;
    Coeffs {
        dt,
        b: [b0, 2.0 * b0, b0],
        a: [2.0 * (c * c - 1.0) / d, (1.0 - SQRT_2 * c + c * c) / d],
    }
}

/// Gain of a first-order step towards a target with time constant τ over `dt`.
pub fn gain_from_tau(tau: Real, dt: Real) -> Real {
    if tau < 0.0 {
        0.0
    } else if tau == 0.0 {
        1.0
    } else {
        1.0 - crate::real::exp(-dt.max(0.0) / tau)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn passes_a_constant_and_settles_on_a_step() {
        let mut f = LowPass2::<1>::new(1.0);
        let dt = 0.01;
        for _ in 0..200 {
            assert!((f.update([2.0], dt)[0] - 2.0).abs() < 1e-12);
        }
        // A step to 3: first-order-like settling, no more than a few % overshoot.
        let mut peak = 0.0f64;
        let mut at_tau = 0.0;
        for k in 0..2000 {
            let y = f.update([3.0], dt)[0];
            peak = peak.max(y);
            if k == 99 {
                at_tau = y;
            }
        }
        assert!((f.value()[0] - 3.0).abs() < 1e-6);
        assert!(peak < 3.0 + 0.05, "overshoot {peak}");
        assert!(at_tau > 2.3 && at_tau < 2.9, "after τ: {at_tau}");
    }

    #[test]
    fn averages_while_warming_up() {
        let mut f = LowPass2::<2>::new(1.0);
        assert_eq!(f.update([1.0, -1.0], 0.0), [1.0, -1.0]);
        assert_eq!(f.update([3.0, 1.0], 0.1), [2.0, 0.0]);
    }

    #[test]
    fn attenuates_fast_motion_at_forty_db_per_decade() {
        // τ = 3 s: cut-off 0.075 Hz; a 3 Hz shake (40× above) must come out below 1e-3.
        let mut f = LowPass2::<1>::new(3.0);
        let dt = 1.0 / 285.7;
        let mut worst = 0.0f64;
        for k in 0..(60.0 / dt) as usize {
            let t = k as Real * dt;
            let y = f.update([(2.0 * PI * 3.0 * t).sin()], dt)[0];
            if t > 30.0 {
                worst = worst.max(y.abs());
            }
        }
        assert!(worst < 1e-3, "{worst}");
    }
}
