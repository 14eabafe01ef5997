//! Mip chains made on the GPU from level 0: by blits, nearest-texel or linear (radiance),
//! or by a fragment shader that chooses what each texel of a level keeps of the level
//! above it ([`ShaderChain`]).

use std::sync::Arc;

use ash::vk;

use super::pipeline::{self, AttachmentDesc, Binding, Blend, GraphicsDesc, Load, Write};
use super::resources::{aspect_of, Image, ImageView};
use super::{DescriptorPool, DescriptorSetLayout, Device, Framebuffer, Pipeline, PipelineLayout, RenderPass};
use crate::error::Result;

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
    image: vk::Image,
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
        .image(image)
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
        barrier(image.raw, level_range(image, 0, 1), (color, color_write, attachment), (blit, read, src)),
        // Levels 1.. hold nothing yet: their old contents are dropped.
        barrier(
            image.raw,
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
        // SAFETY: a recording command buffer; the levels are in the layouts the barriers around the blit set.
        unsafe { device.raw.cmd_blit_image(cmd, image.raw, src, image.raw, dst, &[region], image.filter) };
        let next = [barrier(image.raw, level_range(image, level, 1), (blit, write, dst), (blit, read, src))];
        device.cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().image_memory_barriers(&next));
    }
    let last = [barrier(
        image.raw,
        level_range(image, 0, levels),
        (blit, write, src),
        (color, color_write | vk::AccessFlags2::COLOR_ATTACHMENT_READ, attachment),
    )];
    device.cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().image_memory_barriers(&last));
}

/// One level a [`ShaderChain`] makes: its views, framebuffer and the set that samples
/// the level above it.
struct ChainLevel {
    framebuffer: Framebuffer,
    set: vk::DescriptorSet,
    extent: vk::Extent2D,
    _source: ImageView,
    _target: ImageView,
}

/// Levels 1.. of one layer of an image, each drawn by a fragment shader from the one
/// above it: set 0 is the caller's (bound as given to [`ShaderChain::record`]), and the
/// shader samples level k − 1 through set 1, binding 0 (a `sampler2D` with
/// nearest filtering, read with `texelFetch`) and writes level k through its one colour
/// output, one fragment per texel. What a texel keeps of its 2×2 block is the shader's
/// choice (a blit can only pick the same texel of every block, or average them).
///
/// The image must allow sampling and colour attachment, with every level in
/// `COLOR_ATTACHMENT_OPTIMAL` and level 0 written as a colour attachment before
/// [`ShaderChain::record`]; after it, every level is again in that layout, written as if
/// by a colour attachment, as [`blit_chain`] leaves it.
pub struct ShaderChain {
    levels: Vec<ChainLevel>,
    pipeline: Pipeline,
    layout: PipelineLayout,
    render_pass: RenderPass,
    _set_layout: DescriptorSetLayout,
    _pool: DescriptorPool,
    raw: vk::Image,
    aspect: vk::ImageAspectFlags,
    layer: u32,
}

