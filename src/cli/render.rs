//! `ssdo render`: one frame headless, to a PNG and optionally an EXR.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;

use super::args::{check_writable, load_scene, parse_size, settings_for, FrameArgs};
use ssdo::render::outputs;
use ssdo::vk::{Device, DeviceOptions};
use ssdo::{Renderer, RendererOptions};

#[derive(Args)]
pub struct RenderArgs {
    #[command(flatten)]
    pub frame: FrameArgs,
    /// The PNG to write (sRGB).
    #[arg(short = 'o', long = "out", default_value = "ssdo.png")]
    pub out: PathBuf,
    /// Image size WxH.
    #[arg(long, default_value = "1280x720")]
    pub size: String,
    /// The buffer to write instead of the frame (see --list-outputs).
    #[arg(long)]
    pub output: Option<String>,
    /// Also write linear radiance (or the chosen buffer's values) to this EXR.
    #[arg(long)]
    pub exr: Option<PathBuf>,
    /// List the buffers --output can write, and exit.
    #[arg(long)]
    pub list_outputs: bool,
    /// Frames rendered before the one that is saved and timed (lavapipe compiles
    /// shaders during the first frame that uses them).
    #[arg(long, default_value_t = 1)]
    pub warmup: u32,
}

pub fn print_timings(timings: &ssdo::FrameTimings) -> Result<()> {
    let width = timings.passes.iter().map(|(n, _)| n.len()).max().unwrap_or(5).max(5);
    outln!("{:width$}  {:>9}", "pass", "GPU ms");
    for (name, ms) in &timings.passes {
        outln!("{name:width$}  {ms:9.3}");
    }
    outln!("{:width$}  {:9.3}", "frame", timings.frame_ms);
    Ok(())
}

pub fn render(args: &RenderArgs) -> Result<()> {
    if args.list_outputs {
        outln!("{}", outputs::listing());
        return Ok(());
    }
    let (width, height) = parse_size(&args.size)?;
    let scene = load_scene(&args.frame)?;
    let settings = settings_for(&scene, &args.frame, args.output.as_deref())?;
    ssdo::plan_for_scene(&scene, &settings)?;
    check_writable(&args.out)?;
    if let Some(exr) = &args.exr {
        check_writable(exr)?;
    }
    let device = Device::new(&DeviceOptions::headless())?;
    let mut renderer = Renderer::new(device.clone(), &scene, &settings, width, height, RendererOptions::default())?;
    for _ in 0..args.warmup {
        renderer.render()?;
    }
    // With temporal accumulation, N frames of the resting view from a fresh history
    // (Renderer::render_accumulated); the timings are the last frame's.
    let (timings, accumulated_ms) = if settings.accumulate > 1 {
        let (last, total) = renderer.render_accumulated(settings.accumulate)?;
        (last, Some(total))
    } else {
        (renderer.render()?, None)
    };
    let picture = renderer.read_display()?;
    let exr_pixels = match &args.exr {
        Some(_) => Some(renderer.read_target(outputs::target_in(outputs::info(settings.output), settings.mode))?),
        None => None,
    };
    drop(renderer);
    device.check_validation()?;

    ssdo::write_atomically(&args.out, |tmp| {
        picture
            .save_with_format(tmp, image::ImageFormat::Png)
            .map_err(|e| ssdo::Error::input(&args.out, None, format!("cannot write PNG: {e}")))
    })?;
    if let (Some(path), Some(px)) = (&args.exr, exr_pixels) {
        px.write_exr(path)?;
    }
    outln!(
        "rendered {} ({}x{}, mode {}, output {}) on {}",
        args.out.display(),
        width,
        height,
        settings.mode.name(),
        settings.output.name(),
        device.description
    );
    print_timings(&timings)?;
    if let Some(total) = accumulated_ms {
        outln!(
            "{:20} {total:.3} ({} frames; the passes above are the last frame's)",
            "accumulated",
            settings.accumulate
        );
    }
    Ok(())
}
