//! The BROAD evaluation: frames and metric on synthetic data with a known answer.

use hexa_sim::imu_eval::faults::{self, Fault};
use hexa_sim::imu_eval::held_out::leave_one_out;
use hexa_sim::imu_eval::{
    Peer, Trial, errors, ned_to_enu, nwu_to_enu, run_hexa, run_hexa_with_range, run_peer, score,
};
use hexa_sim::params::{AttitudeEstimator, FirmwareParams};
use nalgebra::{UnitQuaternion, Vector3};

#[test]
fn frame_rotations_map_the_axes_they_claim() {
    let t = ned_to_enu();
    // North (NED x) is ENU y; east (NED y) is ENU x; down (NED z) is −ENU z.
    assert!((t * Vector3::x() - Vector3::y()).norm() < 1e-12);
    assert!((t * Vector3::y() - Vector3::x()).norm() < 1e-12);
    assert!((t * Vector3::z() + Vector3::z()).norm() < 1e-12);
    let n = nwu_to_enu();
    // North (NWU x) is ENU y; west (NWU y) is −ENU x; up is up.
    assert!((n * Vector3::x() - Vector3::y()).norm() < 1e-12);
    assert!((n * Vector3::y() + Vector3::x()).norm() < 1e-12);
    assert!((n * Vector3::z() - Vector3::z()).norm() < 1e-12);
}

#[test]
fn metric_separates_inclination_from_heading() {
    let q = UnitQuaternion::from_euler_angles(0.3, -0.2, 1.0);
    let deg = |x: f64| x.to_degrees();
    // A pure heading error (about the earth's vertical): heading only.
    let h = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), 10f64.to_radians()) * q;
    let (i, hd, t) = errors(&h, &q);
    assert!(deg(i).abs() < 1e-9 && (deg(hd) - 10.0).abs() < 1e-9 && (deg(t) - 10.0).abs() < 1e-9);
    // A pure tilt error (about a horizontal earth axis): inclination only.
    let p = UnitQuaternion::from_axis_angle(&Vector3::x_axis(), 5f64.to_radians()) * q;
    let (i, hd, t) = errors(&p, &q);
    assert!((deg(i) - 5.0).abs() < 1e-9 && deg(hd).abs() < 1e-9 && (deg(t) - 5.0).abs() < 1e-9);
    // No error.
    let (i, hd, t) = errors(&q, &q);
    assert!(i.abs() < 1e-7 && hd.abs() < 1e-12 && t.abs() < 1e-7);
}

/// A sensor turning through known orientations, with its readings made from them.
fn synthetic(seconds: f64) -> Trial {
    let rate = 285.714;
    let n = (seconds * rate) as usize;
    let field_enu = Vector3::new(0.0, 19.0, -45.0); // north and down, µT
    let gravity_up = Vector3::new(0.0, 0.0, 9.81);
    let mut tr = Trial::default();
    let attitude = |t: f64| {
        // Still for 3 s, then a slow tumble about all three axes.
        let m = (t - 3.0).max(0.0);
        UnitQuaternion::from_euler_angles(0.4 * (0.7 * m).sin(), 0.3 * (0.5 * m).sin(), 0.8 * m)
    };
    for k in 0..n {
        let t = k as f64 / rate;
        let q = attitude(t); // sensor → ENU
        let q_next = attitude(t + 1.0 / rate);
        let omega = (q.inverse() * q_next).scaled_axis() * rate; // body rate over the step
        tr.t.push(t);
        tr.gyr.push(omega);
        tr.acc.push(q.inverse() * gravity_up);
        tr.mag.push(q.inverse() * field_enu);
        tr.opt.push(Some(q));
        tr.movement.push(t > 3.0);
    }
    tr
}

