//! `hexa-sim`: the simulated Hexa vehicle on a serial device, on a pty, or headless.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use anyhow::Context;
use clap::{Args, Parser, Subcommand};
use hexa_sim::LinkConfig;
use hexa_sim::faults::Fault;
use hexa_sim::transport::{self, Port, PtyHost, SerialDevice};
use hexa_sim::{Vehicle, VehicleConfig, script};

#[derive(Debug, Parser)]
#[command(
    name = "hexa-sim",
    version,
    about = "The simulated Hexa hexacopter: firmware and plant",
    long_about = "The simulated Hexa hexacopter. Its firmware (DCM filter, PID cascade, flight \
                  state machine, failsafes, telemetry) flies a simulated airframe and talks the \
                  Hexa token protocol on a serial device, on a pty it opens itself, or headless \
                  from a script.",
    after_help = "Examples:\n  hexa-sim pty                                  # then: hexa-gcs --port <printed path>\n  hexa-sim serve --port /dev/ttyUSB0 --baud 57600\n  hexa-sim run --script assets/scenarios/mission.txt --out mission.csv --seed 1"
)]
struct Cli {
    #[command(flatten)]
    common: Common,
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Args)]
struct Common {
    /// Seed of every noise source: the same seed gives the same bytes out.
    #[arg(long, global = true, default_value_t = 0)]
    seed: u64,
    /// Reject uplink commands that carry no checksum (reason 6).
    #[arg(long, global = true)]
    strict: bool,
    /// Send downlink tokens without checksums (the thesis's bare `[gx30]`).
    #[arg(long, global = true)]
    no_checksum: bool,
    /// Inject a fault at start, NAME=VALUE; repeatable. Names: link-drop (s), byte-error
    /// (probability), gyro-bias (°/s), accel-noise (×), motor-loss (1–6), battery (V),
    /// vision-drop (s).
    #[arg(long = "fault", global = true, value_name = "NAME=VALUE")]
    faults: Vec<Fault>,
    /// `serve`/`pty`: run simulated time this many times faster than the wall clock
    /// (for tests that do not measure timing).
    #[arg(long, global = true, default_value_t = 1.0, value_parser = parse_speed)]
    speed: f64,
    /// Link baud rate (8N1); the telemetry schedule is sized to it.
    #[arg(long, global = true, default_value_t = 115_200, value_parser = clap::value_parser!(u32).range(1200..=4_000_000))]
    baud: u32,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Real-time vehicle on a serial device (a pty slave works).
    Serve {
        /// Serial device, e.g. /dev/ttyUSB0.
        #[arg(long, value_name = "PATH")]
        port: String,
    },
    /// Open a pty pair and serve the vehicle on it; prints `PTY <path>` first.
    Pty,
    /// Headless: play a script as fast as the CPU allows and write a CSV row per 10 ms.
    Run {
        /// Script: `<t_s> send <uplink>`, `<t_s> target x y z [vx vy vz]`,
        /// `<t_s> fault <name> <value>`, `<t_s> end`, `# comment`.
        #[arg(long, value_name = "FILE")]
        script: PathBuf,
        /// CSV output.
        #[arg(long, value_name = "FILE.csv")]
        out: PathBuf,
    },
    /// Moved: step metrics are the station's (`hexa-gcs stepinfo`, same flags and output).
    #[command(hide = true, disable_help_flag = true)]
    Stepinfo {
        #[arg(trailing_var_arg = true, allow_hyphen_values = true, hide = true)]
        args: Vec<String>,
    },
    /// Score the firmware's attitude filter on BROAD recordings (IMU + optical truth),
    /// beside Madgwick (β 0.12) and Mahony (Kp 0.74, Ki 0.0012) from the `ahrs` crate.
    ImuEval {
        /// One JSON array, one object per file, instead of a table.
        #[arg(long)]
        json: bool,
        /// Do not use the magnetometer (heading is then not observable).
        #[arg(long)]
        no_mag: bool,
        /// Also write DIR/<name>.csv with t_s,qw,qx,qy,qz (sensor-to-ENU) per sample.
        #[arg(long, value_name = "DIR")]
        quat_out: Option<PathBuf>,
        /// BROAD trial CSVs.
        #[arg(required = true, value_name = "CSV")]
        files: Vec<PathBuf>,
    },
}

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("info")).init();
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("hexa-sim: {e:#}");
            ExitCode::from(2)
        }
    }
}

fn vehicle(common: &Common) -> anyhow::Result<Vehicle> {
    let config = VehicleConfig {
        seed: common.seed,
        link: LinkConfig {
            baud: common.baud,
            strict: common.strict,
            checksum: !common.no_checksum,
        },
        ..VehicleConfig::default()
    };
    let mut v = Vehicle::new(&config).context("vehicle parameters")?;
    for f in &common.faults {
        log::info!("fault {f}");
        v.apply_fault(*f);
    }
    Ok(v)
}

