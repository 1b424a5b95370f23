//! `hexa-sim imu-eval`: the firmware's attitude filter on real IMU recordings with
//! optical ground truth (the BROAD benchmark: D. Laidig, M. Caruso, A. Cereatti, T. Seel,
//! "BROAD — A Benchmark for Robust Inertial Orientation Estimation", Data 6(7), 2021,
//! doi:10.3390/data6070072; data CC BY 4.0), scored exactly as the benchmark defines,
//! beside three peers (`peers`: Madgwick, Mahony, VQF), with injected faults (`faults`)
//! and a leave-one-trial-out check of the parameter choice (`held_out`).
//!
//! Frames: the dataset's earth frame is ENU, ours is NED. The firmware estimates the
//! sensor-to-NED rotation; it is turned into sensor-to-ENU by the fixed rotation
//! NED → ENU (x_enu = y_ned, y_enu = x_ned, z_enu = −z_ned) before scoring. The sensor
//! axes are the sensor's own on both sides. Accelerometer readings are specific force in
//! m/s² (+9.8 up at rest) and go to the firmware in g unchanged in direction.

use std::path::Path;

use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};

use crate::clock::Micros;
use crate::firmware::ahrs::AttitudeFilter;
use crate::hal::SensorRange;
use crate::params::FirmwareParams;

pub mod ablation;
pub mod faults;
pub mod held_out;
pub mod peers;

pub use peers::{Peer, run_peer};

pub(crate) const G: f64 = 9.80665;

/// One trial.
#[derive(Debug, Clone, Default)]
pub struct Trial {
    pub t: Vec<f64>,
    pub gyr: Vec<Vector3<f64>>,
    pub acc: Vec<Vector3<f64>>,
    pub mag: Vec<Vector3<f64>>,
    /// Optical reference, sensor-to-ENU.
    pub opt: Vec<Option<UnitQuaternion<f64>>>,
    pub movement: Vec<bool>,
}

#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    #[error("{0}")]
    Io(String),
    /// A row the CSV reader could not take as a recording's row, as the reader says it:
    /// a column missing from the header is named (`missing field \`gyr_y\``). A row of
    /// the wrong length is the reader's own error ([`EvalError::Io`]).
    #[error("line {line}: {message}")]
    Row { line: u64, message: String },
    #[error("line {line}: '{value}' in column {column} is not a number")]
    BadNumber {
        line: u64,
        column: String,
        value: String,
    },
    #[error("line {line}: `{value}` in the IMU data ({column}): not a finite number")]
    NotFinite {
        line: u64,
        column: &'static str,
        value: String,
    },
    #[error("no movement phase (no row with movement = 1 and an optical reference)")]
    NoMovement,
    #[error("no samples")]
    Empty,
}

/// One row of a trial as the BROAD export names its columns (the csv crate matches
/// fields to the header by name). The reference and the phase flag are optional: an
/// empty or unreadable reference is a sample without one, as the dataset marks frames
/// the optical system lost.
#[derive(Debug, serde::Deserialize)]
struct Row {
    t_s: f64,
    gyr_x: f64,
    gyr_y: f64,
    gyr_z: f64,
    acc_x: f64,
    acc_y: f64,
    acc_z: f64,
    mag_x: f64,
    mag_y: f64,
    mag_z: f64,
    #[serde(deserialize_with = "csv::invalid_option")]
    opt_qw: Option<f64>,
    #[serde(deserialize_with = "csv::invalid_option")]
    opt_qx: Option<f64>,
    #[serde(deserialize_with = "csv::invalid_option")]
    opt_qy: Option<f64>,
    #[serde(deserialize_with = "csv::invalid_option")]
    opt_qz: Option<f64>,
    #[serde(deserialize_with = "csv::invalid_option")]
    movement: Option<f64>,
}

