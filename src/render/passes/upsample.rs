//! Depth- and normal-aware upsample of the half-resolution DO and bounce images.

use super::{BuildCtx, FullscreenPipeline, Pass, RecordCtx};
use crate::error::Result;
use crate::render::graph::{FrameGraph, ImageHandle, ImageInfo};
use crate::render::names::{ImageName, PassName};

/// The upsample passes of the frame.
/// The DO ratio (and L_ind), before a bounce reads the blurred ratio at full size.
pub const FIRST: PassName = PassName("upsample");
/// L_ind of a half-sized bounce with blurred senders.
pub const BOUNCE: PassName = PassName("upsample_bounce");
/// A half-sized buffer shown that the frame uses only after its blur and upsample.
pub const VIEW: PassName = PassName("upsample_view");
/// Never passes of their own (their readers upsample), named where the frame says so.
pub const SHADOW: PassName = PassName("upsample_shadow");
pub const SSAO: PassName = PassName("upsample_ssao");
pub const GTAO: PassName = PassName("upsample_gtao");

/// Joint bilateral upsample (half_resolution): each full-resolution pixel blends the up
/// to four half-sized texels around it by their bilinear weight times the match of their
/// pixel's depth and normal with its own, so that what DO computed for a quarter of the
/// pixels does not leak across depth edges. One or two images with shared weights (the
/// DO ratio and L_ind). Equations 2 and 3 are evaluated at the texels' pixels; this pass
/// only interpolates them. See `glsl/upsample.glsl`.
///
/// - Reads: `normal` (its w holds the depth), one or two half-sized sources.
/// - Writes: one full-sized destination per source.
pub struct UpsamplePass {
    fullscreen: FullscreenPipeline,
}

/// Adds an upsample pass named `name` of one or two half-sized `sources` into new
/// full-sized images named `dests`, each of its source's format; returns them.
pub fn add(
    graph: &mut FrameGraph,
    name: PassName,
    sources: &[ImageHandle],
    dests: &[ImageName],
    normal: ImageHandle,
) -> Vec<ImageHandle> {
    assert!(matches!(sources.len(), 1 | 2) && sources.len() == dests.len(), "an upsample takes one or two images");
    let outputs: Vec<ImageHandle> = sources
        .iter()
        .zip(dests)
        .map(|(s, d)| graph.create(*d, ImageInfo::screen(graph.image(*s).info.format)))
        .collect();
    let mut inputs = vec![normal];
    inputs.extend_from_slice(sources);
    let (pass_name, to) = (name.0, outputs.clone());
    graph
        .pass(name)
        .reads(&inputs)
        .writes(&outputs)
        .build(move |ctx| Ok(Box::new(UpsamplePass::new(ctx, pass_name, &inputs, &to)?)));
    outputs
}

impl UpsamplePass {
    /// `inputs`: normals, then the sources; one output per source.
    pub fn new(
        ctx: &BuildCtx<'_>,
        name: &str,
        inputs: &[ImageHandle],
        outputs: &[ImageHandle],
    ) -> Result<UpsamplePass> {
        let spirv = if outputs.len() == 2 { crate::shaders::UPSAMPLE2_FRAG } else { crate::shaders::UPSAMPLE_FRAG };
        let fullscreen = FullscreenPipeline::new(ctx, name, spirv, inputs, outputs, 0, &[])?;
        Ok(UpsamplePass { fullscreen })
    }
}

impl Pass for UpsamplePass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        self.fullscreen.record(ctx, None);
    }
}

#[cfg(test)]
mod tests {
    use crate::shaders::{Upsample2FragInputs, UpsampleFragInputs};

    /// `add` binds the normals, then the sources.
    #[test]
    fn the_variants_bind_in_the_order_add_lists_them() {
        assert_eq!(UpsampleFragInputs::NAMES, ["normals", "half_a"]);
        assert_eq!(Upsample2FragInputs::NAMES, ["normals", "half_a", "half_b"]);
    }
}