fn imu_eval(
    files: &[PathBuf],
    json: bool,
    use_mag: bool,
    quat_out: Option<&std::path::Path>,
) -> anyhow::Result<()> {
    use hexa_sim::imu_eval::{self, Peer};
    let params = hexa_sim::params::FirmwareParams::default();
    if let Some(dir) = quat_out {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let mut objects = Vec::new();
    let mut failed = 0;
    let mut sums = [0.0f64; 3];
    let mut n = 0;
    if !json {
        println!(
            "{:<46} {:>9} {:>9} {:>9}   {:>9} {:>9}   {:>9} {:>9}",
            "file", "incl", "heading", "total", "Madg.inc", "Madg.hdg", "Mah.inc", "Mah.hdg"
        );
    }
    for f in files {
        let name = f.file_stem().map_or_else(
            || f.display().to_string(),
            |s| s.to_string_lossy().into_owned(),
        );
        let trial = match imu_eval::load(f) {
            Ok(t) => t,
            Err(e) => {
                failed += 1;
                eprintln!("hexa-sim: {}: {e}", f.display());
                objects.push(
                    serde_json::json!({ "file": f.display().to_string(), "error": e.to_string() }),
                );
                continue;
            }
        };
        let ours = imu_eval::run_hexa(&trial, &params, use_mag);
        let s = imu_eval::score(&ours, &trial);
        let mg = imu_eval::score(&imu_eval::run_peer(&trial, Peer::Madgwick, use_mag), &trial);
        let mh = imu_eval::score(&imu_eval::run_peer(&trial, Peer::Mahony, use_mag), &trial);
        if let Some(dir) = quat_out {
            imu_eval::write_quats(&dir.join(format!("{name}.csv")), &trial, &ours)?;
        }
        sums[0] += s.inclination_deg;
        sums[1] += mg.inclination_deg;
        sums[2] += mh.inclination_deg;
        n += 1;
        if json {
            objects.push(serde_json::json!({
                "file": f.display().to_string(),
                "inclination_rmse_deg": s.inclination_deg,
                "heading_rmse_deg": s.heading_deg,
                "total_rmse_deg": s.total_deg,
                "samples": s.samples,
                "madgwick": { "inclination_rmse_deg": mg.inclination_deg, "heading_rmse_deg": mg.heading_deg, "total_rmse_deg": mg.total_deg },
                "mahony": { "inclination_rmse_deg": mh.inclination_deg, "heading_rmse_deg": mh.heading_deg, "total_rmse_deg": mh.total_deg },
            }));
        } else {
            println!(
                "{name:<46} {:>9.2} {:>9.2} {:>9.2}   {:>9.2} {:>9.2}   {:>9.2} {:>9.2}",
                s.inclination_deg,
                s.heading_deg,
                s.total_deg,
                mg.inclination_deg,
                mg.heading_deg,
                mh.inclination_deg,
                mh.heading_deg
            );
        }
    }
    if json {
        println!("{}", serde_json::to_string_pretty(&objects)?);
    } else if n > 0 {
        let k = n as f64;
        println!(
            "{:<46} {:>9.2} {:>9} {:>9}   {:>9.2} {:>9}   {:>9.2}",
            "mean inclination",
            sums[0] / k,
            "",
            "",
            sums[1] / k,
            "",
            sums[2] / k
        );
        println!(
            "(BROAD: Laidig, Caruso, Cereatti, Seel, Data 6(7) 2021, doi:10.3390/data6070072, CC BY 4.0)"
        );
    }
    if failed > 0 {
        anyhow::bail!("{failed} of {} files could not be evaluated", files.len());
    }
    Ok(())
}

fn parse_speed(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if (0.1..=50.0).contains(&v) => Ok(v),
        _ => Err(format!("'{s}' is not a speed factor between 0.1 and 50")),
    }
}

fn stop_flag() -> anyhow::Result<Arc<AtomicBool>> {
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    ctrlc::set_handler(move || s.store(true, Ordering::Relaxed))
        .context("installing the SIGINT/SIGTERM handler")?;
    Ok(stop)
}

/// The stop flag must exist before anything announces the server (the `PTY` line, the
/// "serving" log): a client that signals as soon as it reads the announcement would
/// otherwise kill the process with the default SIGTERM action.
fn serve(mut v: Vehicle, port: &mut dyn Port, speed: f64, stop: &AtomicBool) -> anyhow::Result<()> {
    transport::run_scaled(&mut v, port, stop, speed).context("link")?;
    log::info!("stopped after {:.1} s", v.now().as_secs_f64());
    Ok(())
}

fn run(cli: Cli) -> anyhow::Result<()> {
    let common = cli.common;
    match cli.command {
        Command::Serve { port } => {
            let stop = stop_flag()?;
            let v = vehicle(&common)?;
            let mut dev = SerialDevice::open(&port, common.baud)
                .with_context(|| format!("cannot open {port}"))?;
            log::info!("serving on {port} at {} baud", common.baud);
            serve(v, &mut dev, common.speed, &stop)
        }
        Command::Pty => {
            let stop = stop_flag()?;
            let v = vehicle(&common)?;
            let mut host = PtyHost::open().context("cannot open a pty pair")?;
            // The first stdout line is the contract: scripts and tests read it.
            println!("PTY {}", host.path.display());
            use std::io::Write;
            std::io::stdout().flush().context("stdout")?;
            serve(v, &mut host, common.speed, &stop)
        }
        Command::Stepinfo { args } => anyhow::bail!(
            "stepinfo moved to the station: run `hexa-gcs stepinfo {}`",
            args.join(" ")
        ),
        Command::ImuEval {
            json,
            no_mag,
            quat_out,
            files,
        } => imu_eval(&files, json, !no_mag, quat_out.as_deref()),
        Command::Run { script, out } => {
            let lines = script::parse_file(&script)?;
            let mut v = vehicle(&common)?;
            let file = std::fs::File::create(&out)
                .with_context(|| format!("cannot create {}", out.display()))?;
            // 256 KiB a write: the 9 MB of a 600 s run in 35 system calls, not 1100.
            let csv = std::io::BufWriter::with_capacity(1 << 18, file);
            let summary = script::run(&mut v, &lines, csv)?;
            eprintln!(
                "hexa-sim: {:.1} s simulated, {} rows to {}, final mode {}",
                summary.duration_s,
                summary.rows,
                out.display(),
                v.firmware().state().name()
            );
            Ok(())
        }
    }
}
