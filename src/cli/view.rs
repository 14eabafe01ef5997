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
    let mut settings = settings_for(&scene, &args.frame, None)?;
    // The viewer accumulates over time while the view rests, unless the command line
    // or the scene names `accumulate` (`--accumulate 1` switches it off; so does T).
    let named = args.frame.accumulate.is_some()
        || args.frame.set.iter().any(|a| a.trim_start().starts_with("accumulate"))
        || scene.settings.accumulate != ssdo::Settings::default().accumulate;
    if !named {
        settings.accumulate = ssdo::viewer::VIEWER_HISTORY;
    }
    ssdo::plan_for_scene(&scene, &settings)?;
    ssdo::viewer::run(scene, settings, ssdo::viewer::ViewerOptions { width, height, log_frames: args.log_frames })?;
    Ok(())
}
