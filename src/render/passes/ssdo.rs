//! DO pass (report §2.1 step 4): equation 2.

use ash::vk;

use super::gbuffer::Gbuffer;
use super::temporal::History;
use super::{BuildCtx, FullscreenPipeline, Pass, RecordCtx};
use crate::error::Result;
use crate::render::graph::{FrameGraph, ImageHandle, ImageInfo};
use crate::render::interface::spec;
use crate::render::names::{ImageName, PassName};
use crate::shaders::{SsdoFragInputs, SsdoRestingFragInputs};
use crate::vk::mips;

/// The pass's name in the frame graph.
pub const NAME: PassName = PassName("ssdo");

/// Direct radiance with directional occlusion, equation 2:
/// L_dir(P) = Σ_i ρ/π · L_in(ω_i) · V(ω_i) · cos θ_i · Δω, with N = samplingPhi ×
/// samplingTheta directions from the sample array, steps λ_i·r_max, the occluder test
/// of depth peeling (fig. 5), samples outside the frustum visible (§2.2.3), and point
/// lights weighted by the absorb coefficient max(0, ω·l) (§2.2.4), each scaled by its
/// own shadow factor when there are shadow maps. See `glsl/ssdo.glsl`.
///
/// - Reads: `view_depth`, `normal`, `albedo`, `depth_pyramid` (the occluder test's
///   front and back depths, far taps from its coarse levels), `sample_directions`, the
///   shadow factors (when there are shadow maps), the sky cameras (when the frame has
///   them: a sky direction is open only if they see nothing in the way either). With a
///   wide view, the pyramid's layer 1 tests the points outside the G-buffer.
/// - Writes: `do_ratio` (L_dir over its unoccluded value, per channel: what the blur
///   smooths; a: plain DO visibility), `ldir_raw` (rgb: L_dir) when the bounce or the
///   view needs it, and `occluder_mask` when the bounce runs; at half resolution
///   `do_ratio_half` and `ldir_half` instead, and the mask half-sized. L_dir gets its
///   mip levels (`SsdoConfig::ldir_levels`) at the pass's end.
/// - With `SsdoConfig::resting_blend`, a resting view's frame also reads the history and
///   writes the temporal pass's outputs (`passes/temporal.rs` `History`).
pub struct SsdoPass {
    fullscreen: FullscreenPipeline,
    /// A resting view's pipeline, which also makes the temporal blend
    /// (`SsdoConfig::resting_blend`).
    resting: Option<FullscreenPipeline>,
    /// L_dir's coarser levels, when it has them.
    ldir_chain: Option<mips::MipChain>,
}

/// What the DO pass is built with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SsdoConfig {
    /// The occluder test's depths (`depth_pyramid`).
    pub pyramid: ImageHandle,
    /// The shadow factors to apply per light, if any.
    pub shadow: Option<ImageHandle>,
    /// The sky cameras' depths, if the frame has them (world-space sky visibility).
    pub sky: Option<ImageHandle>,
    /// Record the occluder mask for the bounce (and L_dir, its senders' radiance).
    pub occluder_mask: bool,
    /// Write L_dir itself (the ratio alone suffices for the frame).
    pub ldir: bool,
    /// Run on the half-sized texels (`do_ratio_half`, `ldir_half`, a half-sized mask).
    pub half_resolution: bool,
    /// Mip levels of L_dir (1: level 0 alone): with more, the pass ends by making them
    /// (linear blits, each level the mean of the one above), so that the bounce can read
    /// a sender's radiance averaged over its sample's footprint (`bounce_prefilter`).
    pub ldir_levels: u32,
    /// With accumulation, where the pass writes the ratio alone (no L_dir, no mask):
    /// a resting view's frame blends it into the history here, and leaves the temporal
    /// pass out.
    pub resting_blend: Option<History>,
}

/// The DO pass's images.
#[derive(Clone, Copy, Debug)]
pub struct SsdoImages {
    pub do_ratio: ImageHandle,
    pub ldir: Option<ImageHandle>,
    pub occluder_mask: Option<ImageHandle>,
}

/// Adds the DO pass; returns its images.
pub fn add(graph: &mut FrameGraph, g: &Gbuffer, samples: ImageHandle, c: SsdoConfig) -> SsdoImages {
    // Half-sized images under names of their own: the upsample makes the full-sized ones.
    let (info, ratio_name, ldir_name): (fn(vk::Format) -> ImageInfo, _, _) = if c.half_resolution {
        (ImageInfo::half_screen, ImageName::DO_RATIO_HALF, ImageName::LDIR_HALF)
    } else {
        (ImageInfo::screen, ImageName::DO_RATIO, ImageName::LDIR_RAW)
    };
    let radiance = || info(vk::Format::R16G16B16A16_SFLOAT);
    let do_ratio = graph.create(ratio_name, radiance());
    let ldir = (c.ldir || c.occluder_mask).then(|| graph.create(ldir_name, radiance().with_mips(c.ldir_levels)));
    // 64 bits: one per sample for N <= 64 with one point per direction, else 4 per sample
    // (the occluding step) for N <= 16; the bounce re-tests samples beyond.
    let occluder_mask = c.occluder_mask.then(|| graph.create(ImageName::OCCLUDER_MASK, info(vk::Format::R32G32_UINT)));
    // Optional inputs absent from the frame are replaced by an image of the same type
    // (the view depth, the pyramid); the shader's specialisation constants (HAS_SHADOWS,
    // SKY_VISIBILITY) then never read them.
    let inputs = SsdoFragInputs {
        view_depth: g.view_depth,
        normals: g.normal,
        albedo: g.albedo,
        depth_pyramid: c.pyramid,
        sample_directions: samples,
        shadow_factors: c.shadow.unwrap_or(g.view_depth),
        sky_depths: c.sky.unwrap_or(c.pyramid),
    };
    let outputs: Vec<ImageHandle> = [Some(do_ratio), ldir, occluder_mask].into_iter().flatten().collect();
    // The resting blend's shader writes the ratio alone besides.
    assert!(c.resting_blend.is_none() || outputs.len() == 1, "the DO pass blends at rest only with the ratio alone");
    let blend_inputs: Vec<ImageHandle> = c.resting_blend.map(|h| h.kept.to_vec()).unwrap_or_default();
    let blend_outputs: Vec<ImageHandle> = c.resting_blend.map(|h| h.accumulated.to_vec()).unwrap_or_default();
    graph
        .pass(NAME)
        .reads(&inputs.in_order())
        .reads(&blend_inputs)
        .writes(&outputs)
        .writes(&blend_outputs)
        .build(move |ctx| Ok(Box::new(SsdoPass::new(ctx, c, &inputs, &outputs, ldir)?)));
    SsdoImages { do_ratio, ldir, occluder_mask }
}

