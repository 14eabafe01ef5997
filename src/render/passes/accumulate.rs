//! Accumulate pass (report §2.1 step 12): equation 4, or equation 1 in SSAO mode.

use super::{BuildCtx, FullscreenPipeline, Pass, PassIo, RecordCtx};
use crate::error::Result;
use crate::render::targets::Target;
use crate::settings::Mode;

/// The frame's radiance fColor.
/// - SSDO, equation 4: fColor = L_ind + clamp(1 − shadow, 0, 1)·(L_dir + L_specular);
///   reads L_dir (blurred or raw) and `lspecular`.
/// - SSAO, equation 1: fColor = (1 − occlusion)·L_pbr; reads the occlusion (blurred or
///   raw) and `lpbr`.
///
/// - Writes: `final`.
pub struct AccumulatePass {
    fullscreen: FullscreenPipeline,
}

impl AccumulatePass {
    /// The inputs in binding order, given the mode and whether the blur ran.
    pub fn inputs(mode: Mode, blurred: bool) -> Vec<Target> {
        match mode {
            Mode::Ssao => vec![if blurred { Target::SsaoBlurred } else { Target::SsaoRaw }, Target::Lpbr],
            _ => vec![if blurred { Target::LdirBlurred } else { Target::LdirRaw }, Target::Lspecular],
        }
    }

    pub fn io(mode: Mode, blurred: bool) -> PassIo {
        PassIo { reads: Self::inputs(mode, blurred), writes: vec![Target::Final] }
    }

    pub fn new(ctx: &BuildCtx<'_>, mode: Mode, blurred: bool) -> Result<AccumulatePass> {
        let mode_constant = match mode {
            Mode::Ssao => 1,
            _ => 0,
        };
        let fullscreen = FullscreenPipeline::new(
            ctx,
            "accumulate",
            crate::shaders::ACCUMULATE_FRAG,
            &Self::inputs(mode, blurred),
            &[Target::Final],
            0,
            &[(2, mode_constant)],
        )?;
        Ok(AccumulatePass { fullscreen })
    }
}

impl Pass for AccumulatePass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        self.fullscreen.record(ctx, None);
    }
}
