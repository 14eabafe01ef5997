//! The per-frame uniform block, laid out as std140 exactly as `glsl/common/frame.glsl`.

use glam::{Mat4, Vec3};

use super::graph::FrameSize;
use crate::scene::{Camera, Scene};
use crate::settings::{BouncePatch, Mode, Settings};

pub use super::interface::{FrameUniforms, GpuLight, MAX_LIGHTS, MAX_SHADOWED_LIGHTS};

/// The scene lights that get a shadow map with `settings`: on, casting shadows, with
/// shadows on in SSDO mode; at most [`MAX_SHADOWED_LIGHTS`], in scene order.
pub fn shadowed_lights(scene: &Scene, settings: &Settings) -> Vec<usize> {
    if !settings.shadows || !matches!(settings.mode, Mode::Ssdo | Mode::Ao | Mode::Gtao) {
        return Vec::new();
    }
    let on: Vec<usize> = enabled_lights(scene, settings);
    on.into_iter().filter(|i| scene.lights[*i].casts_shadows).take(MAX_SHADOWED_LIGHTS).collect()
}

/// The scene lights that are on (at most [`MAX_LIGHTS`]), in scene order.
pub fn enabled_lights(scene: &Scene, settings: &Settings) -> Vec<usize> {
    (0..scene.lights.len()).filter(|i| settings.lights.is_on(*i)).take(MAX_LIGHTS).collect()
}

/// The distance a light's shadow map covers: to the farthest corner of the scene's
/// bounds `(lo, hi)`.
pub fn shadow_range(bounds: (Vec3, Vec3), light: Vec3) -> f32 {
    let far = crate::scene::farthest_corner(bounds, light);
    // 1 % margin so that the farthest corner is inside the range; never zero.
    (far * 1.01).max(1e-3)
}

/// The six face view-projections of a cube shadow map at `light`, in the face order of
/// `cube_face` in `glsl/common/shadow.glsl`. Like the camera, Y is flipped for Vulkan.
pub fn cube_face_matrices(light: Vec3, range: f32) -> [Mat4; 6] {
    let faces = [
        (Vec3::X, -Vec3::Y),
        (-Vec3::X, -Vec3::Y),
        (Vec3::Y, Vec3::Z),
        (-Vec3::Y, -Vec3::Z),
        (Vec3::Z, -Vec3::Y),
        (-Vec3::Z, -Vec3::Y),
    ];
    let mut proj = Mat4::perspective_rh(std::f32::consts::FRAC_PI_2, 1.0, range * 1e-4, range);
    proj.y_axis.y = -proj.y_axis.y;
    faces.map(|(dir, up)| proj * Mat4::look_at_rh(light, light + dir, up))
}

/// What the frame uniforms need of the frames before (temporal accumulation).
#[derive(Clone, Copy, Debug, Default)]
pub struct History {
    /// Frames rendered so far (turns the sample pattern).
    pub frame_index: u64,
    /// Frames since the history was last reset: 0 ignores what the history holds.
    pub frames: u64,
    /// The previous frame's projection times view, if there was one.
    pub previous_view_proj: Option<Mat4>,
}

impl History {
    /// Whether a frame of `view_proj` rests on this history: the same view as the frame
    /// before, bit for bit, with history to rest on (the temporal pass then blends each
    /// texel with its own history, and the frame may keep its view-invariant passes).
    pub fn rests_at(&self, view_proj: Mat4) -> bool {
        self.frames > 0 && self.previous_view_proj == Some(view_proj)
    }
}

/// What the uniforms need of the scene's extent, computed once from its geometry.
#[derive(Clone, Copy, Debug)]
pub struct SceneExtent {
    /// The scene's bounds.
    pub bounds: (Vec3, Vec3),
    /// The same holding the main model at every turn.
    pub bounds_any_turn: (Vec3, Vec3),
    /// r_max where the settings name none (`Scene::auto_radius`).
    pub auto_radius: f32,
}

