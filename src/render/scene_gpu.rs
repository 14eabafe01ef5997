//! The scene's lifetime on the GPU: geometry and textures, the sky image and its SH9
//! (projected once), and the scene-derived values each frame needs.

use std::sync::Arc;

use ash::vk;

use super::geometry::GpuScene;
use crate::error::Result;
use crate::scene::{Camera, Scene, Sky};
use crate::settings::Settings;
use crate::vk::{upload, Device, Image, ImageDesc, Sampler};

/// The scene on the GPU, with what the renderer keeps of it on the host.
pub(super) struct SceneOnGpu {
    /// The scene without its geometry (which is on the GPU in `geometry`): a
    /// ten-million-triangle mesh need not stay in host memory twice.
    pub(super) info: Scene,
    /// The scene's bounds, from the geometry.
    pub(super) bounds: (glam::Vec3, glam::Vec3),
    /// The same holding the main model at every turn (its draws' bounding spheres): what
    /// decides whether the frame needs the wide view, so that turning the model does not.
    pub(super) bounds_any_turn: (glam::Vec3, glam::Vec3),
    /// r_max where the settings name none (`Scene::auto_radius`), from the geometry.
    pub(super) auto_radius: f32,
    pub(super) geometry: GpuScene,
    pub(super) sky_image: Image,
    pub(super) sky_sampler: Sampler,
    pub(super) sky_base_texels: f32,
    /// Irradiance of the sky in SH9: projected once, not every frame.
    pub(super) sky_sh: [glam::Vec3; 9],
}

impl SceneOnGpu {
    /// Whether a frame of `width`×`height` (and the guard band of `settings`) from
    /// `camera` gets the wide view (`uniforms::wide_view_needed`), decided on the bounds
    /// that hold the main model at every turn.
    pub(super) fn needs_wide_view(&self, camera: &Camera, settings: &Settings, width: u32, height: u32) -> bool {
        let size = super::graph::FrameSize::new(width, height, settings.guard_band);
        super::uniforms::wide_view_needed(camera, self.bounds_any_turn, settings, size)
    }
}

/// The sky as a sampled image: the map with its mips, or a 1×1 texel for a constant
/// sky (set 0 always binds one). Returns the image and its base texel count.
pub(super) fn upload_sky(device: &Arc<Device>, sky: &Sky) -> Result<(Image, f32)> {
    let (name, levels, w, h) = match sky {
        Sky::Constant(_) => ("sky (constant)".to_string(), vec![(1, 1, vec![[1.0f32; 4]])], 1, 1),
        Sky::Map { map, .. } => (format!("sky {}", map.name), map.mip_chain(), map.width, map.height),
    };
    let mut desc = ImageDesc::new_2d(
        name,
        vk::Format::R16G16B16A16_SFLOAT,
        w,
        h,
        vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST,
    );
    desc.mips = levels.len() as u32;
    let image = Image::new(device, desc)?;
    let bytes: Vec<Vec<u8>> = levels
        .iter()
        .map(|(_, _, texels)| texels.iter().flatten().flat_map(|v| half::f16::from_f32(*v).to_le_bytes()).collect())
        .collect();
    upload::image(device, &image, &bytes)?;
    Ok((image, (w * h) as f32))
}

/// Mip level of the sky map whose texels cover one DO sample's solid angle 2π/N:
/// a base texel covers 4π/(W·H) on average, so lod = ½·log2(W·H / (2N)).
pub(super) fn sky_sample_lod(base_texels: f32, samples: u32) -> f32 {
    (0.5 * (base_texels / (2.0 * samples.max(1) as f32)).log2()).max(0.0)
}

/// Nearest and farthest distance from the eye to the scene's bounding box corners,
/// for the depth views. Never zero, never inverted.
pub(super) fn scene_depth_range(camera: &Camera, bounds: (glam::Vec3, glam::Vec3)) -> (f32, f32) {
    let (lo, hi) = bounds;
    let eye = camera.eye;
    let far = crate::scene::farthest_corner(bounds, eye);
    let closest = eye.clamp(lo, hi);
    let near = (closest - eye).length().max(camera.near);
    let far = far.min(camera.far).max(near * 1.01);
    (near, far)
}
