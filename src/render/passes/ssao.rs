//! SSAO pass (report §1.1): the occlusion of equation 1.

use super::{BuildCtx, FullscreenPipeline, Pass, PassIo, RecordCtx};
use crate::error::Result;
use crate::render::targets::Target;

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

const INPUTS: [Target; 3] = [Target::ViewDepth, Target::Normal, Target::SampleDirections];

impl SsaoPass {
    pub fn io() -> PassIo {
        PassIo { reads: INPUTS.to_vec(), writes: vec![Target::SsaoRaw] }
    }

    pub fn new(ctx: &BuildCtx<'_>) -> Result<SsaoPass> {
        let fullscreen =
            FullscreenPipeline::new(ctx, "ssao", crate::shaders::SSAO_FRAG, &INPUTS, &[Target::SsaoRaw], 0, &[])?;
        Ok(SsaoPass { fullscreen })
    }
}

impl Pass for SsaoPass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        self.fullscreen.record(ctx, None);
    }
}
