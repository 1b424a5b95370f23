//! `hexa-sim imu-eval`: tables and JSON for the attitude filter on BROAD recordings
//! (data: Laidig, Caruso, Cereatti, Seel, Data 6(7) 2021, CC BY 4.0).

use std::path::{Path, PathBuf};

use anyhow::Context;
use hexa_sim::imu_eval::faults::{self, Fault};
use hexa_sim::imu_eval::{self, Peer, Scores, Trial, ablation, held_out};
use hexa_sim::params::{AttitudeEstimator, FirmwareParams};
use nalgebra::UnitQuaternion;
use serde_json::json;

const ATTRIBUTION: &str =
    "(BROAD: Laidig, Caruso, Cereatti, Seel, Data 6(7) 2021, doi:10.3390/data6070072, CC BY 4.0)";

pub struct Options<'a> {
    pub files: &'a [PathBuf],
    pub json: bool,
    pub use_mag: bool,
    pub quat_out: Option<&'a Path>,
    pub estimator: AttitudeEstimator,
    pub faults: bool,
    pub leave_one_out: bool,
    pub ablation: bool,
}

/// Everything run on one trial.
struct Row {
    name: String,
    ours: Scores,
    peers: Vec<(Peer, Scores)>,
}

pub fn run(o: &Options) -> anyhow::Result<()> {
    let params = FirmwareParams {
        attitude_estimator: o.estimator,
        ..FirmwareParams::default()
    };
    if let Some(dir) = o.quat_out {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let mut errors = Vec::new();
    let mut trials = Vec::new();
    for f in o.files {
        match imu_eval::load(f) {
            Ok(t) => trials.push((stem(f), t)),
            Err(e) => {
                eprintln!("hexa-sim: {}: {e}", f.display());
                errors.push(json!({ "file": f.display().to_string(), "error": e.to_string() }));
            }
        }
    }
    let mut rows = Vec::new();
    for (name, trial) in &trials {
        let ours = imu_eval::run_hexa(trial, &params, o.use_mag);
        if let Some(dir) = o.quat_out {
            imu_eval::write_quats(&dir.join(format!("{name}.csv")), trial, &ours)?;
        }
        let peers = Peer::ALL
            .iter()
            .filter_map(|&p| {
                imu_eval::run_peer(trial, p, o.use_mag).map(|q| (p, imu_eval::score(&q, trial)))
            })
            .collect();
        rows.push(Row {
            name: name.clone(),
            ours: imu_eval::score(&ours, trial),
            peers,
        });
    }
    let only: Vec<&Trial> = trials.iter().map(|(_, t)| t).collect();
    let fault_rows = if o.faults {
        fault_table(&only, &params, o.use_mag)
    } else {
        Vec::new()
    };
    let loo = o.leave_one_out.then(|| {
        let owned: Vec<Trial> = only.iter().map(|t| (*t).clone()).collect();
        held_out::leave_one_out(&owned, &params, o.use_mag)
    });

    let ablation = if o.ablation {
        ablation::run(&only, &params, o.use_mag)
    } else {
        Vec::new()
    };
    if o.json {
        print_json(&rows, &errors, &fault_rows, loo.as_ref(), &ablation)?;
    } else {
        print_table(&rows, &fault_rows, loo.as_ref());
        print_ablation(&ablation);
        println!("{ATTRIBUTION}");
    }
    if !errors.is_empty() {
        anyhow::bail!(
            "{} of {} files could not be evaluated",
            errors.len(),
            o.files.len()
        );
    }
    Ok(())
}

fn stem(f: &Path) -> String {
    f.file_stem().map_or_else(
        || f.display().to_string(),
        |s| s.to_string_lossy().into_owned(),
    )
}

/// One fault, one filter, over all trials.
struct FaultRow {
    fault: Fault,
    filter: &'static str,
    /// Mean inclination RMSE with the fault, °.
    rmse_deg: f64,
    /// Worst inclination / heading stray from the clean run, °.
    inclination_deg: f64,
    heading_deg: f64,
    /// The same after the first 30 s.
    inclination_late_deg: f64,
    heading_late_deg: f64,
    /// Worst recovery; `None`: some trial did not recover.
    recovery_s: Option<f64>,
}

fn fault_table(trials: &[&Trial], params: &FirmwareParams, use_mag: bool) -> Vec<FaultRow> {
    type Runner<'a> = Box<dyn Fn(&Trial) -> Option<Vec<UnitQuaternion<f64>>> + 'a>;
    let mut out = Vec::new();
    for fault in Fault::ALL {
        // Ours is told its sensor's range, as the firmware is: under the saturation
        // fault that is the fault's range. (The peers have no notion of one.)
        let range = faults::sensor_range(fault);
        let mut filters: Vec<(&'static str, Runner)> = vec![(
            "ours",
            Box::new(move |t| Some(imu_eval::run_hexa_with_range(t, params, use_mag, range))),
        )];
        for p in Peer::ALL {
            filters.push((
                p.name(),
                Box::new(move |t| imu_eval::run_peer(t, p, use_mag)),
            ));
        }
        for (name, run) in &filters {
            let mut row = FaultRow {
                fault,
                filter: name,
                rmse_deg: 0.0,
                inclination_deg: 0.0,
                heading_deg: 0.0,
                inclination_late_deg: 0.0,
                heading_late_deg: 0.0,
                recovery_s: Some(0.0),
            };
            let mut n = 0;
            for trial in trials {
                let faulted = faults::inject(trial, fault);
                let (Some(clean), Some(est)) = (run(trial), run(&faulted.trial)) else {
                    continue;
                };
                let e = faults::effect(&faulted, &est, &clean);
                row.rmse_deg += imu_eval::score(&est, &faulted.trial).inclination_deg;
                row.inclination_deg = row.inclination_deg.max(e.inclination_deg);
                row.heading_deg = row.heading_deg.max(e.heading_deg);
                row.inclination_late_deg = row.inclination_late_deg.max(e.inclination_late_deg);
                row.heading_late_deg = row.heading_late_deg.max(e.heading_late_deg);
                row.recovery_s = match (row.recovery_s, e.recovery_s) {
                    (Some(a), Some(b)) => Some(a.max(b)),
                    _ => None,
                };
                n += 1;
            }
            if n > 0 {
                row.rmse_deg /= f64::from(n);
                out.push(row);
            }
        }
    }
    out
}

