//! One file per pass. A pass owns its pipeline, layout and descriptor set; `new` builds
//! them and `record` records its commands. What it reads and writes is declared by its
//! `io` function, which the frame plan uses, and from which the executor derives every
//! barrier: passes never write barriers.

pub mod accumulate;
pub mod backface;
pub mod blur;
pub mod bounce;
pub mod display;
pub mod gbuffer;
pub mod lighting;
pub mod shadow;
pub mod shadow_map;
pub mod ssao;
pub mod ssdo;

use std::sync::Arc;

use ash::vk;

use super::geometry::GpuScene;
use super::pipelines::{FullscreenKey, FullscreenShared, MeshKey, MeshShared, PipelineStore};
use super::targets::{Target, Targets};
use crate::error::Result;
use crate::scene::Scene;
use crate::settings::Settings;
use crate::vk::{
    pipeline, AttachmentDesc, Binding, DescriptorPool, DescriptorSetLayout, Device, Framebuffer, GraphicsDesc, Load,
    Pipeline, PipelineLayout, RenderPass, Sampler, Write,
};

/// What a pass reads (sampled in its fragment shader) and writes (as attachments).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PassIo {
    pub reads: Vec<Target>,
    pub writes: Vec<Target>,
}

/// Everything a pass needs to build itself.
pub struct BuildCtx<'a> {
    pub device: &'a Arc<Device>,
    pub targets: &'a Targets,
    /// Layout of set 0: frame uniforms, sky map, sample directions.
    pub frame_layout: &'a DescriptorSetLayout,
    /// Nearest-filtering sampler for the screen-space inputs (fetched with texelFetch).
    pub nearest: &'a Sampler,
    pub settings: &'a Settings,
    pub scene: &'a Scene,
    pub geometry: &'a GpuScene,
    /// Pipelines kept across rebuilds.
    pub store: &'a PipelineStore,
}

impl BuildCtx<'_> {
    /// Specialisation constants every screen-space shader may declare (ids 0 and 1 of
    /// `glsl/common`): the sky kind and depth peeling.
    pub fn common_constants(&self) -> Vec<(u32, u32)> {
        let sky_is_map = matches!(self.scene.sky, crate::scene::Sky::Map { .. });
        // Depth peeling where the frame has the back-face pass (the plan may leave it out
        // although `backface` is on, when nothing runs the occluder test).
        let backface = self.targets.contains(Target::BackfaceDepth);
        vec![(0, sky_is_map as u32), (1, backface as u32)]
    }
}

/// Everything a pass needs to record itself into a frame.
pub struct RecordCtx<'a> {
    pub device: &'a Device,
    pub cmd: vk::CommandBuffer,
    /// Set 0 of this frame in flight.
    pub frame_set: vk::DescriptorSet,
    pub geometry: &'a GpuScene,
    pub settings: &'a Settings,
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
}

