//! GTAO pass: ground-truth ambient occlusion with a bent normal (Jimenez, Wu, Pesce and
//! Jarabo 2016, "Practical Realtime Strategies for Accurate Indirect Occlusion").

use ash::vk;

use super::gbuffer::Gbuffer;
use super::{BuildCtx, FullscreenPipeline, Pass, RecordCtx};
use crate::error::Result;
use crate::shaders::{GtaoFragInputs, GtaoSkyFragInputs};
use crate::render::graph::{FrameGraph, ImageHandle, ImageInfo};
use crate::render::interface::spec;
use crate::render::names::{ImageName, PassName};
use crate::settings::GtaoQuality;

/// The pass's name in the frame graph.
pub const NAME: PassName = PassName("gtao");

/// The baseline engines ship for sky occlusion. Per pixel, a few slices through the view
/// direction, each turned by the pixel's place in the interleaved tile; along each, the
/// horizon on both sides within r_max (the G-buffer's depths, an occluder's weight
/// falling to 0 over `gtao_falloff` of the radius), then in closed form the
/// cosine-weighted integral of the arc between the two horizons about the normal
/// projected into the slice (the paper's equation 10), and the mean direction of that
/// arc, the bent normal. The accumulate pass lights the sky's diffuse term with the
/// irradiance at the bent normal times the visibility, as engines light a sky with GTAO.
///
/// - Reads: `view_depth`, `normal`; the sky cameras when the frame has them (the
///   visibility is then also multiplied by theirs, cosine-weighted over N directions as DO's,
///   as an engine multiplies its screen-space AO by a world-space sky visibility).
/// - Writes: `gtao_raw` (xyz: the bent normal in view space; w: the visibility).
pub struct GtaoPass {
    fullscreen: FullscreenPipeline,
}

/// Adds the GTAO pass; returns its bent normal and visibility.
pub fn add(
    graph: &mut FrameGraph,
    g: &Gbuffer,
    sky: Option<ImageHandle>,
    quality: GtaoQuality,
    half_resolution: bool,
) -> ImageHandle {
    let format = vk::Format::R16G16B16A16_SFLOAT;
    let raw = if half_resolution {
        graph.create(ImageName::GTAO_RAW_HALF, ImageInfo::half_screen(format))
    } else {
        graph.create(ImageName::GTAO_RAW, ImageInfo::screen(format))
    };
    // Without the sky cameras the shader binds the first two (the unit test below).
    let all = GtaoSkyFragInputs { view_depth: g.view_depth, normals: g.normal, sky_depths: sky.unwrap_or(g.view_depth) };
    let bound = if sky.is_some() { GtaoSkyFragInputs::NAMES.len() } else { GtaoFragInputs::NAMES.len() };
    let inputs: Vec<ImageHandle> = all.in_order()[..bound].to_vec();
    graph
        .pass(NAME)
        .reads(&inputs)
        .write(raw)
        .build(move |ctx| Ok(Box::new(GtaoPass::new(ctx, &inputs, raw, quality, half_resolution)?)));
    raw
}

impl GtaoPass {
    pub fn new(
        ctx: &BuildCtx<'_>,
        inputs: &[ImageHandle],
        output: ImageHandle,
        quality: GtaoQuality,
        half_resolution: bool,
    ) -> Result<GtaoPass> {
        let (slices, steps) = quality.slices_steps();
        // The third input, when present, is the sky cameras: the shader that reads them
        // (GTAO's has no other 2D-array input to bind in their place).
        let sky = inputs.len() > 2;
        let constants = [
            (spec::HALF_RESOLUTION, half_resolution as u32),
            (spec::GTAO_SLICES, slices),
            (spec::GTAO_STEPS, steps),
            (spec::SKY_VISIBILITY, sky as u32),
            (spec::SKY_DIRECTIONS, ctx.settings.sample_count()),
        ];
        let spirv = if sky { crate::shaders::GTAO_SKY_FRAG } else { crate::shaders::GTAO_FRAG };
        let fullscreen = FullscreenPipeline::new(ctx, "gtao", spirv, inputs, &[output], 0, &constants)?;
        Ok(GtaoPass { fullscreen })
    }
}

impl Pass for GtaoPass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        self.fullscreen.record(ctx, None);
    }
}

#[cfg(test)]
mod tests {
    use crate::shaders::{GtaoFragInputs, GtaoSkyFragInputs};

    #[test]
    fn without_the_sky_cameras_gtao_binds_the_first_inputs() {
        assert_eq!(GtaoFragInputs::NAMES, &GtaoSkyFragInputs::NAMES[..2]);
    }
}
