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
    /// Accumulate: 0 SSDO, 1 SSAO, 2 SSDO with DO off.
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
    /// The scene has more than four lights: the DO pass weighs a second group.
    pub const MORE_THAN_FOUR_LIGHTS: u32 = 9;
}

/// Every specialisation constant by name, as build.rs checks them.
pub const SPEC_CONSTANTS: &[(&str, u32)] = &[
    ("SKY_IS_MAP", spec::SKY_IS_MAP),
    ("USE_BACKFACE", spec::USE_BACKFACE),
    ("MODE", spec::MODE),
    ("HAS_SHADOWS", spec::HAS_SHADOWS),
    ("HAS_INDIRECT", spec::HAS_INDIRECT),
    ("SHADOW_CORRECTION", spec::SHADOW_CORRECTION),
    ("SLOT", spec::SLOT),
    ("SENDER_BLURRED", spec::SENDER_BLURRED),
    ("DIRECTION_STEPS", spec::DIRECTION_STEPS),
    ("MORE_THAN_FOUR_LIGHTS", spec::MORE_THAN_FOUR_LIGHTS),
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
    /// samplingPhi, samplingTheta, light count, points tested along each direction.
    pub counts: [i32; 4],
    /// SSAO view-direction offset (scene units), min light distance, A_s, unused.
    pub occlusion: [f32; 4],
    /// Light range (stored depth = distance / range), face size, bias_min, slope-bias scale.
    pub shadow: [f32; 4],
    /// Shadowed lights, K correction samples, unused, unused.
    pub shadow_counts: [i32; 4],
    /// Normal offset of the shadow lookup in shadow-map texels at the receiver, unused ×3.
    pub shadow_receiver: [f32; 4],
    /// World position of each shadow slot's light.
    pub shadow_light: [[f32; 4]; MAX_SHADOWED_LIGHTS],
    /// View-projection of each cube face (+X −X +Y −Y +Z −Z) of each shadow slot.
    pub shadow_view_proj: [[f32; 16]; MAX_SHADOWED_LIGHTS * 6],
    pub lights: [GpuLight; MAX_LIGHTS],
}

/// Per-draw push constants, mirrored by `glsl/common/draw.glsl`.
#[derive(Clone, Copy, Debug, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub struct DrawPush {
    pub model: [f32; 16],
    pub albedo: [f32; 4],
    pub specular: [f32; 4],
    pub flags: [f32; 4],
}

/// Byte offset of every member of the frame uniforms, by its GLSL name.
pub const FRAME_UNIFORMS_LAYOUT: &[(&str, usize)] = &[
    ("view", offset_of!(FrameUniforms, view)),
    ("proj", offset_of!(FrameUniforms, proj)),
    ("inv_view", offset_of!(FrameUniforms, inv_view)),
    ("inv_proj", offset_of!(FrameUniforms, inv_proj)),
    ("viewport", offset_of!(FrameUniforms, viewport)),
    ("camera", offset_of!(FrameUniforms, camera)),
    ("sky", offset_of!(FrameUniforms, sky)),
    ("sky_sh", offset_of!(FrameUniforms, sky_sh)),
    ("sampling", offset_of!(FrameUniforms, sampling)),
    ("counts", offset_of!(FrameUniforms, counts)),
    ("occlusion", offset_of!(FrameUniforms, occlusion)),
    ("shadow", offset_of!(FrameUniforms, shadow)),
    ("shadow_counts", offset_of!(FrameUniforms, shadow_counts)),
    ("shadow_receiver", offset_of!(FrameUniforms, shadow_receiver)),
    ("shadow_light", offset_of!(FrameUniforms, shadow_light)),
    ("shadow_view_proj", offset_of!(FrameUniforms, shadow_view_proj)),
    ("lights", offset_of!(FrameUniforms, lights)),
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
];

/// Bytes of the frame uniforms, of one light and of the draw push constants.
pub const SIZES: [(&str, usize); 3] = [
    ("FrameUniforms", std::mem::size_of::<FrameUniforms>()),
    ("PointLight", std::mem::size_of::<GpuLight>()),
    ("DrawPush", std::mem::size_of::<DrawPush>()),
];
