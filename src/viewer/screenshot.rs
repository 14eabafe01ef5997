//! Screenshots: the presented picture (both halves of a split screen, without the
//! panel) as a PNG, the shown output's linear values as an EXR, and the settings and
//! camera that reproduce them in a TOML file beside them.

use std::path::{Path, PathBuf};

use crate::error::{Error, Result};
use crate::render::outputs;
use crate::scene::Camera;
use crate::settings::{Settings, KNOWN};
use crate::Renderer;

/// The files one screenshot wrote.
pub struct Written {
    pub png: PathBuf,
    pub exr: Vec<PathBuf>,
    pub sidecar: PathBuf,
}

/// The flags of `ssdo render` and `ssdo view` that reproduce `camera`.
pub fn camera_flags(camera: &Camera) -> String {
    let v = |p: glam::Vec3| format!("{},{},{}", p.x, p.y, p.z);
    format!("--eye {} --target {} --fov {}", v(camera.eye), v(camera.target), camera.fov_y_deg)
}

/// The first `ssdo-NNN` in `dir` that no file uses yet.
fn free_stem(dir: &Path) -> PathBuf {
    (1..)
        .map(|n| dir.join(format!("ssdo-{n:03}")))
        .find(|stem| ["png", "exr", "toml"].iter().all(|e| !stem.with_extension(e).exists()))
        .expect("an unused number")
}

/// The shown output's values in `renderer`'s last frame.
fn output_pixels(renderer: &mut Renderer) -> Result<crate::TargetPixels> {
    let settings = renderer.settings().clone();
    renderer.read_target(outputs::target_in(outputs::info(settings.output), settings.mode))
}

/// Writes the last frame of `left` (and of `right` from column `column` on, when the
/// screen is split) into `dir`.
pub fn write(dir: &Path, left: &mut Renderer, right: Option<(&mut Renderer, u32)>, camera: &Camera) -> Result<Written> {
    let stem = free_stem(dir);
    let mut picture = left.read_display()?;
    let mut exrs = vec![(stem.with_extension("exr"), output_pixels(left)?)];
    let mut split = None;
    if let Some((renderer, column)) = right {
        let other = renderer.read_display()?;
        if other.dimensions() == picture.dimensions() {
            for (x, y, p) in other.enumerate_pixels().filter(|(x, _, _)| *x >= column) {
                picture.put_pixel(x, y, *p);
            }
        }
        let right_exr = PathBuf::from(format!("{}-right.exr", stem.display()));
        exrs.push((right_exr, output_pixels(renderer)?));
        split = Some((renderer.settings().mode, column));
    }
    let png = stem.with_extension("png");
    crate::write_atomically(&png, |tmp| {
        picture
            .save_with_format(tmp, image::ImageFormat::Png)
            .map_err(|e| Error::input(&png, None, format!("cannot write PNG: {e}")))
    })?;
    for (path, pixels) in &exrs {
        pixels.write_exr(path)?;
    }
    let sidecar = stem.with_extension("toml");
    let text = sidecar_text(left.settings(), camera, split, &exrs.iter().map(|e| e.0.clone()).collect::<Vec<_>>());
    crate::write_atomically(&sidecar, |tmp| {
        std::fs::write(tmp, &text).map_err(|e| Error::input(&sidecar, None, e.to_string()))
    })?;
    Ok(Written { png, exr: exrs.into_iter().map(|e| e.0).collect(), sidecar })
}

/// The sidecar: the camera (and the flags that reproduce it), the settings as `--set`
/// takes them, the split screen's right-hand mode and divider column.
fn sidecar_text(settings: &Settings, camera: &Camera, split: Option<(crate::Mode, u32)>, exrs: &[PathBuf]) -> String {
    use toml::Value;
    let vec3 = |p: glam::Vec3| Value::Array(vec![p.x.into(), p.y.into(), p.z.into()]);
    let mut cam = toml::Table::new();
    cam.insert("eye".into(), vec3(camera.eye));
    cam.insert("target".into(), vec3(camera.target));
    cam.insert("fov".into(), Value::from(camera.fov_y_deg));
    cam.insert("flags".into(), Value::from(camera_flags(camera)));
    let mut set = toml::Table::new();
    for d in KNOWN {
        if let Some(v) = settings.get(d.key) {
            set.insert(d.key.into(), Value::from(v));
        }
    }
    let mut top = toml::Table::new();
    top.insert("camera".into(), Value::Table(cam));
    top.insert("settings".into(), Value::Table(set));
    let names = exrs.iter().filter_map(|p| p.file_name()).map(|n| Value::from(n.to_string_lossy().to_string()));
    top.insert("exr".into(), Value::Array(names.collect()));
    if let Some((mode, column)) = split {
        let mut t = toml::Table::new();
        t.insert("right_mode".into(), Value::from(mode.name()));
        t.insert("column".into(), Value::from(column as i64));
        top.insert("split".into(), Value::Table(t));
    }
    format!(
        "# A screenshot of `ssdo view`: the camera and the settings (as --set takes them) of its frame.\n{}",
        toml::to_string(&top).unwrap_or_default()
    )
}
