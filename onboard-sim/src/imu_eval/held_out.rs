//! Leave one trial out: would the parameters have been chosen the same without the
//! trial they are scored on? The firmware's set is VQF's published one, not fitted
//! here; this check fits the one parameter that matters most for inclination (the
//! accelerometer's low-pass τ_acc) on all trials but one, from a grid, and scores the
//! one left out. Held-out figures near the in-sample ones say the result does not hang
//! on a choice made by looking at the trials.

use super::{Trial, run_hexa, score};
use crate::params::FirmwareParams;

/// τ_acc values tried, s.
pub const TAU_ACC_GRID: [f64; 7] = [1.0, 1.5, 2.0, 3.0, 4.5, 6.0, 9.0];

#[derive(Debug, Clone)]
pub struct HeldOut {
    /// Inclination RMSE (°) per trial and grid point: `table[trial][grid]`.
    pub table: Vec<Vec<f64>>,
    /// Per trial: the τ_acc chosen on the others, and its inclination RMSE on this one.
    pub folds: Vec<(f64, f64)>,
}

impl HeldOut {
    /// Mean inclination RMSE over all trials at each grid point.
    pub fn grid_means(&self) -> Vec<f64> {
        let n = self.table.len().max(1) as f64;
        (0..TAU_ACC_GRID.len())
            .map(|g| self.table.iter().map(|row| row[g]).sum::<f64>() / n)
            .collect()
    }

    pub fn held_out_mean(&self) -> f64 {
        self.folds.iter().map(|f| f.1).sum::<f64>() / self.folds.len().max(1) as f64
    }
}

pub fn leave_one_out(trials: &[Trial], base: &FirmwareParams, use_mag: bool) -> HeldOut {
    let table: Vec<Vec<f64>> = trials
        .iter()
        .map(|tr| {
            TAU_ACC_GRID
                .iter()
                .map(|&tau| {
                    let mut p = base.clone();
                    p.inertial.tau_acc_s = tau;
                    score(&run_hexa(tr, &p, use_mag), tr).inclination_deg
                })
                .collect()
        })
        .collect();
    let folds = (0..trials.len())
        .map(|out| {
            let best = (0..TAU_ACC_GRID.len())
                .map(|g| {
                    let others: f64 = (0..trials.len())
                        .filter(|&k| k != out)
                        .map(|k| table[k][g])
                        .sum();
                    (g, others)
                })
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map_or(0, |(g, _)| g);
            (TAU_ACC_GRID[best], table[out][best])
        })
        .collect();
    HeldOut { table, folds }
}
