//! The Rust/GLSL interface in one place. `build.rs` includes this file and checks the
//! SPIR-V of every shader against it (reflection of the unoptimised SPIR-V): each
//! specialisation constant's id by its name, set 0's bindings, the offsets of every
//! member of the frame uniforms and the draw push constants, and that each pass's
//! inputs (set 1) are bindings 0..n in order. A mismatch fails the build with the
//! shader's file and what differs.
//!
//! Nothing here may depend on the rest of the crate: build.rs compiles it alone.

use std::mem::offset_of;

/// Most point lights a scene may hold (`MAX_LIGHTS` in glsl/common/frame.glsl).
pub const MAX_LIGHTS: usize = 8;

/// Most lights that may cast shadows: one channel each of the RGBA shadow buffer.
pub const MAX_SHADOWED_LIGHTS: usize = 4;

/// Specialisation-constant ids, named as the shaders name them.
pub mod spec {
    /// The sky is an equirectangular map (glsl/common/frame.glsl).
    pub const SKY_IS_MAP: u32 = 0;
    /// Depth peeling with the back-face depth (glsl/common/occlusion.glsl).
    pub const USE_BACKFACE: u32 = 1;
    /// Accumulate: 0 SSDO, 1 SSAO, 2 SSDO with DO off, 3 AO, 4 GTAO.
    pub const MODE: u32 = 2;
    /// The frame has shadow maps (glsl/common/shadow.glsl).
    pub const HAS_SHADOWS: u32 = 3;
    /// Accumulate adds L_ind.
    pub const HAS_INDIRECT: u32 = 4;
    /// The DO correction of Peter Panning (glsl/shadow.frag).
    pub const SHADOW_CORRECTION: u32 = 5;
    /// The shadow slot a shadow-result variant computes.
    pub const SLOT: u32 = 6;
    /// The bounce's senders are the blurred DO ratio times the diffuse term.
    pub const SENDER_BLURRED: u32 = 7;
    /// Points tested along each DO direction.
    pub const DIRECTION_STEPS: u32 = 8;
    /// The sample count N, where a shader bounds loops by it at compile time (the
    /// bounce: glsl/bounce.frag).
    pub const KERNEL_SAMPLES: u32 = 11;
    /// The scene's light count (at most `MAX_LIGHTS`): the light loops' bound (DO and
    /// lighting passes).
    pub const LIGHT_SLOTS: u32 = 9;
    /// Levels of the depth pyramid the occluder test reads (glsl/common/occlusion.glsl).
    pub const PYRAMID_LEVELS: u32 = 10;
    /// The pass writes a half-sized image: its texel (x, y) is pixel (2x, 2y)
    /// (glsl/common/gbuffer.glsl).
    pub const HALF_RESOLUTION: u32 = 12;
    /// The accumulate pass's ratio or occlusion is half-sized: it upsamples it.
    pub const HALF_RATIO: u32 = 13;
    /// The accumulate pass's L_ind is half-sized: it upsamples it.
    pub const HALF_INDIRECT: u32 = 14;
    /// The depth pyramid starts at half size: its level m is level m + 1 of the full
    /// chain (glsl/common/occlusion.glsl).
    pub const PYRAMID_HALF_BASE: u32 = 15;
    /// The DO pass tests samples outside the G-buffer against the wide view's depths
    /// (glsl/common/occlusion.glsl).
    pub const WIDE_VIEW: u32 = 16;
    /// The lighting pass's shadow factors are half-sized: it upsamples them
    /// (glsl/lighting.glsl).
    pub const HALF_SHADOWS: u32 = 17;
    /// The temporal pass reprojects the history and clamps it to this frame's
    /// neighbourhood (the view moved); off, it blends each texel's own history (a
    /// resting view; glsl/temporal.frag).
    pub const MOVING_VIEW: u32 = 18;
    /// Mip levels of the bounce's raw sender radiance (1: its texel alone; more: the
    /// level of each sample's footprint; glsl/bounce.frag).
    pub const SENDER_LEVELS: u32 = 19;
    /// The accumulate pass shades the pixel itself from the G-buffer and the shadow
    /// factors (no lighting pass runs; glsl/accumulate.frag).
    pub const SHADED: u32 = 20;
    /// The temporal pass's history starts with this frame: it keeps the frame's values
    /// (glsl/temporal.frag).
    pub const FRESH_HISTORY: u32 = 21;
    /// GTAO's slices per pixel (glsl/gtao.glsl).
    pub const GTAO_SLICES: u32 = 22;
    /// GTAO's steps per side of each slice (glsl/gtao.glsl).
    pub const GTAO_STEPS: u32 = 23;
    /// The accumulate pass applies GTAO's multi-bounce fit to the visibility.
    pub const MULTIBOUNCE: u32 = 24;
    /// The frame has the sky cameras: DO, AO and GTAO test the sky's directions in world
    /// space too (glsl/common/sky_cameras.glsl).
    pub const SKY_VISIBILITY: u32 = 25;
    /// Directions of AO's and GTAO's world-space sky visibility: N, DO's sample count.
    pub const SKY_DIRECTIONS: u32 = 26;
}

