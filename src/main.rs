//! The `ssdo` command: render headless, (later) view in a window, list passes, benchmark.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use clap::{Args, Parser, Subcommand};

use ssdo::render::names::ImageName;
use ssdo::render::outputs;
use ssdo::vk::{Device, DeviceOptions};
use ssdo::{Renderer, RendererOptions, Scene, Settings};

#[derive(Parser)]
#[command(
    name = "ssdo",
    version,
    about = "Screen-Space Directional Occlusion on Vulkan",
    args_conflicts_with_subcommands = true
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    /// With no command: the scene to view (or, without a display, to render).
    scene: Option<PathBuf>,
}

#[derive(Subcommand)]
enum Command {
    /// Open the viewer (the default when there is a display).
    View(ViewArgs),
    /// Render a scene headless to a PNG (and optionally an EXR).
    Render(RenderArgs),
    /// Measure GPU time per pass and per frame, and memory; sweep settings.
    Bench(BenchArgs),
    /// List the frame as it will run: passes, their inputs and outputs, images.
    Passes(PassesArgs),
    /// Measure image error against a path-traced reference, and GPU time, over a sweep.
    Eval(EvalArgs),
}

#[derive(Args)]
struct EvalArgs {
    #[command(flatten)]
    frame: FrameArgs,
    /// The reference: a linear EXR of the same scene (see tools/reference/).
    #[arg(long)]
    reference: PathBuf,
    /// Sweep a setting over values, e.g. --sweep mode=ssdo,ssao,pbr; repeatable
    /// (default: the three modes).
    #[arg(long, value_name = "KEY=V1,V2,...")]
    sweep: Vec<String>,
    /// Timed frames per configuration.
    #[arg(long, default_value_t = 5)]
    frames: u32,
    /// Untimed frames first.
    #[arg(long, default_value_t = 2)]
    warmup: u32,
    /// Where the CSV goes.
    #[arg(long, default_value = "eval.csv")]
    csv: PathBuf,
    /// Where the plot of error against time goes.
    #[arg(long, default_value = "eval.png")]
    plot: PathBuf,
    /// Write the FLIP error map of every configuration into this folder.
    #[arg(long)]
    heatmap: Option<PathBuf>,
}

fn eval(args: &EvalArgs) -> Result<()> {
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
        &mut |label| {
            bar.set_message(label.to_string());
            bar.inc(1);
        },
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

#[derive(Args)]
struct BenchArgs {
    #[command(flatten)]
    frame: FrameArgs,
    /// Image size WxH.
    #[arg(long, default_value = "1280x720")]
    size: String,
    /// Timed frames.
    #[arg(long, default_value_t = 20)]
    frames: u32,
    /// Frames rendered first and not timed (shader compilation, caches).
    #[arg(long, default_value_t = 3)]
    warmup: u32,
    /// Also write the report as JSON (schema in the README).
    #[arg(long)]
    json: Option<PathBuf>,
    /// Time only whole frames (no timestamp between passes).
    #[arg(long)]
    no_pass_timestamps: bool,
    /// Sweep a setting (or `size`) over values, e.g. --sweep samples=4x2,4x4; repeatable.
    #[arg(long, value_name = "KEY=V1,V2,...")]
    sweep: Vec<String>,
    /// Where the sweep's CSV goes.
    #[arg(long, default_value = "bench-sweep.csv")]
    csv: PathBuf,
    /// Where the sweep's plot goes.
    #[arg(long, default_value = "bench-sweep.png")]
    plot: PathBuf,
}

#[derive(Args)]
struct PassesArgs {
    #[command(flatten)]
    frame: FrameArgs,
    /// Image size WxH, for the image bytes.
    #[arg(long, default_value = "1280x720")]
    size: String,
}

fn progress_bar(total: u64) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(total);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} frames {msg} [{elapsed_precise}, {eta} left]")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}

