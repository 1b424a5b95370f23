//! `hexa-gcs`: the Hexa ground control station.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::{Parser, Subcommand};
use hexa_gcs::app::{StationApp, run_window};
use hexa_gcs::recording::{self, Recording};
use hexa_gcs::station::{LinkTarget, Station};

#[derive(Debug, Parser)]
#[command(
    name = "hexa-gcs",
    version,
    about = "Hexa ground control station",
    long_about = "Hexa ground control station. With no arguments the window opens on the embedded \
                  simulated vehicle. Every session is recorded (both directions, raw bytes with time \
                  stamps) under the platform's data directory, or $HEXA_GCS_DATA_DIR.",
    after_help = "Examples:\n  hexa-gcs                                  # the embedded simulator\n  hexa-gcs --port /dev/ttyUSB0 --baud 57600\n  hexa-gcs --port /dev/pts/5                # what `hexa-sim pty` printed\n  hexa-gcs --replay ~/.local/share/hexa-gcs/recordings/hexa-….hexarec\n  hexa-gcs export flight.hexarec flight.csv\n  hexa-gcs monitor --port /dev/pts/5"
)]
struct Cli {
    /// Serial device of a vehicle (a pty path works).
    #[arg(long, value_name = "PATH", conflicts_with = "replay")]
    port: Option<String>,
    /// Baud rate of --port.
    #[arg(long, default_value_t = 115_200, value_parser = clap::value_parser!(u32).range(1200..=4_000_000))]
    baud: u32,
    /// Open a recording (read-only).
    #[arg(long, value_name = "FILE")]
    replay: Option<PathBuf>,
    /// Do not record this session.
    #[arg(long)]
    no_record: bool,
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Turn a recording into CSV (one column per dictionary quantity) without a window.
    Export {
        /// The recording.
        file: PathBuf,
        /// The CSV to write.
        out: PathBuf,
    },
    /// Headless station: connect, send heartbeats, record, print a status line per second.
    Monitor {
        #[arg(long, value_name = "PATH")]
        port: String,
        #[arg(long, default_value_t = 115_200, value_parser = clap::value_parser!(u32).range(1200..=4_000_000))]
        baud: u32,
        /// Do not record.
        #[arg(long)]
        no_record: bool,
    },
}

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("info")).init();
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("hexa-gcs: {e:#}");
            ExitCode::from(2)
        }
    }
}

fn station(record: bool) -> Station {
    let mut s = Station::new();
    if record {
        s.recording_dir = Some(recording::default_dir());
    }
    s
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Some(Command::Export { file, out }) => {
            let rec = Recording::open(&file)?;
            let f = std::fs::File::create(&out)
                .with_context(|| format!("cannot create {}", out.display()))?;
            let rows = hexa_gcs::export::write_csv(&rec, std::io::BufWriter::new(f))?;
            eprintln!("hexa-gcs: {rows} rows to {}", out.display());
            Ok(())
        }
        Some(Command::Monitor {
            port,
            baud,
            no_record,
        }) => {
            if !std::path::Path::new(&port).exists() {
                anyhow::bail!("{port} does not exist");
            }
            hexa_gcs::monitor::run(station(!no_record), LinkTarget::Serial { path: port, baud })
        }
        None => {
            if let Some(path) = &cli.port
                && !std::path::Path::new(path).exists()
            {
                anyhow::bail!("{path} does not exist (connect a vehicle, or run `hexa-sim pty`)");
            }
            let replay = match &cli.replay {
                // Opened here too so that a bad file is an error before any window.
                Some(file) => Some((file.clone(), Recording::open(file)?)),
                None => None,
            };
            let record = !cli.no_record;
            let (port, baud) = (cli.port, cli.baud);
            run_window("Hexa GCS", move |settings| {
                // gilrs is made and polled on the core thread, beside the Manual stream.
                let gamepads: hexa_gcs::station_core::GamepadFactory = Box::new(|| {
                    hexa_gcs::joystick::gamepad::Gamepads::new()
                        .map(|g| Box::new(g) as Box<dyn hexa_gcs::joystick::InputSource>)
                });
                let mut app = StationApp::with_core_thread(station(record), Some(gamepads))
                    .context("cannot start the station core")?;
                app.apply_settings(&settings);
                if let Some((file, _)) = replay {
                    if let Err(e) = app.open_replay(&file) {
                        app.notice = Some(e);
                    }
                    return Ok(app);
                }
                let (target, notice) = match port {
                    Some(path) => (LinkTarget::Serial { path, baud }, None),
                    None => settings.startup_link(),
                };
                app.notice = notice;
                if let LinkTarget::Serial { path, baud } = &target {
                    app.form.path = path.clone();
                    app.form.baud = *baud;
                }
                app.core().station.connect(target);
                Ok(app)
            })
        }
    }
}
