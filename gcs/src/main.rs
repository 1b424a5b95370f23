//! `hexa-gcs`: the Hexa ground control station.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::{Parser, Subcommand};
use hexa_gcs::app::{StationApp, run_window};
use hexa_gcs::bridge::{Bridge, BridgeConfig, Endpoint};
use hexa_gcs::recording::{self, RecordReader};
use hexa_gcs::renderer::RendererChoice;
use hexa_gcs::station::{LinkTarget, Station};

#[derive(Debug, Parser)]
#[command(
    name = "hexa-gcs",
    version,
    about = "Hexa ground control station",
    long_about = "Hexa ground control station. With no arguments the window opens on the embedded \
                  simulated vehicle (when built with the `simulator` feature, the default). Every session is recorded (both directions, raw bytes with time \
                  stamps) under the platform's data directory, or $HEXA_GCS_DATA_DIR.",
    after_help = "Examples:\n  hexa-gcs                                  # the embedded simulator\n  hexa-gcs --port /dev/ttyUSB0 --baud 57600\n  hexa-gcs --port /dev/pts/5                # what `hexa-sim pty` printed\n  hexa-gcs --replay ~/.local/share/hexa-gcs/recordings/hexa-….hexarec\n  hexa-gcs export flight.hexarec flight.csv\n  hexa-gcs export flight.hexarec flight.tlog  # MAVLink log: mavlogdump, MAVExplorer\n  hexa-gcs --mavlink udpout:127.0.0.1:14550  # QGroundControl watches (add --mavlink-commands to fly)\n  hexa-gcs monitor --port /dev/pts/5\n  hexa-gcs stepinfo --num 101 --den 1,6.848,95.52\n  hexa-gcs stepinfo --csv mission.csv --column pitch_deg --t0 2 --json"
)]
struct Cli {
    /// Serial device of a vehicle (a pty path works).
    #[arg(long, value_name = "PATH", conflicts_with = "replay")]
    port: Option<String>,
    /// Baud rate of --port.
    #[arg(long, default_value_t = hexa_protocol::serial::DEFAULT_BAUD, value_parser = hexa_protocol::serial::parse_baud)]
    baud: u32,
    /// Open a recording (read-only).
    #[arg(long, value_name = "FILE")]
    replay: Option<PathBuf>,
    /// Do not record this session.
    #[arg(long)]
    no_record: bool,
    /// Diagnostic: start with SECONDS of synthetic history in the plots (every downlink
    /// quantity at 30 Hz, ending at start-up) and the plot window that wide, to measure
    /// what drawing a long session costs on this machine.
    #[arg(long, value_name = "SECONDS", hide = true, value_parser = clap::value_parser!(u32).range(1..=86_400))]
    diag_history: Option<u32>,
    /// Which renderer draws the window: auto is wgpu on a GPU and OpenGL (glow) when
    /// the only adapter is a CPU rasterizer, where it draws several times cheaper.
    #[arg(long, value_enum, default_value_t = RendererChoice::Auto)]
    renderer: RendererChoice,
    #[command(flatten)]
    mavlink: MavlinkArgs,
    #[command(subcommand)]
    command: Option<Command>,
}

/// The MAVLink bridge's flags (SPEC §10), on the window and on `monitor`.
#[derive(Debug, clap::Args)]
struct MavlinkArgs {
    /// Bridge the vehicle to MAVLink (QGroundControl, MAVProxy, pymavlink); repeatable.
    /// ENDPOINT as MAVProxy writes it: udpout:HOST:PORT (send to a ground station
    /// listening there, e.g. udpout:127.0.0.1:14550 for QGroundControl), udpin:HOST:PORT
    /// (listen; answer whoever sent last), tcpin:HOST:PORT. A left-out HOST is 127.0.0.1.
    #[arg(long = "mavlink", value_name = "ENDPOINT")]
    endpoints: Vec<Endpoint>,
    /// Let MAVLink clients command the vehicle (take-off, land, mode, kill, manual
    /// control, gains). Without it every command is answered DENIED and nothing reaches
    /// the vehicle.
    #[arg(long, requires = "endpoints")]
    mavlink_commands: bool,
    /// The MAVLink system id the vehicle has.
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u8).range(1..=255))]
    mavlink_sysid: u8,
    /// MAVLink 2 signing: the key is the SHA-256 of FILE's first line (as MAVProxy's
    /// `signing setup` and QGroundControl derive it). Everything sent is signed; only
    /// messages with a valid, fresh signature are taken. Needed for --mavlink-commands
    /// on an endpoint that is not loopback.
    #[arg(long, value_name = "FILE", requires = "endpoints")]
    mavlink_signing_key: Option<PathBuf>,
}

