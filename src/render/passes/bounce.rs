//! Bounce pass (report §2.1 step 7): equation 3.

use super::{BuildCtx, FullscreenPipeline, Pass, PassIo, RecordCtx};
use crate::error::Result;
use crate::render::targets::Target;

/// Indirect radiance by equation 3,
/// L_ind(P) = Σ_i ρ/π · L_pixel · (1 − V(ω_i)) · A_s cos θ_s cos θ_r / d_i²,
/// over the samples the DO pass found occluded (its occluder mask: the occluder test is
/// not repeated), with senders limited to surfaces whose object has the bounce flag and
/// that face P. See `glsl/bounce.frag` for the clamps.
///
/// - Reads: `view_depth`, `normal`, `albedo`, the sender radiance (`ldir_raw`, or the
///   blurred DO ratio and `ldiffuse`), `occluder_mask`, `sample_directions`,
///   `backface_depth` (for samples beyond the mask's 64; `view_depth` stands in when
///   depth peeling is off).
/// - Writes: `lind_raw`.
pub struct BouncePass {
    fullscreen: FullscreenPipeline,
}

impl BouncePass {
    /// `sender` is `ldir_raw`, or the blurred DO ratio, which the shader multiplies by
    /// `ldiffuse` (binding 7; `view_depth` stands in, unread, for a raw sender).
    fn inputs(sender: Target, backface: bool) -> [Target; 8] {
        [
            Target::ViewDepth,
            Target::Normal,
            Target::Albedo,
            sender,
            Target::OccluderMask,
            Target::SampleDirections,
            if backface { Target::BackfaceDepth } else { Target::ViewDepth },
            if sender == Target::LdirRaw { Target::ViewDepth } else { Target::Ldiffuse },
        ]
    }

    pub fn io(sender: Target, backface: bool) -> PassIo {
        PassIo { reads: Self::inputs(sender, backface).to_vec(), writes: vec![Target::LindRaw] }
    }

    pub fn new(ctx: &BuildCtx<'_>, sender: Target) -> Result<BouncePass> {
        let fullscreen = FullscreenPipeline::new(
            ctx,
            "bounce",
            crate::shaders::BOUNCE_FRAG,
            &Self::inputs(sender, ctx.targets.contains(Target::BackfaceDepth)),
            &[Target::LindRaw],
            0,
            &[(7, (sender != Target::LdirRaw) as u32)],
        )?;
        Ok(BouncePass { fullscreen })
    }
}

impl Pass for BouncePass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        self.fullscreen.record(ctx, None);
    }
}
