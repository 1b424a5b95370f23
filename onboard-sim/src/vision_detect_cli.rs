//! `hexa-sim vision detect` — owned by the pipeline work (issue 15).

use std::path::PathBuf;

#[derive(Debug, clap::Args)]
pub struct DetectArgs {
    /// Folder of NNN_rgb.png / NNN_depth.png pairs.
    #[arg(long, value_name = "DIR")]
    pub dir: PathBuf,
    /// One JSON object a line instead of a table.
    #[arg(long)]
    pub json: bool,
}

pub fn run(_args: &DetectArgs) -> anyhow::Result<()> {
    anyhow::bail!("vision detect is not built yet")
}
