//! Shadow result pass (report §2.1 step 10, §2.2.5, §1.2.4).

use ash::vk;

use super::gbuffer::Gbuffer;
use super::{BuildCtx, FullscreenPipeline, Pass, RecordCtx};
use crate::error::Result;
use crate::shaders::ShadowFragInputs;
use crate::render::graph::{FrameGraph, ImageHandle, ImageInfo};
use crate::render::interface::spec;
use crate::render::names::{ImageName, PassName};

/// The pass's name in the frame graph.
pub const NAME: PassName = PassName("shadow");

/// Per shadow-casting light, a shadow factor: the cube-map depth comparison with the
/// slope-scaled bias of §2.2.5, bias = max(bias_min, patchSize·0.5·tan α), and the DO
/// correction of Peter Panning (§1.2.4): K samples between P and P + b·l tested with the
/// DO occluder test, any occluder putting P in shadow. See `glsl/shadow.frag`.
///
/// - Reads: `view_depth`, `normal`, `backface_depth` (the occluder test's depth
///   peeling; `view_depth` stands in when it is off), `shadow_map`.
/// - Writes: `shadow_raw` (channel k = shadow slot k; 1 = in shadow), or at half
///   resolution `shadow_raw_half` (texel (x, y) for pixel (2x, 2y)).
pub struct ShadowPass {
    fullscreen: FullscreenPipeline,
}

/// Adds the shadow result pass; returns the per-light shadow factors.
pub fn add(
    graph: &mut FrameGraph,
    g: &Gbuffer,
    backface: Option<ImageHandle>,
    map: ImageHandle,
    half_resolution: bool,
) -> ImageHandle {
    // Shadow factors in [0, 1]: 8 bits resolve the blur's soft edges well enough.
    let format = vk::Format::R8G8B8A8_UNORM;
    let raw = if half_resolution {
        graph.create(ImageName::SHADOW_RAW_HALF, ImageInfo::half_screen(format))
    } else {
        graph.create(ImageName::SHADOW_RAW, ImageInfo::screen(format))
    };
    // An absent back-face depth is replaced by the view depth, which the shader's
    // USE_BACKFACE constant then never reads.
    let inputs = ShadowFragInputs {
        view_depth: g.view_depth,
        normals: g.normal,
        backface_depth: backface.unwrap_or(g.view_depth),
        shadow_maps: map,
    }
    .in_order();
    graph
        .pass(NAME)
        .reads(&inputs)
        .write(raw)
        .build(move |ctx| Ok(Box::new(ShadowPass::new(ctx, &inputs, raw, half_resolution)?)));
    raw
}

impl ShadowPass {
    pub fn new(
        ctx: &BuildCtx<'_>,
        inputs: &[ImageHandle; 4],
        output: ImageHandle,
        half_resolution: bool,
    ) -> Result<ShadowPass> {
        let slots = crate::render::uniforms::shadowed_lights(ctx.scene, ctx.settings).len() as u32;
        // One variant per shadow slot, each writing its own channel (glsl/shadow.frag).
        let fullscreen = FullscreenPipeline::per_channel(
            ctx,
            "shadow",
            crate::shaders::SHADOW_FRAG,
            inputs,
            output,
            slots,
            spec::SLOT,
            &[
                (spec::SHADOW_CORRECTION, ctx.settings.shadow_correction as u32),
                (spec::HALF_RESOLUTION, half_resolution as u32),
            ],
        )?;
        Ok(ShadowPass { fullscreen })
    }
}

impl Pass for ShadowPass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        self.fullscreen.record_channels(ctx);
    }
}