fn bench(args: &BenchArgs) -> Result<()> {
    let (width, height) = parse_size(&args.size)?;
    let scene = load_scene(&args.frame)?;
    let settings = settings_for(&scene, &args.frame, None)?;
    ssdo::plan_for_scene(&scene, &settings)?;
    let axes = args.sweep.iter().map(|s| ssdo::bench::SweepAxis::parse(s)).collect::<ssdo::Result<Vec<_>>>()?;
    if let Some(j) = &args.json {
        check_writable(j)?;
    }
    let device = Device::new(&DeviceOptions::headless())?;
    if !axes.is_empty() {
        check_writable(&args.csv)?;
        check_writable(&args.plot)?;
        let points = ssdo::bench::combinations(&axes).len() as u64;
        let bar = progress_bar(points * (args.warmup + 2 * args.frames) as u64);
        let rows = ssdo::bench::sweep(
            &device,
            &scene,
            &settings,
            (width, height),
            &axes,
            args.frames,
            args.warmup,
            &mut |label| {
                bar.set_message(label.to_string());
                bar.inc(1);
            },
        )?;
        bar.finish_and_clear();
        print_sweep(&rows);
        ssdo::write_atomically(&args.csv, |tmp| {
            std::fs::write(tmp, ssdo::bench::sweep_csv(&rows))
                .map_err(|source| ssdo::Error::Io { path: args.csv.clone(), source })
        })?;
        plot_sweep(&rows, &args.plot)?;
        println!("wrote {} and {}", args.csv.display(), args.plot.display());
        device.check_validation()?;
        return Ok(());
    }
    let mut renderer = Renderer::new(device.clone(), &scene, &settings, width, height, RendererOptions::default())?;
    let per_frame = if args.no_pass_timestamps { 1 } else { 2 };
    let bar = progress_bar((args.warmup + per_frame * args.frames) as u64);
    let report =
        ssdo::bench::run(&mut renderer, args.frames, args.warmup, !args.no_pass_timestamps, &mut || bar.inc(1))?;
    bar.finish_and_clear();
    drop(renderer);
    device.check_validation()?;
    print!("{}", report.table());
    if let Some(path) = &args.json {
        let text = serde_json::to_string_pretty(&report).context("JSON")?;
        ssdo::write_atomically(path, |tmp| {
            std::fs::write(tmp, text.as_bytes()).map_err(|source| ssdo::Error::Io { path: path.clone(), source })
        })?;
        println!("wrote {}", path.display());
    }
    Ok(())
}

fn print_sweep(rows: &[ssdo::bench::SweepRow]) {
    let opt = |v: Option<f64>| v.map(|x| format!("{x:9.2}")).unwrap_or_else(|| format!("{:>9}", "-"));
    println!("{:40} {:>10} {:>12} {:>9} {:>9}", "configuration", "frame ms", "no-stamps ms", "DO ms", "bounce ms");
    for r in rows {
        let label = r.point.iter().map(|(k, v)| format!("{k}={v}")).collect::<Vec<_>>().join(" ");
        println!(
            "{label:40} {:10.2} {:12.2} {} {}",
            r.frame_ms,
            r.frame_ms_without_pass_timestamps,
            opt(r.ssdo_ms),
            opt(r.bounce_ms)
        );
    }
    let points: Vec<(f64, f64)> = rows
        .iter()
        .map(|r| ((r.width as f64 * r.height as f64 * r.samples as f64) / 1e6, r.frame_ms_without_pass_timestamps))
        .collect();
    if let Some(f) = ssdo::bench::fit_line(&points) {
        println!(
            "frame cost = {:.2} ms + {:.3} ms per million pixel-samples (pixels x N), R^2 = {:.3}",
            f.intercept, f.slope, f.r2
        );
    }
    let do_points: Vec<(f64, f64)> = rows
        .iter()
        .filter_map(|r| r.ssdo_ms.map(|ms| ((r.width as f64 * r.height as f64 * r.samples as f64) / 1e6, ms)))
        .collect();
    if let Some(f) = ssdo::bench::fit_line(&do_points) {
        println!(
            "DO pass cost = {:.2} ms + {:.3} ms per million pixel-samples, R^2 = {:.3}",
            f.intercept, f.slope, f.r2
        );
    }
}

