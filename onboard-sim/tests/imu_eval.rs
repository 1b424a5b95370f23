//! The BROAD evaluation: frames and metric on synthetic data with a known answer.

use hexa_sim::imu_eval::{Trial, errors, ned_to_enu, nwu_to_enu, run_hexa, score};
use hexa_sim::params::FirmwareParams;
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
    assert!(e.to_string().contains("missing column 'gyr_y'"), "{e}");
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
}

/// On the real BROAD trials in `shared/` beside the repository (CI puts a copy there):
/// below the published Madgwick and Mahony means. Data: BROAD, Laidig et al. 2021,
/// CC BY 4.0. Missing data fail the test: an evaluation that did not run is no pass.
#[test]
fn beats_the_published_figures_on_the_broad_trials() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/data/broad");
    let entries = match std::fs::read_dir(&dir) {
        Ok(entries) => entries,
        Err(e) => panic!(
            "BROAD data not found at {} ({e}): put the eight trials' CSV files of shared/data/broad \
             beside the repository",
            dir.display()
        ),
    };
    let mut files: Vec<_> = entries
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|x| x == "csv"))
        .collect();
    files.sort();
    assert_eq!(files.len(), 8, "the eight trials");
    let mut incl = Vec::new();
    for f in &files {
        let tr = hexa_sim::imu_eval::load(f).expect("loads");
        let s = score(&run_hexa(&tr, &FirmwareParams::default(), true), &tr);
        println!(
            "{}: incl {:.2}° heading {:.2}°",
            f.display(),
            s.inclination_deg,
            s.heading_deg
        );
        incl.push(s.inclination_deg);
    }
    let mean = incl.iter().sum::<f64>() / incl.len() as f64;
    println!("mean inclination RMSE {mean:.2}° (Madgwick 2.32°, Mahony 3.32°)");
    assert!(mean < 2.32, "mean inclination {mean:.2}°");
}
