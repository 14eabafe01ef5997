//! Accumulate pass (report §2.1 step 12): equation 4, or equation 1 in SSAO mode.

use ash::vk;

use super::gbuffer::Gbuffer;
use super::lighting::Lighting;
use super::{BuildCtx, FullscreenPipeline, Pass, RecordCtx};
use crate::error::Result;
use crate::shaders::AccumulateFragInputs;
use crate::render::graph::{FrameGraph, ImageHandle, ImageInfo, ImageSize};
use crate::render::interface::spec;
use crate::render::names::{ImageName, PassName};

/// The pass's name in the frame graph.
pub const NAME: PassName = PassName("accumulate");

/// The frame's radiance fColor.
/// - SSDO, equation 4: fColor = L_ind + clamp(1 − shadow, 0, 1)·(L_dir + L_specular).
///   The per-light shadow factors are already inside the diffuse and specular terms
///   (each light's own term), and L_dir is the DO ratio (blurred or raw) times the
///   unoccluded diffuse term: the blur smooths occlusion, not lighting. Reads the ratio,
///   `ldiffuse`, `lspecular`, and L_ind (blurred or raw) when the bounce runs.
/// - SSAO, equation 1: fColor = (1 − occlusion)·L_pbr; reads the occlusion (blurred or
///   raw) and `lpbr`.
/// - AO: the lights' diffuse and specular terms (shadowed) + (1 − occlusion)·the sky's
///   diffuse light.
/// - GTAO: the same with the sky's diffuse light at the bent normal b times the
///   visibility V: ρ/π·E_sky(b)·V (V through the multi-bounce fit if asked).
///
/// At half resolution the ratio (or occlusion) and L_ind may be half-sized: the pass
/// then upsamples them by depth and normal (`normal`) as it sums.
///
/// The lighting pass's terms are read from its images, or, with [`Lit::Here`], shaded
/// here from the G-buffer and the shadow factors (`glsl/common/direct.glsl`): where
/// nothing else reads them and no resting view keeps them, the lighting pass is left
/// out, and with it the writing and reading of two or three full-sized images and a
/// pass boundary.
///
/// - Writes: `final`.
pub struct AccumulatePass {
    fullscreen: FullscreenPipeline,
}

/// The direct term of equation 4.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DirectTerm {
    /// The DO ratio (raw or blurred) times `ldiffuse`, plus `lspecular`.
    Occluded(ImageHandle),
    /// `ldiffuse` + `lspecular` with no DO: the report's key 4 switched off.
    Unoccluded,
    /// The ablation of DO's directional part (`do_scalar`): the DO pass's mean visibility
    /// (the ratio's alpha, the same taps with their directions thrown away) as scalar AO
    /// on the sky's diffuse light, the lights' terms as in AO mode. Always shaded here.
    Scalar(ImageHandle),
}

/// Where the lighting pass's terms come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Lit {
    /// The lighting pass's images: `ldiffuse` and `lspecular` (SSDO), `lpbr` (SSAO),
    /// `ldiffuse`, `lspecular` and `lsky` (AO).
    Read(Lighting),
    /// Shaded in the accumulate pass, each light with its factor from `shadow` (if any).
    Here { shadow: Option<ImageHandle> },
}

/// What the accumulate pass sums.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AccumulateInputs {
    /// Equation 4: the direct term, and L_ind if the bounce runs.
    Ssdo { direct: DirectTerm, indirect: Option<ImageHandle>, lit: Lit },
    /// Equation 1: the occlusion (raw or blurred).
    Ssao { occlusion: ImageHandle, lit: Lit },
    /// The AO mode: the occlusion scales the sky's diffuse light only.
    Ao { occlusion: ImageHandle, lit: Lit },
    /// The GTAO mode: the sky's diffuse light at the bent normal (xyz of `occlusion`)
    /// times the visibility (w), optionally through the multi-bounce fit.
    Gtao { occlusion: ImageHandle, lit: Lit, multibounce: bool },
}

impl AccumulateInputs {
    fn lit(&self) -> Lit {
        match *self {
            AccumulateInputs::Ssdo { lit, .. }
            | AccumulateInputs::Ssao { lit, .. }
            | AccumulateInputs::Ao { lit, .. }
            | AccumulateInputs::Gtao { lit, .. } => lit,
        }
    }
}

