//! ssdo: Screen-Space Directional Occlusion (Ritschel, Grosch and Seidel, I3D 2009) on
//! raw Vulkan, with SSAO and PBR shading to compare against.
//!
//! The library renders a [`Scene`] with [`Settings`] through a [`Renderer`]; `vk/` is
//! the Vulkan layer (it knows nothing of SSDO), `render/` the passes and the frame,
//! `scene/` the loaders.

pub mod bench;
pub mod error;
pub mod eval;
pub mod render;
pub mod scene;
pub mod settings;
pub mod viewer;
pub mod vk;

/// The SPIR-V of every shader, compiled by build.rs from `glsl/`.
pub mod shaders {
    include!(concat!(env!("OUT_DIR"), "/shaders.rs"));
}

pub use error::{Error, Result};
pub use render::FrameTimings;
pub use render::{plan_for_scene, plan_frame, FramePlan, Renderer, RendererOptions, TargetPixels};
pub use scene::Scene;
pub use settings::{Mode, Settings};

use std::path::Path;
use std::sync::Arc;

/// One rendered frame, read back.
pub struct Rendered {
    /// The shown image, sRGB.
    pub image: image::RgbaImage,
    /// GPU times of the frame.
    pub timings: FrameTimings,
}

/// Renders `scene` headless at `width`×`height` with `settings` on a new device.
pub fn render_offscreen(scene: &Scene, settings: &Settings, width: u32, height: u32) -> Result<Rendered> {
    let device = vk::Device::new(&vk::DeviceOptions::headless())?;
    let mut renderer = Renderer::new(device.clone(), scene, settings, width, height, RendererOptions::default())?;
    let timings = renderer.render()?;
    let image = renderer.read_display()?;
    drop(renderer);
    device.check_validation()?;
    Ok(Rendered { image, timings })
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a rename,
/// so that a failure never leaves a half-written file behind.
pub fn write_atomically(path: &Path, write: impl FnOnce(&Path) -> Result<()>) -> Result<()> {
    let dir = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_else(|| "out".into());
    let ext = path.extension().map(|e| e.to_string_lossy().to_string()).unwrap_or_default();
    let tmp = dir.join(format!(".{name}.{}.tmp.{ext}", std::process::id()));
    let result = write(&tmp)
        .and_then(|_| std::fs::rename(&tmp, path).map_err(|error| Error::Io { path: path.to_path_buf(), error }));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Keeps the device alive in an `Arc` for callers that build several renderers.
pub type SharedDevice = Arc<vk::Device>;
