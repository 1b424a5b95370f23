//! `hexa-sim`: the simulated Hexa vehicle on a serial device, on a pty, or headless.

use std::path::PathBuf;
use std::process::ExitCode;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

mod cli_args;
mod gestures_cli;
mod imu_eval_cli;
mod vision_cli;
mod vision_detect_cli;
mod vision_render_cli;

use anyhow::Context;
use clap::{Args, Parser, Subcommand};
use hexa_sim::LinkConfig;
use hexa_sim::fc::FlightController;
use hexa_sim::onboard::gestures::GestureModel;
use hexa_sim::pil::{Board, Channel, PilOptions, QemuFc};
use hexa_sim::transport::{self, Port, PtyHost, SerialDevice};
use hexa_sim::{Vehicle, VehicleConfig, script};

#[derive(Debug, Parser)]
#[command(
    name = "hexa-sim",
    version,
    about = "The simulated Hexa hexacopter: firmware and plant; the firmware on an emulated MCU",
    long_about = "The simulated Hexa hexacopter. Its firmware (inertial attitude filter, or the \
                  thesis's DCM filter with --estimator dcm; PID cascade, flight state machine, \
                  failsafes, telemetry) flies a simulated airframe and talks the \
                  Hexa token protocol on a serial device, on a pty it opens itself, or headless \
                  from a script.",
    after_help = "Examples:\n  hexa-sim pty                                  # then: hexa-gcs --port <printed path>\n  hexa-sim serve --port /dev/ttyUSB0 --baud 57600\n  hexa-sim run --script assets/scenarios/mission.txt --out mission.csv --seed 1\n  hexa-sim pil --script assets/scenarios/hover.txt --out hover.csv   # firmware in QEMU"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// The flags of the subcommands that fly a vehicle (`serve`, `pty`, `run`, `pil`): each
/// subcommand lists only the options it takes.
#[derive(Debug, Args)]
struct VehicleArgs {
    #[command(flatten)]
    noise: cli_args::Noise,
    /// Reject uplink commands that carry no checksum (reason 6).
    #[arg(long)]
    strict: bool,
    /// Send downlink tokens without checksums (the thesis's bare `[gx30]`).
    #[arg(long)]
    no_checksum: bool,
    #[command(flatten)]
    faults: cli_args::Faults,
    #[command(flatten)]
    estimator: cli_args::Estimator,
    /// What the camera gives the onboard computer: `rendered` 640×480 RGB-D frames that
    /// the vision pipeline reads (the default), or the detection `model`'s pixel centre
    /// and distance (no pixels; for long headless runs, thousands × real time).
    #[arg(long, value_enum, default_value = "rendered")]
    camera: hexa_sim::params::CameraArg,
    /// The room's floor plan for the rendered camera, XMIN,YMIN,XMAX,YMAX in metres NED
    /// (default −3,−3,5,3; the take-off point is the origin). A scripted target must stay
    /// inside it: `run` refuses a path that leaves it.
    #[arg(long, value_name = "XMIN,YMIN,XMAX,YMAX", allow_hyphen_values = true, value_parser = parse_room)]
    room: Option<[f64; 4]>,
    /// The operator's gestures on from the start: a synthetic operator in front of the
    /// Kinect and the recogniser in the firmware, with the shipped model unless
    /// `--gesture-model` names another. A script's first `gesture` line turns them on
    /// too.
    #[arg(long)]
    gestures: bool,
    /// Gesture model file (`hexa-sim gestures train`); implies `--gestures`.
    #[arg(long, value_name = "MODEL.json")]
    gesture_model: Option<PathBuf>,
    /// Link baud rate (8N1); the telemetry schedule is sized to it.
    #[arg(long, default_value_t = hexa_protocol::serial::DEFAULT_BAUD, value_parser = hexa_protocol::serial::parse_baud)]
    baud: u32,
}