fn print_table(rows: &[Row], faults: &[FaultRow], loo: Option<&held_out::HeldOut>) {
    let peers: Vec<Peer> = rows
        .first()
        .map(|r| r.peers.iter().map(|p| p.0).collect())
        .unwrap_or_default();
    let mut head = format!(
        "{:<44} {:>7} {:>7} {:>7}",
        "file", "incl", "heading", "total"
    );
    for p in &peers {
        head += &format!(
            "   {:>8} {:>8}",
            format!("{}.inc", short(*p)),
            format!("{}.hdg", short(*p))
        );
    }
    println!("{head}");
    for r in rows {
        let mut line = format!(
            "{:<44} {:>7.2} {:>7.2} {:>7.2}",
            r.name, r.ours.inclination_deg, r.ours.heading_deg, r.ours.total_deg
        );
        for (_, s) in &r.peers {
            line += &format!("   {:>8.2} {:>8.2}", s.inclination_deg, s.heading_deg);
        }
        println!("{line}");
    }
    if !rows.is_empty() {
        let n = rows.len() as f64;
        let mut line = format!(
            "{:<44} {:>7.2} {:>7} {:>7}",
            "mean inclination",
            rows.iter().map(|r| r.ours.inclination_deg).sum::<f64>() / n,
            "",
            ""
        );
        for k in 0..peers.len() {
            let m = rows
                .iter()
                .map(|r| r.peers[k].1.inclination_deg)
                .sum::<f64>()
                / n;
            line += &format!("   {m:>8.2} {:>8}", "");
        }
        println!("{line}");
    }
    if !faults.is_empty() {
        println!(
            "\nstray: largest difference from the filter's clean run in the first 30 s after the \
             onset, and after that (late); worst over the files"
        );
        println!(
            "{:<11} {:<9} {:>10} {:>11} {:>11} {:>10} {:>10} {:>11}",
            "fault",
            "filter",
            "incl.rmse",
            "incl.stray",
            "head.stray",
            "incl.late",
            "head.late",
            "recovery_s"
        );
        for f in faults {
            let rec = f
                .recovery_s
                .map_or_else(|| "not".to_owned(), |s| format!("{s:.2}"));
            println!(
                "{:<11} {:<9} {:>10.2} {:>11.2} {:>11.2} {:>10.2} {:>10.2} {:>11}",
                f.fault.name(),
                f.filter,
                f.rmse_deg,
                f.inclination_deg,
                f.heading_deg,
                f.inclination_late_deg,
                f.heading_late_deg,
                rec
            );
        }
    }
    if let Some(l) = loo {
        println!("\nleave one trial out (τ_acc chosen on the other trials):");
        println!(
            "{:<44} {:>10} {:>10} {:>10}",
            "held-out trial", "τ_acc", "held-out", "in-sample"
        );
        for (r, (tau, e)) in rows.iter().zip(&l.folds) {
            println!(
                "{:<44} {:>10.1} {:>10.2} {:>10.2}",
                r.name, tau, e, r.ours.inclination_deg
            );
        }
        println!("{:<44} {:>10} {:>10.2}", "mean", "", l.held_out_mean());
        let grid: Vec<String> = held_out::TAU_ACC_GRID
            .iter()
            .zip(l.grid_means())
            .map(|(t, m)| format!("{t}s→{m:.2}°"))
            .collect();
        println!("mean inclination by τ_acc: {}", grid.join("  "));
    }
}

