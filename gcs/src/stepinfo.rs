//! Step-response metrics with python-control's `step_info` conventions: rise time from
//! 10 % to 90 % of the final value, settling time to within 2 % of it (from the start),
//! overshoot in percent of the final value, peak and its time, steady-state value.
//!
//! For a transfer function the response is computed exactly (the matrix exponential of
//! the augmented state-space model) and every crossing is found by bisection, so the
//! figures do not depend on a time grid — python-control's default grid misses the
//! rise time of the thesis's Y plant by about 13 %. For a sampled signal, crossings are
//! interpolated linearly between samples.
//!
//! The metrics belong to the tuning assistant ([`crate::tuning`]) and `hexa-gcs stepinfo`;
//! the vehicle crate does not depend on them.

use nalgebra::{DMatrix, DVector};

/// The metrics of one step response (times in the signal's units, usually seconds).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepInfo {
    pub rise_time: f64,
    pub settling_time: f64,
    pub overshoot_pct: f64,
    pub peak: f64,
    pub peak_time: f64,
    pub steady_state: f64,
}

pub const RISE_LIMITS: (f64, f64) = (0.1, 0.9);
/// Highest denominator degree accepted (the exact response costs a matrix exponential
/// of this size per evaluation).
pub const MAX_ORDER: usize = 12;
pub const SETTLING_THRESHOLD: f64 = 0.02;

#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StepError {
    #[error("the denominator must have a non-zero leading coefficient and degree ≥ 1")]
    BadDenominator,
    #[error("the numerator's degree exceeds the denominator's: not proper")]
    NotProper,
    #[error("unstable or marginally stable (pole at {0:.4}): no steady state")]
    Unstable(f64),
    #[error("the final value is zero: the metrics are undefined")]
    ZeroFinal,
    #[error("need at least two samples, in time order")]
    TooFewSamples,
    #[error("coefficients must be finite numbers")]
    NotFinite,
    #[error("denominator of degree {0}: at most {MAX_ORDER} is supported")]
    TooHighOrder(usize),
}

impl StepInfo {
    /// One `name value` line per metric, as `hexa-gcs stepinfo` prints them.
    pub fn lines(&self) -> String {
        format!(
            "rise_time_s {:.6}\nsettling_time_s {:.6}\novershoot_pct {:.6}\npeak {:.6}\npeak_time_s {:.6}\nsteady_state {:.6}\n",
            self.rise_time,
            self.settling_time,
            self.overshoot_pct,
            self.peak,
            self.peak_time,
            self.steady_state
        )
    }
}

/// A continuous transfer function num(s)/den(s), coefficients from the highest power.
#[derive(Debug, Clone)]
pub struct TransferFunction {
    a: DMatrix<f64>,
    b: DVector<f64>,
    c: DVector<f64>,
    d: f64,
}

impl TransferFunction {
    pub fn new(num: &[f64], den: &[f64]) -> Result<TransferFunction, StepError> {
        if num.iter().chain(den).any(|x| !x.is_finite()) {
            return Err(StepError::NotFinite);
        }
        let den: Vec<f64> = den.iter().copied().skip_while(|x| *x == 0.0).collect();
        let num: Vec<f64> = num.iter().copied().skip_while(|x| *x == 0.0).collect();
        if den.len() < 2 {
            return Err(StepError::BadDenominator);
        }
        if num.len() > den.len() {
            return Err(StepError::NotProper);
        }
        if den.len() - 1 > MAX_ORDER {
            return Err(StepError::TooHighOrder(den.len() - 1));
        }
        let n = den.len() - 1;
        let lead = den[0];
        let a_coef: Vec<f64> = den[1..].iter().map(|x| x / lead).collect();
        let mut b_coef = vec![0.0; n + 1];
        for (k, v) in num.iter().enumerate() {
            b_coef[n + 1 - num.len() + k] = v / lead;
        }
        // Controllable canonical form.
        let mut a = DMatrix::zeros(n, n);
        for i in 0..n.saturating_sub(1) {
            a[(i, i + 1)] = 1.0;
        }
        for j in 0..n {
            a[(n - 1, j)] = -a_coef[n - 1 - j];
        }
        let mut b = DVector::zeros(n);
        b[n - 1] = 1.0;
        let d = b_coef[0];
        let mut c = DVector::zeros(n);
        for j in 0..n {
            c[j] = b_coef[n - j] - a_coef[n - 1 - j] * d;
        }
        Ok(TransferFunction { a, b, c, d })
    }