impl MavlinkArgs {
    /// Bind the bridge's endpoints (`None` without `--mavlink`).
    fn open(&self) -> anyhow::Result<Option<Bridge>> {
        if self.endpoints.is_empty() {
            return Ok(None);
        }
        let signing_key = self
            .mavlink_signing_key
            .as_deref()
            .map(hexa_gcs::bridge::signing::key_from_file)
            .transpose()?;
        let config = BridgeConfig {
            endpoints: self.endpoints.clone(),
            commands: self.mavlink_commands,
            sysid: self.mavlink_sysid,
            signing_key,
        };
        // SPEC §10: whoever can reach a non-loopback endpoint could fly the vehicle.
        if let Some(e) = config.unsigned_remote_commands() {
            anyhow::bail!(
                "--mavlink-commands on {e}, which is not loopback, needs --mavlink-signing-key FILE \
                 (or a 127.0.0.1 endpoint behind an SSH tunnel or mavlink-router)"
            );
        }
        let bridge = Bridge::open(config)?;
        for (e, local) in bridge.config.endpoints.iter().zip(bridge.local_addrs()) {
            eprintln!(
                "hexa-gcs: MAVLink {e} (bound to {local}){}{}",
                if self.mavlink_commands {
                    ", commands on"
                } else {
                    ", read-only"
                },
                if bridge.config.signing_key.is_some() {
                    ", signed"
                } else {
                    ""
                }
            );
        }
        Ok(Some(bridge))
    }
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Turn a recording into CSV (one column per dictionary quantity), or into a MAVLink
    /// telemetry log when OUT ends in .tlog (what the bridge would have sent; for
    /// mavlogdump, MAVExplorer, QGroundControl's replay), without a window.
    Export {
        /// The recording.
        file: PathBuf,
        /// The CSV (or .tlog) to write.
        out: PathBuf,
    },
    /// Headless station: connect, send heartbeats, record, print a status line per second.
    Monitor {
        #[arg(long, value_name = "PATH")]
        port: String,
        #[arg(long, default_value_t = hexa_protocol::serial::DEFAULT_BAUD, value_parser = hexa_protocol::serial::parse_baud)]
        baud: u32,
        /// Do not record.
        #[arg(long)]
        no_record: bool,
        #[command(flatten)]
        mavlink: MavlinkArgs,
    },
    /// Step-response metrics of a transfer function (exact) or of a recorded signal,
    /// as the Tuning tab computes them.
    #[command(group(clap::ArgGroup::new("source").required(true).args(["num", "csv"])))]
    Stepinfo {
        /// Numerator coefficients, highest power first: `--num 101`.
        #[arg(
            long,
            value_delimiter = ',',
            allow_hyphen_values = true,
            requires = "den"
        )]
        num: Option<Vec<f64>>,
        /// Denominator coefficients, highest power first: `--den 1,6.848,95.52`.
        #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
        den: Option<Vec<f64>>,
        /// A CSV with a time column (`t_s`) and the signal (`hexa-sim run` and
        /// `hexa-gcs export` write such files).
        #[arg(long, value_name = "FILE", requires = "column")]
        csv: Option<PathBuf>,
        /// The signal's column.
        #[arg(long, value_name = "NAME")]
        column: Option<String>,
        /// When the step was applied, s (metrics are taken from here, relative to the
        /// value here).
        #[arg(long, default_value_t = 0.0)]
        t0: f64,
        /// One JSON object instead of `name value` lines.
        #[arg(long)]
        json: bool,
    },
}