/// Adds the accumulate pass; returns the frame's radiance. The view depth stands in at
/// the bindings a configuration leaves unread.
pub fn add(graph: &mut FrameGraph, a: AccumulateInputs, g: &Gbuffer) -> ImageHandle {
    let final_image = graph.create(ImageName::FINAL, ImageInfo::screen(vk::Format::R16G16B16A16_SFLOAT));
    let stand_in = g.view_depth;
    let read = |image: Option<ImageHandle>, what: &str| -> ImageHandle {
        image.unwrap_or_else(|| panic!("the lighting pass read by the accumulate pass writes {what}"))
    };
    let lit = a.lit();
    // The lighting pass's images at bindings 1-3, or stand-ins when the pass shades.
    let [diffuse, specular, sky] = match (lit, a) {
        (Lit::Here { .. }, _) => [stand_in; 3],
        (Lit::Read(l), AccumulateInputs::Ssdo { .. }) => {
            [read(l.ldiffuse, "ldiffuse"), read(l.lspecular, "lspecular"), stand_in]
        }
        (Lit::Read(l), AccumulateInputs::Ssao { .. }) => [read(l.lpbr, "lpbr"), stand_in, stand_in],
        (Lit::Read(l), AccumulateInputs::Ao { .. } | AccumulateInputs::Gtao { .. }) => {
            [read(l.ldiffuse, "ldiffuse"), read(l.lspecular, "lspecular"), read(l.lsky, "lsky")]
        }
    };
    let (ratio, indirect) = match a {
        AccumulateInputs::Ssdo { direct, indirect, .. } => (
            match direct {
                DirectTerm::Occluded(ratio) | DirectTerm::Scalar(ratio) => ratio,
                DirectTerm::Unoccluded => stand_in,
            },
            indirect.unwrap_or(stand_in),
        ),
        AccumulateInputs::Ssao { occlusion, .. } => (occlusion, stand_in),
        // The AO and GTAO modes' sky term sits at L_ind's binding.
        AccumulateInputs::Ao { occlusion, .. } | AccumulateInputs::Gtao { occlusion, .. } => (occlusion, sky),
    };
    // Bindings 5-8: what the pass shades from (stand-ins when it reads the lighting; the
    // multi-bounce fit reads the albedo either way).
    let (shaded, shadow) = match (lit, a) {
        (Lit::Here { shadow }, _) => ([g.view_depth, g.albedo, g.material], shadow),
        (Lit::Read(_), AccumulateInputs::Gtao { multibounce: true, .. }) => ([stand_in, g.albedo, stand_in], None),
        (Lit::Read(_), _) => ([stand_in; 3], None),
    };
    let [view_depth, albedo, material] = shaded;
    let inputs = AccumulateFragInputs {
        ratio_or_occlusion: ratio,
        diffuse_or_pbr: diffuse,
        specular,
        indirect,
        normals: g.normal,
        view_depth,
        albedo,
        material,
        shadow_factors: shadow.unwrap_or(stand_in),
    }
    .in_order();
    let half = |image: ImageHandle| graph.image(image).info.size == ImageSize::HalfScreen;
    let halves = Halves { ratio: half(ratio), indirect: half(indirect), shadows: shadow.is_some_and(half) };
    graph
        .pass(NAME)
        .reads(&inputs)
        .write(final_image)
        .build(move |ctx| Ok(Box::new(AccumulatePass::new(ctx, a, &inputs, final_image, halves)?)));
    final_image
}

/// Which of the pass's inputs are half-sized (it upsamples them).
#[derive(Clone, Copy, Debug)]
pub struct Halves {
    pub ratio: bool,
    pub indirect: bool,
    pub shadows: bool,
}

impl AccumulatePass {
    pub fn new(
        ctx: &BuildCtx<'_>,
        a: AccumulateInputs,
        inputs: &[ImageHandle; 9],
        output: ImageHandle,
        halves: Halves,
    ) -> Result<AccumulatePass> {
        let (shaded, has_shadows) = match a.lit() {
            Lit::Here { shadow } => (true, shadow.is_some()),
            Lit::Read(_) => (false, false),
        };
        let (mode, indirect) = match a {
            AccumulateInputs::Ssdo { direct: DirectTerm::Occluded(_), indirect, .. } => (0, indirect.is_some()),
            AccumulateInputs::Ssdo { direct: DirectTerm::Unoccluded, indirect, .. } => (2, indirect.is_some()),
            AccumulateInputs::Ssdo { direct: DirectTerm::Scalar(_), indirect, .. } => (5, indirect.is_some()),
            AccumulateInputs::Ssao { .. } => (1, false),
            AccumulateInputs::Ao { .. } => (3, false),
            AccumulateInputs::Gtao { .. } => (4, false),
        };
        let multibounce = matches!(a, AccumulateInputs::Gtao { multibounce: true, .. });
        let fullscreen = FullscreenPipeline::new(
            ctx,
            "accumulate",
            crate::shaders::ACCUMULATE_FRAG,
            inputs,
            &[output],
            0,
            &[
                (spec::MODE, mode),
                (spec::HAS_INDIRECT, indirect as u32),
                (spec::HALF_RATIO, halves.ratio as u32),
                (spec::HALF_INDIRECT, halves.indirect as u32),
                (spec::SHADED, shaded as u32),
                (spec::HAS_SHADOWS, has_shadows as u32),
                (spec::HALF_SHADOWS, (has_shadows && halves.shadows) as u32),
                (spec::MULTIBOUNCE, multibounce as u32),
            ],
        )?;
        Ok(AccumulatePass { fullscreen })
    }
}

impl Pass for AccumulatePass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        self.fullscreen.record(ctx, None);
    }
}