fn print_ablation(rows: &[(&'static str, ablation::Outcome)]) {
    if rows.is_empty() {
        return;
    }
    println!(
        "\n{:<46} {:>9} {:>9} {:>11} {:>9}",
        "inertial filter, one choice off", "incl", "heading", "worst.incl", "gap.incl"
    );
    for (name, o) in rows {
        println!(
            "{name:<46} {:>9.2} {:>9.2} {:>11.2} {:>9.2}",
            o.inclination_deg, o.heading_deg, o.worst_inclination_deg, o.gap_inclination_deg
        );
    }
}

fn short(p: Peer) -> &'static str {
    match p {
        Peer::Madgwick => "Madg",
        Peer::Mahony => "Mah",
        Peer::Vqf => "VQF",
    }
}

fn scores_json(s: &Scores) -> serde_json::Value {
    json!({
        "inclination_rmse_deg": s.inclination_deg,
        "heading_rmse_deg": s.heading_deg,
        "total_rmse_deg": s.total_deg,
    })
}

fn print_json(
    rows: &[Row],
    errors: &[serde_json::Value],
    faults: &[FaultRow],
    loo: Option<&held_out::HeldOut>,
    ablation: &[(&'static str, ablation::Outcome)],
) -> anyhow::Result<()> {
    let mut objects: Vec<serde_json::Value> = rows
        .iter()
        .map(|r| {
            let mut o = json!({
                "file": r.name,
                "inclination_rmse_deg": r.ours.inclination_deg,
                "heading_rmse_deg": r.ours.heading_deg,
                "total_rmse_deg": r.ours.total_deg,
                "samples": r.ours.samples,
            });
            for (p, s) in &r.peers {
                o[p.name()] = scores_json(s);
            }
            o
        })
        .collect();
    objects.extend(errors.iter().cloned());
    let mut doc = json!({ "trials": objects, "data": ATTRIBUTION });
    if !faults.is_empty() {
        doc["faults"] = faults
            .iter()
            .map(|f| {
                json!({
                    "fault": f.fault.name(),
                    "filter": f.filter,
                    "inclination_rmse_deg": f.rmse_deg,
                    "inclination_stray_deg": f.inclination_deg,
                    "heading_stray_deg": f.heading_deg,
                    "inclination_stray_late_deg": f.inclination_late_deg,
                    "heading_stray_late_deg": f.heading_late_deg,
                    "recovery_s": f.recovery_s,
                })
            })
            .collect();
    }
    if let Some(l) = loo {
        doc["leave_one_out"] = json!({
            "tau_acc_grid_s": held_out::TAU_ACC_GRID,
            "grid_mean_inclination_deg": l.grid_means(),
            "folds": rows.iter().zip(&l.folds).map(|(r, (tau, e))| json!({
                "held_out": r.name, "tau_acc_s": tau, "inclination_rmse_deg": e,
            })).collect::<Vec<_>>(),
            "held_out_mean_deg": l.held_out_mean(),
        });
    }
    if !ablation.is_empty() {
        doc["ablation"] = ablation
            .iter()
            .map(|(name, o)| {
                json!({
                    "variant": name,
                    "inclination_rmse_deg": o.inclination_deg,
                    "heading_rmse_deg": o.heading_deg,
                    "worst_inclination_rmse_deg": o.worst_inclination_deg,
                    "gap_inclination_rmse_deg": o.gap_inclination_deg,
                })
            })
            .collect();
    }
    println!("{}", serde_json::to_string_pretty(&doc)?);
    Ok(())
}