impl FullscreenPipeline {
    /// Builds the pipeline of `fragment_spirv` reading `inputs` and writing `outputs`.
    pub fn new(
        ctx: &BuildCtx<'_>,
        name: &str,
        fragment_spirv: &[u8],
        inputs: &[Target],
        outputs: &[Target],
        push_bytes: u32,
        constants: &[(u32, u32)],
    ) -> Result<FullscreenPipeline> {
        Self::build(ctx, name, fragment_spirv, inputs, outputs, push_bytes, constants, None)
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
        inputs: &[Target],
        output: Target,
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
            Some((channels.clamp(1, 4), constant_id)),
        )
    }

    #[allow(clippy::too_many_arguments)]
    fn build(
        ctx: &BuildCtx<'_>,
        name: &str,
        fragment_spirv: &[u8],
        inputs: &[Target],
        outputs: &[Target],
        push_bytes: u32,
        constants: &[(u32, u32)],
        per_channel: Option<(u32, u32)>,
    ) -> Result<FullscreenPipeline> {
        let device = ctx.device;
        let mut all_constants = ctx.common_constants();
        all_constants.extend_from_slice(constants);
        let key = FullscreenKey {
            name: name.to_string(),
            fragment: fragment_spirv.as_ptr() as usize,
            inputs: inputs.len(),
            outputs: outputs.iter().map(|t| t.format()).collect(),
            push_bytes,
            constants: all_constants.clone(),
            per_channel,
        };
        let bindings: Vec<Binding> = (0..inputs.len() as u32).map(Binding::fragment_image).collect();
        let shared = ctx.store.fullscreen(key, || {
            let pass_with = |load: Load, label: &str| {
                let colors: Vec<AttachmentDesc> = outputs
                    .iter()
                    .map(|t| AttachmentDesc {
                        format: t.format(),
                        load,
                        layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL,
                    })
                    .collect();
                RenderPass::new(device, &colors, None, &format!("{name} render pass{label}"))
            };
            let render_passes = match per_channel {
                None => vec![pass_with(Load::Overwrite, "")?],
                Some(_) => vec![pass_with(Load::Clear, " (clear)")?, pass_with(Load::Keep, " (keep)")?],
            };
            let set_layout = DescriptorSetLayout::new(device, &bindings, &format!("{name} inputs"))?;
            let layout =
                PipelineLayout::new(device, &[ctx.frame_layout, &set_layout], push_bytes, &format!("{name} layout"))?;
            // (specialisation constants, channels written, debug name) of each pipeline.
            type Variant = (Vec<(u32, u32)>, vk::ColorComponentFlags, String);
            let variants: Vec<Variant> = match per_channel {
                None => vec![(all_constants.clone(), vk::ColorComponentFlags::RGBA, name.to_string())],
                Some((channels, id)) => (0..channels)
                    .map(|k| {
                        let mut c = all_constants.clone();
                        c.push((id, k));
                        (c, vk::ColorComponentFlags::from_raw(1 << k), format!("{name} channel {k}"))
                    })
                    .collect(),
            };
            let mut pipelines = Vec::new();
            for (variant_constants, mask, label) in variants {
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
                        depth_bias: None,
                        specialization: &variant_constants,
                        color_write_mask: mask,
                    },
                )?);
            }
            Ok(FullscreenShared { render_passes, set_layout, layout, pipelines })
        })?;
        let views: Vec<vk::ImageView> = outputs.iter().map(|t| ctx.targets.get(*t).view).collect();
        let extent = ctx.targets.extent();
        // Render passes that differ only in load operations (with the same dependency)
        // are compatible: one framebuffer and one set of pipelines serve both.
        let framebuffer =
            Framebuffer::new(device, &shared.render_passes[0], &views, extent, &format!("{name} framebuffer"))?;
        let pool = DescriptorPool::new(device, 1, &bindings, &format!("{name} pool"))?;
        let set = pool.allocate(&shared.set_layout, &format!("{name} inputs"))?;
        let writes: Vec<Write> = inputs
            .iter()
            .enumerate()
            .map(|(i, t)| Write::Image { binding: i as u32, view: ctx.targets.get(*t).view, sampler: ctx.nearest.raw })
            .collect();
        pipeline::write_set(device, set, &writes);
        Ok(FullscreenPipeline { shared, framebuffer, _pool: pool, set, extent })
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
            .render_area(vk::Rect2D { offset: vk::Offset2D::default(), extent: self.extent })
            .clear_values(&clears);
        unsafe {
            d.cmd_begin_render_pass(ctx.cmd, &begin, vk::SubpassContents::INLINE);
            d.cmd_bind_pipeline(ctx.cmd, vk::PipelineBindPoint::GRAPHICS, self.shared.pipelines[pipeline].raw);
            pipeline::set_viewport(ctx.device, ctx.cmd, self.extent);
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

/// Views plain-old-data push constants as bytes.
pub fn push_bytes<T: Copy>(value: &T) -> &[u8] {
    // SAFETY: callers pass repr(C) structs of 4-byte scalars without padding.
    unsafe { std::slice::from_raw_parts(value as *const T as *const u8, std::mem::size_of::<T>()) }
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
}

/// How a [`MeshPipeline`] is made.
pub struct MeshDesc<'a> {
    pub name: &'a str,
    pub fragment_spirv: Option<&'a [u8]>,
    /// Colour formats with their clear colours.
    pub colors: &'a [(vk::Format, [f32; 4])],
    pub depth_format: vk::Format,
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
        let depth = AttachmentDesc {
            format: desc.depth_format,
            load: Load::Clear,
            layout: vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
        };
        let key = MeshKey {
            name: desc.name.to_string(),
            vertex: desc.vertex_spirv.as_ptr() as usize,
            fragment: desc.fragment_spirv.map(|f| f.as_ptr() as usize).unwrap_or(0),
            colors: colors.iter().map(|c| c.format).collect(),
            depth: desc.depth_format,
            cull: desc.cull.as_raw(),
            textured: desc.textured,
            depth_bias: desc.depth_bias.map(|(a, b)| (a.to_bits(), b.to_bits())),
            position_only: desc.position_only,
        };
        let shared = ctx.store.mesh(key, || {
            let render_pass = RenderPass::new(device, &colors, Some(depth), &format!("{} render pass", desc.name))?;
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
                    depth_test: true,
                    depth_write: true,
                    depth_bias: desc.depth_bias,
                    specialization: &[],
                    color_write_mask: vk::ColorComponentFlags::RGBA,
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
        clears.push(vk::ClearValue { depth_stencil: vk::ClearDepthStencilValue { depth: 1.0, stencil: 0 } });
        Ok(MeshPipeline { shared, framebuffers, extent: desc.extent, clears, textured: desc.textured })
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
            self.textured.then_some(1),
            ctx.settings.main_rotation,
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