impl Row {
    /// The IMU values with their columns' names, in the file's order.
    fn imu(&self) -> [(&'static str, f64); 10] {
        [
            ("t_s", self.t_s),
            ("gyr_x", self.gyr_x),
            ("gyr_y", self.gyr_y),
            ("gyr_z", self.gyr_z),
            ("acc_x", self.acc_x),
            ("acc_y", self.acc_y),
            ("acc_z", self.acc_z),
            ("mag_x", self.mag_x),
            ("mag_y", self.mag_y),
            ("mag_z", self.mag_z),
        ]
    }

    /// The optical reference when all four components are there and finite.
    fn reference(&self) -> Option<UnitQuaternion<f64>> {
        let [w, x, y, z] = [self.opt_qw?, self.opt_qx?, self.opt_qy?, self.opt_qz?];
        [w, x, y, z]
            .iter()
            .all(|c| c.is_finite())
            .then(|| UnitQuaternion::from_quaternion(Quaternion::new(w, x, y, z)))
    }
}

pub fn load(path: &Path) -> Result<Trial, EvalError> {
    let mut rdr = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .map_err(|e| EvalError::Io(e.to_string()))?;
    let headers = rdr
        .headers()
        .map_err(|e| EvalError::Io(e.to_string()))?
        .clone();
    let mut trial = Trial::default();
    for rec in rdr.records() {
        let rec = rec.map_err(|e| EvalError::Io(e.to_string()))?;
        let line = rec.position().map_or(0, csv::Position::line);
        let row: Row = rec
            .deserialize(Some(&headers))
            .map_err(|e| row_error(&e, line, &headers, &rec))?;
        let imu = row.imu();
        // NaN and ±inf alike: one infinite sample turns every estimate after it
        // into NaN.
        if let Some((column, x)) = imu.iter().find(|(_, x)| !x.is_finite()) {
            return Err(EvalError::NotFinite {
                line,
                column,
                value: x.to_string(),
            });
        }
        let v = imu.map(|(_, x)| x);
        trial.t.push(v[0]);
        trial.gyr.push(Vector3::new(v[1], v[2], v[3]));
        trial.acc.push(Vector3::new(v[4], v[5], v[6]));
        trial.mag.push(Vector3::new(v[7], v[8], v[9]));
        trial.opt.push(row.reference());
        trial.movement.push(row.movement.unwrap_or(0.0) > 0.5);
    }
    if trial.t.is_empty() {
        return Err(EvalError::Empty);
    }
    if !trial
        .movement
        .iter()
        .zip(&trial.opt)
        .any(|(m, q)| *m && q.is_some())
    {
        return Err(EvalError::NoMovement);
    }
    Ok(trial)
}

/// The reader's complaint about one row, in the file's terms: which column, which text.
fn row_error(
    e: &csv::Error,
    line: u64,
    headers: &csv::StringRecord,
    rec: &csv::StringRecord,
) -> EvalError {
    if let csv::ErrorKind::Deserialize { err, .. } = e.kind()
        && let csv::DeserializeErrorKind::ParseFloat(_) = err.kind()
        && let Some(i) = err.field().and_then(|i| usize::try_from(i).ok())
    {
        return EvalError::BadNumber {
            line,
            column: headers.get(i).unwrap_or("?").to_owned(),
            value: rec.get(i).unwrap_or("").to_owned(),
        };
    }
    let message = match e.kind() {
        csv::ErrorKind::Deserialize { err, .. } => err.kind().to_string(),
        _ => e.to_string(),
    };
    EvalError::Row { line, message }
}

/// NED → ENU as a rotation: x_enu = y_ned, y_enu = x_ned, z_enu = −z_ned.
pub fn ned_to_enu() -> UnitQuaternion<f64> {
    let m = Matrix3::new(0.0, 1.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, -1.0);
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m))
}

/// NWU (Madgwick's and Mahony's earth frame: x magnetic north, z up) → ENU.
pub fn nwu_to_enu() -> UnitQuaternion<f64> {
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), std::f64::consts::FRAC_PI_2)
}