impl FrameUniforms {
    /// Fills the uniforms for `camera` in a frame of `size` (the frustum widened to its
    /// guard band), with the scene lights that
    /// `settings` switches on (at most [`MAX_LIGHTS`]); `bounds` are the scene's,
    /// `sky_sh` its sky's irradiance (projected once, at upload).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        scene: &Scene,
        extent: SceneExtent,
        camera: &Camera,
        settings: &Settings,
        size: FrameSize,
        sky_lod: f32,
        sky_sh: &[Vec3; 9],
        history: &History,
    ) -> FrameUniforms {
        let SceneExtent { bounds, bounds_any_turn, auto_radius } = extent;
        let (width, height) = size.render();
        let RenderedFrustum { widen, tan_half_fov, aspect } = RenderedFrustum::new(camera, size);
        let view = camera.view();
        let proj = camera.projection_widened(widen, aspect);
        let sky = match &scene.sky {
            crate::scene::Sky::Constant(c) => c.extend(sky_lod),
            crate::scene::Sky::Map { scale, .. } => Vec3::splat(*scale).extend(sky_lod),
        };
        let sky_sh = sky_sh.map(|c| c.extend(0.0).to_array());
        let n = settings.sample_count();
        let shadowed = shadowed_lights(scene, settings);
        // One range for every shadow map: the largest any of them needs.
        let range = shadowed.iter().map(|i| shadow_range(bounds, scene.lights[*i].position)).fold(1e-3, f32::max);
        let mut shadow_light = [[0.0; 4]; MAX_SHADOWED_LIGHTS];
        let mut shadow_view_proj = [[0.0; 16]; MAX_SHADOWED_LIGHTS * 6];
        for (slot, i) in shadowed.iter().enumerate() {
            let p = scene.lights[*i].position;
            shadow_light[slot] = p.extend(1.0).to_array();
            for (face, m) in cube_face_matrices(p, range).iter().enumerate() {
                shadow_view_proj[slot * 6 + face] = m.to_cols_array();
            }
        }
        let mut lights = [GpuLight::default(); MAX_LIGHTS];
        let on = enabled_lights(scene, settings);
        for (k, i) in on.iter().enumerate() {
            let l = &scene.lights[*i];
            let slot = shadowed.iter().position(|s| s == i).map(|s| s as i32).unwrap_or(-1);
            lights[k] = GpuLight {
                position_view: view.transform_point3(l.position).extend(1.0).to_array(),
                position_world: l.position.extend(1.0).to_array(),
                intensity: l.intensity.extend(0.0).to_array(),
                info: [*i as i32, slot, 0, 0],
            };
        }
        let (lo, hi) = bounds;
        let extent = (hi - lo).length().max(1e-6);
        let radius = settings.radius.unwrap_or(auto_radius);
        // The sphere every sky camera frames: around the bounds at every turn of the main
        // model, so that a turn redraws the cameras but never moves them.
        let (sky_lo, sky_hi) = bounds_any_turn;
        let sky_radius = ((sky_hi - sky_lo).length() * 0.5).max(1e-6);
        let sky_centre = (sky_lo + sky_hi) * 0.5;
        let sky_texels = settings.sky_camera_size as f32;
        FrameUniforms {
            view: view.to_cols_array(),
            proj: proj.to_cols_array(),
            inv_view: view.inverse().to_cols_array(),
            inv_proj: proj.inverse().to_cols_array(),
            viewport_size: [width as f32, height as f32],
            inv_viewport_size: [1.0 / width as f32, 1.0 / height as f32],
            camera_near: camera.near,
            camera_far: camera.far,
            tan_half_fov,
            aspect,
            sky_radiance: sky.truncate().to_array(),
            sky_lod: sky.w,
            sky_sh,
            r_max: radius,
            sample_count: n as f32,
            tile: settings.tile as f32,
            delta_omega: std::f32::consts::TAU / n as f32,
            samples_phi: settings.samples.phi as i32,
            samples_theta: settings.samples.theta as i32,
            light_count: on.len() as i32,
            direction_steps: settings.direction_steps as i32,
            ssao_offset: settings.ssao_offset * radius,
            // A light closer than 1e-4 of the scene's size is treated as that far: the
            // 1/d² falloff stays finite when a light sits on a surface.
            min_light_distance: extent * 1e-4,
            bounce_area: match settings.bounce_patch {
                BouncePatch::Disc => std::f32::consts::PI * radius * radius / n as f32,
                _ => settings.bounce_area,
            },
            bounce_solid_angle: (settings.bounce_patch == BouncePatch::SolidAngle) as u32 as f32,
            shadow_range: range,
            shadow_face_size: settings.shadow_map_size as f32,
            shadow_bias_min: settings.shadow_bias_min,
            shadow_slope_scale: settings.shadow_slope_bias,
            shadowed_lights: shadowed.len() as i32,
            shadow_samples: settings.shadow_samples as i32,
            guard_band: size.guard as i32,
            history_frames: history.frames.min(i32::MAX as u64) as i32,
            shadow_normal_offset: settings.shadow_normal_offset,
            history_cap: settings.accumulate as f32,
            shadow_light,
            shadow_view_proj,
            lights,
            reproject: (history.previous_view_proj.unwrap_or(proj * view) * view.inverse()).to_cols_array(),
            // Read only by a frame that has the wide view (the renderer leaves it out where
            // it would see nothing the frame does not: wide_view_needed); 0 when off.
            wide_tan_half_fov: tan_half_fov * settings.wide_view,
            gtao_falloff_range: settings.gtao_falloff * radius,
            gtao_depth_scale: 1.0 + settings.gtao_thickness,
            sky_camera_side: settings.sky_cameras as f32,
            sky_sphere: sky_centre.extend(sky_radius).to_array(),
            sky_camera_texels: sky_texels,
            // A texel is 2R / texels wide. The lookup moves off its surface by 1.5 of them
            // (the shadow lookup's normal offset) and tolerates one texel's depth (the
            // depth a surface at 45 degrees to the camera changes by across a texel);
            // depths are in units of the sphere's diameter 2R.
            sky_camera_offset: 1.5 * 2.0 * sky_radius / sky_texels,
            sky_camera_depth_bias: 1.0 / sky_texels,
            noise_seed: noise_seed(settings.seed, settings.accumulate > 1, history.frame_index),
            // The frames a pixel's history will average: the cap where the view rests
            // (History::rests_at, as the renderer tests it) or the history starts; while
            // it moves the temporal pass clamps each history to the current
            // neighbourhood, which holds it near one frame, so the cone is one frame's (a
            // narrower one would only add noise the clamp keeps).
            bounce_cone_frames: if history.frames == 0 || history.rests_at(proj * view) {
                settings.accumulate as f32
            } else {
                1.0
            },
        }
    }
}

