//! `hexa-sim vision render`: fly a seeded vehicle and render its camera at 30 fps from
//! the true pose into `NNN_rgb.png` / `NNN_depth.png`, with `truth.csv` beside them.
//!
//! The flight: boot on the floor for 5 s (not rendered; the filter learns its bias), the
//! command-line faults then, the hold 1.5 m behind the target at 1 m, and the target
//! walking a fixed slow figure in front of the vehicle (standing for the first
//! 4 s, while the vehicle climbs). The vehicle flies on the model camera (`--camera
//! model`): the frames come from this command's own renderer, drawn once.

use std::path::PathBuf;

use anyhow::Context;
use hexa_sim::clock::Micros;
use hexa_sim::frames_io;
use hexa_sim::hal::RgbdFrame;
use hexa_sim::params::CameraMode;
use hexa_sim::plant::camera::{CameraPose, CameraRenderer, CameraSceneParams, RenderTruth};
use hexa_sim::{Vehicle, VehicleConfig};
use nalgebra::Vector3;

#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// Folder to write NNN_rgb.png / NNN_depth.png and truth.csv into (created).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Seconds of flight to render (30 frames a second), up to 600.
    #[arg(long, default_value_t = 2.0, value_parser = crate::cli_args::number_in((std::ops::Bound::Excluded(0.0), std::ops::Bound::Included(600.0)), " s"))]
    pub seconds: f64,
    // The flight's noise and the renderer's.
    #[command(flatten)]
    pub noise: crate::cli_args::Noise,
    // Faults of the flight (the scene's: lighting, distractor, camera-noise,
    // target-occluded, and any other).
    #[command(flatten)]
    pub faults: crate::cli_args::Faults,
}

/// Frames a second.
const FPS: u64 = 30;
const BOOT_S: f64 = 5.0;
/// The target stands this long after the hold is commanded, then walks.
const TARGET_STILL_S: f64 = 4.0;

/// The target's walk, NED position and velocity `tau` seconds after it sets off: a
/// Lissajous figure round its start, ±0.4 m north, ±0.8 m east, at walking pace.
fn target_at(tau: f64) -> (Vector3<f64>, Vector3<f64>) {
    use std::f64::consts::TAU;
    let (wx, wy) = (TAU / 12.0, TAU / 9.0);
    let tau = tau.max(0.0);
    let p = Vector3::new(1.5 + 0.4 * (wx * tau).sin(), 0.8 * (wy * tau).sin(), -1.0);
    let v = Vector3::new(
        0.4 * wx * (wx * tau).cos(),
        0.8 * wy * (wy * tau).cos(),
        0.0,
    );
    (p, v)
}

pub fn run(args: &RenderArgs) -> anyhow::Result<()> {
    let seed = args.noise.seed;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let mut config = VehicleConfig {
        seed,
        ..VehicleConfig::default()
    };
    // The frames written are this renderer's; the vehicle steering the flight need not
    // render them a second time.
    config.sensors.camera = CameraMode::Model;
    let mut v = Vehicle::new(&config).context("vehicle parameters")?;
    let mut camera = CameraRenderer::new(&CameraSceneParams::default(), seed)
        .context("camera scene parameters")?;
    v.run_for(BOOT_S);
    for f in &args.faults.list {
        log::info!("fault {f}");
        v.apply_fault(*f);
    }
    v.hold_behind_target(1.5, 1.0);
    let start = v.now();
    let frames = (args.seconds * FPS as f64).round().max(1.0) as u64;
    let digits = frames.saturating_sub(1).to_string().len().max(3);
    let truth_path = args.out.join("truth.csv");
    let mut truth = csv::Writer::from_path(&truth_path)
        .with_context(|| format!("cannot create {}", truth_path.display()))?;
    truth.write_record([
        "frame",
        "t_s",
        "in_view",
        "u",
        "v",
        "area_px",
        "distance_m",
        "target_x_m",
        "target_y_m",
        "target_z_m",
    ])?;
    let mut frame = RgbdFrame::kinect();
    for k in 0..frames {
        let due = Micros(start.0 + k * 1_000_000 / FPS);
        while v.now() < due {
            v.step();
            let tau = (v.now().0 - start.0) as f64 * 1e-6 - TARGET_STILL_S;
            if tau >= 0.0 {
                let (p, vel) = target_at(tau);
                v.set_target(p, vel);
            }
        }
        camera.faults = v.scene_faults().clone();
        let t_s = v.now().as_secs_f64();
        let plant = v.plant();
        let seen = camera.render(
            &CameraPose::of_body(&plant.body),
            plant.target.position,
            t_s,
            &mut frame,
        );
        let name = format!("{k:0digits$}");
        frames_io::write(&args.out, &name, &frame)?;
        truth.write_record(truth_row(&name, t_s, &seen))?;
    }
    truth
        .flush()
        .with_context(|| format!("cannot write {}", truth_path.display()))?;
    eprintln!(
        "hexa-sim: {frames} frames and truth.csv in {}",
        args.out.display()
    );
    Ok(())
}

fn truth_row(name: &str, t_s: f64, seen: &RenderTruth) -> [String; 10] {
    let (u, v) = seen
        .centre_px
        .map_or((String::new(), String::new()), |(u, v)| {
            (format!("{u:.2}"), format!("{v:.2}"))
        });
    let [x, y, z] = seen.target_body_m;
    [
        name.to_owned(),
        format!("{t_s:.3}"),
        u8::from(seen.in_view).to_string(),
        u,
        v,
        seen.visible_area_px.to_string(),
        format!("{:.4}", seen.distance_m),
        format!("{x:.4}"),
        format!("{y:.4}"),
        format!("{z:.4}"),
    ]
}
