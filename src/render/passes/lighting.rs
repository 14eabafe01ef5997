//! Lighting pass (report §2.1 step 6).

use super::{BuildCtx, FullscreenPipeline, Pass, PassIo, RecordCtx};
use crate::error::Result;
use crate::render::targets::Target;

/// GGX microfacet specular of the point lights and the sky (`lspecular`), and the PBR
/// reference colour, diffuse plus specular with no occlusion (`lpbr`). In the PBR and
/// SSAO modes only `lpbr` is needed, and a reduced shader writes only that.
/// See `glsl/lighting.frag`, `glsl/pbr.frag` and `glsl/common/shading.glsl`.
///
/// - Reads: `view_depth`, `normal`, `albedo`, `material`.
/// - Writes: `lspecular` and `lpbr`, or `lpbr` alone.
pub struct LightingPass {
    fullscreen: FullscreenPipeline,
}

const INPUTS: [Target; 4] = [Target::ViewDepth, Target::Normal, Target::Albedo, Target::Material];

impl LightingPass {
    fn outputs(pbr_only: bool) -> Vec<Target> {
        if pbr_only {
            vec![Target::Lpbr]
        } else {
            vec![Target::Lspecular, Target::Lpbr]
        }
    }

    pub fn io(pbr_only: bool) -> PassIo {
        PassIo { reads: INPUTS.to_vec(), writes: Self::outputs(pbr_only) }
    }

    pub fn new(ctx: &BuildCtx<'_>, pbr_only: bool) -> Result<LightingPass> {
        let (name, spirv) =
            if pbr_only { ("pbr", crate::shaders::PBR_FRAG) } else { ("lighting", crate::shaders::LIGHTING_FRAG) };
        let fullscreen = FullscreenPipeline::new(ctx, name, spirv, &INPUTS, &Self::outputs(pbr_only), 0, &[])?;
        Ok(LightingPass { fullscreen })
    }
}

impl Pass for LightingPass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        self.fullscreen.record(ctx, None);
    }
}