/// Frame ms against N, one series per size (or per other swept values).
fn plot_sweep(rows: &[ssdo::bench::SweepRow], path: &Path) -> Result<()> {
    let mut series: Vec<ssdo::bench::Series> = Vec::new();
    for r in rows {
        let label: Vec<String> =
            r.point.iter().filter(|(k, _)| k != "samples").map(|(k, v)| format!("{k}={v}")).collect();
        let label = if label.is_empty() { format!("{}x{}", r.width, r.height) } else { label.join(" ") };
        let point = (r.samples as f64, r.frame_ms_without_pass_timestamps);
        match series.iter_mut().find(|s| s.label == label) {
            Some(s) => s.points.push(point),
            None => series.push(ssdo::bench::Series { label, points: vec![point], point_labels: Vec::new() }),
        }
    }
    for s in &mut series {
        s.points.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    ssdo::bench::plot_png(
        path,
        "GPU frame time against sample count",
        "samples N",
        "frame ms",
        &series,
        &[],
        ssdo::bench::PlotKind::Cost,
    )?;
    Ok(())
}

fn passes(args: &PassesArgs) -> Result<()> {
    let (width, height) = parse_size(&args.size)?;
    let scene = load_scene(&args.frame)?;
    let settings = settings_for(&scene, &args.frame, None)?;
    let plan = ssdo::plan_for_scene(&scene, &settings)?;
    println!("frame of {} at {width}x{height}: {}", scene.source.display(), settings);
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
        println!(
            "{:2}. {:width_name$}  reads: {}
    {:width_name$}  writes: {}",
            i + 1,
            p.name,
            names(&p.io.reads),
            "",
            names(&p.io.writes)
        );
    }
    if !plan.left_out.is_empty() {
        println!("left out:");
        for l in &plan.left_out {
            println!("    {:20} {}", l.name, l.reason);
        }
    }
    println!("images:");
    let mut total = 0;
    for image in &plan.images {
        let bytes = image.info.bytes((width, height));
        let (w, h) = image.info.extent((width, height));
        let size = if image.info.layers > 1 { format!("{w}x{h}x{}", image.info.layers) } else { format!("{w}x{h}") };
        println!(
            "    {:20} {:24} {:14} {:10} {:>12}",
            image.name.name(),
            format!("{:?}", image.info.format),
            size,
            image.lifetime,
            ssdo::bench::human_bytes(bytes)
        );
        total += bytes;
    }
    println!("    {:20} {:24} {:14} {:10} {:>12}", "total", "", "", "", ssdo::bench::human_bytes(total));
    Ok(())
}

#[derive(Args, Default)]
struct ViewArgs {
    #[command(flatten)]
    frame: FrameArgs,
    /// Initial window size WxH.
    #[arg(long, default_value = "1280x720")]
    size: String,
    /// Print a line after every presented frame.
    #[arg(long)]
    log_frames: bool,
}

fn view(args: &ViewArgs) -> Result<()> {
    let (width, height) = parse_size(&args.size)?;
    let scene = load_scene(&args.frame)?;
    let settings = settings_for(&scene, &args.frame, None)?;
    ssdo::plan_for_scene(&scene, &settings)?;
    ssdo::viewer::run(scene, settings, ssdo::viewer::ViewerOptions { width, height, log_frames: args.log_frames })?;
    Ok(())
}

/// Settings shared by every command that builds a frame.
#[derive(Args, Clone, Default)]
struct FrameArgs {
    /// A .toml scene file or a bare .obj (default: the built-in scene).
    scene: Option<PathBuf>,
    /// ssdo | ssao | pbr
    #[arg(long)]
    mode: Option<String>,
    /// Sample directions as PHIxTHETA, e.g. 4x4.
    #[arg(long)]
    samples: Option<String>,
    /// Sampling radius r_max in scene units.
    #[arg(long, allow_hyphen_values = true)]
    radius: Option<String>,
    /// Any setting as key=value (repeatable); see the README for the list.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Camera position, replacing the scene's (near and far widen to keep the scene).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    eye: Option<String>,
    /// The point the camera looks at, replacing the scene's.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    target: Option<String>,
    /// Vertical field of view in degrees, replacing the scene's.
    #[arg(long, value_name = "DEGREES", allow_hyphen_values = true)]
    fov: Option<String>,
}

