//! Mip chains made on the GPU from level 0 by blits: nearest-texel (depths) or linear
//! (radiance).

use ash::vk;

use super::resources::{aspect_of, Image};
use super::Device;

/// What recording an image's mip chain needs of it (kept by a pass between frames).
#[derive(Clone, Copy, Debug)]
pub struct MipChain {
    raw: vk::Image,
    aspect: vk::ImageAspectFlags,
    layers: u32,
    levels: u32,
    filter: vk::Filter,
    /// The part of level 0 the chain is made of (the whole level unless
    /// [`MipChain::of_window`]): level k ≥ 1 holds it, shrunk by 2^k, from its origin.
    window: vk::Rect2D,
}

impl MipChain {
    pub fn of(image: &Image) -> MipChain {
        MipChain {
            raw: image.raw,
            aspect: aspect_of(image.desc.format),
            layers: image.desc.layers,
            levels: image.desc.mips,
            filter: vk::Filter::NEAREST,
            window: vk::Rect2D { offset: vk::Offset2D::default(), extent: image.extent() },
        }
    }

    /// The same chain of the part `window` of level 0 alone (what a pass wrote of it):
    /// level k ≥ 1 holds the window shrunk by 2^k (rounded down, at least 1), from its
    /// origin; the rest of each level is undefined. Its readers map a level-0
    /// texel t to (t − window.offset) · (size_k / window.extent) at level k.
    pub fn of_window(self, window: vk::Rect2D) -> MipChain {
        MipChain { window, ..self }
    }

    /// The same chain made by linear blits: each texel of level k the mean of the 2×2
    /// texels of level k − 1 it covers (a box filter, for values that may be averaged,
    /// such as radiance). The format must support linear blits (RGBA16F must, on every
    /// Vulkan device).
    pub fn linear(self) -> MipChain {
        MipChain { filter: vk::Filter::LINEAR, ..self }
    }

    /// The same chain for layer 0 alone (the other layers' levels are not made).
    pub fn first_layer(self) -> MipChain {
        MipChain { layers: 1, ..self }
    }

    /// Where the window starts in level 0 (the levels made from it start at 0).
    fn window_origin(&self) -> vk::Offset3D {
        vk::Offset3D { x: self.window.offset.x, y: self.window.offset.y, z: 0 }
    }

    /// The extent of the window at `level` (the whole of level 0's window at 0).
    fn level_extent(&self, level: u32) -> vk::Extent2D {
        let e = self.window.extent;
        vk::Extent2D { width: (e.width >> level).max(1), height: (e.height >> level).max(1) }
    }
}

fn level_range(image: &MipChain, base: u32, count: u32) -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange {
        aspect_mask: image.aspect,
        base_mip_level: base,
        level_count: count,
        base_array_layer: 0,
        layer_count: image.layers,
    }
}

#[allow(clippy::too_many_arguments)]
fn barrier(
    image: &MipChain,
    range: vk::ImageSubresourceRange,
    (src_stage, src_access, old): (vk::PipelineStageFlags2, vk::AccessFlags2, vk::ImageLayout),
    (dst_stage, dst_access, new): (vk::PipelineStageFlags2, vk::AccessFlags2, vk::ImageLayout),
) -> vk::ImageMemoryBarrier2<'static> {
    vk::ImageMemoryBarrier2::default()
        .src_stage_mask(src_stage)
        .src_access_mask(src_access)
        .dst_stage_mask(dst_stage)
        .dst_access_mask(dst_access)
        .old_layout(old)
        .new_layout(new)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .image(image.raw)
        .subresource_range(range)
}

/// Makes levels 1.. of `image` from level 0, each from the one above by a blit. With
/// nearest filtering (the default) every texel of level k is one texel of level k − 1,
/// never a blend (an average of a near and a far depth would be a surface that is not
/// there); with [`MipChain::linear`], the mean of the texels it covers.
///
/// Before: level 0 written as a colour attachment, every level in
/// `COLOR_ATTACHMENT_OPTIMAL`. After: the same, every level written, as if by a colour
/// attachment write, so that whoever tracks the image as one colour-attachment-written
/// whole (the frame graph's executor) stays right. Records nothing for one level.
pub fn blit_chain(device: &Device, cmd: vk::CommandBuffer, image: &MipChain) {
    let levels = image.levels;
    if levels < 2 {
        return;
    }
    let color = vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT;
    let color_write = vk::AccessFlags2::COLOR_ATTACHMENT_WRITE;
    let attachment = vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL;
    let blit = vk::PipelineStageFlags2::BLIT;
    let (src, dst) = (vk::ImageLayout::TRANSFER_SRC_OPTIMAL, vk::ImageLayout::TRANSFER_DST_OPTIMAL);
    let (read, write) = (vk::AccessFlags2::TRANSFER_READ, vk::AccessFlags2::TRANSFER_WRITE);
    let first = [
        barrier(image, level_range(image, 0, 1), (color, color_write, attachment), (blit, read, src)),
        // Levels 1.. hold nothing yet: their old contents are dropped.
        barrier(
            image,
            level_range(image, 1, levels - 1),
            (color, vk::AccessFlags2::NONE, vk::ImageLayout::UNDEFINED),
            (blit, write, dst),
        ),
    ];
    device.cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().image_memory_barriers(&first));
    let aspect = image.aspect;
    for level in 1..levels {
        let (a, b) = (image.level_extent(level - 1), image.level_extent(level));
        let layers = |mip_level| vk::ImageSubresourceLayers {
            aspect_mask: aspect,
            mip_level,
            base_array_layer: 0,
            layer_count: image.layers,
        };
        let corner = |e: vk::Extent2D| vk::Offset3D { x: e.width as i32, y: e.height as i32, z: 1 };
        // Level 0's window starts at its offset; the levels made from it at their origin.
        let o = if level == 1 { image.window_origin() } else { vk::Offset3D::default() };
        let region = vk::ImageBlit {
            src_subresource: layers(level - 1),
            src_offsets: [o, vk::Offset3D { x: o.x + a.width as i32, y: o.y + a.height as i32, z: 1 }],
            dst_subresource: layers(level),
            dst_offsets: [vk::Offset3D::default(), corner(b)],
        };
        unsafe { device.raw.cmd_blit_image(cmd, image.raw, src, image.raw, dst, &[region], image.filter) };
        let next = [barrier(image, level_range(image, level, 1), (blit, write, dst), (blit, read, src))];
        device.cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().image_memory_barriers(&next));
    }
    let last = [barrier(
        image,
        level_range(image, 0, levels),
        (blit, write, src),
        (color, color_write | vk::AccessFlags2::COLOR_ATTACHMENT_READ, attachment),
    )];
    device.cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().image_memory_barriers(&last));
}
