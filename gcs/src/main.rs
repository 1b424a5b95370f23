//! `hexa-gcs`: the Hexa ground control station.
//!
//! With no arguments the window opens. The station proper (link, telemetry, plots,
//! commands) arrives with issue 5; this binary already parses the command line the
//! SPEC defines and refuses what it cannot do yet with a clear message.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Debug, Parser)]
#[command(name = "hexa-gcs", version, about = "Hexa ground control station")]
struct Cli {
    /// Serial device of a vehicle (e.g. /dev/ttyUSB0, or the path `hexa-sim pty` prints).
    #[arg(long, value_name = "PATH")]
    port: Option<PathBuf>,
    /// Baud rate of --port.
    #[arg(long, default_value_t = 115_200, value_parser = clap::value_parser!(u32).range(1200..=4_000_000))]
    baud: u32,
    /// Open a recording instead of a live link.
    #[arg(long, value_name = "FILE", conflicts_with = "port")]
    replay: Option<PathBuf>,
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Turn a recording into CSV without opening a window.
    Export { file: PathBuf, out: PathBuf },
    /// Headless: connect, send heartbeats, record, print a status line per second.
    Monitor {
        #[arg(long, value_name = "PATH")]
        port: PathBuf,
        #[arg(long, default_value_t = 115_200)]
        baud: u32,
    },
}

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("info")).init();
    let cli = Cli::parse();
    if let Some(cmd) = &cli.command {
        let name = match cmd {
            Command::Export { .. } => "export",
            Command::Monitor { .. } => "monitor",
        };
        eprintln!("hexa-gcs: '{name}' is not available in this build yet");
        return ExitCode::from(2);
    }
    if cli.port.is_some() || cli.replay.is_some() {
        eprintln!("hexa-gcs: --port and --replay are not available in this build yet");
        return ExitCode::from(2);
    }
    match hexa_gcs::app::run_window() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("hexa-gcs: {e:#}");
            ExitCode::from(1)
        }
    }
}
