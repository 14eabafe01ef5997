//! The `ssdo` command: render headless, (later) view in a window, list passes, benchmark.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::{bail, Context, Result};
use clap::{Args, Parser, Subcommand};

use ssdo::render::outputs;
use ssdo::render::targets::Target;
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
    let scene = load_scene(args.frame.scene.as_deref())?;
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

fn load_scene(path: Option<&Path>) -> Result<Scene> {
    Ok(match path {
        Some(p) => Scene::load(p)?,
        None => Scene::builtin()?,
    })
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
    let scene = load_scene(args.frame.scene.as_deref())?;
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
    for t in px.data.chunks(px.channels as usize) {
        match t.len() {
            1 => rgba.extend_from_slice(&[t[0], t[0], t[0], 1.0]),
            _ => rgba.extend_from_slice(&[t[0], t[1], t[2], if px.target == Target::Final { 1.0 } else { t[3] }]),
        }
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
