//! Geometry-aware blur (report §2.1 steps 5, 8, 11), one direction per instance.

use super::{push_bytes, BuildCtx, FullscreenPipeline, Pass, PassIo, RecordCtx};
use crate::error::Result;
use crate::render::targets::Target;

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
/// pass, built with another input and output. See `glsl/blur.frag`.
///
/// - Reads: one or two sources, `normal` (its w holds the depth).
/// - Writes: one destination per source.
pub struct BlurPass {
    fullscreen: FullscreenPipeline,
    push: BlurPush,
}

#[derive(Clone, Copy)]
#[repr(C)]
struct BlurPush {
    step_radius: [i32; 4],
    weights: [f32; 4],
}

impl BlurPass {
    /// Inputs in binding order: the first source, normals (with depth in w), the second
    /// source.
    fn inputs(sources: &[Target]) -> Vec<Target> {
        let mut v = vec![sources[0], Target::Normal];
        v.extend_from_slice(&sources[1..]);
        v
    }

    /// One or two buffers (`sources[k]` into `dests[k]`), sharing the weights.
    pub fn io(sources: &[Target], dests: &[Target]) -> PassIo {
        PassIo { reads: Self::inputs(sources), writes: dests.to_vec() }
    }

    pub fn new(
        ctx: &BuildCtx<'_>,
        name: &str,
        sources: &[Target],
        dests: &[Target],
        direction: Direction,
    ) -> Result<BlurPass> {
        assert!(matches!(sources.len(), 1 | 2) && sources.len() == dests.len(), "a blur takes one or two buffers");
        let push = BlurPush {
            step_radius: match direction {
                Direction::Horizontal => [1, 0, ctx.settings.blur_radius as i32, 0],
                Direction::Vertical => [0, 1, ctx.settings.blur_radius as i32, 0],
            },
            weights: [ctx.settings.blur_depth_sigma, ctx.settings.blur_normal_power, 0.0, 0.0],
        };
        let spirv = if sources.len() == 2 { crate::shaders::BLUR2_FRAG } else { crate::shaders::BLUR_FRAG };
        let fullscreen = FullscreenPipeline::new(
            ctx,
            name,
            spirv,
            &Self::inputs(sources),
            dests,
            std::mem::size_of::<BlurPush>() as u32,
            &[],
        )?;
        Ok(BlurPass { fullscreen, push })
    }
}

impl Pass for BlurPass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        self.fullscreen.record(ctx, Some(push_bytes(&self.push)));
    }
}
