//! Geometry-aware blur (report §2.1 steps 5, 8, 11), one direction per instance.

use ash::vk;

use super::{push_bytes, BuildCtx, FullscreenPipeline, Pass, RecordCtx};
use crate::error::Result;
use crate::render::graph::{FrameGraph, ImageHandle, ImageInfo, ImageSize};
use crate::render::interface::spec;
use crate::render::names::{ImageName, PassName};

/// The blurs of the frame, each a family of two passes (`_h`, `_v`).
/// The DO ratio's alone.
pub const DO: PassName = PassName("blur_do");
/// L_ind's alone (its senders read the blurred ratio).
pub const BOUNCE: PassName = PassName("blur_bounce");
/// The DO ratio's and L_ind's with shared weights.
pub const DO_BOUNCE: PassName = PassName("blur_do_bounce");
/// The shadow factors'.
pub const SHADOW: PassName = PassName("blur_shadow");
/// SSAO's occlusion.
pub const SSAO: PassName = PassName("blur_ssao");
/// GTAO's bent normal and visibility.
pub const GTAO: PassName = PassName("blur_gtao");

/// Which way a blur pass runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Direction {
    Horizontal,
    Vertical,
}

/// One direction of the separable, geometry-aware blur that replaces the report's
/// Gaussian (its conclusion: the Gaussian lost detail across edges). Taps on other
/// surfaces are rejected by depth and normal weights; the box width 2R cancels the
/// interleaved M×M sample pattern. The DO, SSAO, bounce and shadow blurs are all this
/// pass, built with another input and output. See `glsl/blur.glsl`.
///
/// Under temporal accumulation the DO blur is guided (`guide`: the temporal pass's
/// moments): SVGF's luminance weight on the first source, whose tolerance is
/// `blur_variance_sigma` standard deviations of the centre's accumulated mean, so the
/// blur fades as the history converges.
///
/// - Reads: one or two sources, `normal` (its w holds the depth), the guide (if any).
/// - Writes: one destination per source.
pub struct BlurPass {
    fullscreen: FullscreenPipeline,
    direction: Direction,
    half_resolution: bool,
    guided: bool,
    reach: Reach,
}

/// Which setting gives a blur its half-width.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reach {
    /// `blur_radius`: the DO ratio, L_ind and SSAO, whose box cancels the M×M pattern.
    Pattern,
    /// `shadow_blur_radius`: the shadow factors, whose hard edges it only smooths.
    Shadow,
}

impl Reach {
    /// The half-width in pixels.
    pub fn pixels(self, s: &crate::settings::Settings) -> u32 {
        match self {
            Reach::Pattern => s.blur_radius,
            Reach::Shadow => s.shadow_blur_radius,
        }
    }
}

#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
struct BlurPush {
    step_radius: [i32; 4],
    weights: [f32; 4],
}

/// The half-way images of the separable blurs: one per buffer blurred together,
/// shared by every blur of the frame (they run one after another). RGBA16F whatever the
/// source, so that every blur rounds its half-way result alike.
const SCRATCH: [ImageName; 2] = [ImageName::BLUR_SCRATCH, ImageName::BLUR_SCRATCH2];
const SCRATCH_HALF: [ImageName; 2] = [ImageName::BLUR_SCRATCH_HALF, ImageName::BLUR_SCRATCH_HALF2];