#[test]
fn the_filter_on_synthetic_data_scores_near_zero() {
    let tr = synthetic(30.0);
    let est = run_hexa(&tr, &FirmwareParams::default(), true);
    let s = score(&est, &tr);
    println!(
        "synthetic: incl {:.3}° heading {:.3}° total {:.3}°",
        s.inclination_deg, s.heading_deg, s.total_deg
    );
    assert!(s.samples > 7000);
    assert!(s.inclination_deg < 0.5, "{s:?}");
    assert!(s.heading_deg < 1.0, "{s:?}");
}

#[test]
fn a_wrong_frame_would_be_caught() {
    // Scoring the NED estimate as if it were ENU must fail badly: the conversion matters.
    let tr = synthetic(10.0);
    let est = run_hexa(&tr, &FirmwareParams::default(), true);
    let wrong: Vec<UnitQuaternion<f64>> = est.iter().map(|q| ned_to_enu().inverse() * q).collect();
    assert!(score(&wrong, &tr).total_deg > 90.0);
}

#[test]
fn bad_files_are_errors_for_that_file() {
    let dir = std::env::temp_dir().join(format!("hexa-imu-eval-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp");
    let missing = dir.join("missing.csv");
    std::fs::write(&missing, "t_s,gyr_x\n0,0\n").expect("write");
    let e = hexa_sim::imu_eval::load(&missing).expect_err("missing columns");
    assert!(
        e.to_string().contains("line 2") && e.to_string().contains("missing field `gyr_y`"),
        "{e}"
    );
    let header = "t_s,gyr_x,gyr_y,gyr_z,acc_x,acc_y,acc_z,mag_x,mag_y,mag_z,opt_qw,opt_qx,opt_qy,opt_qz,movement\n";
    let nan = dir.join("nan.csv");
    std::fs::write(
        &nan,
        format!("{header}0,0,0,NaN,0,0,9.8,20,0,-40,1,0,0,0,1\n"),
    )
    .expect("write");
    assert!(
        hexa_sim::imu_eval::load(&nan)
            .expect_err("NaN")
            .to_string()
            .contains("NaN")
    );
    // A word where a number belongs: the line, the column and the text.
    let word = dir.join("word.csv");
    std::fs::write(
        &word,
        format!("{header}0,0,0,zero,0,0,9.8,20,0,-40,1,0,0,0,1\n"),
    )
    .expect("write");
    let e = hexa_sim::imu_eval::load(&word)
        .expect_err("word")
        .to_string();
    assert!(
        e.contains("line 2") && e.contains("gyr_z") && e.contains("'zero'"),
        "{e}"
    );
    // An infinite sample as well: the row and the column are named, exit 2 below.
    let inf = dir.join("inf.csv");
    std::fs::write(
        &inf,
        format!("{header}0,0,0,0,0,0,9.8,20,0,-40,1,0,0,0,1\n0.0035,0,inf,0,0,0,9.8,20,0,-40,1,0,0,0,1\n"),
    )
    .expect("write");
    let e = hexa_sim::imu_eval::load(&inf).expect_err("inf").to_string();
    assert!(
        e.contains("line 3") && e.contains("gyr_y") && e.contains("inf"),
        "{e}"
    );
    let still = dir.join("still.csv");
    std::fs::write(
        &still,
        format!("{header}0,0,0,0,0,0,9.8,20,0,-40,1,0,0,0,0\n"),
    )
    .expect("write");
    assert!(matches!(
        hexa_sim::imu_eval::load(&still),
        Err(hexa_sim::imu_eval::EvalError::NoMovement)
    ));
    // The CLI evaluates the good files and reports the bad ones.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_hexa-sim"))
        .args(["imu-eval", "--json"])
        .arg(&missing)
        .arg(&nan)
        .output()
        .expect("run");
    assert_eq!(out.status.code(), Some(2));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("\"error\""), "{text}");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_hexa-sim"))
        .args(["imu-eval"])
        .arg(&inf)
        .output()
        .expect("run");
    assert_eq!(out.status.code(), Some(2));
    let all = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(all.contains("line 3") && !all.contains("NaN"), "{all}");
}

