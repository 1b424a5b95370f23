//! Faults injected into a real trial, to see how far an estimate strays and how fast it
//! comes back. Each fault starts halfway through the movement phase (saturation: from
//! the start) and is scored against the same filter's run on the clean trial, so what
//! is measured is the fault's effect alone, not the filter's error on that trial.
//! Transient faults (shocks, a gap) end; recovery counts from their end. Lasting ones
//! (a magnet, a bias step, a sensor range) do not; recovery counts from the onset and
//! means the filter has adapted to the new condition.

use nalgebra::{UnitQuaternion, Vector3};

use super::{G, Trial, errors};
use crate::hal::SensorRange;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Fault {
    /// A magnet fixed to the sensor from the onset: a constant 40 µT body-frame offset.
    Magnet,
    /// Five 3 g shocks of 10 ms, one every 2 s from the onset, in turning directions.
    Shock,
    /// Accelerometer clipped at ±2 g and gyro at ±250 °/s per axis, all trial.
    Saturation,
    /// 0.2 s of samples missing at the onset.
    Gap,
    /// The gyro bias steps by 1 °/s on every axis at the onset.
    BiasStep,
}

impl Fault {
    pub const ALL: [Fault; 5] = [
        Fault::Magnet,
        Fault::Shock,
        Fault::Saturation,
        Fault::Gap,
        Fault::BiasStep,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Fault::Magnet => "magnet",
            Fault::Shock => "shock",
            Fault::Saturation => "saturation",
            Fault::Gap => "gap",
            Fault::BiasStep => "bias-step",
        }
    }
}

/// A faulted copy of a trial, the onset and end (s; lasting faults end with the trial)
/// and, per faulted sample, the index of the clean sample it came from.
pub struct Faulted {
    pub trial: Trial,
    pub onset_s: f64,
    pub end_s: f64,
    pub source: Vec<usize>,
}

/// The sensor ranges of the saturation fault: ±2 g and ±250 °/s.
pub const SATURATION_ACCEL_G: f64 = 2.0;
pub const SATURATION_GYRO_DPS: f64 = 250.0;
const SHOCKS: f64 = 5.0;
const SHOCK_EVERY_S: f64 = 2.0;
const GAP_S: f64 = 0.2;

/// The middle of the movement phase, s.
pub fn onset(trial: &Trial) -> f64 {
    let moving: Vec<f64> = trial
        .t
        .iter()
        .zip(&trial.movement)
        .filter_map(|(t, m)| m.then_some(*t))
        .collect();
    match (moving.first(), moving.last()) {
        (Some(a), Some(b)) => 0.5 * (a + b),
        _ => trial.t.get(trial.t.len() / 2).copied().unwrap_or(0.0),
    }
}

/// The sensor range a filter should be told for a trial with this fault.
pub fn sensor_range(fault: Fault) -> SensorRange {
    match fault {
        Fault::Saturation => SensorRange {
            gyro_dps: SATURATION_GYRO_DPS,
            accel_g: SATURATION_ACCEL_G,
        },
        _ => SensorRange::UNLIMITED,
    }
}