/// Every specialisation constant by name, as build.rs checks them.
pub const SPEC_CONSTANTS: &[(&str, u32)] = &[
    ("SKY_IS_MAP", spec::SKY_IS_MAP),
    ("USE_BACKFACE", spec::USE_BACKFACE),
    ("WIDE_VIEW", spec::WIDE_VIEW),
    ("MODE", spec::MODE),
    ("HAS_SHADOWS", spec::HAS_SHADOWS),
    ("HAS_INDIRECT", spec::HAS_INDIRECT),
    ("SHADOW_CORRECTION", spec::SHADOW_CORRECTION),
    ("SLOT", spec::SLOT),
    ("SENDER_BLURRED", spec::SENDER_BLURRED),
    ("DIRECTION_STEPS", spec::DIRECTION_STEPS),
    ("LIGHT_SLOTS", spec::LIGHT_SLOTS),
    ("KERNEL_SAMPLES", spec::KERNEL_SAMPLES),
    ("PYRAMID_LEVELS", spec::PYRAMID_LEVELS),
    ("HALF_RESOLUTION", spec::HALF_RESOLUTION),
    ("HALF_RATIO", spec::HALF_RATIO),
    ("HALF_INDIRECT", spec::HALF_INDIRECT),
    ("PYRAMID_HALF_BASE", spec::PYRAMID_HALF_BASE),
    ("HALF_SHADOWS", spec::HALF_SHADOWS),
    ("MOVING_VIEW", spec::MOVING_VIEW),
    ("FRESH_HISTORY", spec::FRESH_HISTORY),
    ("SENDER_LEVELS", spec::SENDER_LEVELS),
    ("SHADED", spec::SHADED),
    ("GTAO_SLICES", spec::GTAO_SLICES),
    ("GTAO_STEPS", spec::GTAO_STEPS),
    ("MULTIBOUNCE", spec::MULTIBOUNCE),
    ("SKY_VISIBILITY", spec::SKY_VISIBILITY),
    ("SKY_DIRECTIONS", spec::SKY_DIRECTIONS),
];

/// Set 0 of every pass: (binding, the name of its variable or block in GLSL).
pub const SET0_BINDINGS: &[(u32, &str)] = &[(0, "FrameUniforms"), (1, "sky_map")];

/// One light, std140.
#[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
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

