//! SSAO pass (report §1.1): the occlusion of equation 1.

use ash::vk;

use super::gbuffer::Gbuffer;
use super::{BuildCtx, FullscreenPipeline, Pass, RecordCtx};
use crate::error::Result;
use crate::shaders::SsaoFragInputs;
use crate::render::graph::{FrameGraph, ImageHandle, ImageInfo};
use crate::render::interface::spec;
use crate::render::names::{ImageName, PassName};

/// The pass's name in the frame graph.
pub const NAME: PassName = PassName("ssao");

/// Screen-space ambient occlusion after Shanmugam & Arikan: neighbours within r_far are
/// sphere occluders, each adding its cap's solid angle times the cosine to the normal,
/// with the view-direction offset trick against self-occlusion on planes (fig. 2).
/// The accumulate pass applies equation 1, fColor = (1 − occlusion)·colorResponse.
///
/// - Reads: `view_depth`, `normal`, `sample_directions` (the same array as DO, so that
///   SSAO and SSDO compare at equal sample counts); in AO mode the sky cameras, when the
///   frame has them: the occlusion then also holds what they hide of the sky (1 − the
///   screen-space visibility times theirs, cosine-weighted over N directions as DO's), as an
///   engine multiplies its screen-space AO by a world-space sky visibility.
/// - Writes: `ssao_raw` (occlusion in [0, 1]).
pub struct SsaoPass {
    fullscreen: FullscreenPipeline,
}

/// Adds the SSAO pass; returns the occlusion.
pub fn add(
    graph: &mut FrameGraph,
    g: &Gbuffer,
    samples: ImageHandle,
    sky: Option<ImageHandle>,
    half_resolution: bool,
) -> ImageHandle {
    let format = vk::Format::R16_SFLOAT;
    let raw = if half_resolution {
        graph.create(ImageName::SSAO_RAW_HALF, ImageInfo::half_screen(format))
    } else {
        graph.create(ImageName::SSAO_RAW, ImageInfo::screen(format))
    };
    // Without the sky cameras the sample array stands in for them (an image of the same
    // type, never read: SKY_VISIBILITY is off).
    let inputs = SsaoFragInputs {
        view_depth: g.view_depth,
        normals: g.normal,
        sample_directions: samples,
        sky_depths: sky.unwrap_or(samples),
    }
    .in_order();
    let has_sky = sky.is_some();
    graph
        .pass(NAME)
        .reads(&inputs)
        .write(raw)
        .build(move |ctx| Ok(Box::new(SsaoPass::new(ctx, &inputs, raw, half_resolution, has_sky)?)));
    raw
}

impl SsaoPass {
    pub fn new(
        ctx: &BuildCtx<'_>,
        inputs: &[ImageHandle; 4],
        output: ImageHandle,
        half_resolution: bool,
        sky: bool,
    ) -> Result<SsaoPass> {
        let constants = [
            (spec::HALF_RESOLUTION, half_resolution as u32),
            (spec::SKY_VISIBILITY, sky as u32),
            (spec::SKY_DIRECTIONS, ctx.settings.sample_count()),
        ];
        let fullscreen =
            FullscreenPipeline::new(ctx, "ssao", crate::shaders::SSAO_FRAG, inputs, &[output], 0, &constants)?;
        Ok(SsaoPass { fullscreen })
    }
}

impl Pass for SsaoPass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        self.fullscreen.record(ctx, None);
    }
}
