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

use std::sync::Arc;

use ash::vk;

use super::frame::FrameImages;
use super::geometry::GpuScene;
use super::graph::{ImageHandle, ImageSize};
use super::names::ImageName;
use super::pipelines::{FullscreenKey, FullscreenShared, MeshKey, MeshShared, PipelineStore};
use crate::error::Result;
use crate::render::interface::spec;
use crate::scene::{Camera, Scene};
use crate::settings::Settings;
use crate::vk::{
    pipeline, AttachmentDesc, Binding, Blend, DescriptorPool, DescriptorSetLayout, Device, Framebuffer, GraphicsDesc,
    Image, Load, Pipeline, PipelineLayout, RenderPass, Sampler, Write,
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
    pub cmd: vk::CommandBuffer,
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
        let d = &ctx.device.raw;
        let clears = [vk::ClearValue { color: vk::ClearColorValue { float32: [0.0; 4] } }];
        let begin = vk::RenderPassBeginInfo::default()
            .render_pass(self.shared.render_passes[render_pass].raw)
            .framebuffer(self.framebuffer.raw)
            .render_area(self.area)
            .clear_values(&clears);
        unsafe {
            d.cmd_begin_render_pass(ctx.cmd, &begin, vk::SubpassContents::INLINE);
            d.cmd_bind_pipeline(ctx.cmd, vk::PipelineBindPoint::GRAPHICS, self.shared.pipelines[pipeline].raw);
            pipeline::set_viewport_scissor(ctx.device, ctx.cmd, self.extent, self.area);
            d.cmd_bind_descriptor_sets(
                ctx.cmd,
                vk::PipelineBindPoint::GRAPHICS,
                self.shared.layout.raw,
                0,
                &[ctx.frame_set, self.set],
                &[],
            );
            if let Some(bytes) = push {
                d.cmd_push_constants(
                    ctx.cmd,
                    self.shared.layout.raw,
                    vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
                    0,
                    bytes,
                );
            }
            d.cmd_draw(ctx.cmd, 3, 1, 0, 0);
            d.cmd_end_render_pass(ctx.cmd);
        }
    }
}

/// Views push constants as bytes: only `Pod` types (no padding, any bit pattern valid).
pub fn push_bytes<T: bytemuck::Pod>(value: &T) -> &[u8] {
    bytemuck::bytes_of(value)
}

/// The machinery of a pass that draws the scene's meshes: render pass over colour
/// targets and a depth target, one framebuffer per set of views (several for layered
/// targets such as cube maps), and a pipeline with the scene's vertex layout. Shared by
/// the G-buffer, back-face and shadow-map passes.
pub struct MeshPipeline {
    /// Render pass, layout and pipeline, kept across rebuilds.
    shared: Arc<MeshShared>,
    framebuffers: Vec<Framebuffer>,
    extent: vk::Extent2D,
    clears: Vec<vk::ClearValue>,
    textured: bool,
    triangles: super::geometry::Triangles,
}

/// The shaders and vertex inputs of a depth pass (shadow maps, back faces, wide view, sky
/// cameras): its plain pair, or where the scene has cut-outs (`GpuScene::has_masked`) its
/// pair with the alpha test, which reads uv and the material's texture set. A scene
/// without cut-outs keeps depth-only shaders with early depth tests.
pub struct DepthShaders<'a> {
    pub vertex: &'a [u8],
    pub fragment: Option<&'a [u8]>,
    pub textured: bool,
    pub position_only: bool,
}

impl<'a> DepthShaders<'a> {
    pub fn choose(ctx: &BuildCtx<'_>, plain: (&'a [u8], Option<&'a [u8]>), masked: (&'a [u8], &'a [u8])) -> Self {
        if ctx.geometry.has_masked {
            DepthShaders { vertex: masked.0, fragment: Some(masked.1), textured: true, position_only: false }
        } else {
            DepthShaders { vertex: plain.0, fragment: plain.1, textured: false, position_only: true }
        }
    }
}

/// How a [`MeshPipeline`] is made.
pub struct MeshDesc<'a> {
    pub name: &'a str,
    pub fragment_spirv: Option<&'a [u8]>,
    /// Colour formats with their clear colours.
    pub colors: &'a [(vk::Format, [f32; 4])],
    /// The depth attachment's format; `None`: no depth test, every fragment blends
    /// (`blend`) into the colours.
    pub depth_format: Option<vk::Format>,
    /// The depth attachment holds reversed depth, as the camera's projection writes it (1
    /// at near, 0 at far; cleared to 0, the test keeps the greater): a float depth buffer
    /// then resolves about the same fraction of the distance at every distance, where
    /// standard depth spends its precision near the near plane. False: standard depth
    /// (the shadow maps' linear distance over the light's range).
    pub reversed_depth: bool,
    pub blend: Blend,
    /// One list of views (colours, then depth) per framebuffer.
    pub framebuffers: &'a [Vec<vk::ImageView>],
    pub extent: vk::Extent2D,
    pub cull: vk::CullModeFlags,
    /// Bind each draw's albedo texture as set 1.
    pub textured: bool,
    pub depth_bias: Option<(f32, f32)>,
    pub vertex_spirv: &'a [u8],
    /// The vertex shader reads only the position (depth-only passes).
    pub position_only: bool,
    /// Each mesh's own triangles, or its depth proxy's.
    pub triangles: super::geometry::Triangles,
}