/// Adds both directions of a blur named `name` (passes `name_h`, `name_v`) of one or
/// two `sources` (sharing the weights) into new images named `dests`, each like its
/// source; returns them. `guide`: the moments of the first source's accumulation, at
/// its size (`temporal::Accumulated::moments`), for the guided blur. `reach`: the setting
/// its half-width comes from.
pub fn add(
    graph: &mut FrameGraph,
    name: PassName,
    sources: &[ImageHandle],
    dests: &[ImageName],
    normal: ImageHandle,
    guide: Option<ImageHandle>,
    reach: Reach,
) -> Vec<ImageHandle> {
    assert!(matches!(sources.len(), 1 | 2) && sources.len() == dests.len(), "a blur takes one or two buffers");
    // Half-sized sources (half_resolution) blur over half-sized texels.
    let half = graph.image(sources[0]).info.size == ImageSize::HalfScreen;
    let (scratch_names, scratch_info) = if half {
        (SCRATCH_HALF, ImageInfo::half_screen(vk::Format::R16G16B16A16_SFLOAT))
    } else {
        (SCRATCH, ImageInfo::screen(vk::Format::R16G16B16A16_SFLOAT))
    };
    let scratch: Vec<ImageHandle> = (0..sources.len()).map(|k| graph.scratch(scratch_names[k], scratch_info)).collect();
    let outputs: Vec<ImageHandle> =
        sources.iter().zip(dests).map(|(s, d)| graph.create(*d, graph.image(*s).info)).collect();
    for (suffix, from, to, direction) in
        [("h", sources, &scratch, Direction::Horizontal), ("v", &scratch[..], &outputs, Direction::Vertical)]
    {
        // Inputs in binding order: the first source, normals (with depth in w), the
        // second source, the guide.
        let mut inputs = vec![from[0], normal];
        inputs.extend_from_slice(&from[1..]);
        inputs.extend(guide);
        let to = to.clone();
        let pass_name = format!("{name}_{suffix}");
        let guided = guide.is_some();
        let config = BlurConfig { direction, half_resolution: half, guided, reach };
        graph
            .pass_part(name, suffix)
            .reads(&inputs)
            .writes(&to)
            .build(move |ctx| Ok(Box::new(BlurPass::new(ctx, &pass_name, &inputs, &to, config)?)));
    }
    outputs
}

/// How one blur pass runs.
#[derive(Clone, Copy, Debug)]
pub struct BlurConfig {
    pub direction: Direction,
    /// Over half-sized texels.
    pub half_resolution: bool,
    /// With the guide (the last input).
    pub guided: bool,
    pub reach: Reach,
}

impl BlurPass {
    /// `inputs`: the first source, normals, the second source (if any), the guide (if
    /// `guided`); one output per source.
    pub fn new(
        ctx: &BuildCtx<'_>,
        name: &str,
        inputs: &[ImageHandle],
        outputs: &[ImageHandle],
        config: BlurConfig,
    ) -> Result<BlurPass> {
        let BlurConfig { direction, half_resolution, guided, reach } = config;
        let spirv = match (outputs.len(), guided) {
            (2, false) => crate::shaders::BLUR2_FRAG,
            (2, true) => crate::shaders::BLUR2_GUIDED_FRAG,
            (_, false) => crate::shaders::BLUR_FRAG,
            (_, true) => crate::shaders::BLUR_GUIDED_FRAG,
        };
        let push = std::mem::size_of::<BlurPush>() as u32;
        let constants = [(spec::HALF_RESOLUTION, half_resolution as u32)];
        let fullscreen = FullscreenPipeline::new(ctx, name, spirv, inputs, outputs, push, &constants)?;
        Ok(BlurPass { fullscreen, direction, half_resolution, guided, reach })
    }
}

impl Pass for BlurPass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        // The weights are push constants read when recording: changing them rebuilds
        // nothing.
        let s = ctx.settings;
        // The radius is in pixels: over half-sized texels the same reach is half as many
        // taps, rounded up (R = 4 gives 2, whose box of 4 texels still cancels the 4 x 4
        // pattern laid over the texels; the shadows' 2 gives 1).
        let pixels = self.reach.pixels(s);
        let radius = if self.half_resolution { pixels.div_ceil(2) } else { pixels } as i32;
        let push = BlurPush {
            step_radius: match self.direction {
                Direction::Horizontal => [1, 0, radius, 0],
                Direction::Vertical => [0, 1, radius, 0],
            },
            weights: [
                s.blur_depth_sigma,
                s.blur_normal_power,
                if self.guided { s.blur_variance_sigma } else { 0.0 },
                0.0,
            ],
        };
        self.fullscreen.record(ctx, Some(push_bytes(&push)));
    }
}

#[cfg(test)]
mod tests {
    use crate::shaders::{Blur2FragInputs, Blur2GuidedFragInputs, BlurFragInputs, BlurGuidedFragInputs};

    /// `add` binds the first source, the normals, the second source, the guide.
    #[test]
    fn the_variants_bind_in_the_order_add_lists_them() {
        assert_eq!(BlurFragInputs::NAMES, ["source", "normals"]);
        assert_eq!(Blur2FragInputs::NAMES, ["source", "normals", "source2"]);
        assert_eq!(BlurGuidedFragInputs::NAMES, ["source", "normals", "moments"]);
        assert_eq!(Blur2GuidedFragInputs::NAMES, ["source", "normals", "source2", "moments"]);
    }
}
