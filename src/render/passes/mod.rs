//! One file per pass. A pass owns its pipeline, layout and descriptor set; `new` builds
//! them and `record` records its commands. Each file's `add` function puts the pass in
//! the frame graph: it takes the handles the pass reads, creates the images it writes
//! (their formats are the pass's business), declares every use, and returns the new
//! handles. The executor derives every barrier from those uses: passes never write
//! barriers.

// Every file of this folder is a module (build.rs lists them): a new pass is its file.
include!(concat!(env!("OUT_DIR"), "/pass_modules.rs"));

pub use super::pass::{BuildBase, BuildCtx, ExternalImage, Pass, RecordCtx, ViewsDrawn};
pub use mesh::{DepthShaders, MeshDesc, MeshPipeline};

use std::sync::Arc;

use ash::vk;

use super::pipelines::{FullscreenKey, FullscreenShared};
use super::resources::{ImageHandle, ImageSize};
use crate::error::Result;
use crate::vk::{
    pipeline, AttachmentDesc, Binding, Blend, DescriptorPool, DescriptorSetLayout, Framebuffer, GraphicsDesc, Load,
    Pipeline, PipelineLayout, RenderPass, Write,
};

/// The machinery of a full-screen fragment pass: render pass and framebuffer over its
/// outputs, a pipeline drawing one triangle, and set 1 holding its inputs in order
/// (binding k = k-th input). Shared by every screen-space pass; it is not a pass itself.
pub struct FullscreenPipeline {
    /// Render passes (one, or a clearing and a keeping one), layouts and pipelines (one,
    /// or one per output channel), kept across rebuilds.
    shared: Arc<FullscreenShared>,
    framebuffer: Framebuffer,
    _pool: DescriptorPool,
    set: vk::DescriptorSet,
    extent: vk::Extent2D,
    /// What the pass draws: the visible part of a screen-sized image (the guard band
    /// is the G-buffer's), or all of it.
    area: vk::Rect2D,
}

/// Which pipelines a full-screen pass has.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Variants {
    /// One pipeline overwriting its outputs.
    One,
    /// One pipeline per channel of the output; the first clears it.
    PerChannel { channels: u32, constant_id: u32 },
    /// One pipeline adding to its outputs' kept contents.
    Additive,
}

impl FullscreenPipeline {
    /// Builds the pipeline of `fragment_spirv` reading `inputs` and writing `outputs`.
    pub fn new(
        ctx: &BuildCtx<'_>,
        name: &str,
        fragment_spirv: &[u8],
        inputs: &[ImageHandle],
        outputs: &[ImageHandle],
        push_bytes: u32,
        constants: &[(u32, u32)],
    ) -> Result<FullscreenPipeline> {
        Self::build(ctx, name, fragment_spirv, inputs, outputs, push_bytes, constants, Variants::One)
    }

    /// Like [`FullscreenPipeline::new`], but the outputs keep their contents (loaded,
    /// not cleared) and the fragment's colour is added to them: read-modify-write of
    /// persistent images.
    pub fn accumulating(
        ctx: &BuildCtx<'_>,
        name: &str,
        fragment_spirv: &[u8],
        inputs: &[ImageHandle],
        outputs: &[ImageHandle],
        constants: &[(u32, u32)],
    ) -> Result<FullscreenPipeline> {
        Self::build(ctx, name, fragment_spirv, inputs, outputs, 0, constants, Variants::Additive)
    }

    /// One pipeline per channel of `output`: variant k gets specialisation constant
    /// (`constant_id`, k) and writes channel k only. The first clears the image, the
    /// others keep what the earlier ones wrote. Each variant is a small shader for one
    /// channel, where a loop over the channels would be one large shader.
    #[allow(clippy::too_many_arguments)]
    pub fn per_channel(
        ctx: &BuildCtx<'_>,
        name: &str,
        fragment_spirv: &[u8],
        inputs: &[ImageHandle],
        output: ImageHandle,
        channels: u32,
        constant_id: u32,
        constants: &[(u32, u32)],
    ) -> Result<FullscreenPipeline> {
        Self::build(
            ctx,
            name,
            fragment_spirv,
            inputs,
            &[output],
            0,
            constants,
            Variants::PerChannel { channels: channels.clamp(1, 4), constant_id },
        )
    }

