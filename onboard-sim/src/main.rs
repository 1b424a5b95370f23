//! `hexa-sim`: the simulated Hexa vehicle.

use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[derive(Debug, Parser)]
#[command(
    name = "hexa-sim",
    version,
    about = "The simulated Hexa hexacopter: firmware and plant"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Real-time vehicle on a serial device (a pty slave works).
    Serve,
    /// Open a pty pair and serve the vehicle on it.
    Pty,
    /// Headless run of a script, as fast as the CPU allows.
    Run,
}

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("info")).init();
    let cli = Cli::parse();
    let name = match cli.command {
        Command::Serve => "serve",
        Command::Pty => "pty",
        Command::Run => "run",
    };
    eprintln!("hexa-sim: '{name}' is not available in this build yet");
    ExitCode::from(2)
}