/// The shaders' per-pixel noise seed: the pattern's `seed` folded to 32 bits, and with
/// temporal accumulation each frame's own (the frame index spread by the golden ratio).
fn noise_seed(seed: u64, accumulating: bool, frame_index: u64) -> u32 {
    let seed = (seed ^ (seed >> 32)) as u32;
    if accumulating {
        seed ^ (frame_index as u32).wrapping_mul(0x9E37_79B9)
    } else {
        seed
    }
}

/// Whether a frame of `size` from `camera` gets the wide view: `wide_view` is on and
/// the view would see part of `bounds` (the scene's, with the main model at every turn)
/// that the frame's frustum (the guard band included, as `FrameUniforms::new` widens
/// it) does not.
pub fn wide_view_needed(camera: &Camera, bounds: (Vec3, Vec3), settings: &Settings, size: FrameSize) -> bool {
    if settings.wide_view <= 0.0 {
        return false;
    }
    let frustum = RenderedFrustum::new(camera, size);
    wide_view_sees_more(camera, bounds, frustum.tan_half_fov, frustum.aspect)
}

/// The frustum a frame of `size` renders: the visible one and the guard band. Its
/// tangents grow with its pixel count (by `widen`), so that a visible pixel keeps its
/// direction.
struct RenderedFrustum {
    widen: f32,
    tan_half_fov: f32,
    aspect: f32,
}

impl RenderedFrustum {
    fn new(camera: &Camera, size: FrameSize) -> RenderedFrustum {
        let (width, height) = size.render();
        let widen = height as f32 / size.height.max(1) as f32;
        RenderedFrustum {
            widen,
            tan_half_fov: camera.tan_half_fov() * widen,
            aspect: width as f32 / height.max(1) as f32,
        }
    }
}

/// Whether a wider view from the eye can see a surface that the rendered frustum
/// (`tan_half_fov`, `aspect`: the guard band included) cannot: some corner of the scene's
/// bounds lies outside the frustum's four sides or before its near plane. The frustum is
/// convex, so with every corner inside the whole box is.
fn wide_view_sees_more(camera: &Camera, bounds: (Vec3, Vec3), tan_half_fov: f32, aspect: f32) -> bool {
    let view = camera.view();
    let (lo, hi) = bounds;
    (0..8).any(|i| {
        let corner = Vec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        );
        let p = view.transform_point3(corner);
        let depth = -p.z;
        depth < camera.near || p.x.abs() > depth * tan_half_fov * aspect || p.y.abs() > depth * tan_half_fov
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_matches_std140() {
        // 4 mat4, 3 vec4, 9 vec4 (SH), 3 vec4, 3 vec4 (shadow), 4 vec4 (shadow lights),
        // 24 mat4 (faces), 8 lights of 4 vec4, 1 mat4 (reprojection), 4 floats (wide view,
        // GTAO's falloff and depth scale, the sky cameras' side), 1 vec4 (their sphere), 3
        // floats (their texels, offset and bias: the block ends there, std140 pads only
        // structs nested in it).
        let expected =
            4 * 64 + 3 * 16 + 9 * 16 + 3 * 16 + 3 * 16 + 4 * 16 + 24 * 64 + MAX_LIGHTS * 64 + 64 + 16 + 16 + 12;
        assert_eq!(std::mem::size_of::<FrameUniforms>(), expected);
        assert_eq!(std::mem::size_of::<GpuLight>(), 64);
    }

    #[test]
    fn each_cube_face_sees_its_own_axis_at_its_centre() {
        let light = Vec3::new(1.0, 2.0, 3.0);
        let faces = cube_face_matrices(light, 10.0);
        let axes = [Vec3::X, -Vec3::X, Vec3::Y, -Vec3::Y, Vec3::Z, -Vec3::Z];
        for (m, axis) in faces.iter().zip(axes) {
            let c = m.project_point3(light + axis * 2.0);
            assert!(c.x.abs() < 1e-5 && c.y.abs() < 1e-5 && c.z > 0.0 && c.z < 1.0, "{axis:?}: {c:?}");
            // A direction 40 degrees off the axis still lands inside the face.
            let side = if axis.x != 0.0 { Vec3::Y } else { Vec3::X };
            let off = m.project_point3(light + (axis + side * 0.84).normalize());
            assert!(off.x.abs() <= 1.0 && off.y.abs() <= 1.0, "{axis:?}: {off:?}");
        }
    }
}