    /// Exact step response at time t ≥ 0.
    pub fn step_at(&self, t: f64) -> f64 {
        let n = self.a.nrows();
        let mut m = DMatrix::zeros(n + 1, n + 1);
        m.view_mut((0, 0), (n, n)).copy_from(&(&self.a * t));
        m.view_mut((0, n), (n, 1)).copy_from(&(&self.b * t));
        let e = m.exp();
        let x = e.view((0, n), (n, 1)).clone_owned();
        self.c.dot(&x.column(0)) + self.d
    }

    /// The slowest decay rate of the poles (> 0 when stable).
    fn slowest_decay(&self) -> Result<f64, StepError> {
        let eig = self.a.clone().complex_eigenvalues();
        let mut slowest = f64::INFINITY;
        for l in eig.iter() {
            if l.re >= -1e-12 {
                return Err(StepError::Unstable(l.re));
            }
            slowest = slowest.min(-l.re);
        }
        Ok(slowest)
    }

    /// The step metrics, exact to the bisection tolerance.
    pub fn step_info(&self) -> Result<StepInfo, StepError> {
        let sigma = self.slowest_decay()?;
        let y_inf = {
            // Final value: C (−A)⁻¹ B + D.
            let inv = (-&self.a).try_inverse().ok_or(StepError::Unstable(0.0))?;
            self.c.dot(&(inv * &self.b)) + self.d
        };
        if y_inf.abs() < 1e-300 {
            return Err(StepError::ZeroFinal);
        }
        let t_end = 12.0 / sigma;
        let n = 20_000;
        let ts: Vec<f64> = (0..=n).map(|k| t_end * k as f64 / n as f64).collect();
        let ys: Vec<f64> = ts.iter().map(|&t| self.step_at(t)).collect();
        let f = |t: f64| self.step_at(t);
        let sgn = y_inf.signum();
        let cross = |level: f64| -> f64 {
            let target = level * y_inf;
            let k = ys
                .iter()
                .position(|&y| sgn * (y - target) >= 0.0)
                .unwrap_or(n);
            if k == 0 {
                return 0.0;
            }
            bisect(&f, ts[k - 1], ts[k], target, sgn)
        };
        let rise_time = cross(RISE_LIMITS.1) - cross(RISE_LIMITS.0);
        // Settling: the last time |y − y∞| = 2 % |y∞|.
        let band = SETTLING_THRESHOLD * y_inf.abs();
        let settling_time = match ys.iter().rposition(|&y| (y - y_inf).abs() >= band) {
            None => 0.0,
            Some(k) if k >= n => t_end,
            Some(k) => {
                let above = ys[k] > y_inf;
                let target = if above { y_inf + band } else { y_inf - band };
                bisect(&f, ts[k], ts[k + 1], target, if above { -1.0 } else { 1.0 })
            }
        };
        // Peak: the grid's largest |y|, refined by a golden-section search around it.
        let (k, _) = ys
            .iter()
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |acc, (i, &y)| {
                if y.abs() > acc.1 { (i, y.abs()) } else { acc }
            });
        let (lo, hi) = (ts[k.saturating_sub(1)], ts[(k + 1).min(n)]);
        let peak_time = golden_max(&|t| f(t).abs(), lo, hi);
        let peak = f(peak_time).abs().max(ys[k].abs());
        let overshoot = (sgn * f(peak_time) - y_inf.abs()).max(0.0) / y_inf.abs() * 100.0;
        Ok(StepInfo {
            rise_time,
            settling_time,
            overshoot_pct: overshoot,
            peak,
            peak_time,
            steady_state: y_inf,
        })
    }
}

