//! `ssdo view`: the windowed viewer.

use anyhow::Result;
use clap::Args;

use super::args::{load_scene, parse_size, settings_for, FrameArgs};

#[derive(Args, Default)]
pub struct ViewArgs {
    #[command(flatten)]
    pub frame: FrameArgs,
    /// Initial window size WxH.
    #[arg(long, default_value = "1280x720")]
    pub size: String,
    /// Print a line after every presented frame.
    #[arg(long)]
    pub log_frames: bool,
}

pub fn view(args: &ViewArgs) -> Result<()> {
    let (width, height) = parse_size(&args.size)?;
    let scene = load_scene(&args.frame)?;
    let settings = settings_for(&scene, &args.frame, None)?;
    ssdo::plan_for_scene(&scene, &settings)?;
    ssdo::viewer::run(scene, settings, ssdo::viewer::ViewerOptions { width, height, log_frames: args.log_frames })?;
    Ok(())
}