impl ShaderChain {
    /// The chain of `layer` of `image` (all its levels), drawn by `fragment_spirv` over
    /// the full-screen triangle of `vertex_spirv`, sampling through `nearest`, with set 0
    /// of `set0_layout`.
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        device: &Arc<Device>,
        set0_layout: &DescriptorSetLayout,
        image: &Image,
        layer: u32,
        vertex_spirv: &[u8],
        fragment_spirv: &[u8],
        nearest: vk::Sampler,
        name: &str,
    ) -> Result<ShaderChain> {
        let format = image.desc.format;
        let colors =
            [AttachmentDesc { format, load: Load::Overwrite, layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL }];
        let render_pass = RenderPass::new(device, &colors, None, &format!("{name} render pass"))?;
        let bindings = [Binding::fragment_image(0)];
        let set_layout = DescriptorSetLayout::new(device, &bindings, &format!("{name} source"))?;
        let layout = PipelineLayout::new(device, &[set0_layout, &set_layout], 0, &format!("{name} layout"))?;
        let pipeline = Pipeline::graphics(
            device,
            &GraphicsDesc {
                name,
                vertex_spirv,
                fragment_spirv: Some(fragment_spirv),
                layout: &layout,
                render_pass: &render_pass,
                color_count: 1,
                vertices: None,
                cull: vk::CullModeFlags::NONE,
                depth_test: false,
                depth_write: false,
                depth_compare: vk::CompareOp::ALWAYS,
                depth_bias: None,
                specialization: &[],
                color_write_mask: vk::ColorComponentFlags::RGBA,
                blend: Blend::None,
            },
        )?;
        let count = image.desc.mips.saturating_sub(1);
        // Room for one set at least: a pool of no descriptors is invalid (an image of one
        // level, a window a pixel high, has no level to make).
        let pool = DescriptorPool::new(device, count.max(1), &bindings, &format!("{name} pool"))?;
        let base = image.extent();
        let mut levels = Vec::new();
        for level in 1..image.desc.mips {
            let source = image.level_view(layer, level - 1)?;
            let target = image.level_view(layer, level)?;
            let extent = vk::Extent2D { width: (base.width >> level).max(1), height: (base.height >> level).max(1) };
            let framebuffer =
                Framebuffer::new(device, &render_pass, &[target.raw], extent, &format!("{name} level {level}"))?;
            let set = pool.allocate(&set_layout, &format!("{name} level {} source", level - 1))?;
            pipeline::write_set(device, set, &[Write::Image { binding: 0, view: source.raw, sampler: nearest }]);
            levels.push(ChainLevel { framebuffer, set, extent, _source: source, _target: target });
        }
        Ok(ShaderChain {
            levels,
            pipeline,
            layout,
            render_pass,
            _set_layout: set_layout,
            _pool: pool,
            raw: image.raw,
            aspect: aspect_of(format),
            layer,
        })
    }

    fn range(&self, base: u32, count: u32) -> vk::ImageSubresourceRange {
        vk::ImageSubresourceRange {
            aspect_mask: self.aspect,
            base_mip_level: base,
            level_count: count,
            base_array_layer: self.layer,
            layer_count: 1,
        }
    }

    /// Records the levels in order, each after a barrier that makes the level above it
    /// readable, with `set0` bound as set 0. Records nothing for an image of one level.
    pub fn record(&self, device: &Device, cmd: vk::CommandBuffer, set0: vk::DescriptorSet) {
        if self.levels.is_empty() {
            return;
        }
        let color = vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT;
        let color_write = vk::AccessFlags2::COLOR_ATTACHMENT_WRITE;
        let attachment = vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL;
        let fragment = vk::PipelineStageFlags2::FRAGMENT_SHADER;
        let sampled = vk::AccessFlags2::SHADER_SAMPLED_READ;
        let read_only = vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL;
        let d = &device.raw;
        for (i, level) in self.levels.iter().enumerate() {
            let above = [barrier(
                self.raw,
                self.range(i as u32, 1),
                (color, color_write, attachment),
                (fragment, sampled, read_only),
            )];
            device.cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().image_memory_barriers(&above));
            let area = vk::Rect2D { offset: vk::Offset2D::default(), extent: level.extent };
            let begin = vk::RenderPassBeginInfo::default()
                .render_pass(self.render_pass.raw)
                .framebuffer(level.framebuffer.raw)
                .render_area(area);
            // SAFETY: the pass, framebuffer, pipeline and set were made on this device for
            // this image and live as long as the chain; the barrier above ordered level
            // k − 1's writes before this draw's reads.
            unsafe {
                d.cmd_begin_render_pass(cmd, &begin, vk::SubpassContents::INLINE);
                d.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::GRAPHICS, self.pipeline.raw);
                pipeline::set_viewport(device, cmd, level.extent);
                d.cmd_bind_descriptor_sets(
                    cmd,
                    vk::PipelineBindPoint::GRAPHICS,
                    self.layout.raw,
                    0,
                    &[set0, level.set],
                    &[],
                );
                d.cmd_draw(cmd, 3, 1, 0, 0);
                d.cmd_end_render_pass(cmd);
            }
        }
        // Every level but the last was read: back to the attachment layout, as if written
        // by a colour attachment (the layout change is a write that the reads precede).
        let sampled_levels = self.levels.len() as u32;
        let back = [barrier(
            self.raw,
            self.range(0, sampled_levels),
            (fragment, sampled, read_only),
            (color, color_write | vk::AccessFlags2::COLOR_ATTACHMENT_READ, attachment),
        )];
        device.cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().image_memory_barriers(&back));
    }
}