/// The full BROAD set: `HEXA_BROAD_DIR`, or `shared/data/broad` beside the repository
/// (CI puts a copy there). Data: BROAD, Laidig et al. 2021, CC BY 4.0. A clone with
/// nothing beside it has only the excerpt the repository ships (`assets/data/broad/`,
/// tested below): the full-set tests say so and pass — except under `CI=true`, where an
/// evaluation that did not run is no pass.
fn broad_trials() -> Option<Vec<(String, Trial)>> {
    let dir = std::env::var_os("HEXA_BROAD_DIR").map_or_else(
        || std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/data/broad"),
        std::path::PathBuf::from,
    );
    let entries = match std::fs::read_dir(&dir) {
        Ok(entries) => entries,
        Err(e) => {
            let msg = format!(
                "the full BROAD set is not at {} ({e}); set HEXA_BROAD_DIR to the eight trials' \
                 CSV files: only the shipped excerpt was checked",
                dir.display()
            );
            assert!(std::env::var("CI").as_deref() != Ok("true"), "{msg}");
            // Past the harness's capture (it takes only the print macros): a user
            // running `cargo test` sees what did not run.
            use std::io::Write;
            let _ = writeln!(std::io::stderr(), "SKIPPED: {msg}");
            return None;
        }
    };
    Some(load_all(entries.flatten().map(|e| e.path()), 8))
}

/// Every CSV among `paths`, sorted, loaded; `expected` of them.
fn load_all(
    paths: impl Iterator<Item = std::path::PathBuf>,
    expected: usize,
) -> Vec<(String, Trial)> {
    let mut files: Vec<_> = paths
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .collect();
    files.sort();
    assert_eq!(files.len(), expected, "the trials: {files:?}");
    files
        .iter()
        .map(|f| {
            let name = f.file_stem().map(|s| s.to_string_lossy().into_owned());
            (
                name.unwrap_or_default(),
                hexa_sim::imu_eval::load(f).expect("loads"),
            )
        })
        .collect()
}

/// The excerpt of two BROAD trials the repository ships (45 s each: 10 s at rest, then
/// the movement; assets/data/broad/README.md), so that a clone with nothing beside it
/// still checks the filter on real data.
fn shipped_excerpt() -> Vec<(String, Trial)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/data/broad");
    let entries = std::fs::read_dir(&dir).expect("the shipped BROAD excerpt");
    load_all(entries.flatten().map(|e| e.path()), 2)
}

/// On the shipped excerpt of real data: below Madgwick and Mahony on each trial, the
/// mean inclination within 1.4× of what was measured when it was cut (0.44°; Madgwick
/// 1.08°, Mahony 0.82°, VQF 0.44°), and the DCM mode worse than the default.
#[test]
fn on_the_shipped_excerpt_the_filter_beats_madgwick_and_mahony() {
    let mut ours = Vec::new();
    for (name, tr) in shipped_excerpt() {
        let s = score(&run_hexa(&tr, &FirmwareParams::default(), true), &tr).inclination_deg;
        let peer = |p| score(&run_peer(&tr, p, true).expect("peer built in"), &tr).inclination_deg;
        let (mg, mh) = (peer(Peer::Madgwick), peer(Peer::Mahony));
        let dcm = FirmwareParams {
            attitude_estimator: AttitudeEstimator::Dcm,
            ..FirmwareParams::default()
        };
        let d = score(&run_hexa(&tr, &dcm, true), &tr).inclination_deg;
        println!("{name}: incl {s:.2}° (DCM {d:.2}°, Madgwick {mg:.2}°, Mahony {mh:.2}°)");
        assert!(
            s < mg && s < mh,
            "{name}: {s:.2}° against {mg:.2}°, {mh:.2}°"
        );
        assert!(s < d, "{name}: the default {s:.2}° against DCM {d:.2}°");
        ours.push(s);
    }
    let mean = ours.iter().sum::<f64>() / ours.len() as f64;
    assert!(mean <= 0.62, "mean inclination {mean:.3}°");
}

