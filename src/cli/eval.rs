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
    /// Timed frames per configuration.
    #[arg(long, default_value_t = 5)]
    pub frames: u32,
    /// Untimed frames first.
    #[arg(long, default_value_t = 2)]
    pub warmup: u32,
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
    let bar = progress_bar(points * (args.warmup + args.frames) as u64);
    let (w, h) = (reference.width, reference.height);
    let rows = ssdo::eval::evaluate(
        &device,
        &scene,
        &settings,
        &reference,
        &axes,
        args.frames,
        args.warmup,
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
    println!("{:44} {:>9} {:>9} {:>8} {:>7}  front", "configuration", "frame ms", "RMSE", "PSNR dB", "FLIP");
    for r in &rows {
        let label = r.point.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(" ");
        println!(
            "{label:44} {:9.2} {:9.5} {:8.2} {:7.4}  {}",
            r.frame_ms,
            r.rmse,
            r.psnr_db,
            r.flip,
            if r.pareto { "*" } else { "" }
        );
    }
    ssdo::write_atomically(&args.csv, |tmp| {
        std::fs::write(tmp, ssdo::eval::csv(&rows)).map_err(|source| ssdo::Error::Io { path: args.csv.clone(), source })
    })?;
    let title = format!("Error against GPU time: {}", scene.source.display());
    ssdo::eval::plot(&rows, &args.plot, &title)?;
    println!("wrote {} and {}", args.csv.display(), args.plot.display());
    Ok(())
}
