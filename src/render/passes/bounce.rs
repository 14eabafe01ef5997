//! Bounce pass (report §2.1 step 7): equation 3.

use ash::vk;

use super::gbuffer::Gbuffer;
use super::{BuildCtx, FullscreenPipeline, Pass, RecordCtx};
use crate::error::Result;
use crate::render::graph::{FrameGraph, ImageHandle, ImageInfo, ImageSize};
use crate::render::interface::spec;
use crate::render::names::{ImageName, PassName};
use crate::shaders::BounceFragInputs;

/// The pass's name in the frame graph.
pub const NAME: PassName = PassName("bounce");

/// Indirect radiance by equation 3,
/// L_ind(P) = Σ_i ρ/π · L_pixel · (1 − V(ω_i)) · A_s cos θ_s cos θ_r / d_i²,
/// over the samples the DO pass found occluded (its occluder record, with the step along
/// the direction that found the occluder: the occluder test is not repeated), with senders limited to surfaces whose object has the bounce flag and
/// that face P. See `glsl/bounce.frag` for the clamps.
///
/// - Reads: `view_depth`, `normal`, `albedo`, the sender radiance (`ldir_raw`, or the
///   blurred DO ratio and `ldiffuse`), `occluder_mask`, `sample_directions`,
///   `depth_pyramid` (the occluder test's depths, for samples past the record: 64 with
///   one point per direction, 16 with several).
/// - Writes: `lind_raw`, or `lind_half` where the record is half-sized (half_resolution).
pub struct BouncePass {
    fullscreen: FullscreenPipeline,
}

/// Where the bounce takes its senders' radiance from.
#[derive(Clone, Copy, Debug)]
pub enum Sender {
    /// The DO pass's raw L_dir.
    Raw(ImageHandle),
    /// The blurred DO ratio, which the shader multiplies by the diffuse term.
    Blurred { ratio: ImageHandle, diffuse: ImageHandle },
}

/// Mip levels a prefiltered raw sender's L_dir gets (`bounce_prefilter`): down to 1/32
/// of the frame, as the depth pyramid's, from the full-sized image or the half-sized one
/// (whose first level is the chain's second). A sample's footprint beyond that reads
/// the coarsest.
pub fn prefilter_levels(half_resolution: bool) -> u32 {
    super::depth_pyramid::MAX_LEVELS - half_resolution as u32
}

/// Adds the bounce pass; returns L_ind.
pub fn add(
    graph: &mut FrameGraph,
    g: &Gbuffer,
    sender: Sender,
    occluder_mask: ImageHandle,
    samples: ImageHandle,
    pyramid: ImageHandle,
    sky: Option<ImageHandle>,
) -> ImageHandle {
    // At the size of the occluder record it reads: half-sized at half resolution.
    let half = graph.image(occluder_mask).info.size == ImageSize::HalfScreen;
    let lind = if half {
        graph.create(ImageName::LIND_HALF, ImageInfo::half_screen(vk::Format::R16G16B16A16_SFLOAT))
    } else {
        graph.create(ImageName::LIND_RAW, ImageInfo::screen(vk::Format::R16G16B16A16_SFLOAT))
    };
    // The diffuse term is absent for a raw sender: the view depth stands in and a
    // specialisation constant makes the shader skip it.
    let (radiance, diffuse) = match sender {
        Sender::Raw(ldir) => (ldir, g.view_depth),
        Sender::Blurred { ratio, diffuse } => (ratio, diffuse),
    };
    // Without the sky cameras the pyramid stands in for them (unread: SKY_VISIBILITY).
    let inputs = BounceFragInputs {
        view_depth: g.view_depth,
        normals: g.normal,
        albedo: g.albedo,
        sender_radiance: radiance,
        occluder_mask,
        sample_directions: samples,
        depth_pyramid: pyramid,
        sender_diffuse: diffuse,
        sky_depths: sky.unwrap_or(pyramid),
    };
    let has_sky = sky.is_some();
    let blurred = matches!(sender, Sender::Blurred { .. });
    graph
        .pass(NAME)
        .reads(&inputs.in_order())
        .write(lind)
        .build(move |ctx| Ok(Box::new(BouncePass::new(ctx, &inputs, lind, blurred, half, has_sky)?)));
    lind
}

impl BouncePass {
    pub fn new(
        ctx: &BuildCtx<'_>,
        inputs: &BounceFragInputs,
        output: ImageHandle,
        blurred: bool,
        half_resolution: bool,
        sky: bool,
    ) -> Result<BouncePass> {
        // A blurred sender is read at its pixel (its ratio has one level); a raw one with
        // levels at its sample's footprint (bounce_prefilter).
        let sender_levels = if blurred { 1 } else { ctx.image(inputs.sender_radiance).desc.mips };
        let fullscreen = FullscreenPipeline::new(
            ctx,
            "bounce",
            crate::shaders::BOUNCE_FRAG,
            &inputs.in_order(),
            &[output],
            0,
            &[
                (spec::SENDER_BLURRED, blurred as u32),
                (spec::DIRECTION_STEPS, ctx.settings.direction_steps),
                (spec::PYRAMID_LEVELS, ctx.image(inputs.depth_pyramid).desc.mips),
                (spec::PYRAMID_HALF_BASE, super::depth_pyramid::half_base(ctx, inputs.depth_pyramid) as u32),
                (spec::WIDE_VIEW, super::depth_pyramid::has_wide_view(ctx, inputs.depth_pyramid) as u32),
                (spec::HALF_RESOLUTION, half_resolution as u32),
                (spec::SENDER_LEVELS, sender_levels),
                // N, the array's layers: the loops over the record's words and the
                // samples past it are bounded at compile time.
                (spec::KERNEL_SAMPLES, ctx.image(inputs.sample_directions).desc.layers),
                (spec::SKY_VISIBILITY, sky as u32),
            ],
        )?;
        Ok(BouncePass { fullscreen })
    }
}

impl Pass for BouncePass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        self.fullscreen.record(ctx, None);
    }
}