#[derive(Args)]
struct RenderArgs {
    #[command(flatten)]
    frame: FrameArgs,
    /// The PNG to write (sRGB).
    #[arg(short = 'o', long = "out", default_value = "ssdo.png")]
    out: PathBuf,
    /// Image size WxH.
    #[arg(long, default_value = "1280x720")]
    size: String,
    /// The buffer to write instead of the frame (see --list-outputs).
    #[arg(long)]
    output: Option<String>,
    /// Also write linear radiance (or the chosen buffer's values) to this EXR.
    #[arg(long)]
    exr: Option<PathBuf>,
    /// List the buffers --output can write, and exit.
    #[arg(long)]
    list_outputs: bool,
    /// Frames rendered before the one that is saved and timed (lavapipe compiles
    /// shaders during the first frame that uses them).
    #[arg(long, default_value_t = 1)]
    warmup: u32,
}

fn parse_size(text: &str) -> Result<(u32, u32)> {
    let (w, h) = text
        .split_once(['x', 'X'])
        .with_context(|| format!("--size: expected WxH such as 1280x720, got \"{text}\""))?;
    let w: u32 = w.trim().parse().with_context(|| format!("--size: \"{w}\" is not a whole number"))?;
    let h: u32 = h.trim().parse().with_context(|| format!("--size: \"{h}\" is not a whole number"))?;
    if w == 0 || h == 0 {
        bail!("--size: {w}x{h} has no pixels; both sides must be at least 1");
    }
    Ok((w, h))
}

/// The scene of `args`, with the camera flags applied.
fn load_scene(args: &FrameArgs) -> Result<Scene> {
    let mut scene = match args.scene.as_deref() {
        Some(p) => Scene::load(p)?,
        None => Scene::builtin()?,
    };
    let eye = args.eye.as_deref().map(|t| parse_vec3("--eye", t)).transpose()?;
    let target = args.target.as_deref().map(|t| parse_vec3("--target", t)).transpose()?;
    let fov = match args.fov.as_deref() {
        Some(t) => Some(
            t.trim()
                .parse::<f32>()
                .ok()
                .filter(|v| v.is_finite())
                .with_context(|| format!("--fov: \"{t}\" is not a number"))?,
        ),
        None => None,
    };
    scene.set_view(eye, target, fov).map_err(|e| {
        let flags: Vec<&str> = [(eye.is_some(), "--eye"), (target.is_some(), "--target"), (fov.is_some(), "--fov")]
            .iter()
            .filter(|(set, _)| *set)
            .map(|(_, f)| *f)
            .collect();
        anyhow::anyhow!("{}: {e}", flags.join("/"))
    })?;
    Ok(scene)
}

/// Parses `X,Y,Z` (three finite numbers).
fn parse_vec3(flag: &str, text: &str) -> Result<glam::Vec3> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    let numbers: Option<Vec<f32>> = parts.iter().map(|p| p.parse::<f32>().ok().filter(|v| v.is_finite())).collect();
    match numbers.as_deref() {
        Some([x, y, z]) => Ok(glam::Vec3::new(*x, *y, *z)),
        _ => bail!("{flag}: expected three finite numbers X,Y,Z such as 1.5,2,-3, got \"{text}\""),
    }
}

/// The scene's settings, then the flags, then each --set in order.
fn settings_for(scene: &Scene, args: &FrameArgs, output: Option<&str>) -> Result<Settings> {
    let mut s = scene.settings.clone();
    let flags = [("mode", &args.mode), ("samples", &args.samples), ("radius", &args.radius)];
    for (key, value) in flags {
        if let Some(v) = value {
            s.set(key, v).map_err(|e| anyhow::anyhow!("--{key}: {e}"))?;
        }
    }
    if let Some(o) = output {
        s.set("output", o).map_err(anyhow::Error::msg)?;
    }
    for a in &args.set {
        s.apply(a).map_err(|e| anyhow::anyhow!("--set {a}: {e}"))?;
    }
    Ok(s)
}