fn main() -> ExitCode {
    hexa_gcs::draw_budget::process_start();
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
            // Checked before the output is created: a wrong input leaves no empty file.
            let mut records = RecordReader::open(&file)?;
            let tlog = out
                .extension()
                .is_some_and(|e| e.eq_ignore_ascii_case("tlog"));
            let anchor = if tlog {
                // The anchor needs the span and the tail: one pass that keeps nothing.
                let scan = recording::scan(&file)?;
                Some(
                    hexa_gcs::bridge::tlog::anchor_from_file(&file, &scan)
                        .with_context(|| format!("{}: no modification time", file.display()))?,
                )
            } else {
                None
            };
            let f = std::fs::File::create(&out)
                .with_context(|| format!("cannot create {}", out.display()))?;
            let w = std::io::BufWriter::with_capacity(256 * 1024, f);
            match anchor {
                Some(anchor) => {
                    let s = hexa_gcs::bridge::tlog::write_tlog(&mut records, 1, anchor, w)
                        .with_context(|| format!("cannot write {}", out.display()))?;
                    eprintln!(
                        "hexa-gcs: {} MAVLink messages ({} heartbeats) to {}",
                        s.messages,
                        s.heartbeats,
                        out.display()
                    );
                    if s.messages == 0 {
                        eprintln!(
                            "hexa-gcs: {} holds no vehicle telemetry: the log is empty",
                            file.display()
                        );
                    }
                }
                None => {
                    let rows = hexa_gcs::export::write_csv(&mut records, w)
                        .with_context(|| format!("cannot export {}", file.display()))?;
                    eprintln!("hexa-gcs: {rows} rows to {}", out.display());
                    records.warn_tail(&file);
                }
            }
            Ok(())
        }
        Some(Command::Monitor {
            port,
            baud,
            no_record,
            mavlink,
        }) => {
            if !std::path::Path::new(&port).exists() {
                anyhow::bail!("{port} does not exist");
            }
            let bridge = mavlink.open()?;
            hexa_gcs::monitor::run(
                station(!no_record),
                LinkTarget::Serial { path: port, baud },
                bridge,
            )
        }
        Some(Command::Stepinfo {
            num,
            den,
            csv,
            column,
            t0,
            json,
        }) => stepinfo(num, den, csv, column, t0, json),
        None => {
            if !cfg!(feature = "simulator") && cli.port.is_none() && cli.replay.is_none() {
                anyhow::bail!("{}", hexa_gcs::station::NO_SIMULATOR);
            }
            if let Some(path) = &cli.port
                && !std::path::Path::new(path).exists()
            {
                anyhow::bail!("{path} does not exist (connect a vehicle, or run `hexa-sim pty`)");
            }
            let replay = match &cli.replay {
                // Its magic checked here so that a bad file is an error before any
                // window; the window reads it (once: a replay streams its file).
                Some(file) => Some((file.clone(), RecordReader::open(file)?)),
                None => None,
            };
            // Bound before the window opens: a port in use is an error on the terminal.
            let bridge = cli.mavlink.open()?;
            let record = !cli.no_record;
            let (port, baud, diag_history) = (cli.port, cli.baud, cli.diag_history);
            run_window("Hexa GCS", cli.renderer, move |settings| {
                // gilrs is made and polled on the core thread, beside the Manual stream.
                let gamepads: hexa_gcs::station_core::GamepadFactory = Box::new(|| {
                    hexa_gcs::joystick::gamepad::Gamepads::new()
                        .map(|g| Box::new(g) as Box<dyn hexa_gcs::joystick::InputSource>)
                });
                let mut app = StationApp::with_core_thread(station(record), Some(gamepads))
                    .context("cannot start the station core")?;
                app.apply_settings(&settings);
                app.core().bridge = bridge;
                if let Some(secs) = diag_history {
                    synthetic_history(&mut app, f64::from(secs));
                }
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

/// `--diag-history`: every downlink quantity at 30 Hz for `secs` before now, as smooth
/// waves inside each entry's range.
fn synthetic_history(app: &mut StationApp, secs: f64) {
    use hexa_protocol::{Link, TokenId};
    let mut core = app.core();
    let store = &mut core.station.store;
    let ids: Vec<TokenId> = TokenId::on(Link::Downlink).collect();
    let n = (secs * 30.0) as u64;
    for k in 0..n {
        let t = (k as f64 - n as f64) / 30.0;
        for (i, id) in ids.iter().enumerate() {
            let e = id.entry();
            let mid = (f64::from(e.min) + f64::from(e.max)) / 2.0;
            let amp = (f64::from(e.max) - f64::from(e.min)) / 8.0;
            let v = mid + amp * (t * 0.3 + i as f64).sin();
            store.record(t, *id, v.round() as i32);
        }
    }
    drop(core);
    app.tabs.plots.view.window_s = secs;
}

/// `hexa-gcs stepinfo`: the metrics as `name value` lines or one JSON object (the same
/// output `hexa-sim stepinfo` gave before the metrics moved to the station).
fn stepinfo(
    num: Option<Vec<f64>>,
    den: Option<Vec<f64>>,
    csv: Option<PathBuf>,
    column: Option<String>,
    t0: f64,
    json: bool,
) -> anyhow::Result<()> {
    use hexa_gcs::stepinfo::{TransferFunction, from_samples};
    let info = match (num, den, csv, column) {
        (Some(n), Some(d), _, _) => TransferFunction::new(&n, &d)?.step_info()?,
        (_, _, Some(path), Some(col)) => {
            let mut rdr =
                ::csv::Reader::from_path(&path).with_context(|| format!("{}", path.display()))?;
            let headers = rdr.headers()?.clone();
            let find = |name: &str| headers.iter().position(|h| h.trim() == name);
            let tc =
                find("t_s").ok_or_else(|| anyhow::anyhow!("{}: no t_s column", path.display()))?;
            let yc = find(&col).ok_or_else(|| {
                anyhow::anyhow!(
                    "{}: no column '{col}' (have: {})",
                    path.display(),
                    headers.iter().collect::<Vec<_>>().join(", ")
                )
            })?;
            let (mut t, mut y) = (Vec::new(), Vec::new());
            for (i, rec) in rdr.records().enumerate() {
                let rec = rec?;
                let parse = |c: usize| rec.get(c).and_then(|v| v.trim().parse::<f64>().ok());
                match (parse(tc), parse(yc)) {
                    (Some(a), Some(b)) => {
                        t.push(a);
                        y.push(b);
                    }
                    _ => anyhow::bail!("{}:{}: not a number", path.display(), i + 2),
                }
            }
            from_samples(&t, &y, t0)?
        }
        _ => anyhow::bail!("give --num and --den, or --csv and --column"),
    };
    if json {
        println!(
            "{}",
            serde_json::json!({
                "rise_time_s": info.rise_time, "settling_time_s": info.settling_time,
                "overshoot_pct": info.overshoot_pct, "peak": info.peak,
                "peak_time_s": info.peak_time, "steady_state": info.steady_state,
            })
        );
    } else {
        print!("{}", info.lines());
    }
    Ok(())
}