/// The frame's uniforms, std140 (every member a multiple of 16 bytes, so `Pod`: no
/// padding anywhere).
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub struct FrameUniforms {
    pub view: [f32; 16],
    pub proj: [f32; 16],
    pub inv_view: [f32; 16],
    pub inv_proj: [f32; 16],
    /// Width and height in pixels.
    pub viewport_size: [f32; 2],
    /// 1/width, 1/height.
    pub inv_viewport_size: [f32; 2],
    pub camera_near: f32,
    pub camera_far: f32,
    /// tan(fov_y / 2).
    pub tan_half_fov: f32,
    /// Width over height.
    pub aspect: f32,
    /// Constant sky radiance, or the map's scale (grey).
    pub sky_radiance: [f32; 3],
    /// Mip level of the sky map matching Δω of one DO sample.
    pub sky_lod: f32,
    /// Irradiance of the sky in SH9 (world space), rgb per coefficient.
    pub sky_sh: [[f32; 4]; 9],
    /// r_max: the sampling radius.
    pub r_max: f32,
    /// N, as a float.
    pub sample_count: f32,
    /// Side M of the interleaved M×M pattern.
    pub tile: f32,
    /// Δω = 2π/N.
    pub delta_omega: f32,
    pub samples_phi: i32,
    pub samples_theta: i32,
    /// Lights switched on.
    pub light_count: i32,
    /// Points tested along each DO direction.
    pub direction_steps: i32,
    /// SSAO view-direction offset, scene units.
    pub ssao_offset: f32,
    /// A light nearer than this is treated as this far (the 1/d² falloff stays finite).
    pub min_light_distance: f32,
    /// A_s of equation 3, scene units² (the disc's π r_max²/N, or the fixed one).
    pub bounce_area: f32,
    /// 1: an occluded sample's sender stands for Δω (the solid angle of one sample
    /// direction); 0: for A_s seen at its distance.
    pub bounce_solid_angle: f32,
    /// Stored shadow-map depth = distance / range.
    pub shadow_range: f32,
    /// Texels per cube-face side.
    pub shadow_face_size: f32,
    /// bias_min of §2.2.5.
    pub shadow_bias_min: f32,
    /// Scale of the slope-bias term.
    pub shadow_slope_scale: f32,
    pub shadowed_lights: i32,
    /// K of the DO shadow correction.
    pub shadow_samples: i32,
    /// Pixels of guard band on each side of the visible image.
    pub guard_band: i32,
    /// Frames since the history was last reset (0: this frame starts it).
    pub history_frames: i32,
    /// Normal offset of the shadow lookup in shadow-map texels at the receiver.
    pub shadow_normal_offset: f32,
    /// Frames blended per pixel at most (temporal accumulation; 1: none).
    pub history_cap: f32,
    /// Seeds the per-pixel random numbers of the shaders that draw their own (the
    /// bounce's stochastic lookup): from the pattern's seed, and with temporal
    /// accumulation from the frame too.
    pub noise_seed: u32,
    /// The frames over which the bounce's prefiltered senders narrow their cone (the
    /// history cap while the view rests or the history starts, 1 while it moves).
    pub bounce_cone_frames: f32,
    /// World position of each shadow slot's light.
    pub shadow_light: [[f32; 4]; MAX_SHADOWED_LIGHTS],
    /// View-projection of each cube face (+X −X +Y −Y +Z −Z) of each shadow slot.
    pub shadow_view_proj: [[f32; 16]; MAX_SHADOWED_LIGHTS * 6],
    pub lights: [GpuLight; MAX_LIGHTS],
    /// The current view space to the previous frame's clip space (reprojection).
    pub reproject: [f32; 16],
    /// tan(fov_y / 2) of the wide view (the additional camera; 0 without one).
    pub wide_tan_half_fov: f32,
    /// GTAO: the distance over which an occluder's weight falls to 0 at the radius,
    /// scene units (the falloff fraction times r_max).
    pub gtao_falloff_range: f32,
    /// GTAO's thin-occluder compensation: the factor 1 + thickness on an occluder's
    /// view-depth difference in its falloff distance.
    pub gtao_depth_scale: f32,
    /// S: the sky cameras are the S×S cells of an octahedral map of the sphere
    /// (glsl/common/sky_cameras.glsl); 0 without them.
    pub sky_camera_side: f32,
    /// xyz: world centre, w: radius of the sphere every sky camera frames.
    pub sky_sphere: [f32; 4],
    /// Texels per side of each sky camera's depth image.
    pub sky_camera_texels: f32,
    /// World distance a sky-camera lookup moves off its surface along the normal.
    pub sky_camera_offset: f32,
    /// Depth tolerance of a sky-camera lookup, in the cameras' depth units (the sphere's
    /// diameter is 1).
    pub sky_camera_depth_bias: f32,
}

/// Per-draw push constants, mirrored by `glsl/common/draw.glsl`.
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub struct DrawPush {
    pub model: [f32; 16],
    pub albedo: [f32; 4],
    pub specular: [f32; 4],
    pub flags: [f32; 4],
    /// x: the alpha cutoff of the albedo texture (0: its alpha is ignored); y: the normal
    /// texture's scale (0: none); z, w: the metallic and perceptual-roughness factors of a
    /// per-texel metallic-roughness texture (z < 0: none, and albedo and specular hold).
    pub surface: [f32; 4],
}

