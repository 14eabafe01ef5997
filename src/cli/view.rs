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
    /// Print every pass's GPU time once a second.
    #[arg(long)]
    pub log_timings: bool,
    /// Start with the on-screen panel shown (F1 shows and hides it).
    #[arg(long)]
    pub panel: bool,
    /// Start with the split screen on, MODE right of the divider (F2 switches it).
    #[arg(long, value_name = "MODE")]
    pub split: Option<String>,
    /// Where F12 writes its screenshots (PNG, EXR and a TOML of the settings and camera).
    #[arg(long, value_name = "DIR", default_value = ".")]
    pub screenshot_dir: std::path::PathBuf,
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
    let split = match &args.split {
        Some(name) => {
            let mut s = settings.clone();
            s.set("mode", name).map_err(|e| anyhow::anyhow!("--split: {e}"))?;
            Some(s.mode)
        }
        None => None,
    };
    if !args.screenshot_dir.is_dir() {
        anyhow::bail!("--screenshot-dir: {} is not a directory", args.screenshot_dir.display());
    }
    let options = ssdo::viewer::ViewerOptions {
        width,
        height,
        log_frames: args.log_frames,
        log_timings: args.log_timings,
        panel: args.panel,
        split,
        screenshot_dir: args.screenshot_dir.clone(),
    };
    ssdo::viewer::run(scene, settings, options)?;
    Ok(())
}
