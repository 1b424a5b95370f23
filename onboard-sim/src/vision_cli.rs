//! `hexa-sim vision …` (SPEC §8): the pipeline on frames from disk, and the plant's
//! renderer writing frames with their truth.

#[derive(Debug, clap::Subcommand)]
pub enum VisionCommand {
    /// Run the colour-target pipeline on every NNN_rgb.png / NNN_depth.png pair in DIR.
    Detect(crate::vision_detect_cli::DetectArgs),
    /// Render the plant's camera over a seeded flight into DIR, with a truth file.
    Render(crate::vision_render_cli::RenderArgs),
}

pub fn run(command: VisionCommand) -> anyhow::Result<()> {
    match command {
        VisionCommand::Detect(args) => crate::vision_detect_cli::run(&args),
        VisionCommand::Render(args) => crate::vision_render_cli::run(&args),
    }
}
