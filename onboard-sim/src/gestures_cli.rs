//! `hexa-sim gestures …` (SPEC §9) — owned by the gesture work (issue 16).

#[derive(Debug, clap::Subcommand)]
pub enum GesturesCommand {
    /// Synthetic operators' skeleton windows to a CSV.
    Synth,
}

pub fn run(_command: GesturesCommand) -> anyhow::Result<()> {
    anyhow::bail!("gestures is not built yet")
}
