//! Shadow result pass (report §2.1 step 10, §2.2.5, §1.2.4).

use super::{BuildCtx, FullscreenPipeline, Pass, PassIo, RecordCtx};
use crate::error::Result;
use crate::render::targets::Target;

/// Per shadow-casting light, a shadow factor: the cube-map depth comparison with the
/// slope-scaled bias of §2.2.5, bias = max(bias_min, patchSize·0.5·tan α), and the DO
/// correction of Peter Panning (§1.2.4): K samples between P and P + b·l tested with the
/// DO occluder test, any occluder putting P in shadow. See `glsl/shadow.frag`.
///
/// - Reads: `view_depth`, `normal`, `backface_depth` (the occluder test's depth
///   peeling; `view_depth` stands in when it is off), `shadow_map`.
/// - Writes: `shadow_raw` (channel k = shadow slot k; 1 = in shadow).
pub struct ShadowPass {
    fullscreen: FullscreenPipeline,
}

impl ShadowPass {
    fn inputs(backface: bool) -> [Target; 4] {
        [
            Target::ViewDepth,
            Target::Normal,
            if backface { Target::BackfaceDepth } else { Target::ViewDepth },
            Target::ShadowMap,
        ]
    }

    pub fn io(backface: bool) -> PassIo {
        PassIo { reads: Self::inputs(backface).to_vec(), writes: vec![Target::ShadowRaw] }
    }

    pub fn new(ctx: &BuildCtx<'_>) -> Result<ShadowPass> {
        let slots = crate::render::uniforms::shadowed_lights(ctx.scene, ctx.settings).len() as u32;
        // One variant per shadow slot, each writing its own channel (glsl/shadow.frag).
        let fullscreen = FullscreenPipeline::per_channel(
            ctx,
            "shadow",
            crate::shaders::SHADOW_FRAG,
            &Self::inputs(ctx.targets.contains(Target::BackfaceDepth)),
            Target::ShadowRaw,
            slots,
            6,
            &[(5, ctx.settings.shadow_correction as u32)],
        )?;
        Ok(ShadowPass { fullscreen })
    }
}

impl Pass for ShadowPass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        self.fullscreen.record_channels(ctx);
    }
}
