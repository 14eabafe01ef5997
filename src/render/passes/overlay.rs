//! Overlay pass: what the viewer draws over the presented frame (its panel, the labels
//! of a split screen), after the copy of the picture.

use crate::render::names::PassName;
use super::{Pass, RecordCtx};
use crate::render::graph::{FrameGraph, ImageHandle, Use};

/// The pass's name in the frame graph.
pub const NAME: PassName = PassName("overlay");

/// Hands the swapchain image, as a colour attachment kept from the present pass, to the
/// frame's overlay drawer; records nothing in a frame without one.
///
/// - Reads and writes: `swapchain` (external), as a colour attachment.
pub struct OverlayPass;

/// Adds the overlay pass over `swapchain` (after the present pass's copy).
pub fn add(graph: &mut FrameGraph, swapchain: ImageHandle) {
    graph.pass(NAME).uses(swapchain, Use::ColorReadWrite).build(|_| Ok(Box::new(OverlayPass)));
}

impl Pass for OverlayPass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        if let (Some(target), Some(overlay)) = (ctx.external, ctx.overlay) {
            overlay.record(&ctx.rec, &target);
        }
    }
}
