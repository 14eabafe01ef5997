//! The machinery of the passes that draw the scene's meshes (G-buffer, back faces,
//! shadow maps, wide view, sky cameras): their render pass, framebuffers and pipeline,
//! and the choice of depth shaders.

use std::sync::Arc;

use ash::vk;

use super::{BuildCtx, RecordCtx};
use crate::error::Result;
use crate::render::pipelines::{MeshKey, MeshShared};
use crate::vk::{
    AttachmentDesc, Blend, DescriptorSetLayout, Framebuffer, GraphicsDesc, Load, Pipeline, PipelineLayout, RenderPass,
};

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
    triangles: crate::render::geometry::Triangles,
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
    pub triangles: crate::render::geometry::Triangles,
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
                std::mem::size_of::<crate::render::geometry::DrawPush>() as u32,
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
                    vertices: Some(crate::render::geometry::vertex_layout(desc.position_only)),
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
        visible: &dyn Fn(&crate::render::geometry::Draw) -> bool,
    ) {
        let rec = ctx.rec;
        let area = vk::Rect2D { offset: vk::Offset2D::default(), extent: self.extent };
        let layout = &self.shared.layout;
        rec.begin_render_pass(&self.shared.render_pass, &self.framebuffers[index], area, &self.clears);
        rec.bind_graphics_pipeline(&self.shared.pipeline);
        rec.set_viewport(self.extent);
        rec.bind_graphics_sets(layout, 0, &[ctx.frame_set]);
        ctx.geometry.record_draws(
            &rec,
            layout,
            self.triangles,
            self.textured.then_some(1),
            ctx.settings.main_rotation,
            ctx.settings.specular,
            view_slot,
            visible,
        );
        rec.end_render_pass();
    }

    /// Number of framebuffers (views) this pipeline draws into.
    pub fn views(&self) -> usize {
        self.framebuffers.len()
    }
}
