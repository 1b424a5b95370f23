//! Step-response metrics of a sampled signal, for the vehicle's own tests.
//!
//! The station's tuning assistant owns the real implementation (`hexa-gcs`'s
//! `stepinfo`); the vehicle crate cannot depend on the station (the station depends on
//! the vehicle for its embedded simulator), so its tests measure a step here, with the
//! same conventions: rise 10 → 90 % of the final value, settling to within 2 % for good,
//! overshoot in percent of the final value; times from `t0`, values relative to the
//! value at `t0`, the final value is the last sample's.

/// What one step response measured (times in s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepResponse {
    pub rise_time: f64,
    pub settling_time: f64,
    pub overshoot_pct: f64,
    pub peak: f64,
    pub peak_time: f64,
    pub steady_state: f64,
}

impl StepResponse {
    /// One `name value` line per metric.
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

/// The metrics of `y(t)` for a step applied at `t0`.
pub fn from_samples(t: &[f64], y: &[f64], t0: f64) -> Result<StepResponse, String> {
    let samples: Vec<(f64, f64)> = t
        .iter()
        .zip(y)
        .filter(|(t, _)| **t >= t0)
        .map(|(t, y)| (*t - t0, *y))
        .collect();
    let (Some(&(_, base)), Some(&(_, last))) = (samples.first(), samples.last()) else {
        return Err("no samples after the step".into());
    };
    let final_value = last - base;
    if samples.len() < 2 || final_value.abs() < 1e-12 {
        return Err(format!(
            "{} samples, final value {final_value}: nothing to measure",
            samples.len()
        ));
    }
    // Everything in units of the final value: 0 before the step, 1 at the end.
    let unit: Vec<(f64, f64)> = samples
        .iter()
        .map(|&(t, v)| (t, (v - base) / final_value))
        .collect();
    // The first time the normalised response reaches `level`, interpolated.
    let reaches = |level: f64| -> Option<f64> {
        let k = unit.iter().position(|&(_, u)| u >= level)?;
        if k == 0 {
            return Some(unit[0].0);
        }
        let ((t_a, u_a), (t_b, u_b)) = (unit[k - 1], unit[k]);
        Some(t_a + (level - u_a) / (u_b - u_a) * (t_b - t_a))
    };
    let (Some(t10), Some(t90)) = (reaches(0.1), reaches(0.9)) else {
        return Err("the response never reaches 90 % of its final value".into());
    };
    // Settled from the first sample after the last one outside the 2 % band.
    let settling_time = match unit.iter().rposition(|&(_, u)| (u - 1.0).abs() >= 0.02) {
        None => 0.0,
        Some(k) => unit.get(k + 1).map_or(unit[k].0, |&(t, _)| t),
    };
    let (peak_time, peak_unit) =
        unit.iter()
            .copied()
            .fold((0.0, f64::NEG_INFINITY), |best, (t, u)| {
                if u > best.1 { (t, u) } else { best }
            });
    Ok(StepResponse {
        rise_time: t90 - t10,
        settling_time,
        overshoot_pct: (peak_unit - 1.0).max(0.0) * 100.0,
        peak: (peak_unit * final_value).abs(),
        peak_time,
        steady_state: final_value,
    })
}

#[test]
fn a_first_order_step_measures_its_closed_form() {
    // 3 + 2·(1 − e^(−(t−1)/τ)) after a step at 1 s: rise τ·ln 9, settling τ·ln 50.
    let tau = 0.2;
    let t: Vec<f64> = (0..3000).map(|k| f64::from(k) * 0.001).collect();
    let y: Vec<f64> = t
        .iter()
        .map(|&t| {
            3.0 + if t < 1.0 {
                0.0
            } else {
                2.0 * (1.0 - (-(t - 1.0) / tau).exp())
            }
        })
        .collect();
    let m = from_samples(&t, &y, 1.0).expect("measurable");
    assert!((m.rise_time - tau * 9f64.ln()).abs() < 1e-3, "{m:?}");
    assert!((m.settling_time - tau * 50f64.ln()).abs() < 2e-3, "{m:?}");
    assert!(
        m.overshoot_pct < 1e-9 && (m.steady_state - 2.0).abs() < 1e-3,
        "{m:?}"
    );
    assert!(
        from_samples(&t, &vec![3.0; t.len()], 1.0).is_err(),
        "no step"
    );
}