/// Fails early (before a long render) when `path` cannot be written.
fn check_writable(path: &Path) -> Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let probe = dir.join(format!(".ssdo-write-probe-{}", std::process::id()));
    std::fs::write(&probe, b"").with_context(|| format!("{}: cannot write here", path.display()))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

fn print_timings(timings: &ssdo::FrameTimings) {
    let width = timings.passes.iter().map(|(n, _)| n.len()).max().unwrap_or(5).max(5);
    println!("{:width$}  {:>9}", "pass", "GPU ms");
    for (name, ms) in &timings.passes {
        println!("{name:width$}  {ms:9.3}");
    }
    println!("{:width$}  {:9.3}", "frame", timings.frame_ms);
}

fn render(args: &RenderArgs) -> Result<()> {
    if args.list_outputs {
        println!("{}", outputs::listing());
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
    let timings = renderer.render()?;
    let picture = renderer.read_display()?;
    let exr_pixels = match &args.exr {
        Some(_) => {
            let output = outputs::find(&settings.output).expect("plan_frame checked the output");
            Some(renderer.read_target(outputs::target_in(output, settings.mode))?)
        }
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
        write_exr(path, &px)?;
    }
    println!(
        "rendered {} ({}x{}, mode {}, output {}) on {}",
        args.out.display(),
        width,
        height,
        settings.mode.name(),
        settings.output,
        device.description
    );
    print_timings(&timings);
    Ok(())
}

/// Writes linear floats as an RGBA EXR (one channel is repeated into RGB).
fn write_exr(path: &Path, px: &ssdo::TargetPixels) -> Result<()> {
    let mut rgba = Vec::with_capacity((px.width * px.height * 4) as usize);
    // Every channel count a target can have maps to RGBA by its own rule: one channel
    // is grey, two (view depth and its change) fill R and G, three leave alpha opaque.
    // The frame's alpha is coverage, not a value, so its EXR is opaque.
    for t in px.data.chunks_exact(px.channels.max(1) as usize) {
        let texel = match *t {
            [v] => [v, v, v, 1.0],
            [r, g] => [r, g, 0.0, 1.0],
            [r, g, b] => [r, g, b, 1.0],
            [r, g, b, a, ..] => [r, g, b, if px.target == ImageName::FINAL { 1.0 } else { a }],
            [] => [0.0, 0.0, 0.0, 1.0],
        };
        rgba.extend_from_slice(&texel);
    }
    let img = image::Rgba32FImage::from_raw(px.width, px.height, rgba).context("EXR buffer size")?;
    ssdo::write_atomically(path, |tmp| {
        img.save_with_format(tmp, image::ImageFormat::OpenExr)
            .map_err(|e| ssdo::Error::input(path, None, format!("cannot write EXR: {e}")))
    })?;
    Ok(())
}

fn run() -> Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Some(Command::Render(args)) => render(&args),
        Some(Command::Bench(args)) => bench(&args),
        Some(Command::Passes(args)) => passes(&args),
        Some(Command::Eval(args)) => eval(&args),
        Some(Command::View(args)) => {
            if !ssdo::viewer::display_available() {
                bail!("no display to open a window on (DISPLAY and WAYLAND_DISPLAY are unset); use `ssdo render`");
            }
            view(&args)
        }
        None if ssdo::viewer::display_available() => view(&ViewArgs {
            frame: FrameArgs { scene: cli.scene, ..Default::default() },
            size: "1280x720".into(),
            log_frames: false,
        }),
        None => {
            let args = RenderArgs {
                frame: FrameArgs { scene: cli.scene, ..Default::default() },
                out: PathBuf::from("ssdo.png"),
                size: "1280x720".into(),
                output: None,
                exr: None,
                list_outputs: false,
                warmup: 1,
            };
            println!("no display to open the viewer on: rendering the scene headless to ssdo.png instead");
            render(&args)
        }
    }
}

fn main() -> ExitCode {
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or("warn")).init();
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
