//! `ssdo eval`: image error against a path-traced reference, and GPU time, over a sweep.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;

use super::args::{check_writable, load_scene, progress_bar, settings_for, ticker, FrameArgs};
use ssdo::vk::{Device, DeviceOptions};

#[derive(Args)]
pub struct EvalArgs {
    #[command(flatten)]
    pub frame: FrameArgs,
    /// The reference: a linear EXR of the same scene (see tools/reference/).
    #[arg(long)]
    pub reference: PathBuf,
    /// Sweep a setting over values, e.g. --sweep mode=ssdo,ssao,pbr; repeatable
    /// (default: the three modes).
    #[arg(long, value_name = "KEY=V1,V2,...")]
    pub sweep: Vec<String>,
    /// Timed rounds: each times every configuration once (one frame, or one
    /// accumulation of `accumulate` frames), alternated so that the machine's drift
    /// falls on all alike; a configuration's time is its rounds' median.
    #[arg(long, default_value_t = 5)]
    pub frames: u32,
    /// Untimed rounds first (shader compilation, first touch of the images).
    #[arg(long, default_value_t = 2)]
    pub warmup: u32,
    /// Render each configuration with this many sample-pattern seeds (the seed setting
    /// and the ones after it) and report the mean time, RMSE and FLIP, with the FLIP of
    /// the best and worst seed: one seed is one draw of a random pattern.
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(1..=64))]
    pub seeds: u32,
    /// Where the CSV goes.
    #[arg(long, default_value = "eval.csv")]
    pub csv: PathBuf,
    /// Where the plot of error against time goes.
    #[arg(long, default_value = "eval.png")]
    pub plot: PathBuf,
    /// Write the FLIP error map of every configuration into this folder.
    #[arg(long)]
    pub heatmap: Option<PathBuf>,
}

pub fn eval(args: &EvalArgs) -> Result<()> {
    let scene = load_scene(&args.frame)?;
    let settings = settings_for(&scene, &args.frame, None)?;
    let reference = ssdo::eval::LinearImage::load_exr(&args.reference)?;
    let sweeps = if args.sweep.is_empty() { vec!["mode=ssdo,ssao,pbr".to_string()] } else { args.sweep.clone() };
    let axes = sweeps.iter().map(|s| ssdo::bench::SweepAxis::parse(s)).collect::<ssdo::Result<Vec<_>>>()?;
    check_writable(&args.csv)?;
    check_writable(&args.plot)?;
    if let Some(dir) = &args.heatmap {
        std::fs::create_dir_all(dir).with_context(|| format!("{}: cannot create the folder", dir.display()))?;
    }
    let device = Device::new(&DeviceOptions::headless())?;
    let points = ssdo::bench::combinations(&axes).len() as u64;
    let runs = ssdo::eval::EvalRuns { frames: args.frames, warmup: args.warmup, seeds: args.seeds };
    let bar = progress_bar(ssdo::eval::progress_ticks(points, runs));
    let (w, h) = (reference.width, reference.height);
    let rows = ssdo::eval::evaluate(
        &device,
        &scene,
        &settings,
        &reference,
        &axes,
        runs,
        &mut ticker(&bar),
        &mut |label, map| match &args.heatmap {
            Some(dir) => {
                let name: String =
                    label.chars().map(|c| if c.is_ascii_alphanumeric() || c == '=' { c } else { '_' }).collect();
                ssdo::eval::write_heatmap(&dir.join(format!("{name}.png")), map, w, h)
            }
            None => Ok(()),
        },
    )?;
    bar.finish_and_clear();
    device.check_validation()?;
    let spread = args.seeds > 1;
    if !args.sweep.iter().any(|a| a.starts_with("specular=")) {
        outln!("rendered with specular=off: the references are Lambertian (docs/design/algorithm.md, \"Evaluation\")");
    }
    if spread {
        outln!(
            "error: means over {} pattern seeds from seed={}; FLIP range: the best and worst seed; time: the first seed's",
            args.seeds, settings.seed
        );
    }
    out!("{:44} {:>9} {:>9} {:>8} {:>7}", "configuration", "frame ms", "RMSE", "PSNR dB", "FLIP");
    outln!("{}  front", if spread { format!(" {:>15}", "FLIP range") } else { String::new() });
    for r in &rows {
        let label = r.point.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(" ");
        let range =
            if spread { format!(" {:>15}", format!("{:.4}-{:.4}", r.flip_min, r.flip_max)) } else { String::new() };
        outln!(
            "{label:44} {:9.2} {:9.5} {:8.2} {:7.4}{range}  {}",
            r.frame_ms,
            r.rmse,
            r.psnr_db,
            r.flip,
            if r.pareto { "*" } else { "" }
        );
    }
    ssdo::write_atomically(&args.csv, |tmp| {
        std::fs::write(tmp, ssdo::eval::csv(&rows)).map_err(|error| ssdo::Error::Io { path: args.csv.clone(), error })
    })?;
    let title = format!("Error against GPU time: {}", scene.source.display());
    ssdo::eval::plot(&rows, &args.plot, &title)?;
    outln!("wrote {} and {}", args.csv.display(), args.plot.display());
    Ok(())
}