pub fn inject(trial: &Trial, fault: Fault) -> Faulted {
    let t0 = if fault == Fault::Saturation {
        trial.t.first().copied().unwrap_or(0.0)
    } else {
        onset(trial)
    };
    let mut out = Trial::default();
    let mut source = Vec::with_capacity(trial.t.len());
    let magnet = Vector3::new(25.0, -20.0, 24.0); // |·| ≈ 40 µT, about the Earth's field
    let bias = Vector3::repeat(1f64.to_radians());
    let (acc_max, gyr_max) = (SATURATION_ACCEL_G * G, SATURATION_GYRO_DPS.to_radians());
    let last = trial.t.last().copied().unwrap_or(t0);
    let end_s = match fault {
        Fault::Shock => t0 + SHOCK_EVERY_S * (SHOCKS - 1.0) + 0.010,
        Fault::Gap => t0 + GAP_S,
        Fault::Magnet | Fault::Saturation | Fault::BiasStep => last,
    };
    for i in 0..trial.t.len() {
        let t = trial.t[i];
        let after = t >= t0;
        if fault == Fault::Gap && after && t < t0 + GAP_S {
            continue;
        }
        let (mut g, mut a, mut m) = (trial.gyr[i], trial.acc[i], trial.mag[i]);
        match fault {
            Fault::Magnet if after => m += magnet,
            Fault::Shock if after && t <= end_s => {
                let since = t - t0;
                let k = (since / SHOCK_EVERY_S).floor();
                if since - SHOCK_EVERY_S * k < 0.010 {
                    // Turn the direction from shock to shock so no axis is spared.
                    let dir = Vector3::new((1.3 * k).cos(), (1.3 * k).sin(), (0.7 * k).cos());
                    a += dir.normalize() * (3.0 * G);
                }
            }
            Fault::Saturation => {
                a = a.map(|x| x.clamp(-acc_max, acc_max));
                g = g.map(|x| x.clamp(-gyr_max, gyr_max));
            }
            Fault::BiasStep if after => g += bias,
            _ => {}
        }
        out.t.push(t);
        out.gyr.push(g);
        out.acc.push(a);
        out.mag.push(m);
        out.opt.push(trial.opt[i]);
        out.movement.push(trial.movement[i]);
        source.push(i);
    }
    Faulted {
        trial: out,
        onset_s: t0,
        end_s,
        source,
    }
}

/// How far a faulted estimate strayed from the clean one, and when it came back.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Effect {
    /// Largest inclination and heading difference from the clean run in the
    /// `STRAY_WINDOW_S` after the onset, °.
    pub inclination_deg: f64,
    pub heading_deg: f64,
    /// The same over the rest of the trial, °.
    pub inclination_late_deg: f64,
    pub heading_late_deg: f64,
    /// From the end of a transient fault (the onset of a lasting one) until the
    /// difference stays within 0.5° inclination and 1° heading; `None` when it is still
    /// outside in the trial's last second.
    pub recovery_s: Option<f64>,
}

/// The window over which the stray is reported, s.
pub const STRAY_WINDOW_S: f64 = 30.0;

pub const RECOVERED_INCLINATION_DEG: f64 = 0.5;
pub const RECOVERED_HEADING_DEG: f64 = 1.0;

pub fn effect(
    faulted: &Faulted,
    est: &[UnitQuaternion<f64>],
    clean: &[UnitQuaternion<f64>],
) -> Effect {
    let (mut incl, mut head, mut incl_late, mut head_late) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let mut last_out: Option<f64> = None;
    let mut end = faulted.onset_s;
    let transient = faulted.end_s < faulted.trial.t.last().copied().unwrap_or(0.0);
    let from = if transient {
        faulted.end_s
    } else {
        faulted.onset_s
    };
    for ((q, &src), &t) in est.iter().zip(&faulted.source).zip(&faulted.trial.t) {
        end = end.max(t);
        if t < faulted.onset_s {
            continue;
        }
        let Some(c) = clean.get(src) else { continue };
        let (i, h, _) = errors(q, c);
        let (i, h) = (i.to_degrees(), h.to_degrees());
        if t <= faulted.onset_s + STRAY_WINDOW_S {
            incl = incl.max(i);
            head = head.max(h);
        } else {
            incl_late = incl_late.max(i);
            head_late = head_late.max(h);
        }
        if i > RECOVERED_INCLINATION_DEG || h > RECOVERED_HEADING_DEG {
            last_out = Some(t);
        }
    }
    let recovery_s = match last_out {
        None => Some(0.0),
        Some(t) if t > end - 1.0 => None,
        Some(t) => Some((t - from).max(0.0)),
    };
    Effect {
        inclination_deg: incl,
        heading_deg: head,
        inclination_late_deg: incl_late,
        heading_late_deg: head_late,
        recovery_s,
    }
}
