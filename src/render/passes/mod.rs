//! One file per pass. A pass owns its pipeline, layout and descriptor set; `new` builds
//! them and `record` records its commands. Each file's `add` function puts the pass in
//! the frame graph: it takes the handles the pass reads, creates the images it writes
//! (their formats are the pass's business), declares every use, and returns the new
//! handles. The executor derives every barrier from those uses: passes never write
//! barriers.

pub mod accumulate;
pub mod backface;
pub mod blur;
pub mod bounce;
pub mod depth_pyramid;
pub mod display;
pub mod gbuffer;
pub mod gtao;
pub mod lighting;
mod mesh;
pub mod overlay;
pub mod present;
pub mod sample_pattern;
pub mod shadow;
pub mod shadow_map;
pub mod sky_cameras;
pub mod ssao;
pub mod ssdo;
pub mod temporal;
pub mod upsample;
pub mod wide_view;

pub use mesh::{DepthShaders, MeshDesc, MeshPipeline};

use std::sync::Arc;

use ash::vk;

use super::frame::FrameImages;
use super::geometry::GpuScene;
use super::graph::{ImageHandle, ImageSize};
use super::names::ImageName;
use super::pipelines::{FullscreenKey, FullscreenShared, PipelineStore};
use crate::error::Result;
use crate::render::interface::spec;
use crate::scene::{Camera, Scene};
use crate::settings::Settings;
use crate::vk::{
    pipeline, AttachmentDesc, Binding, Blend, DescriptorPool, DescriptorSetLayout, Device, Framebuffer, GraphicsDesc,
    Image, Load, Pipeline, PipelineLayout, Recorder, RenderPass, Sampler, Write,
};

/// Everything a pass needs to build itself.
pub struct BuildCtx<'a> {
    pub device: &'a Arc<Device>,
    /// The frame's images, by handle.
    pub images: &'a FrameImages,
    /// Layout of set 0: frame uniforms, sky map.
    pub frame_layout: &'a DescriptorSetLayout,
    /// Nearest-filtering sampler for the screen-space inputs (fetched with texelFetch).
    pub nearest: &'a Sampler,
    pub settings: &'a Settings,
    pub scene: &'a Scene,
    pub geometry: &'a GpuScene,
    /// Pipelines kept across rebuilds.
    pub store: &'a PipelineStore,
    /// Frames the renderer may have in flight (`RecordCtx::slot` is below it): a pass
    /// that writes host memory every frame keeps one buffer per frame.
    pub frames_in_flight: usize,
}

impl BuildCtx<'_> {
    /// The image of `handle`.
    pub fn image(&self, handle: ImageHandle) -> &Image {
        self.images.get(handle)
    }

    /// The format of `handle`.
    pub fn format(&self, handle: ImageHandle) -> vk::Format {
        self.images.info(handle).format
    }

    /// The size of the frame's screen-sized images.
    pub fn extent(&self) -> vk::Extent2D {
        self.images.extent()
    }

    /// Specialisation constants every screen-space shader may declare (ids 0, 1 and 9 of
    /// `glsl/common`): the sky kind, depth peeling and the scene's light count (the
    /// light loops' bound, lights on or off).
    pub fn common_constants(&self) -> Vec<(u32, u32)> {
        let sky_is_map = matches!(self.scene.sky, crate::scene::Sky::Map { .. });
        // Depth peeling where the frame has the back-face pass (the plan may leave it out
        // although `backface` is on, when nothing runs the occluder test).
        let backface = self.images.find(ImageName::BACKFACE_DEPTH).is_some();
        vec![
            (spec::SKY_IS_MAP, sky_is_map as u32),
            (spec::USE_BACKFACE, backface as u32),
            (spec::LIGHT_SLOTS, self.scene.lights.len().min(crate::render::interface::MAX_LIGHTS) as u32),
        ]
    }
}

/// An image supplied for one frame from outside the graph (the swapchain image).
#[derive(Clone, Copy, Debug)]
pub struct ExternalImage {
    pub raw: vk::Image,
    pub extent: vk::Extent2D,
    /// Its index in the swapchain (what a drawer over it keeps one framebuffer per).
    pub index: u32,
    /// The columns `[start, end)` of the image that this frame's picture fills: all of
    /// them, or one side of the viewer's split screen.
    pub columns: (u32, u32),
}

/// Views drawn by the passes that keep their depths across frames, since the renderer
/// began: what shows that a static scene draws them once.
#[derive(Debug, Default)]
pub struct ViewsDrawn {
    /// Cube faces of the shadow maps.
    pub shadow_faces: std::cell::Cell<u64>,
    /// Sky cameras.
    pub sky_cameras: std::cell::Cell<u64>,
}

/// Everything a pass needs to record itself into a frame.
pub struct RecordCtx<'a> {
    /// The renderer's count of the depth views drawn (`ViewsDrawn`).
    pub views_drawn: &'a ViewsDrawn,
    pub device: &'a Device,
    /// The frame's command buffer (`rec.raw()`), for the layer's helpers that take one.
    pub cmd: vk::CommandBuffer,
    /// The commands a pass records, without `unsafe`.
    pub rec: Recorder<'a>,
    /// Set 0 of this frame in flight.
    pub frame_set: vk::DescriptorSet,
    pub geometry: &'a GpuScene,
    pub settings: &'a Settings,
    /// The camera of this frame.
    pub camera: &'a Camera,
    /// Nearest and farthest distance from the eye to the scene's bounds this frame (the
    /// display pass's depth scale).
    pub depth_range: (f32, f32),
    /// The swapchain image of this frame, when there is one.
    pub external: Option<ExternalImage>,
    /// What the overlay pass draws over it this frame (the viewer's panel), if anything.
    pub overlay: Option<&'a dyn overlay::Overlay>,
    /// The view-projection is the previous frame's and the history holds frames: a
    /// resting view (every setting change restarts the history).
    pub view_resting: bool,
    /// The history starts with this frame (none was kept, or a change restarted it).
    pub history_fresh: bool,
    /// Which frame in flight this is (below `BuildCtx::frames_in_flight`): its host
    /// memory is free, the renderer having waited for the frame that last used it.
    pub slot: usize,
    /// The frame of the sample pattern under temporal accumulation (frames since the
    /// renderer began, or since the history restarted).
    pub pattern_frame: u64,
}

/// A pass of the frame.
pub trait Pass {
    /// Records the pass. Its inputs and outputs are already in the layouts it declared.
    fn record(&self, ctx: &RecordCtx<'_>);
}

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
