//! Lighting pass (report §2.1 step 6).

use super::{BuildCtx, FullscreenPipeline, Pass, PassIo, RecordCtx};
use crate::error::Result;
use crate::render::targets::Target;

/// GGX microfacet specular of the point lights and the sky (`lspecular`) and the
/// unoccluded Lambertian term (`ldiffuse`), each light scaled by its own shadow factor,
/// and, when shown, the PBR colour (`lpbr`, their sum). In the PBR and SSAO modes only
/// the unshadowed `lpbr` is needed, and a reduced shader writes only that.
/// See `glsl/lighting.frag`, `glsl/pbr.frag` and `glsl/common/shading.glsl`.
///
/// - Reads: `view_depth`, `normal`, `albedo`, `material`, the shadow factors.
/// - Writes: `lspecular` and `ldiffuse` (and `lpbr`), or `lpbr` alone.
pub struct LightingPass {
    fullscreen: FullscreenPipeline,
}

/// Which lighting shader runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LightingVariant {
    /// `lpbr` only (PBR and SSAO modes).
    PbrOnly,
    /// `lspecular` and `ldiffuse` (each light with its shadow factor from `shadow`, if
    /// any), and `lpbr` when `pbr` (it is shown).
    Full { shadow: Option<Target>, pbr: bool },
}

impl LightingPass {
    /// The inputs in binding order; without shadow maps `view_depth` stands in at the
    /// shadow binding and HAS_SHADOWS keeps the shader from reading it.
    fn inputs(v: LightingVariant) -> Vec<Target> {
        let mut inputs = vec![Target::ViewDepth, Target::Normal, Target::Albedo, Target::Material];
        if let LightingVariant::Full { shadow, .. } = v {
            inputs.push(shadow.unwrap_or(Target::ViewDepth));
        }
        inputs
    }

    fn outputs(v: LightingVariant) -> Vec<Target> {
        match v {
            LightingVariant::PbrOnly => vec![Target::Lpbr],
            LightingVariant::Full { pbr: true, .. } => vec![Target::Lspecular, Target::Ldiffuse, Target::Lpbr],
            LightingVariant::Full { pbr: false, .. } => vec![Target::Lspecular, Target::Ldiffuse],
        }
    }

    pub fn io(v: LightingVariant) -> PassIo {
        PassIo { reads: Self::inputs(v), writes: Self::outputs(v) }
    }

    pub fn new(ctx: &BuildCtx<'_>, v: LightingVariant) -> Result<LightingPass> {
        let (name, spirv, has_shadows) = match v {
            LightingVariant::PbrOnly => ("pbr", crate::shaders::PBR_FRAG, false),
            LightingVariant::Full { shadow, pbr: true } => {
                ("lighting", crate::shaders::LIGHTING_FRAG, shadow.is_some())
            }
            LightingVariant::Full { shadow, pbr: false } => {
                ("lighting", crate::shaders::SPECULAR_FRAG, shadow.is_some())
            }
        };
        let fullscreen = FullscreenPipeline::new(
            ctx,
            name,
            spirv,
            &Self::inputs(v),
            &Self::outputs(v),
            0,
            &[(3, has_shadows as u32)],
        )?;
        Ok(LightingPass { fullscreen })
    }
}

impl Pass for LightingPass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        self.fullscreen.record(ctx, None);
    }
}