/// The t in [a, b] where f crosses `target` going in direction `sgn`.
fn bisect(f: &dyn Fn(f64) -> f64, mut a: f64, mut b: f64, target: f64, sgn: f64) -> f64 {
    for _ in 0..80 {
        let m = 0.5 * (a + b);
        if sgn * (f(m) - target) >= 0.0 {
            b = m;
        } else {
            a = m;
        }
    }
    0.5 * (a + b)
}

fn golden_max(f: &dyn Fn(f64) -> f64, mut a: f64, mut b: f64) -> f64 {
    let g = 0.5 * (5f64.sqrt() - 1.0);
    for _ in 0..100 {
        let c = b - g * (b - a);
        let d = a + g * (b - a);
        if f(c) > f(d) { b = d } else { a = c }
    }
    0.5 * (a + b)
}

/// Metrics of a sampled response `y(t)` to a step applied at `t0`: times are measured
/// from `t0`, values relative to the value at `t0` (the signal before the step), the
/// final value is the last sample's.
pub fn from_samples(t: &[f64], y: &[f64], t0: f64) -> Result<StepInfo, StepError> {
    let start = t.partition_point(|&x| x < t0);
    let (t, y) = (
        &t[start..t.len().min(y.len())],
        &y[start..t.len().min(y.len())],
    );
    // Times may repeat (values that arrived in one read share a stamp), not go back.
    if t.len() < 2
        || t.windows(2).any(|w| w[1] < w[0])
        || t[t.len() - 1] <= t[0]
        || y.iter().any(|v| !v.is_finite())
    {
        return Err(StepError::TooFewSamples);
    }
    let base = y[0];
    let ys: Vec<f64> = y.iter().map(|v| v - base).collect();
    let ts: Vec<f64> = t.iter().map(|v| v - t0).collect();
    let y_inf = *ys.last().unwrap_or(&0.0);
    if y_inf.abs() < 1e-12 {
        return Err(StepError::ZeroFinal);
    }
    let sgn = y_inf.signum();
    let interp = |k: usize, target: f64| -> f64 {
        if k == 0 {
            return ts[0];
        }
        let (t0, t1, y0, y1) = (ts[k - 1], ts[k], ys[k - 1], ys[k]);
        if (y1 - y0).abs() < 1e-300 {
            t1
        } else {
            t0 + (target - y0) / (y1 - y0) * (t1 - t0)
        }
    };
    let cross = |level: f64| {
        let target = level * y_inf;
        ys.iter()
            .position(|&v| sgn * (v - target) >= 0.0)
            .map_or(f64::NAN, |k| interp(k, target))
    };
    let rise_time = cross(RISE_LIMITS.1) - cross(RISE_LIMITS.0);
    let band = SETTLING_THRESHOLD * y_inf.abs();
    let settling_time = match ys.iter().rposition(|&v| (v - y_inf).abs() >= band) {
        None => 0.0,
        Some(k) if k + 1 >= ys.len() => ts[k],
        Some(k) => {
            let target = if ys[k] > y_inf {
                y_inf + band
            } else {
                y_inf - band
            };
            let (t0, t1, y0, y1) = (ts[k], ts[k + 1], ys[k], ys[k + 1]);
            if (y1 - y0).abs() < 1e-300 {
                t1
            } else {
                t0 + (target - y0) / (y1 - y0) * (t1 - t0)
            }
        }
    };
    let (k, peak) = ys
        .iter()
        .enumerate()
        .fold((0, f64::NEG_INFINITY), |acc, (i, &v)| {
            if v.abs() > acc.1 { (i, v.abs()) } else { acc }
        });
    let overshoot = ((sgn * ys[k]).max(sgn * y_inf) - y_inf.abs()).max(0.0) / y_inf.abs() * 100.0;
    Ok(StepInfo {
        rise_time,
        settling_time,
        overshoot_pct: overshoot,
        peak,
        peak_time: ts[k],
        steady_state: y_inf,
    })
}