impl SsdoPass {
    pub fn new(
        ctx: &BuildCtx<'_>,
        c: SsdoConfig,
        inputs: &SsdoFragInputs,
        outputs: &[ImageHandle],
        ldir: Option<ImageHandle>,
    ) -> Result<SsdoPass> {
        // The variants bind what `glsl/ssdo.glsl` declares (the unit test below).
        let spirv = if c.occluder_mask {
            crate::shaders::SSDO_BOUNCE_FRAG
        } else if c.ldir {
            crate::shaders::SSDO_LDIR_FRAG
        } else {
            crate::shaders::SSDO_FRAG
        };
        let constants = [
            (spec::HAS_SHADOWS, c.shadow.is_some() as u32),
            (spec::DIRECTION_STEPS, ctx.settings.direction_steps),
            (spec::PYRAMID_LEVELS, ctx.image(inputs.depth_pyramid).desc.mips),
            (spec::PYRAMID_HALF_BASE, super::depth_pyramid::half_base(ctx, inputs.depth_pyramid) as u32),
            (spec::HALF_RESOLUTION, c.half_resolution as u32),
            (spec::WIDE_VIEW, super::depth_pyramid::has_wide_view(ctx, inputs.depth_pyramid) as u32),
            (spec::SENDER_LEVELS, c.ldir_levels),
            (spec::SKY_VISIBILITY, c.sky.is_some() as u32),
        ];
        let fullscreen = FullscreenPipeline::new(ctx, "ssdo", spirv, &inputs.in_order(), outputs, 0, &constants)?;
        // The resting view's: the history after the inputs, the accumulated images after
        // the ratio (the `ssdo_resting.frag` variant of glsl/ssdo.glsl).
        let resting = c
            .resting_blend
            .map(|b| {
                let [history_ratio, history_lind, history_meta, history_moments] = b.kept;
                let i = inputs;
                let inputs = SsdoRestingFragInputs {
                    view_depth: i.view_depth,
                    normals: i.normals,
                    albedo: i.albedo,
                    depth_pyramid: i.depth_pyramid,
                    sample_directions: i.sample_directions,
                    shadow_factors: i.shadow_factors,
                    sky_depths: i.sky_depths,
                    history_ratio,
                    history_lind,
                    history_meta,
                    history_moments,
                }
                .in_order();
                let outputs: Vec<ImageHandle> = outputs.iter().copied().chain(b.accumulated).collect();
                let spirv = crate::shaders::SSDO_RESTING_FRAG;
                FullscreenPipeline::new(ctx, "ssdo (resting, blending)", spirv, &inputs, &outputs, 0, &constants)
            })
            .transpose()?;
        let ldir_chain = ldir
            .map(|h| ctx.image(h))
            .filter(|image| image.desc.mips > 1)
            // The levels are made of the part the pass writes (the guard band holds
            // what an earlier frame or allocation left there).
            .map(|image| {
                let window = if c.half_resolution { ctx.images.half_visible_rect() } else { ctx.images.visible_rect() };
                mips::MipChain::of(image).linear().of_window(window)
            });
        Ok(SsdoPass { fullscreen, resting, ldir_chain })
    }
}

impl Pass for SsdoPass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        match &self.resting {
            Some(resting) if ctx.view_resting => resting.record(ctx, None),
            _ => self.fullscreen.record(ctx, None),
        }
        if let Some(chain) = &self.ldir_chain {
            mips::blit_chain(ctx.device, ctx.cmd, chain);
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::shaders::{SsdoBounceFragInputs, SsdoFragInputs, SsdoLdirFragInputs, SsdoRestingFragInputs};

    /// The DO pass fills `SsdoFragInputs` for all three of its variants, and the resting
    /// blend's inputs are those followed by the history.
    #[test]
    fn the_variants_bind_the_same_inputs() {
        assert_eq!(SsdoLdirFragInputs::NAMES, SsdoFragInputs::NAMES);
        assert_eq!(SsdoBounceFragInputs::NAMES, SsdoFragInputs::NAMES);
        assert!(SsdoRestingFragInputs::NAMES.starts_with(SsdoFragInputs::NAMES));
        assert!(SsdoRestingFragInputs::NAMES[SsdoFragInputs::NAMES.len()..].iter().all(|n| n.starts_with("history_")));
    }
}
