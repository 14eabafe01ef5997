//! DO pass (report §2.1 step 4): equation 2.

use super::{BuildCtx, FullscreenPipeline, Pass, PassIo, RecordCtx};
use crate::error::Result;
use crate::render::targets::Target;

/// Direct radiance with directional occlusion, equation 2:
/// L_dir(P) = Σ_i ρ/π · L_in(ω_i) · V(ω_i) · cos θ_i · Δω, with N = samplingPhi ×
/// samplingTheta directions from the sample array, steps λ_i·r_max, the occluder test
/// of depth peeling (fig. 5), samples outside the frustum visible (§2.2.3), and point
/// lights weighted by the absorb coefficient max(0, ω·l) (§2.2.4). See `glsl/ssdo.frag`.
///
/// - Reads: `view_depth`, `normal`, `albedo`, `backface_depth` (when depth peeling is
///   on), `sample_directions`.
/// - Writes: `ldir_raw` (rgb: L_dir; a: plain DO visibility).
pub struct SsdoPass {
    fullscreen: FullscreenPipeline,
}

impl SsdoPass {
    /// With depth peeling off, `view_depth` stands in at the back-face binding; the
    /// shader's USE_BACKFACE constant is then false and never reads it.
    fn inputs(backface: bool) -> [Target; 5] {
        [
            Target::ViewDepth,
            Target::Normal,
            Target::Albedo,
            if backface { Target::BackfaceDepth } else { Target::ViewDepth },
            Target::SampleDirections,
        ]
    }

    pub fn io(backface: bool) -> PassIo {
        PassIo { reads: Self::inputs(backface).to_vec(), writes: vec![Target::LdirRaw] }
    }

    pub fn new(ctx: &BuildCtx<'_>) -> Result<SsdoPass> {
        let fullscreen = FullscreenPipeline::new(
            ctx,
            "ssdo",
            crate::shaders::SSDO_FRAG,
            &Self::inputs(ctx.settings.backface),
            &[Target::LdirRaw],
            0,
            &[],
        )?;
        Ok(SsdoPass { fullscreen })
    }
}

impl Pass for SsdoPass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        self.fullscreen.record(ctx, None);
    }
}
