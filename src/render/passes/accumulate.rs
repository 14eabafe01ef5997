//! Accumulate pass (report §2.1 step 12): equation 4, or equation 1 in SSAO mode.

use super::{BuildCtx, FullscreenPipeline, Pass, PassIo, RecordCtx};
use crate::error::Result;
use crate::render::targets::Target;

/// The frame's radiance fColor.
/// - SSDO, equation 4: fColor = L_ind + clamp(1 − shadow, 0, 1)·(L_dir + L_specular).
///   The per-light shadow factors are already inside the diffuse and specular terms
///   (each light's own term), and L_dir is the DO ratio (blurred or raw) times the
///   unoccluded diffuse term: the blur smooths occlusion, not lighting. Reads the ratio,
///   `ldiffuse`, `lspecular`, and L_ind (blurred or raw) when the bounce runs.
/// - SSAO, equation 1: fColor = (1 − occlusion)·L_pbr; reads the occlusion (blurred or
///   raw) and `lpbr`.
///
/// - Writes: `final`.
pub struct AccumulatePass {
    fullscreen: FullscreenPipeline,
}

/// The direct term of equation 4.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DirectTerm {
    /// The DO ratio (raw or blurred) times `ldiffuse`, plus `lspecular`.
    Occluded(Target),
    /// `ldiffuse` + `lspecular` with no DO: the report's key 4 switched off.
    Unoccluded,
}

/// What the accumulate pass sums.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AccumulateInputs {
    /// Equation 4: the direct term, and L_ind if the bounce runs.
    Ssdo { direct: DirectTerm, indirect: Option<Target> },
    /// Equation 1: the occlusion (raw or blurred).
    Ssao { occlusion: Target },
}

impl AccumulatePass {
    /// The inputs in binding order; `view_depth` stands in where a binding is unused
    /// (the shader's constants never read it).
    fn inputs(a: AccumulateInputs) -> Vec<Target> {
        match a {
            AccumulateInputs::Ssdo { direct, indirect } => vec![
                match direct {
                    DirectTerm::Occluded(ratio) => ratio,
                    DirectTerm::Unoccluded => Target::ViewDepth,
                },
                Target::Ldiffuse,
                Target::Lspecular,
                indirect.unwrap_or(Target::ViewDepth),
            ],
            AccumulateInputs::Ssao { occlusion } => vec![occlusion, Target::Lpbr, Target::ViewDepth, Target::ViewDepth],
        }
    }

    pub fn io(a: AccumulateInputs) -> PassIo {
        PassIo { reads: Self::inputs(a), writes: vec![Target::Final] }
    }

    pub fn new(ctx: &BuildCtx<'_>, a: AccumulateInputs) -> Result<AccumulatePass> {
        let (mode, indirect) = match a {
            AccumulateInputs::Ssdo { direct: DirectTerm::Occluded(_), indirect } => (0, indirect.is_some()),
            AccumulateInputs::Ssdo { direct: DirectTerm::Unoccluded, indirect } => (2, indirect.is_some()),
            AccumulateInputs::Ssao { .. } => (1, false),
        };
        let fullscreen = FullscreenPipeline::new(
            ctx,
            "accumulate",
            crate::shaders::ACCUMULATE_FRAG,
            &Self::inputs(a),
            &[Target::Final],
            0,
            &[(2, mode), (4, indirect as u32)],
        )?;
        Ok(AccumulatePass { fullscreen })
    }
}

impl Pass for AccumulatePass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        self.fullscreen.record(ctx, None);
    }
}
