//! Accumulate pass (report §2.1 step 12): equation 4, or equation 1 in SSAO mode.

use ash::vk;

use super::{BuildCtx, FullscreenPipeline, Pass, RecordCtx};
use crate::error::Result;
use crate::render::graph::{FrameGraph, ImageHandle, ImageInfo, ImageSize};
use crate::render::interface::spec;
use crate::render::names::ImageName;

/// The frame's radiance fColor.
/// - SSDO, equation 4: fColor = L_ind + clamp(1 − shadow, 0, 1)·(L_dir + L_specular).
///   The per-light shadow factors are already inside the diffuse and specular terms
///   (each light's own term), and L_dir is the DO ratio (blurred or raw) times the
///   unoccluded diffuse term: the blur smooths occlusion, not lighting. Reads the ratio,
///   `ldiffuse`, `lspecular`, and L_ind (blurred or raw) when the bounce runs.
/// - SSAO, equation 1: fColor = (1 − occlusion)·L_pbr; reads the occlusion (blurred or
///   raw) and `lpbr`.
///
/// At half resolution the ratio (or occlusion) and L_ind may be half-sized: the pass
/// then upsamples them by depth and normal (`normal`) as it sums.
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
}

/// What the accumulate pass sums.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AccumulateInputs {
    /// Equation 4: the direct term, and L_ind if the bounce runs.
    Ssdo { direct: DirectTerm, indirect: Option<ImageHandle>, ldiffuse: ImageHandle, lspecular: ImageHandle },
    /// Equation 1: the occlusion (raw or blurred).
    Ssao { occlusion: ImageHandle, lpbr: ImageHandle },
    /// The AO mode: the occlusion scales the sky's diffuse light only.
    Ao { occlusion: ImageHandle, ldiffuse: ImageHandle, lspecular: ImageHandle, lsky: ImageHandle },
}

/// Adds the accumulate pass; returns the frame's radiance. `stand_in` fills the
/// bindings a configuration leaves unread (the view depth).
pub fn add(graph: &mut FrameGraph, a: AccumulateInputs, stand_in: ImageHandle, normal: ImageHandle) -> ImageHandle {
    let final_image = graph.create(ImageName::FINAL, ImageInfo::screen(vk::Format::R16G16B16A16_SFLOAT));
    let [ratio, diffuse, specular, indirect] = match a {
        AccumulateInputs::Ssdo { direct, indirect, ldiffuse, lspecular } => [
            match direct {
                DirectTerm::Occluded(ratio) => ratio,
                DirectTerm::Unoccluded => stand_in,
            },
            ldiffuse,
            lspecular,
            indirect.unwrap_or(stand_in),
        ],
        AccumulateInputs::Ssao { occlusion, lpbr } => [occlusion, lpbr, stand_in, stand_in],
        AccumulateInputs::Ao { occlusion, ldiffuse, lspecular, lsky } => [occlusion, ldiffuse, lspecular, lsky],
    };
    let inputs = [ratio, diffuse, specular, indirect, normal];
    let half = |image: ImageHandle| graph.image(image).info.size == ImageSize::HalfScreen;
    let halves = (half(ratio), half(indirect));
    graph
        .pass("accumulate")
        .reads(&inputs)
        .write(final_image)
        .build(move |ctx| Ok(Box::new(AccumulatePass::new(ctx, a, &inputs, final_image, halves)?)));
    final_image
}

impl AccumulatePass {
    pub fn new(
        ctx: &BuildCtx<'_>,
        a: AccumulateInputs,
        inputs: &[ImageHandle; 5],
        output: ImageHandle,
        (half_ratio, half_indirect): (bool, bool),
    ) -> Result<AccumulatePass> {
        let (mode, indirect) = match a {
            AccumulateInputs::Ssdo { direct: DirectTerm::Occluded(_), indirect, .. } => (0, indirect.is_some()),
            AccumulateInputs::Ssdo { direct: DirectTerm::Unoccluded, indirect, .. } => (2, indirect.is_some()),
            AccumulateInputs::Ssao { .. } => (1, false),
            AccumulateInputs::Ao { .. } => (3, false),
        };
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
                (spec::HALF_RATIO, half_ratio as u32),
                (spec::HALF_INDIRECT, half_indirect as u32),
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
