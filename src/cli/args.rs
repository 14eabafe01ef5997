//! What every command that builds a frame shares: the scene, the settings flags, the
//! camera flags, and small helpers (sizes, writability, progress bars).

use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use clap::Args;

use ssdo::{Scene, Settings};

/// Settings shared by every command that builds a frame.
#[derive(Args, Clone, Default)]
pub struct FrameArgs {
    /// A .toml scene file, a bare .obj, or a glTF (.gltf, .glb) (default: the built-in scene).
    pub scene: Option<PathBuf>,
    /// ssdo | ssao | ao | gtao | pbr
    #[arg(long)]
    pub mode: Option<String>,
    /// Sample directions as PHIxTHETA, e.g. 4x4.
    #[arg(long)]
    pub samples: Option<String>,
    /// Sampling radius r_max in scene units, or auto (the scene's mean free path 4V/S, from its geometry alone).
    #[arg(long, allow_hyphen_values = true)]
    pub radius: Option<String>,
    /// Temporal accumulation over N frames (the accumulate setting): render and eval
    /// render N frames of the static camera and keep the accumulated image.
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub accumulate: Option<String>,
    /// Any setting as key=value (repeatable); `ssdo settings` lists them.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Camera position, replacing the scene's (near and far widen to keep the scene).
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub eye: Option<String>,
    /// The point the camera looks at, replacing the scene's.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true)]
    pub target: Option<String>,
    /// Vertical field of view in degrees, replacing the scene's.
    #[arg(long, value_name = "DEGREES", allow_hyphen_values = true)]
    pub fov: Option<String>,
}

pub fn parse_size(text: &str) -> Result<(u32, u32)> {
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
pub fn load_scene(args: &FrameArgs) -> Result<Scene> {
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
pub fn settings_for(scene: &Scene, args: &FrameArgs, output: Option<&str>) -> Result<Settings> {
    let mut s = scene.settings.clone();
    let flags =
        [("mode", &args.mode), ("samples", &args.samples), ("radius", &args.radius), ("accumulate", &args.accumulate)];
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
pub fn check_writable(path: &Path) -> Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let probe = dir.join(format!(".ssdo-write-probe-{}", std::process::id()));
    std::fs::write(&probe, b"").with_context(|| format!("{}: cannot write here", path.display()))?;
    let _ = std::fs::remove_file(&probe);
    Ok(())
}

/// A progress callback that names the configuration and steps `bar`.
pub fn ticker(bar: &indicatif::ProgressBar) -> impl FnMut(&str) + '_ {
    move |label| {
        bar.set_message(label.to_string());
        bar.inc(1);
    }
}

pub fn progress_bar(total: u64) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(total);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} frames {msg} [{elapsed_precise}, {eta} left]")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    bar
}