impl MeshPipeline {
    pub fn new(ctx: &BuildCtx<'_>, desc: &MeshDesc<'_>) -> Result<MeshPipeline> {
        let device = ctx.device;
        let colors: Vec<AttachmentDesc> = desc
            .colors
            .iter()
            .map(|(format, _)| AttachmentDesc {
                format: *format,
                load: Load::Clear,
                layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
            })
            .collect();
        let depth = desc.depth_format.map(|format| AttachmentDesc {
            format,
            load: Load::Clear,
            layout: vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
        });
        let key = MeshKey {
            name: desc.name.to_string(),
            vertex: desc.vertex_spirv.as_ptr() as usize,
            fragment: desc.fragment_spirv.map(|f| f.as_ptr() as usize).unwrap_or(0),
            colors: colors.iter().map(|c| c.format).collect(),
            depth: desc.depth_format.unwrap_or(vk::Format::UNDEFINED),
            blend: desc.blend,
            cull: desc.cull.as_raw(),
            textured: desc.textured,
            depth_bias: desc.depth_bias.map(|(a, b)| (a.to_bits(), b.to_bits())),
            position_only: desc.position_only,
        };
        let shared = ctx.store.mesh(key, || {
            let render_pass = RenderPass::new(device, &colors, depth, &format!("{} render pass", desc.name))?;
            let mut sets: Vec<&DescriptorSetLayout> = vec![ctx.frame_layout];
            if desc.textured {
                sets.push(&ctx.geometry.texture_layout);
            }
            let layout = PipelineLayout::new(
                device,
                &sets,
                std::mem::size_of::<super::geometry::DrawPush>() as u32,
                &format!("{} layout", desc.name),
            )?;
            let pipeline = Pipeline::graphics(
                device,
                &GraphicsDesc {
                    name: desc.name,
                    vertex_spirv: desc.vertex_spirv,
                    fragment_spirv: desc.fragment_spirv,
                    layout: &layout,
                    render_pass: &render_pass,
                    color_count: colors.len() as u32,
                    vertices: Some(super::geometry::vertex_layout(desc.position_only)),
                    cull: desc.cull,
                    depth_test: depth.is_some(),
                    depth_write: depth.is_some(),
                    depth_compare: if desc.reversed_depth {
                        vk::CompareOp::GREATER_OR_EQUAL
                    } else {
                        vk::CompareOp::LESS_OR_EQUAL
                    },
                    depth_bias: desc.depth_bias,
                    specialization: &[],
                    color_write_mask: vk::ColorComponentFlags::RGBA,
                    blend: desc.blend,
                },
            )?;
            Ok(MeshShared { render_pass, layout, pipeline })
        })?;
        let framebuffers = desc
            .framebuffers
            .iter()
            .enumerate()
            .map(|(i, views)| {
                Framebuffer::new(
                    device,
                    &shared.render_pass,
                    views,
                    desc.extent,
                    &format!("{} framebuffer {i}", desc.name),
                )
            })
            .collect::<Result<Vec<_>>>()?;
        let mut clears: Vec<vk::ClearValue> =
            desc.colors.iter().map(|(_, c)| vk::ClearValue { color: vk::ClearColorValue { float32: *c } }).collect();
        if desc.depth_format.is_some() {
            let far = if desc.reversed_depth { 0.0 } else { 1.0 };
            clears.push(vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: far, stencil: 0 } });
        }
        Ok(MeshPipeline {
            shared,
            framebuffers,
            extent: desc.extent,
            clears,
            textured: desc.textured,
            triangles: desc.triangles,
        })
    }

    /// Draws the meshes `visible` accepts into framebuffer `index`, passing `view_slot`
    /// to the vertex shader in `draw.flags.y` (the cube face of a shadow map).
    pub fn record(
        &self,
        ctx: &RecordCtx<'_>,
        index: usize,
        view_slot: u32,
        visible: &dyn Fn(&super::geometry::Draw) -> bool,
    ) {
        let d = &ctx.device.raw;
        let begin = vk::RenderPassBeginInfo::default()
            .render_pass(self.shared.render_pass.raw)
            .framebuffer(self.framebuffers[index].raw)
            .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent: self.extent })
            .clear_values(&self.clears);
        let layout = self.shared.layout.raw;
        unsafe {
            d.cmd_begin_render_pass(ctx.cmd, &begin, vk::SubpassContents::INLINE);
            d.cmd_bind_pipeline(ctx.cmd, vk::PipelineBindPoint::GRAPHICS, self.shared.pipeline.raw);
            pipeline::set_viewport(ctx.device, ctx.cmd, self.extent);
            d.cmd_bind_descriptor_sets(ctx.cmd, vk::PipelineBindPoint::GRAPHICS, layout, 0, &[ctx.frame_set], &[]);
        }
        ctx.geometry.record_draws(
            ctx.device,
            ctx.cmd,
            layout,
            self.triangles,
            self.textured.then_some(1),
            ctx.settings.main_rotation,
            ctx.settings.specular,
            view_slot,
            visible,
        );
        unsafe { d.cmd_end_render_pass(ctx.cmd) };
    }

    /// Number of framebuffers (views) this pipeline draws into.
    pub fn views(&self) -> usize {
        self.framebuffers.len()
    }
}
