//! Display pass: the frame or a test-rendering output, as an sRGB image.

use super::{push_bytes, BuildCtx, FullscreenPipeline, Pass, PassIo, RecordCtx};
use crate::error::Result;
use crate::render::outputs::View;
use crate::render::targets::Target;

/// Maps the shown buffer to `display` (sRGB): radiance times exposure, colours as they
/// are, one channel as grey, vectors as 0.5 + 0.5·v, depth on a log scale between the
/// scene's nearest and farthest points. The report's test rendering (§2.3) is this pass
/// pointed at another buffer.
///
/// - Reads: the shown buffer.
/// - Writes: `display`.
pub struct DisplayPass {
    fullscreen: FullscreenPipeline,
    push: DisplayPush,
}

#[derive(Clone, Copy)]
#[repr(C)]
struct DisplayPush {
    mode: [i32; 4],
    params: [f32; 4],
}

impl DisplayPass {
    pub fn io(shown: Target) -> PassIo {
        PassIo { reads: vec![shown], writes: vec![Target::Display] }
    }

    /// `depth_range` is the scene's (nearest, farthest) distance from the eye.
    /// `gain` multiplies radiance on top of the exposure (dim debug buffers).
    pub fn new(
        ctx: &BuildCtx<'_>,
        shown: Target,
        view: View,
        gain: f32,
        depth_range: (f32, f32),
    ) -> Result<DisplayPass> {
        let (mode, channel) = match view {
            View::Radiance => (0, 0),
            View::Color => (1, 0),
            View::Channel(c) => (2, c as i32),
            View::SignedVector => (3, 0),
            View::Depth => (4, 0),
            View::Mask(c) => (5, c as i32),
        };
        let push = DisplayPush {
            mode: [mode, channel, 0, 0],
            params: [ctx.settings.exposure * gain, depth_range.0, depth_range.1, 0.0],
        };
        let fullscreen = FullscreenPipeline::new(
            ctx,
            "display",
            crate::shaders::DISPLAY_FRAG,
            &[shown],
            &[Target::Display],
            std::mem::size_of::<DisplayPush>() as u32,
            &[],
        )?;
        Ok(DisplayPass { fullscreen, push })
    }
}

impl Pass for DisplayPass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        self.fullscreen.record(ctx, Some(push_bytes(&self.push)));
    }
}