/// The firmware's filter over a trial: sensor-to-ENU for every sample.
/// The recordings' sensor range is not in the files; the unfaulted data are taken as
/// unclipped.
pub fn run_hexa(trial: &Trial, params: &FirmwareParams, use_mag: bool) -> Vec<UnitQuaternion<f64>> {
    run_hexa_with_range(trial, params, use_mag, SensorRange::UNLIMITED)
}

/// The same, for a sensor of known range (the saturation fault's).
pub fn run_hexa_with_range(
    trial: &Trial,
    params: &FirmwareParams,
    use_mag: bool,
    range: SensorRange,
) -> Vec<UnitQuaternion<f64>> {
    let mut f = AttitudeFilter::new(params, range);
    let to_enu = ned_to_enu();
    let mut out = Vec::with_capacity(trial.t.len());
    for i in 0..trial.t.len() {
        let t = Micros::from_secs_f64(trial.t[i]);
        let gyro_dps = trial.gyr[i].map(f64::to_degrees);
        let acc_g = trial.acc[i] / G;
        let mag = use_mag.then_some(&trial.mag[i]);
        f.update(t, &gyro_dps, &acc_g, mag, true);
        let r = Rotation3::from_matrix_unchecked(*f.rotation());
        out.push(to_enu * UnitQuaternion::from_rotation_matrix(&r));
    }
    out
}

/// RMSE in degrees over the movement phase.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scores {
    pub inclination_deg: f64,
    pub heading_deg: f64,
    pub total_deg: f64,
    pub samples: usize,
}

/// The benchmark's error angles of one estimate against one reference (both
/// sensor-to-earth in the same frame): q_e = q_imu ⊗ q_opt⁻¹.
pub fn errors(q_imu: &UnitQuaternion<f64>, q_opt: &UnitQuaternion<f64>) -> (f64, f64, f64) {
    let e = (q_imu * q_opt.inverse()).into_inner();
    let (w, z) = (e.w, e.k);
    let inclination = 2.0 * (w * w + z * z).sqrt().clamp(0.0, 1.0).acos();
    let heading = 2.0
        * if w.abs() < 1e-15 {
            std::f64::consts::FRAC_PI_2
        } else {
            (z / w).abs().atan()
        };
    let total = 2.0 * w.abs().clamp(0.0, 1.0).acos();
    (inclination, heading, total)
}

pub fn score(est: &[UnitQuaternion<f64>], trial: &Trial) -> Scores {
    let (mut si, mut sh, mut st, mut n) = (0.0, 0.0, 0.0, 0usize);
    for ((q_est, moving), q_opt) in est.iter().zip(&trial.movement).zip(&trial.opt) {
        let (true, Some(q_opt)) = (*moving, q_opt) else {
            continue;
        };
        let (a, b, c) = errors(q_est, q_opt);
        si += a * a;
        sh += b * b;
        st += c * c;
        n += 1;
    }
    let rmse = |s: f64| {
        if n == 0 {
            f64::NAN
        } else {
            (s / n as f64).sqrt().to_degrees()
        }
    };
    Scores {
        inclination_deg: rmse(si),
        heading_deg: rmse(sh),
        total_deg: rmse(st),
        samples: n,
    }
}

/// Write `t_s,qw,qx,qy,qz` (sensor-to-ENU) for every sample.
pub fn write_quats(
    path: &Path,
    trial: &Trial,
    est: &[UnitQuaternion<f64>],
) -> Result<(), EvalError> {
    let mut w = csv::Writer::from_path(path).map_err(|e| EvalError::Io(e.to_string()))?;
    let io = |e: csv::Error| EvalError::Io(e.to_string());
    w.write_record(["t_s", "qw", "qx", "qy", "qz"])
        .map_err(io)?;
    for (t, q) in trial.t.iter().zip(est) {
        let q = q.quaternion();
        w.write_record([
            format!("{t:.6}"),
            format!("{:.8}", q.w),
            format!("{:.8}", q.i),
            format!("{:.8}", q.j),
            format!("{:.8}", q.k),
        ])
        .map_err(io)?;
    }
    w.flush().map_err(|e| EvalError::Io(e.to_string()))
}
