//! The per-frame uniform block, laid out as std140 exactly as `glsl/common/frame.glsl`.

use glam::{Mat4, Vec3, Vec4};

use crate::scene::{Camera, Scene};
use crate::settings::Settings;

/// Most point lights a frame shades (the uniform array's size).
pub const MAX_LIGHTS: usize = 8;

/// One light, std140.
#[derive(Clone, Copy, Debug, Default)]
#[repr(C)]
pub struct GpuLight {
    /// xyz: view-space position.
    pub position_view: [f32; 4],
    /// xyz: world-space position.
    pub position_world: [f32; 4],
    /// rgb: intensity in W/sr.
    pub intensity: [f32; 4],
    /// x: index of the light in the scene; y: shadow slot or −1.
    pub info: [i32; 4],
}

/// The frame's uniforms, std140 (every member a multiple of 16 bytes).
#[derive(Clone, Copy, Debug)]
#[repr(C)]
pub struct FrameUniforms {
    pub view: [f32; 16],
    pub proj: [f32; 16],
    pub inv_view: [f32; 16],
    pub inv_proj: [f32; 16],
    /// width, height, 1/width, 1/height.
    pub viewport: [f32; 4],
    /// near, far, tan(fov_y/2), aspect.
    pub camera: [f32; 4],
    /// rgb: constant sky radiance or map scale; a: mip level matching Δω of a DO sample.
    pub sky: [f32; 4],
    /// Irradiance of the sky in SH9 (world space), rgb per coefficient.
    pub sky_sh: [[f32; 4]; 9],
    /// r_max, N, tile M, Δω = 2π/N.
    pub sampling: [f32; 4],
    /// samplingPhi, samplingTheta, light count, unused.
    pub counts: [i32; 4],
    /// SSAO view-direction offset (scene units), min light distance, unused, unused.
    pub occlusion: [f32; 4],
    pub lights: [GpuLight; MAX_LIGHTS],
}

impl FrameUniforms {
    /// Fills the uniforms for `camera` at `width`×`height`, with the scene lights that
    /// `settings` switches on (at most [`MAX_LIGHTS`]).
    pub fn new(
        scene: &Scene,
        camera: &Camera,
        settings: &Settings,
        width: u32,
        height: u32,
        sky_lod: f32,
    ) -> FrameUniforms {
        let aspect = width as f32 / height.max(1) as f32;
        let view = camera.view();
        let proj = camera.projection(aspect);
        let sky = match &scene.sky {
            crate::scene::Sky::Constant(c) => c.extend(sky_lod),
            crate::scene::Sky::Map { scale, .. } => Vec3::splat(*scale).extend(sky_lod),
        };
        let mut sky_sh = [[0.0; 4]; 9];
        for (dst, c) in sky_sh.iter_mut().zip(scene.sky.irradiance_sh9()) {
            *dst = c.extend(0.0).to_array();
        }
        let n = settings.sample_count();
        let mut lights = [GpuLight::default(); MAX_LIGHTS];
        let mut count = 0;
        for (i, l) in scene.lights.iter().enumerate() {
            if !settings.lights.is_on(i) || count >= MAX_LIGHTS {
                continue;
            }
            lights[count] = GpuLight {
                position_view: view.transform_point3(l.position).extend(1.0).to_array(),
                position_world: l.position.extend(1.0).to_array(),
                intensity: l.intensity.extend(0.0).to_array(),
                info: [i as i32, -1, 0, 0],
            };
            count += 1;
        }
        let (lo, hi) = scene.bounds();
        let extent = (hi - lo).length().max(1e-6);
        FrameUniforms {
            view: view.to_cols_array(),
            proj: proj.to_cols_array(),
            inv_view: view.inverse().to_cols_array(),
            inv_proj: proj.inverse().to_cols_array(),
            viewport: [width as f32, height as f32, 1.0 / width as f32, 1.0 / height as f32],
            camera: [camera.near, camera.far, camera.tan_half_fov(), aspect],
            sky: sky.to_array(),
            sky_sh,
            sampling: [settings.radius, n as f32, settings.tile as f32, std::f32::consts::TAU / n as f32],
            counts: [settings.samples_phi as i32, settings.samples_theta as i32, count as i32, 0],
            // A light closer than 1e-4 of the scene's size is treated as that far: the
            // 1/d² falloff stays finite when a light sits on a surface.
            occlusion: [settings.ssao_offset * settings.radius, extent * 1e-4, 0.0, 0.0],
            lights,
        }
    }

    /// The uniforms as bytes.
    pub fn as_bytes(&self) -> &[u8] {
        // SAFETY: plain `repr(C)` data of f32/i32 with no padding between 16-byte members.
        unsafe { std::slice::from_raw_parts(self as *const Self as *const u8, std::mem::size_of::<Self>()) }
    }
}

/// View-space normal of a world-space normal (for tests and tools).
pub fn view_normal(view: &Mat4, n: Vec3) -> Vec3 {
    (*view * Vec4::new(n.x, n.y, n.z, 0.0)).truncate().normalize_or_zero()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_matches_std140() {
        // 4 mat4 + 3 vec4 + 9 vec4 + 3 vec4 + 8 lights of 4 vec4.
        assert_eq!(std::mem::size_of::<FrameUniforms>(), 4 * 64 + 3 * 16 + 9 * 16 + 3 * 16 + MAX_LIGHTS * 64);
        assert_eq!(std::mem::size_of::<GpuLight>(), 64);
    }
}
