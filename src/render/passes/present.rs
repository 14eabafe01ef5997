//! Present pass: the viewer's copy of the picture to the swapchain image.

use ash::vk;

use super::{Pass, RecordCtx};
use crate::render::graph::{FrameGraph, ImageHandle, Use};
use crate::render::names::{ImageName, PassName};

/// The pass's name in the frame graph.
pub const NAME: PassName = PassName("present");

/// Blits the sRGB picture onto the swapchain image of the frame, which the executor
/// then hands to the presentation engine. A blit, not a copy: it converts the RGBA
/// picture to the swapchain's channel order, and scales if the window's size is not
/// yet the frame's. Only the frame's columns (`ExternalImage::columns`) are written:
/// the viewer's split screen fills the other side from a second renderer.
///
/// - Reads: `display` (as a transfer source).
/// - Writes: `swapchain` (external: the image acquired for this frame), its columns.
pub struct PresentPass {
    display: vk::Image,
    extent: vk::Extent2D,
}

/// The name of the swapchain image in the graph.
pub const SWAPCHAIN: ImageName = ImageName("swapchain");

/// Adds the present pass after `display`; returns the swapchain's handle.
pub fn add(graph: &mut FrameGraph, display: ImageHandle) -> ImageHandle {
    let info = graph.image(display).info;
    let swapchain = graph.external(SWAPCHAIN, info);
    graph.pass(NAME).uses(display, Use::TransferSrc).uses(swapchain, Use::TransferDstPart).build(move |ctx| {
        let image = ctx.image(display);
        Ok(Box::new(PresentPass { display: image.raw, extent: image.extent() }))
    });
    graph.export(swapchain, Use::Present);
    swapchain
}

impl Pass for PresentPass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        let Some(target) = ctx.external else { return };
        let layers = vk::ImageSubresourceLayers {
            aspect_mask: vk::ImageAspectFlags::COLOR,
            mip_level: 0,
            base_array_layer: 0,
            layer_count: 1,
        };
        let (start, end) = (target.columns.0.min(target.extent.width), target.columns.1.min(target.extent.width));
        if start >= end {
            return;
        }
        // The same fraction of the picture's width (the two differ only while a resize
        // is under way).
        let source_x = |x: u32| (x as u64 * self.extent.width as u64 / target.extent.width.max(1) as u64) as i32;
        let at = |x: i32, y: u32| vk::Offset3D { x, y: y as i32, z: 1 };
        let region = vk::ImageBlit {
            src_subresource: layers,
            src_offsets: [
                vk::Offset3D { x: source_x(start), ..Default::default() },
                at(source_x(end), self.extent.height),
            ],
            dst_subresource: layers,
            dst_offsets: [vk::Offset3D { x: start as i32, ..Default::default() }, at(end as i32, target.extent.height)],
        };
        ctx.rec.blit_image(self.display, target.raw, &[region], vk::Filter::NEAREST);
    }
}
