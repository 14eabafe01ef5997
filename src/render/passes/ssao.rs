//! SSAO pass (report §1.1): the occlusion of equation 1.

use ash::vk;

use super::gbuffer::Gbuffer;
use super::{BuildCtx, FullscreenPipeline, Pass, RecordCtx};
use crate::error::Result;
use crate::render::graph::{FrameGraph, ImageHandle, ImageInfo};
use crate::render::interface::spec;
use crate::render::names::ImageName;

/// Screen-space ambient occlusion after Shanmugam & Arikan: neighbours within r_far are
/// sphere occluders, each adding its cap's solid angle times the cosine to the normal,
/// with the view-direction offset trick against self-occlusion on planes (fig. 2).
/// The accumulate pass applies equation 1, fColor = (1 − occlusion)·colorResponse.
///
/// - Reads: `view_depth`, `normal`, `sample_directions` (the same array as DO, so that
///   SSAO and SSDO compare at equal sample counts).
/// - Writes: `ssao_raw` (occlusion in [0, 1]).
pub struct SsaoPass {
    fullscreen: FullscreenPipeline,
}

/// Adds the SSAO pass; returns the occlusion.
pub fn add(graph: &mut FrameGraph, g: &Gbuffer, samples: ImageHandle, half_resolution: bool) -> ImageHandle {
    let format = vk::Format::R16_SFLOAT;
    let raw = if half_resolution {
        graph.create(ImageName::SSAO_RAW_HALF, ImageInfo::half_screen(format))
    } else {
        graph.create(ImageName::SSAO_RAW, ImageInfo::screen(format))
    };
    let inputs = [g.view_depth, g.normal, samples];
    graph
        .pass("ssao")
        .read(inputs[0])
        .read(inputs[1])
        .read(inputs[2])
        .write(raw)
        .build(move |ctx| Ok(Box::new(SsaoPass::new(ctx, &inputs, raw, half_resolution)?)));
    raw
}

impl SsaoPass {
    pub fn new(
        ctx: &BuildCtx<'_>,
        inputs: &[ImageHandle; 3],
        output: ImageHandle,
        half_resolution: bool,
    ) -> Result<SsaoPass> {
        let constants = [(spec::HALF_RESOLUTION, half_resolution as u32)];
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
