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
/// - Reads: `source`, `view_depth`, `normal`.
/// - Writes: `dest`.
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
    pub fn io(source: Target, dest: Target) -> PassIo {
        PassIo { reads: vec![source, Target::ViewDepth, Target::Normal], writes: vec![dest] }
    }

    pub fn new(ctx: &BuildCtx<'_>, name: &str, source: Target, dest: Target, direction: Direction) -> Result<BlurPass> {
        let push = BlurPush {
            step_radius: match direction {
                Direction::Horizontal => [1, 0, ctx.settings.blur_radius as i32, 0],
                Direction::Vertical => [0, 1, ctx.settings.blur_radius as i32, 0],
            },
            weights: [ctx.settings.blur_depth_sigma, ctx.settings.blur_normal_power, 0.0, 0.0],
        };
        let fullscreen = FullscreenPipeline::new(
            ctx,
            name,
            crate::shaders::BLUR_FRAG,
            &[source, Target::ViewDepth, Target::Normal],
            &[dest],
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
