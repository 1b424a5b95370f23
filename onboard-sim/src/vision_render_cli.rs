//! `hexa-sim vision render` — owned by the renderer work (issue 15).

use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct RenderArgs {
    /// Folder to write NNN_rgb.png / NNN_depth.png and truth.csv into.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Seconds of flight to render (30 frames a second).
    #[arg(long, default_value_t = 2.0)]
    pub seconds: f64,
}

pub fn run(_args: &RenderArgs) -> anyhow::Result<()> {
    anyhow::bail!("vision render is not built yet")
}
