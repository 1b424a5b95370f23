//! `hexa-sim gestures …` (SPEC §9): synthetic operators to a CSV, training the model,
//! classifying windows, and a whole recording through the vehicle's recogniser.
//! `synth` and `train` take `--seed`; the others draw nothing.

use std::io::BufWriter;
use std::path::{Path, PathBuf};

use anyhow::Context;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use hexa_sim::onboard::gestures::GestureModel;
use hexa_sim::plant::operator::{self, NoiseKind};
use hexa_sim::skeleton_csv::{self, NOISE_LABEL, SkeletonWindow, WINDOW_ROWS};
use hexa_sim::{gesture_stream, skeleton_recording};

#[derive(Debug, clap::Subcommand)]
pub enum GesturesCommand {
    /// Synthetic operators' skeleton windows to a CSV (every class, other motions, noise).
    Synth {
        #[arg(long, value_name = "FILE.csv")]
        out: PathBuf,
        /// People; each makes every flight gesture 25 times and 50 windows of other
        /// motions (family A), and 25 noise windows go with each person.
        #[arg(long, default_value_t = 20, value_parser = clap::value_parser!(u32).range(1..=10_000))]
        persons: u32,
        #[command(flatten)]
        noise: crate::cli_args::Noise,
    },
    /// Train the human/noise classifier and the gesture network into one model file.
    Train {
        /// Skeleton-window CSVs; windows labelled `noise` train the human/noise
        /// classifier, other labelled windows both; unlabelled windows are skipped.
        #[arg(long, required = true, num_args = 1.., value_name = "FILE.csv")]
        data: Vec<PathBuf>,
        #[arg(long, value_name = "MODEL.json")]
        out: PathBuf,
        #[command(flatten)]
        noise: crate::cli_args::Noise,
    },
    /// One row per window: window,predicted,confidence,human.
    Classify {
        #[arg(long, value_name = "MODEL.json")]
        model: PathBuf,
        #[arg(long, value_name = "FILE.csv")]
        data: PathBuf,
        #[arg(long, value_name = "PRED.csv")]
        out: PathBuf,
    },
    /// A whole skeleton recording through the vehicle's recogniser exactly as in flight
    /// (the same windows, debounce and confidence rules): one row per input it fires,
    /// t_s,input,confidence. Check a recorded session with it before flying.
    Stream {
        /// Skeleton recording CSV: t_s, then the 60 joint columns (SPEC §9).
        #[arg(long, value_name = "RECORDING.csv")]
        data: PathBuf,
        /// Model file; without it the model the vehicle ships with.
        #[arg(long, value_name = "MODEL.json")]
        model: Option<PathBuf>,
        /// Where the events go; without it, standard output.
        #[arg(long, value_name = "EVENTS.csv")]
        out: Option<PathBuf>,
        /// The sensor's pitch while recording, degrees (nose up positive), −60 … 60.
        #[arg(long, default_value_t = 0.0, allow_hyphen_values = true, value_parser = crate::cli_args::number_in(-60.0..=60.0, "°"))]
        sensor_pitch_deg: f64,
        /// The sensor's roll while recording, degrees (right side down positive), −60 … 60.
        #[arg(long, default_value_t = 0.0, allow_hyphen_values = true, value_parser = crate::cli_args::number_in(-60.0..=60.0, "°"))]
        sensor_roll_deg: f64,
        /// One row per judged window instead (every 0.1 s): t_s, human, human_frames,
        /// class, confidence, decision, input, reason — why a gesture did or did not fire.
        #[arg(long)]
        explain: bool,
    },
}

/// Noise windows `train` makes when the data hold none.
pub const OWN_NOISE_WINDOWS: usize = 400;

pub fn run(command: GesturesCommand) -> anyhow::Result<()> {
    match command {
        GesturesCommand::Synth {
            out,
            persons,
            noise,
        } => synth(&out, persons, noise.seed),
        GesturesCommand::Train { data, out, noise } => train(&data, &out, noise.seed),
        GesturesCommand::Classify { model, data, out } => classify(&model, &data, &out),
        GesturesCommand::Stream {
            data,
            model,
            out,
            sensor_pitch_deg,
            sensor_roll_deg,
            explain,
        } => stream(
            &data,
            model.as_deref(),
            out.as_deref(),
            [sensor_roll_deg, sensor_pitch_deg],
            explain,
        ),
    }
}

fn synth(out: &Path, persons: u32, seed: u64) -> anyhow::Result<()> {
    let windows = skeleton_csv::synth_windows(persons, seed);
    let file =
        std::fs::File::create(out).with_context(|| format!("cannot create {}", out.display()))?;
    skeleton_csv::write_windows(BufWriter::new(file), &windows)
        .with_context(|| format!("writing {}", out.display()))?;
    eprintln!(
        "hexa-sim: {} windows of {persons} persons to {}",
        windows.len(),
        out.display()
    );
    Ok(())
}

