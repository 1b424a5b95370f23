//! `hexa-sim vision detect --dir DIR [--json]` (SPEC §8): the flight computer's
//! colour-target pipeline on every `NNN_rgb.png` / `NNN_depth.png` pair in DIR.
//!
//! A frame that cannot be read (bad PNG, one half missing, sizes that differ, not
//! 640×480) is named on stderr and skipped; the others still run, and the command
//! exits 2 at the end if any failed.

use std::io::Write;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use hexa_sim::firmware::vision::target_in_body;
use hexa_sim::frames_io;
use hexa_sim::onboard::vision_pipeline::{Pipeline, VisionConfig, VisionResult};

#[derive(Debug, clap::Args)]
pub struct DetectArgs {
    /// Folder of NNN_rgb.png / NNN_depth.png pairs.
    #[arg(long, value_name = "DIR")]
    pub dir: PathBuf,
    /// One JSON object a line instead of a table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &DetectArgs) -> anyhow::Result<()> {
    let pairs = frames_io::list(&args.dir)
        .with_context(|| format!("cannot list frames in {}", args.dir.display()))?;
    if pairs.is_empty() {
        anyhow::bail!(
            "no NNN_rgb.png / NNN_depth.png pairs in {}",
            args.dir.display()
        );
    }
    let mut pipeline = Pipeline::new(VisionConfig::default());
    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    if !args.json {
        writeln!(
            out,
            "{:<8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>7}",
            "frame", "px", "py", "area_px", "depth_m", "x_m", "y_m", "z_m", "ms"
        )?;
    }
    let mut failed = 0usize;
    for pair in &pairs {
        let result = frames_io::read(pair)
            .map_err(anyhow::Error::from)
            .and_then(|frame| {
                let start = Instant::now();
                let r = pipeline
                    .process(&frame)
                    .with_context(|| format!("frame {}", pair.name))?;
                Ok((r, start.elapsed().as_secs_f64() * 1e3))
            });
        match result {
            Ok((r, ms)) => {
                let line = if args.json {
                    json_line(&pair.name, &r, ms)
                } else {
                    table_line(&pair.name, &r, ms)
                };
                writeln!(out, "{line}")?;
            }
            Err(e) => {
                failed += 1;
                eprintln!("hexa-sim: skipped: {e:#}");
            }
        }
    }
    out.flush()?;
    if failed > 0 {
        anyhow::bail!("{failed} of {} frames could not be read", pairs.len());
    }
    Ok(())
}

fn json_line(name: &str, r: &VisionResult, ms: f64) -> String {
    let d = r.detection;
    let xyz = d.map(|d| target_in_body(&d));
    serde_json::json!({
        "frame": name,
        "detected": d.is_some(),
        "px": d.map(|d| d.px),
        "py": d.map(|d| d.py),
        "area_px": r.area_px,
        "depth_m": d.map(|d| d.depth_m),
        "x_m": xyz.map(|p| p.x),
        "y_m": xyz.map(|p| p.y),
        "z_m": xyz.map(|p| p.z),
        "ms": ms,
    })
    .to_string()
}

fn table_line(name: &str, r: &VisionResult, ms: f64) -> String {
    match r.detection {
        Some(d) => {
            let p = target_in_body(&d);
            format!(
                "{name:<8} {:>8.1} {:>8.1} {:>8} {:>8.3} {:>8.3} {:>8.3} {:>8.3} {ms:>7.2}",
                d.px, d.py, r.area_px, d.depth_m, p.x, p.y, p.z
            )
        }
        None => format!(
            "{name:<8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {:>8} {ms:>7.2}",
            "-", "-", r.area_px, "-", "-", "-", "-"
        ),
    }
}