/// VQF class on the shared trials: mean inclination ≤ 0.8°, below Madgwick and Mahony
/// on every trial, and no worse than VQF itself run beside it.
#[test]
fn reaches_vqf_accuracy_on_the_broad_trials() {
    let (mut ours, mut vqf) = (Vec::new(), Vec::new());
    let Some(trials) = broad_trials() else { return };
    for (name, tr) in trials {
        let s = score(&run_hexa(&tr, &FirmwareParams::default(), true), &tr);
        let peer = |p| score(&run_peer(&tr, p, true).expect("peer built in"), &tr).inclination_deg;
        let (mg, mh, vq) = (peer(Peer::Madgwick), peer(Peer::Mahony), peer(Peer::Vqf));
        println!(
            "{name}: incl {:.2}° heading {:.2}° (Madgwick {mg:.2}°, Mahony {mh:.2}°, VQF {vq:.2}°)",
            s.inclination_deg, s.heading_deg
        );
        assert!(
            s.inclination_deg < mg && s.inclination_deg < mh,
            "{name}: {:.2}° against Madgwick {mg:.2}°, Mahony {mh:.2}°",
            s.inclination_deg
        );
        ours.push(s.inclination_deg);
        vqf.push(vq);
    }
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (m, mv) = (mean(&ours), mean(&vqf));
    println!(
        "mean inclination RMSE {m:.3}° (VQF {mv:.3}°; Madgwick 2.32°, Mahony 3.32° published)"
    );
    assert!(m <= 0.8, "mean inclination {m:.3}°");
    assert!(m <= mv + 0.02, "mean {m:.3}° against VQF's {mv:.3}°");
}

/// The thesis's DCM filter stays available and is still scored (it is the comparison
/// in docs/IMU.md): below the published Madgwick mean, as it was.
#[test]
fn the_dcm_mode_still_runs_and_stays_below_the_published_madgwick_mean() {
    let p = FirmwareParams {
        attitude_estimator: AttitudeEstimator::Dcm,
        ..FirmwareParams::default()
    };
    let Some(trials) = broad_trials() else { return };
    let mean = trials
        .iter()
        .map(|(_, tr)| score(&run_hexa(tr, &p, true), tr).inclination_deg)
        .sum::<f64>()
        / trials.len() as f64;
    println!("DCM mode: mean inclination {mean:.2}°");
    assert!(mean < 2.32, "DCM mean inclination {mean:.2}°");
}

/// Leaving a trial out of the choice of τ_acc changes nothing on these trials: the
/// held-out mean equals the in-sample one within 0.05°.
#[test]
fn held_out_figures_match_in_sample_ones() {
    let Some(trials) = broad_trials() else { return };
    let trials: Vec<Trial> = trials.into_iter().map(|(_, t)| t).collect();
    let loo = leave_one_out(&trials, &FirmwareParams::default(), true);
    let in_sample: f64 = trials
        .iter()
        .map(|tr| score(&run_hexa(tr, &FirmwareParams::default(), true), tr).inclination_deg)
        .sum::<f64>()
        / trials.len() as f64;
    println!(
        "held out {:.3}°, in sample {in_sample:.3}°, folds {:?}",
        loo.held_out_mean(),
        loo.folds
    );
    assert!((loo.held_out_mean() - in_sample).abs() < 0.05);
}

