//! Lighting pass (report §2.1 step 6).

use ash::vk;

use super::gbuffer::Gbuffer;
use super::{BuildCtx, FullscreenPipeline, Pass, RecordCtx};
use crate::error::Result;
use crate::shaders::{LightingFragInputs, PbrFragInputs};
use crate::render::graph::{FrameGraph, ImageHandle, ImageInfo, ImageSize};
use crate::render::interface::spec;
use crate::render::names::{ImageName, PassName};

/// The lighting pass's name in the frame graph (its full and sky-apart variants).
pub const NAME: PassName = PassName("lighting");
/// Its variant that writes L_pbr alone.
pub const PBR: PassName = PassName("pbr");

/// GGX microfacet specular of the point lights and the sky (`lspecular`) and the
/// unoccluded Lambertian term (`ldiffuse`), each light scaled by its own shadow factor,
/// and, when shown, the PBR colour (`lpbr`, their sum). In the PBR and SSAO modes only
/// the unshadowed `lpbr` is needed, and a reduced shader writes only that.
/// See `glsl/lighting.glsl`, `glsl/pbr.frag` and `glsl/common/shading.glsl`.
///
/// - Reads: `view_depth`, `normal`, `albedo`, `material`, the shadow factors (half-sized
///   at half resolution: the pass upsamples them by depth and normal as it reads them,
///   instead of a full-screen pass of their own).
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
    Full { shadow: Option<ImageHandle>, pbr: bool },
    /// The AO mode's: `lspecular`, the lights' diffuse terms in `ldiffuse` (each with its
    /// shadow factor) and the sky's diffuse light apart in `lsky`.
    SkyApart { shadow: Option<ImageHandle> },
}

/// The lighting pass's images.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Lighting {
    pub lspecular: Option<ImageHandle>,
    pub ldiffuse: Option<ImageHandle>,
    pub lpbr: Option<ImageHandle>,
    pub lsky: Option<ImageHandle>,
}

/// The sky's diffuse light, apart (AO mode).
pub const LSKY: ImageName = ImageName("lsky");

/// Adds the lighting pass (named `pbr` when it writes `lpbr` alone); returns its images.
pub fn add(graph: &mut FrameGraph, g: &Gbuffer, variant: LightingVariant) -> Lighting {
    let radiance = || ImageInfo::screen(vk::Format::R16G16B16A16_SFLOAT);
    let (name, lighting) = match variant {
        LightingVariant::PbrOnly => (
            PBR,
            Lighting {
                lspecular: None,
                ldiffuse: None,
                lpbr: Some(graph.create(ImageName::LPBR, radiance())),
                lsky: None,
            },
        ),
        LightingVariant::Full { pbr, .. } => {
            let lspecular = Some(graph.create(ImageName::LSPECULAR, radiance()));
            let ldiffuse = Some(graph.create(ImageName::LDIFFUSE, radiance()));
            let lpbr = pbr.then(|| graph.create(ImageName::LPBR, radiance()));
            (NAME, Lighting { lspecular, ldiffuse, lpbr, lsky: None })
        }
        LightingVariant::SkyApart { .. } => {
            let lspecular = Some(graph.create(ImageName::LSPECULAR, radiance()));
            let ldiffuse = Some(graph.create(ImageName::LDIFFUSE, radiance()));
            let lsky = Some(graph.create(LSKY, radiance()));
            (NAME, Lighting { lspecular, ldiffuse, lpbr: None, lsky })
        }
    };
    // Without shadow maps `view_depth` stands in at the shadow binding and HAS_SHADOWS
    // keeps the shader from reading it. Every variant binds `LightingFragInputs` (the
    // PBR one its first four: the unit test below).
    let shadow = match variant {
        LightingVariant::Full { shadow, .. } | LightingVariant::SkyApart { shadow } => shadow,
        LightingVariant::PbrOnly => None,
    };
    let all = LightingFragInputs {
        view_depth: g.view_depth,
        normals: g.normal,
        albedo: g.albedo,
        material: g.material,
        shadow_factors: shadow.unwrap_or(g.view_depth),
    }
    .in_order();
    let bound = if variant == LightingVariant::PbrOnly { PbrFragInputs::NAMES.len() } else { all.len() };
    let inputs = all[..bound].to_vec();
    let half_shadows = shadow.is_some_and(|s| graph.image(s).info.size == ImageSize::HalfScreen);
    let outputs: Vec<ImageHandle> =
        [lighting.lspecular, lighting.ldiffuse, lighting.lpbr, lighting.lsky].into_iter().flatten().collect();
    graph
        .pass(name)
        .reads(&inputs)
        .writes(&outputs)
        .build(move |ctx| Ok(Box::new(LightingPass::new(ctx, variant, half_shadows, &inputs, &outputs)?)));
    lighting
}

impl LightingPass {
    pub fn new(
        ctx: &BuildCtx<'_>,
        v: LightingVariant,
        half_shadows: bool,
        inputs: &[ImageHandle],
        outputs: &[ImageHandle],
    ) -> Result<LightingPass> {
        let (name, spirv, has_shadows) = match v {
            LightingVariant::PbrOnly => ("pbr", crate::shaders::PBR_FRAG, false),
            LightingVariant::Full { shadow, pbr: true } => {
                ("lighting", crate::shaders::LIGHTING_FRAG, shadow.is_some())
            }
            LightingVariant::Full { shadow, pbr: false } => {
                ("lighting", crate::shaders::SPECULAR_FRAG, shadow.is_some())
            }
            LightingVariant::SkyApart { shadow } => ("lighting", crate::shaders::LIGHTING_AO_FRAG, shadow.is_some()),
        };
        let constants = [(spec::HAS_SHADOWS, has_shadows as u32), (spec::HALF_SHADOWS, half_shadows as u32)];
        let fullscreen = FullscreenPipeline::new(ctx, name, spirv, inputs, outputs, 0, &constants)?;
        Ok(LightingPass { fullscreen })
    }
}

impl Pass for LightingPass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        self.fullscreen.record(ctx, None);
    }
}

#[cfg(test)]
mod tests {
    use crate::shaders::{LightingAoFragInputs, LightingFragInputs, PbrFragInputs, SpecularFragInputs};

    #[test]
    fn every_variant_binds_the_lighting_inputs_in_their_order() {
        assert_eq!(SpecularFragInputs::NAMES, LightingFragInputs::NAMES);
        assert_eq!(LightingAoFragInputs::NAMES, LightingFragInputs::NAMES);
        assert_eq!(PbrFragInputs::NAMES, &LightingFragInputs::NAMES[..4]);
    }
}