/// The vehicle against the wall clock (`serve`, `pty`, `pil --pty`).
#[derive(Debug, Args)]
struct Pace {
    /// Run simulated time this many times faster than the wall clock (for tests that do
    /// not measure timing).
    #[arg(long, default_value_t = 1.0, value_parser = cli_args::number_in(0.1..=50.0, "×"))]
    speed: f64,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Real-time vehicle on a serial device (a pty slave works).
    Serve {
        /// Serial device, e.g. /dev/ttyUSB0.
        #[arg(long, value_name = "PATH")]
        port: String,
        #[command(flatten)]
        vehicle: VehicleArgs,
        #[command(flatten)]
        pace: Pace,
    },
    /// Open a pty pair and serve the vehicle on it; prints `PTY <path>` first.
    Pty {
        #[command(flatten)]
        vehicle: VehicleArgs,
        #[command(flatten)]
        pace: Pace,
    },
    /// Headless: play a script as fast as the CPU allows and write a CSV row per 10 ms.
    Run {
        /// Script: `<t_s> send <uplink>`, `<t_s> target x y z [vx vy vz]`,
        /// `<t_s> fault <name> <value>`, `<t_s> gesture <class>`, `<t_s> end`, `# comment`.
        #[arg(long, value_name = "FILE")]
        script: PathBuf,
        /// CSV output.
        #[arg(long, value_name = "FILE.csv")]
        out: PathBuf,
        #[command(flatten)]
        vehicle: VehicleArgs,
    },
    /// Processor in the loop: the plant here, the firmware in the `hexa-fc` image on
    /// QEMU's mps2-an386 (Cortex-M4), in lockstep over its UART. With --script and
    /// --out, as `run` (same script, same CSV); with --pty, as `pty` (the station's
    /// bytes ride on the same UART). Prints the loop costs measured on the MCU.
    #[command(group(clap::ArgGroup::new("flight").required(true).args(["script", "pty"])))]
    Pil {
        /// Script, as for `run`.
        #[arg(long, value_name = "FILE", requires = "out", conflicts_with = "pty")]
        script: Option<PathBuf>,
        /// CSV output, as for `run`.
        #[arg(long, value_name = "FILE.csv", requires = "script")]
        out: Option<PathBuf>,
        /// Serve the vehicle on a pty instead (prints `PTY <path>` first).
        #[arg(long)]
        pty: bool,
        /// The board: `mps2` (QEMU's mps2-an386, image `hexa-fc`) or `f405` (the
        /// STM32F405 on QEMU's netduinoplus2, image `hexa-fc-f405`).
        #[arg(long, value_enum, default_value_t = Board::Mps2)]
        board: Board,
        /// What carries the ticks after the boot: `semihosting` (a frame per trap,
        /// several times faster than real time) or `uart` (the board's UART, byte by
        /// byte, as on a real board: 0.6–1.3× real time on mps2, about half on f405).
        #[arg(long, value_enum, default_value_t = ChannelArg::Semihosting)]
        pil_channel: ChannelArg,
        /// The image (default: the board's, where `cargo build -p hexa-fc --target
        /// thumbv7em-none-eabihf --profile fc` puts it).
        #[arg(long, value_name = "ELF")]
        image: Option<PathBuf>,
        /// The emulator.
        #[arg(long, value_name = "PROGRAM", default_value = "qemu-system-arm")]
        qemu: String,
        #[command(flatten)]
        vehicle: VehicleArgs,
        // With `--pty`: the station's pace.
        #[command(flatten)]
        pace: Pace,
    },
    /// The Kinect colour-target pipeline on frames from disk, and the plant's camera.
    Vision {
        #[command(subcommand)]
        command: vision_cli::VisionCommand,
    },
    /// Synthetic operators, the human/noise classifier and the gesture network.
    Gestures {
        #[command(subcommand)]
        command: gestures_cli::GesturesCommand,
    },
    /// Score the firmware's attitude filter on BROAD recordings (IMU + optical truth),
    /// beside Madgwick (β 0.12), Mahony (Kp 0.74, Ki 0.0012) and VQF (its defaults).
    ImuEval {
        /// Also inject each fault (magnet, shock, saturation, gap, bias-step) into every
        /// file and report how far each filter strays and how fast it recovers.
        #[arg(long = "faults")]
        fault_table: bool,
        /// Also fit τ_acc on all files but one and score the one left out, for each file.
        #[arg(long)]
        leave_one_out: bool,
        /// Also score the inertial filter with each of its design choices off in turn.
        #[arg(long)]
        ablation: bool,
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
        #[command(flatten)]
        estimator: cli_args::Estimator,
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

fn vehicle(args: &VehicleArgs) -> anyhow::Result<Vehicle> {
    let config = config(args);
    let v = Vehicle::new(&config).context("vehicle parameters")?;
    prepare(v, args)
}

fn config(args: &VehicleArgs) -> VehicleConfig {
    let mut config = VehicleConfig {
        seed: args.noise.seed,
        link: LinkConfig {
            baud: args.baud,
            strict: args.strict,
            checksum: !args.no_checksum,
        },
        ..VehicleConfig::default()
    };
    config.firmware.attitude_estimator = args.estimator.estimator.into();
    config.sensors.camera = args.camera.into();
    config.sensors.camera_scene = camera_scene(args);
    config
}

/// Gestures and faults as the flags ask.
fn prepare<F: FlightController>(
    mut v: Vehicle<F>,
    args: &VehicleArgs,
) -> anyhow::Result<Vehicle<F>> {
    if let Some(path) = &args.gesture_model {
        let model = GestureModel::load(path)
            .with_context(|| format!("gesture model {}", path.display()))?;
        v.enable_gestures(model);
    } else if args.gestures {
        v.enable_gestures(GestureModel::shipped().context("the shipped gesture model")?);
    }
    for f in &args.faults.list {
        log::info!("fault {f}");
        v.apply_fault(*f);
    }
    Ok(v)
}

/// The rendered camera sees the target only inside the room: a script that walks it
/// through a wall would fly a vehicle that loses vision and lands, silently. Refuse it at
/// load, saying where and when, and how to make the room bigger.
fn check_target_path<F: FlightController>(
    path: &std::path::Path,
    lines: &[script::Line],
    v: &Vehicle<F>,
    args: &VehicleArgs,
) -> anyhow::Result<()> {
    if args.camera != hexa_sim::params::CameraArg::Rendered {
        return Ok(());
    }
    let scene = camera_scene(args);
    let (lo, hi) = (scene.room_min, scene.room_max);
    let Some((t, p)) = script::target_leaves_room(
        lines,
        v.truth().target,
        lo,
        hi,
        scene.target_radius_m,
        script::end_time(lines),
    ) else {
        return Ok(());
    };
    anyhow::bail!(
        "{}: the target leaves the room at t = {t:.2} s, at ({:.2}, {:.2}, {:.2}) m NED; the \
         room spans x {}…{} m, y {}…{} m, height 0…{} m, and the rendered camera cannot see \
         through its walls. Make the room bigger with --room XMIN,YMIN,XMAX,YMAX (metres, \
         NED), keep the path inside it, or fly on --camera model",
        path.display(),
        p.x,
        p.y,
        p.z,
        lo[0],
        hi[0],
        lo[1],
        hi[1],
        -lo[2]
    )
}

/// The camera's scene: the default one, with `--room`'s floor plan if given.
fn camera_scene(args: &VehicleArgs) -> hexa_sim::plant::camera::CameraSceneParams {
    let mut scene = hexa_sim::plant::camera::CameraSceneParams::default();
    if let Some([x0, y0, x1, y1]) = args.room {
        (scene.room_min[0], scene.room_min[1]) = (x0, y0);
        (scene.room_max[0], scene.room_max[1]) = (x1, y1);
    }
    scene
}

/// `--room XMIN,YMIN,XMAX,YMAX`: the room's floor plan, m NED.
fn parse_room(s: &str) -> Result<[f64; 4], String> {
    let v: Vec<f64> = s
        .split(',')
        .map(|x| {
            x.trim()
                .parse::<f64>()
                .map_err(|_| format!("`{x}` is not a number"))
        })
        .collect::<Result<_, _>>()?;
    match v[..] {
        [x0, y0, x1, y1] if v.iter().all(|x| x.is_finite()) && x0 < x1 && y0 < y1 => {
            Ok([x0, y0, x1, y1])
        }
        [_, _, _, _] => Err(format!("`{s}`: need XMIN < XMAX and YMIN < YMAX, finite")),
        _ => Err(format!("`{s}`: four numbers, XMIN,YMIN,XMAX,YMAX")),
    }
}

/// `pil --pil-channel`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
enum ChannelArg {
    /// ARM semihosting on two host FIFOs: a frame per trap (QEMU only).
    Semihosting,
    /// The board's UART, byte by byte, as a real board has it.
    Uart,
}

impl From<ChannelArg> for Channel {
    fn from(c: ChannelArg) -> Channel {
        match c {
            ChannelArg::Semihosting => Channel::Semihosting,
            ChannelArg::Uart => Channel::Uart,
        }
    }
}

/// `run` and `pil --script`: the script flown into the CSV, and the last line.
fn fly_script<F: FlightController>(
    v: &mut Vehicle<F>,
    script: &std::path::Path,
    lines: &[script::Line],
    out: &std::path::Path,
    args: &VehicleArgs,
    where_: &str,
) -> anyhow::Result<()> {
    check_target_path(script, lines, v, args)?;
    let file =
        std::fs::File::create(out).with_context(|| format!("cannot create {}", out.display()))?;
    // 256 KiB a write: the 9 MB of a 600 s run in 35 system calls, not 1100.
    let csv = std::io::BufWriter::with_capacity(1 << 18, file);
    let summary = script::run(v, lines, csv)?;
    eprintln!(
        "hexa-sim: {:.1} s simulated{where_}, {} rows to {}, final mode {}",
        summary.duration_s,
        summary.rows,
        out.display(),
        v.report().state.name()
    );
    Ok(())
}

/// What the MCU's loops cost, as measured in QEMU (stderr: stdout is the pty line).
fn print_costs(fc: &QemuFc) {
    let c = fc.costs();
    let mean = |v: Option<f64>| v.map_or("-".to_owned(), |v| format!("{v:.0}"));
    eprintln!(
        "hexa-sim: MCU instructions (mean/max): attitude step {}/{}, position step {}/{}, \
         whole tick {}/{}, per sample {}; stack peak {} B; real-time factor {:.2} \
         ({:.0} µs a tick; {:.1} B to the MCU, {:.1} B from it)",
        mean(c.mean_instructions(&c.attitude)),
        c.max_instructions(&c.attitude),
        mean(c.mean_instructions(&c.position)),
        c.max_instructions(&c.position),
        mean(c.mean_instructions(&c.tick)),
        c.max_instructions(&c.tick),
        mean(c.sample_instructions()),
        c.stack_peak,
        c.real_time_factor(),
        c.wall_per_tick().as_secs_f64() * 1e6,
        c.bytes_to_fc as f64 / c.exchanged.max(1) as f64,
        c.bytes_from_fc as f64 / c.exchanged.max(1) as f64,
    );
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
fn serve<F: FlightController>(
    mut v: Vehicle<F>,
    port: &mut dyn Port,
    speed: f64,
    stop: &AtomicBool,
) -> anyhow::Result<()> {
    transport::run_scaled(&mut v, port, stop, speed).context("link")?;
    log::info!("stopped after {:.1} s", v.now().as_secs_f64());
    Ok(())
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Serve {
            port,
            vehicle: args,
            pace,
        } => {
            let stop = stop_flag()?;
            let v = vehicle(&args)?;
            let mut dev = SerialDevice::open(&port, args.baud)
                .with_context(|| format!("cannot open {port}"))?;
            log::info!("serving on {port} at {} baud", args.baud);
            serve(v, &mut dev, pace.speed, &stop)
        }
        Command::Pty {
            vehicle: args,
            pace,
        } => {
            let stop = stop_flag()?;
            let v = vehicle(&args)?;
            let mut host = PtyHost::open().context("cannot open a pty pair")?;
            // The first stdout line is the contract: scripts and tests read it.
            println!("PTY {}", host.path.display());
            use std::io::Write;
            std::io::stdout().flush().context("stdout")?;
            serve(v, &mut host, pace.speed, &stop)
        }
        Command::Vision { command } => vision_cli::run(command),
        Command::Gestures { command } => gestures_cli::run(command),
        Command::ImuEval {
            fault_table,
            leave_one_out,
            ablation,
            json,
            no_mag,
            quat_out,
            files,
            estimator,
        } => imu_eval_cli::run(&imu_eval_cli::Options {
            files: &files,
            json,
            use_mag: !no_mag,
            quat_out: quat_out.as_deref(),
            estimator: estimator.estimator.into(),
            faults: fault_table,
            leave_one_out,
            ablation,
        }),
        Command::Pil {
            script,
            out,
            pty,
            board,
            pil_channel,
            image,
            qemu,
            vehicle: args,
            pace,
        } => {
            let config = config(&args);
            let mut options = PilOptions::new(board, args.estimator.estimator.into(), config.link);
            options.qemu = qemu;
            options.channel = pil_channel.into();
            if let Some(image) = image {
                options.image = image;
            }
            // A bad script is refused before the emulator boots.
            let lines = match &script {
                Some(path) => Some(script::parse_file(path)?),
                None => None,
            };
            config.validate().context("vehicle parameters")?;
            let fc = QemuFc::start(&options).context("the flight controller in QEMU")?;
            let v = Vehicle::with_fc(&config, fc).context("vehicle parameters")?;
            let mut v = prepare(v, &args)?;
            if pty {
                let stop = stop_flag()?;
                let mut host = PtyHost::open().context("cannot open a pty pair")?;
                println!("PTY {}", host.path.display());
                use std::io::Write;
                std::io::stdout().flush().context("stdout")?;
                let (wall, sim) = (std::time::Instant::now(), v.now());
                let result = transport::run_scaled(&mut v, &mut host, &stop, pace.speed);
                let (wall, sim) = (
                    wall.elapsed().as_secs_f64(),
                    v.now().as_secs_f64() - sim.as_secs_f64(),
                );
                // Whether the MCU kept the station's pace: 1.00 at `--speed 1`.
                eprintln!(
                    "hexa-sim: {sim:.1} s of the vehicle's clock in {wall:.1} s of the wall's: {:.3}×",
                    sim / wall.max(1e-9)
                );
                print_costs(v.fc());
                return result.context("link");
            }
            let (Some(script), Some(out), Some(lines)) = (script, out, lines) else {
                anyhow::bail!("pil needs --script and --out, or --pty");
            };
            fly_script(&mut v, &script, &lines, &out, &args, " on the MCU")?;
            print_costs(v.fc());
            Ok(())
        }
        Command::Run {
            script,
            out,
            vehicle: args,
        } => {
            let lines = script::parse_file(&script)?;
            let mut v = vehicle(&args)?;
            fly_script(&mut v, &script, &lines, &out, &args, "")
        }
    }
}