/// Each fault on every shared trial: how far the estimate strays from its clean run and
/// how fast it comes back, within bounds set at about 1.5× what was measured
/// (docs/IMU.md has the table).
#[test]
fn faults_stay_within_their_bounds() {
    let Some(trials) = broad_trials() else { return };
    let params = FirmwareParams::default();
    for fault in Fault::ALL {
        let (mut incl, mut head, mut late, mut rmse, mut recovery) =
            (0.0f64, 0.0f64, 0.0f64, 0.0, 0.0f64);
        let mut unrecovered = 0;
        for (_, tr) in &trials {
            let range = faults::sensor_range(fault);
            let clean = run_hexa_with_range(tr, &params, true, range);
            let f = faults::inject(tr, fault);
            let est = run_hexa_with_range(&f.trial, &params, true, range);
            let e = faults::effect(&f, &est, &clean);
            incl = incl.max(e.inclination_deg);
            head = head.max(e.heading_deg);
            late = late.max(e.inclination_late_deg);
            rmse += score(&est, &f.trial).inclination_deg / trials.len() as f64;
            match e.recovery_s {
                Some(r) => recovery = recovery.max(r),
                None => unrecovered += 1,
            }
        }
        println!(
            "{}: incl stray {incl:.2}° (late {late:.2}°), heading stray {head:.2}°, \
             rmse {rmse:.2}°, recovery {recovery:.2} s, {unrecovered} not recovered",
            fault.name()
        );
        match fault {
            // The field is not used while it is disturbed: tilt untouched, heading
            // held on the gyro for 30 s to within 36° on the worst trial (a magnet that
            // never leaves is a new field and cannot be told from the Earth's).
            Fault::Magnet => assert!(incl < 0.05 && rmse < 0.7 && head < 55.0),
            Fault::Shock => assert!(incl < 1.0 && head < 0.9 && recovery < 4.5 && unrecovered == 0),
            // A gyro at its rail loses the rotation; the tilt comes back from the
            // accelerometer instead of staying lost.
            Fault::Saturation => assert!(rmse < 21.0 && late < 80.0),
            Fault::Gap => assert!(rmse < 2.0 && recovery < 40.0 && unrecovered == 0),
            Fault::BiasStep => assert!(incl < 7.0 && rmse < 2.9),
        }
    }
}

/// The command line: every section in the JSON, the estimator chosen by flag, and a
/// wrong estimator refused with exit 2.
#[test]
fn the_cli_reports_every_section_and_refuses_a_wrong_estimator() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../assets/data/broad");
    let files = [
        dir.join("02_undisturbed_slow_rotation_B_excerpt.csv"),
        dir.join("24_disturbed_tapping_A_excerpt.csv"),
    ];
    let run = |extra: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_hexa-sim"))
            .arg("imu-eval")
            .args(extra)
            .args(&files)
            .output()
            .expect("run")
    };
    let out = run(&["--json", "--faults", "--ablation", "--leave-one-out"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
    assert_eq!(doc["trials"].as_array().map(Vec::len), Some(2));
    assert!(doc["trials"][0]["vqf"]["inclination_rmse_deg"].is_number());
    assert!(
        doc["data"]
            .as_str()
            .is_some_and(|s| s.contains("CC BY 4.0"))
    );
    assert_eq!(doc["faults"].as_array().map(Vec::len), Some(5 * 4));
    assert_eq!(doc["ablation"].as_array().map(Vec::len), Some(7));
    assert_eq!(
        doc["leave_one_out"]["folds"].as_array().map(Vec::len),
        Some(2)
    );
    let incl = |o: &std::process::Output| -> f64 {
        let d: serde_json::Value = serde_json::from_slice(&o.stdout).expect("JSON");
        d["trials"][1]["inclination_rmse_deg"]
            .as_f64()
            .unwrap_or(f64::NAN)
    };
    let inertial = incl(&run(&["--json"]));
    let dcm = incl(&run(&["--json", "--estimator", "dcm"]));
    assert!(
        inertial < 0.7 && dcm > inertial + 0.1,
        "tapping: inertial {inertial}°, dcm {dcm}°"
    );
    let bad = run(&["--estimator", "kalman"]);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("possible values: inertial, dcm"));
}
