//! DO pass (report §2.1 step 4): equation 2.

use super::{BuildCtx, FullscreenPipeline, Pass, PassIo, RecordCtx};
use crate::error::Result;
use crate::render::targets::Target;

/// Direct radiance with directional occlusion, equation 2:
/// L_dir(P) = Σ_i ρ/π · L_in(ω_i) · V(ω_i) · cos θ_i · Δω, with N = samplingPhi ×
/// samplingTheta directions from the sample array, steps λ_i·r_max, the occluder test
/// of depth peeling (fig. 5), samples outside the frustum visible (§2.2.3), and point
/// lights weighted by the absorb coefficient max(0, ω·l) (§2.2.4), each scaled by its
/// own shadow factor when there are shadow maps. See `glsl/ssdo.glsl`.
///
/// - Reads: `view_depth`, `normal`, `albedo`, `backface_depth` (when depth peeling is
///   on), `sample_directions`, the shadow factors (when there are shadow maps).
/// - Writes: `do_ratio` (L_dir over its unoccluded value, per channel: what the blur
///   smooths; a: plain DO visibility), `ldir_raw` (rgb: L_dir) when the bounce or the
///   view needs it, and `occluder_mask` when the bounce runs.
pub struct SsdoPass {
    fullscreen: FullscreenPipeline,
}

/// What the DO pass is built with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SsdoConfig {
    pub backface: bool,
    /// The shadow factors to apply per light, if any.
    pub shadow: Option<Target>,
    /// Record the occluder mask for the bounce (and L_dir, its senders' radiance).
    pub occluder_mask: bool,
    /// Write L_dir itself (the ratio alone suffices for the frame).
    pub ldir: bool,
}

impl SsdoPass {
    /// Optional inputs absent from the frame are replaced by `view_depth`; the shader's
    /// specialisation constants (USE_BACKFACE, HAS_SHADOWS) then never read them.
    fn inputs(c: SsdoConfig) -> [Target; 6] {
        [
            Target::ViewDepth,
            Target::Normal,
            Target::Albedo,
            if c.backface { Target::BackfaceDepth } else { Target::ViewDepth },
            Target::SampleDirections,
            c.shadow.unwrap_or(Target::ViewDepth),
        ]
    }

    fn outputs(c: SsdoConfig) -> Vec<Target> {
        if c.occluder_mask {
            vec![Target::DoRatio, Target::LdirRaw, Target::OccluderMask]
        } else if c.ldir {
            vec![Target::DoRatio, Target::LdirRaw]
        } else {
            vec![Target::DoRatio]
        }
    }

    pub fn io(c: SsdoConfig) -> PassIo {
        PassIo { reads: Self::inputs(c).to_vec(), writes: Self::outputs(c) }
    }

    pub fn new(ctx: &BuildCtx<'_>, c: SsdoConfig) -> Result<SsdoPass> {
        let spirv = if c.occluder_mask {
            crate::shaders::SSDO_BOUNCE_FRAG
        } else if c.ldir {
            crate::shaders::SSDO_LDIR_FRAG
        } else {
            crate::shaders::SSDO_FRAG
        };
        let fullscreen = FullscreenPipeline::new(
            ctx,
            "ssdo",
            spirv,
            &Self::inputs(c),
            &Self::outputs(c),
            0,
            &[
                (3, c.shadow.is_some() as u32),
                (8, ctx.settings.direction_steps),
                // The scene's lights, on or off: toggling one needs no new pipeline.
                (9, (ctx.scene.lights.len() > 4) as u32),
            ],
        )?;
        Ok(SsdoPass { fullscreen })
    }
}

impl Pass for SsdoPass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        self.fullscreen.record(ctx, None);
    }
}
