//! Display pass: the frame or a test-rendering output, as an sRGB image.

use ash::vk;

use super::{push_bytes, BuildCtx, FullscreenPipeline, Pass, RecordCtx};
use crate::error::Result;
use crate::shaders::DisplayFragInputs;
use crate::render::graph::{FrameGraph, ImageHandle, ImageInfo};
use crate::render::names::{ImageName, PassName};
use crate::render::outputs::View;

/// The pass's name in the frame graph.
pub const NAME: PassName = PassName("display");

/// Maps the shown buffer to `display` (sRGB): radiance times exposure, colours as they
/// are, one channel as grey, vectors as 0.5 + 0.5·v, depth on a log scale between the
/// scene's nearest and farthest points this frame (from the camera of the frame, so the
/// scale follows the viewer's orbit). The report's test rendering (§2.3) is this pass
/// pointed at another buffer.
///
/// - Reads: the shown buffer.
/// - Writes: `display`.
pub struct DisplayPass {
    fullscreen: FullscreenPipeline,
    /// Mode and channel of the view.
    mode: [i32; 4],
    gain: f32,
}

#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
struct DisplayPush {
    mode: [i32; 4],
    params: [f32; 4],
}

/// Adds the display pass showing `shown` as `view`, radiance times the exposure and
/// `gain`; returns the sRGB picture.
pub fn add(graph: &mut FrameGraph, shown: ImageHandle, view: View, gain: f32) -> ImageHandle {
    let display = graph.create(ImageName::DISPLAY, ImageInfo::visible(vk::Format::R8G8B8A8_SRGB));
    graph
        .pass(NAME)
        .read(shown)
        .write(display)
        .build(move |ctx| Ok(Box::new(DisplayPass::new(ctx, shown, display, view, gain)?)));
    display
}

impl DisplayPass {
    /// `gain` multiplies radiance on top of the exposure (dim debug buffers).
    pub fn new(
        ctx: &BuildCtx<'_>,
        shown: ImageHandle,
        display: ImageHandle,
        view: View,
        gain: f32,
    ) -> Result<DisplayPass> {
        let (mode, channel) = match view {
            View::Radiance => (0, 0),
            View::Color => (1, 0),
            View::Channel(c) => (2, c as i32),
            View::SignedVector => (3, 0),
            View::Depth => (4, 0),
            View::Mask(c) => (5, c as i32),
        };
        let fullscreen = FullscreenPipeline::new(
            ctx,
            "display",
            crate::shaders::DISPLAY_FRAG,
            &DisplayFragInputs { shown }.in_order(),
            &[display],
            std::mem::size_of::<DisplayPush>() as u32,
            &[],
        )?;
        Ok(DisplayPass { fullscreen, mode: [mode, channel, 0, 0], gain })
    }
}

impl Pass for DisplayPass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        // Exposure and depth range are read when recording: changing the exposure or
        // moving the camera rebuilds nothing.
        let push = DisplayPush {
            mode: self.mode,
            params: [ctx.settings.exposure * self.gain, ctx.depth_range.0, ctx.depth_range.1, 0.0],
        };
        self.fullscreen.record(ctx, Some(push_bytes(&push)));
    }
}
