//! What each design choice of the inertial filter buys: the shared trials scored with
//! one choice switched off at a time, everything else as in flight.

use super::faults::{self, Fault};
use super::{Trial, run_hexa, score};
use crate::params::FirmwareParams;

pub struct Variant {
    pub name: &'static str,
    pub change: fn(&mut FirmwareParams),
}

pub const VARIANTS: [Variant; 7] = [
    Variant {
        name: "as flown",
        change: |_| {},
    },
    Variant {
        // The accelerometer nearly as it reads (a 0.05 s low-pass), believed at once; the
        // bias cannot be read off its corrections then, so that is off too.
        name: "no inertial low-pass (τ_acc 0.05 s)",
        change: |p| {
            p.inertial.tau_acc_s = 0.05;
            p.inertial.motion_bias_estimation = false;
        },
    },
    Variant {
        name: "no bias estimation in motion",
        change: |p| p.inertial.motion_bias_estimation = false,
    },
    Variant {
        name: "no bias estimation at rest",
        change: |p| p.inertial.rest_bias_estimation = false,
    },
    Variant {
        name: "no bias estimation",
        change: |p| {
            p.inertial.motion_bias_estimation = false;
            p.inertial.rest_bias_estimation = false;
        },
    },
    Variant {
        name: "no magnetic disturbance rejection",
        change: |p| p.inertial.mag_disturbance_rejection = false,
    },
    Variant {
        name: "no re-acquisition",
        change: |p| p.inertial.reacquisition = false,
    },
];

/// One variant over all trials: mean inclination and heading RMSE, the worst trial's
/// inclination, and the mean inclination RMSE with a 0.2 s gap in the samples (°).
#[derive(Debug, Clone, Copy)]
pub struct Outcome {
    pub inclination_deg: f64,
    pub heading_deg: f64,
    pub worst_inclination_deg: f64,
    pub gap_inclination_deg: f64,
}

pub fn run(
    trials: &[&Trial],
    base: &FirmwareParams,
    use_mag: bool,
) -> Vec<(&'static str, Outcome)> {
    let n = trials.len().max(1) as f64;
    VARIANTS
        .iter()
        .map(|v| {
            let mut p = base.clone();
            (v.change)(&mut p);
            let mut o = Outcome {
                inclination_deg: 0.0,
                heading_deg: 0.0,
                worst_inclination_deg: 0.0,
                gap_inclination_deg: 0.0,
            };
            for tr in trials {
                let s = score(&run_hexa(tr, &p, use_mag), tr);
                o.inclination_deg += s.inclination_deg / n;
                o.heading_deg += s.heading_deg / n;
                o.worst_inclination_deg = o.worst_inclination_deg.max(s.inclination_deg);
                let gap = faults::inject(tr, Fault::Gap);
                let g = score(&run_hexa(&gap.trial, &p, use_mag), &gap.trial);
                o.gap_inclination_deg += g.inclination_deg / n;
            }
            (v.name, o)
        })
        .collect()
}