    #[allow(clippy::too_many_arguments)]
    fn build(
        ctx: &BuildCtx<'_>,
        name: &str,
        fragment_spirv: &[u8],
        inputs: &[ImageHandle],
        outputs: &[ImageHandle],
        push_bytes: u32,
        constants: &[(u32, u32)],
        variants: Variants,
    ) -> Result<FullscreenPipeline> {
        let device = ctx.device;
        let mut all_constants = ctx.common_constants();
        all_constants.extend_from_slice(constants);
        let key = FullscreenKey {
            name: name.to_string(),
            fragment: fragment_spirv.as_ptr() as usize,
            inputs: inputs.len(),
            outputs: outputs.iter().map(|t| ctx.format(*t)).collect(),
            push_bytes,
            constants: all_constants.clone(),
            variants,
        };
        let bindings: Vec<Binding> = (0..inputs.len() as u32).map(Binding::fragment_image).collect();
        let shared = ctx.store.fullscreen(key, || {
            let pass_with = |load: Load, label: &str| {
                let colors: Vec<AttachmentDesc> = outputs
                    .iter()
                    .map(|t| AttachmentDesc {
                        format: ctx.format(*t),
                        load,
                        layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
                    })
                    .collect();
                RenderPass::new(device, &colors, None, &format!("{name} render pass{label}"))
            };
            let render_passes = match variants {
                Variants::One => vec![pass_with(Load::Overwrite, "")?],
                Variants::PerChannel { .. } => {
                    vec![pass_with(Load::Clear, " (clear)")?, pass_with(Load::Keep, " (keep)")?]
                }
                Variants::Additive => vec![pass_with(Load::Keep, " (keep)")?],
            };
            let set_layout = DescriptorSetLayout::new(device, &bindings, &format!("{name} inputs"))?;
            let layout =
                PipelineLayout::new(device, &[ctx.frame_layout, &set_layout], push_bytes, &format!("{name} layout"))?;
            // (specialisation constants, channels written, debug name) of each pipeline.
            type Variant = (Vec<(u32, u32)>, vk::ColorComponentFlags, String);
            let blend = if variants == Variants::Additive { Blend::Additive } else { Blend::None };
            let pipeline_variants: Vec<Variant> = match variants {
                Variants::One | Variants::Additive => {
                    vec![(all_constants.clone(), vk::ColorComponentFlags::RGBA, name.to_string())]
                }
                Variants::PerChannel { channels, constant_id: id } => (0..channels)
                    .map(|k| {
                        let mut c = all_constants.clone();
                        c.push((id, k));
                        (c, vk::ColorComponentFlags::from_raw(1 << k), format!("{name} channel {k}"))
                    })
                    .collect(),
            };
            let mut pipelines = Vec::new();
            for (variant_constants, mask, label) in pipeline_variants {
                pipelines.push(Pipeline::graphics(
                    device,
                    &GraphicsDesc {
                        name: &label,
                        vertex_spirv: crate::shaders::FULLSCREEN_VERT,
                        fragment_spirv: Some(fragment_spirv),
                        layout: &layout,
                        render_pass: &render_passes[0],
                        color_count: outputs.len() as u32,
                        vertices: None,
                        cull: vk::CullModeFlags::NONE,
                        depth_test: false,
                        depth_write: false,
                        depth_compare: vk::CompareOp::ALWAYS,
                        depth_bias: None,
                        specialization: &variant_constants,
                        color_write_mask: mask,
                        blend,
                    },
                )?);
            }
            Ok(FullscreenShared { render_passes, set_layout, layout, pipelines })
        })?;
        let views: Vec<vk::ImageView> = outputs.iter().map(|t| ctx.image(*t).attachment_view()).collect();
        let extent = ctx.image(outputs[0]).extent();
        // Screen-sized outputs are drawn in their visible part (half-sized ones in its
        // half); a visible-sized output
        // (the display) and images of their own size are drawn whole.
        let area = match ctx.images.info(outputs[0]).size {
            ImageSize::Screen => ctx.images.visible_rect(),
            ImageSize::HalfScreen => ctx.images.half_visible_rect(),
            _ => vk::Rect2D { offset: vk::Offset2D::default(), extent },
        };
        // Render passes that differ only in load operations (with the same dependency)
        // are compatible: one framebuffer and one set of pipelines serve both.
        let framebuffer =
            Framebuffer::new(device, &shared.render_passes[0], &views, extent, &format!("{name} framebuffer"))?;
        let pool = DescriptorPool::new(device, 1, &bindings, &format!("{name} pool"))?;
        let set = pool.allocate(&shared.set_layout, &format!("{name} inputs"))?;
        let writes: Vec<Write> = inputs
            .iter()
            .enumerate()
            .map(|(i, t)| Write::Image { binding: i as u32, view: ctx.image(*t).view, sampler: ctx.nearest.raw })
            .collect();
        pipeline::write_set(device, set, &writes);
        Ok(FullscreenPipeline { shared, framebuffer, _pool: pool, set, extent, area })
    }

    /// Draws the guard band too (the passes that make G-buffer data).
    pub fn whole_frame(mut self) -> FullscreenPipeline {
        self.area = vk::Rect2D { offset: vk::Offset2D::default(), extent: self.extent };
        self
    }

    /// Records the full-screen triangle with optional push constants.
    pub fn record(&self, ctx: &RecordCtx<'_>, push: Option<&[u8]>) {
        self.record_variant(ctx, 0, 0, push);
    }

    /// Records every per-channel variant, the first clearing the output.
    pub fn record_channels(&self, ctx: &RecordCtx<'_>) {
        for k in 0..self.shared.pipelines.len() {
            self.record_variant(ctx, k, k.min(1), None);
        }
    }

    fn record_variant(&self, ctx: &RecordCtx<'_>, pipeline: usize, render_pass: usize, push: Option<&[u8]>) {
        let rec = ctx.rec;
        let clears = [vk::ClearValue { color: vk::ClearColorValue { float32: [0.0; 4] } }];
        rec.begin_render_pass(&self.shared.render_passes[render_pass], &self.framebuffer, self.area, &clears);
        rec.bind_graphics_pipeline(&self.shared.pipelines[pipeline]);
        rec.set_viewport_scissor(self.extent, self.area);
        rec.bind_graphics_sets(&self.shared.layout, 0, &[ctx.frame_set, self.set]);
        if let Some(bytes) = push {
            rec.push_constants(&self.shared.layout, bytes);
        }
        rec.draw(3);
        rec.end_render_pass();
    }
}

/// Views push constants as bytes: only `Pod` types (no padding, any bit pattern valid).
pub fn push_bytes<T: bytemuck::Pod>(value: &T) -> &[u8] {
    bytemuck::bytes_of(value)
}