/// Byte offset of every member of the frame uniforms, by its GLSL name.
pub const FRAME_UNIFORMS_LAYOUT: &[(&str, usize)] = &[
    ("view", offset_of!(FrameUniforms, view)),
    ("proj", offset_of!(FrameUniforms, proj)),
    ("inv_view", offset_of!(FrameUniforms, inv_view)),
    ("inv_proj", offset_of!(FrameUniforms, inv_proj)),
    ("viewport_size", offset_of!(FrameUniforms, viewport_size)),
    ("inv_viewport_size", offset_of!(FrameUniforms, inv_viewport_size)),
    ("camera_near", offset_of!(FrameUniforms, camera_near)),
    ("camera_far", offset_of!(FrameUniforms, camera_far)),
    ("tan_half_fov", offset_of!(FrameUniforms, tan_half_fov)),
    ("aspect", offset_of!(FrameUniforms, aspect)),
    ("sky_radiance", offset_of!(FrameUniforms, sky_radiance)),
    ("sky_lod", offset_of!(FrameUniforms, sky_lod)),
    ("sky_sh", offset_of!(FrameUniforms, sky_sh)),
    ("r_max", offset_of!(FrameUniforms, r_max)),
    ("sample_count", offset_of!(FrameUniforms, sample_count)),
    ("tile", offset_of!(FrameUniforms, tile)),
    ("delta_omega", offset_of!(FrameUniforms, delta_omega)),
    ("samples_phi", offset_of!(FrameUniforms, samples_phi)),
    ("samples_theta", offset_of!(FrameUniforms, samples_theta)),
    ("light_count", offset_of!(FrameUniforms, light_count)),
    ("direction_steps", offset_of!(FrameUniforms, direction_steps)),
    ("ssao_offset", offset_of!(FrameUniforms, ssao_offset)),
    ("min_light_distance", offset_of!(FrameUniforms, min_light_distance)),
    ("bounce_area", offset_of!(FrameUniforms, bounce_area)),
    ("bounce_solid_angle", offset_of!(FrameUniforms, bounce_solid_angle)),
    ("shadow_range", offset_of!(FrameUniforms, shadow_range)),
    ("shadow_face_size", offset_of!(FrameUniforms, shadow_face_size)),
    ("shadow_bias_min", offset_of!(FrameUniforms, shadow_bias_min)),
    ("shadow_slope_scale", offset_of!(FrameUniforms, shadow_slope_scale)),
    ("shadowed_lights", offset_of!(FrameUniforms, shadowed_lights)),
    ("shadow_samples", offset_of!(FrameUniforms, shadow_samples)),
    ("guard_band", offset_of!(FrameUniforms, guard_band)),
    ("history_frames", offset_of!(FrameUniforms, history_frames)),
    ("shadow_normal_offset", offset_of!(FrameUniforms, shadow_normal_offset)),
    ("history_cap", offset_of!(FrameUniforms, history_cap)),
    ("noise_seed", offset_of!(FrameUniforms, noise_seed)),
    ("bounce_cone_frames", offset_of!(FrameUniforms, bounce_cone_frames)),
    ("shadow_light", offset_of!(FrameUniforms, shadow_light)),
    ("shadow_view_proj", offset_of!(FrameUniforms, shadow_view_proj)),
    ("lights", offset_of!(FrameUniforms, lights)),
    ("reproject", offset_of!(FrameUniforms, reproject)),
    ("wide_tan_half_fov", offset_of!(FrameUniforms, wide_tan_half_fov)),
    ("gtao_falloff_range", offset_of!(FrameUniforms, gtao_falloff_range)),
    ("gtao_depth_scale", offset_of!(FrameUniforms, gtao_depth_scale)),
    ("sky_camera_side", offset_of!(FrameUniforms, sky_camera_side)),
    ("sky_sphere", offset_of!(FrameUniforms, sky_sphere)),
    ("sky_camera_texels", offset_of!(FrameUniforms, sky_camera_texels)),
    ("sky_camera_offset", offset_of!(FrameUniforms, sky_camera_offset)),
    ("sky_camera_depth_bias", offset_of!(FrameUniforms, sky_camera_depth_bias)),
];

/// Byte offset of every member of one light (`PointLight` in GLSL).
pub const GPU_LIGHT_LAYOUT: &[(&str, usize)] = &[
    ("position_view", offset_of!(GpuLight, position_view)),
    ("position_world", offset_of!(GpuLight, position_world)),
    ("intensity", offset_of!(GpuLight, intensity)),
    ("info", offset_of!(GpuLight, info)),
];

/// Byte offset of every member of the draw push constants.
pub const DRAW_PUSH_LAYOUT: &[(&str, usize)] = &[
    ("model", offset_of!(DrawPush, model)),
    ("albedo", offset_of!(DrawPush, albedo)),
    ("specular", offset_of!(DrawPush, specular)),
    ("flags", offset_of!(DrawPush, flags)),
    ("surface", offset_of!(DrawPush, surface)),
];

/// Bytes of the frame uniforms, of one light and of the draw push constants.
pub const SIZES: [(&str, usize); 3] = [
    ("FrameUniforms", std::mem::size_of::<FrameUniforms>()),
    ("PointLight", std::mem::size_of::<GpuLight>()),
    ("DrawPush", std::mem::size_of::<DrawPush>()),
];