fn read(path: &Path) -> anyhow::Result<Vec<SkeletonWindow>> {
    let file =
        std::fs::File::open(path).with_context(|| format!("cannot open {}", path.display()))?;
    skeleton_csv::read_windows(std::io::BufReader::new(file))
        .with_context(|| format!("{}", path.display()))
}

fn train(data: &[PathBuf], out: &Path, seed: u64) -> anyhow::Result<()> {
    let mut windows = Vec::new();
    for path in data {
        windows.extend(read(path)?);
    }
    let mut own_noise = Vec::new();
    if !windows
        .iter()
        .any(|w| w.label.as_deref() == Some(NOISE_LABEL))
    {
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x0015_E5EE_D000);
        for k in 0..OWN_NOISE_WINDOWS {
            let kind = NoiseKind::ALL[k % NoiseKind::ALL.len()];
            own_noise.push(operator::noise_window(&mut rng, kind));
        }
        eprintln!("hexa-sim: no noise windows in the data; made {OWN_NOISE_WINDOWS}");
    }
    let (gestures, mut noise) = skeleton_csv::training_sets(&windows);
    noise.extend(own_noise.iter().map(Vec::as_slice));
    let started = std::time::Instant::now();
    let model = GestureModel::train(&gestures, &noise, seed)?;
    println!("{}", model.cross_validation.render());
    println!(
        "σ = {} torso lengths, λ = {:e}, human band [{:.4}, {:.4}]; classes {}; {} gesture and {} noise windows; {:.1} s",
        model.kernel.sigma,
        model.kernel.lambda,
        model.kernel.band[0],
        model.kernel.band[1],
        model.network.classes.join(" "),
        gestures.len(),
        noise.len(),
        started.elapsed().as_secs_f64()
    );
    std::fs::write(out, model.to_json()?)
        .with_context(|| format!("cannot write {}", out.display()))?;
    Ok(())
}

fn classify(model: &Path, data: &Path, out: &Path) -> anyhow::Result<()> {
    let model = GestureModel::load(model).with_context(|| format!("{}", model.display()))?;
    let windows = read(data)?;
    let file =
        std::fs::File::create(out).with_context(|| format!("cannot create {}", out.display()))?;
    let mut w = csv::Writer::from_writer(BufWriter::new(file));
    w.write_record(["window", "predicted", "confidence", "human"])?;
    for win in &windows {
        // The reader guarantees 30 frames a window; `None` cannot happen here.
        let Some(v) = model.classify(&win.frames) else {
            anyhow::bail!("window {}: not {WINDOW_ROWS} frames", win.window);
        };
        w.write_record([
            win.window.to_string(),
            model.label(v.class).to_string(),
            format!("{:.4}", v.confidence),
            u8::from(v.human).to_string(),
        ])?;
    }
    w.flush()?;
    Ok(())
}

fn stream(
    data: &Path,
    model: Option<&Path>,
    out: Option<&Path>,
    roll_pitch_deg: [f64; 2],
    explain: bool,
) -> anyhow::Result<()> {
    let model = match model {
        Some(path) => GestureModel::load(path).with_context(|| format!("{}", path.display()))?,
        None => GestureModel::shipped().context("the shipped gesture model")?,
    };
    let file =
        std::fs::File::open(data).with_context(|| format!("cannot open {}", data.display()))?;
    let frames = skeleton_recording::read(std::io::BufReader::new(file))
        .with_context(|| format!("{}", data.display()))?;
    let sink: Box<dyn std::io::Write> = match out {
        Some(path) => Box::new(BufWriter::new(
            std::fs::File::create(path)
                .with_context(|| format!("cannot create {}", path.display()))?,
        )),
        None => Box::new(std::io::stdout().lock()),
    };
    let mut w = csv::Writer::from_writer(sink);
    let fired = if explain {
        let rows = gesture_stream::explain(model, &frames, roll_pitch_deg);
        w.write_record([
            "t_s",
            "human",
            "human_frames",
            "class",
            "confidence",
            "decision",
            "input",
            "reason",
        ])?;
        for j in &rows {
            w.write_record([
                format!("{:.3}", j.t_s),
                u8::from(j.human).to_string(),
                j.human_frames.to_string(),
                j.class.clone(),
                format!("{:.4}", j.confidence),
                j.decision.word().to_string(),
                j.input.unwrap_or("").to_string(),
                j.reason(),
            ])?;
        }
        rows.iter().filter(|j| j.input.is_some()).count()
    } else {
        let events = gesture_stream::events(model, &frames, roll_pitch_deg);
        w.write_record(["t_s", "input", "confidence"])?;
        for e in &events {
            w.write_record([
                format!("{:.3}", e.t_s),
                e.input.to_string(),
                format!("{:.4}", e.confidence),
            ])?;
        }
        events.len()
    };
    w.flush()?;
    let span = frames.last().map_or(0.0, |f| f.0) - frames.first().map_or(0.0, |f| f.0);
    eprintln!(
        "hexa-sim: {} frames over {span:.1} s, {fired} inputs fired",
        frames.len(),
    );
    Ok(())
}
