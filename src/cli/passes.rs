//! `ssdo passes`: the frame graph as it will run, without a GPU.

use anyhow::Result;
use clap::Args;

use super::args::{load_scene, parse_size, settings_for, FrameArgs};
use ssdo::render::names::ImageName;

#[derive(Args)]
pub struct PassesArgs {
    #[command(flatten)]
    pub frame: FrameArgs,
    /// Image size WxH, for the image bytes.
    #[arg(long, default_value = "1280x720")]
    pub size: String,
}

pub fn passes(args: &PassesArgs) -> Result<()> {
    let (width, height) = parse_size(&args.size)?;
    let scene = load_scene(&args.frame)?;
    let settings = settings_for(&scene, &args.frame, None)?;
    let plan = ssdo::plan_for_scene(&scene, &settings)?;
    let frame = ssdo::render::graph::FrameSize::new(width, height, settings.guard_band);
    let (rw, rh) = frame.render();
    outln!(
        "frame of {} at {width}x{height} (rendered {rw}x{rh}: {} px of guard band): {}",
        scene.source.display(),
        frame.guard,
        settings
    );
    let names = |ts: &[ImageName]| {
        let v: Vec<&str> = ts.iter().map(|t| t.name()).collect();
        if v.is_empty() {
            "-".to_string()
        } else {
            v.join(", ")
        }
    };
    let width_name = plan.passes.iter().map(|p| p.name.len()).max().unwrap_or(8);
    for (i, p) in plan.passes.iter().enumerate() {
        outln!(
            "{:2}. {:width_name$}  reads: {}
    {:width_name$}  writes: {}",
            i + 1,
            p.name,
            names(&p.io.reads),
            "",
            names(&p.io.writes)
        );
    }
    if plan.kept_at_rest > 0 {
        let kept = plan.passes[plan.kept_at_rest - 1].name.as_str();
        outln!(
            "a resting view (viewer, accumulation) keeps passes 1 to {} ({kept}) from the frame before",
            plan.kept_at_rest
        );
    }
    for p in plan.passes.iter().filter(|p| p.moving_only) {
        outln!("{}: only while the view moves (at rest an earlier pass makes its outputs)", p.name);
    }
    if plan.history_passes > 0 && plan.history_passes < plan.passes.len() {
        let last = plan.passes[plan.history_passes - 1].name.as_str();
        outln!(
            "accumulated frames before the last run passes up to {} ({last}): nobody reads their image",
            plan.history_passes
        );
    }
    if !plan.left_out.is_empty() {
        outln!("left out:");
        for l in &plan.left_out {
            outln!("    {:20} {}", l.name, l.reason);
        }
    }
    outln!("images:");
    let mut total = 0;
    for image in &plan.images {
        let bytes = image.info.bytes(frame);
        let (w, h) = image.info.extent(frame);
        let size = if image.info.layers > 1 { format!("{w}x{h}x{}", image.info.layers) } else { format!("{w}x{h}") };
        outln!(
            "    {:20} {:24} {:14} {:10} {:>12}",
            image.name.name(),
            format!("{:?}", image.info.format),
            size,
            image.lifetime,
            ssdo::bench::human_bytes(bytes)
        );
        total += bytes;
    }
    outln!("    {:20} {:24} {:14} {:10} {:>12}", "total", "", "", "", ssdo::bench::human_bytes(total));
    Ok(())
}
