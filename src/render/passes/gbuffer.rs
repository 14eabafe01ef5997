//! G-buffer pass (report §2.1 step 1, §2.2.1).

use ash::vk;

use super::{BuildCtx, MeshDesc, MeshPipeline, Pass, RecordCtx};
use crate::error::Result;
use crate::render::graph::{FrameGraph, ImageHandle, ImageInfo};
use crate::render::names::{ImageName, PassName};

/// The pass's name in the frame graph.
pub const NAME: PassName = PassName("gbuffer");

/// Renders every mesh once, storing what the screen-space passes need.
///
/// - Writes: `view_depth` (linear; exactly `far` where empty), `normal` (view space;
///   w = bounce flag), `albedo` (ρ; alpha = the coverage mask of §2.2.1: 1 where a
///   surface was drawn, 0 for the background), `material` (F0, roughness), `depth`.
/// - Reads: nothing but the scene.
pub struct GbufferPass {
    meshes: MeshPipeline,
}

/// The G-buffer's images.
#[derive(Clone, Copy, Debug)]
pub struct Gbuffer {
    pub depth: ImageHandle,
    pub view_depth: ImageHandle,
    pub normal: ImageHandle,
    pub albedo: ImageHandle,
    pub material: ImageHandle,
}

impl Gbuffer {
    fn colors(&self) -> [ImageHandle; 4] {
        [self.view_depth, self.normal, self.albedo, self.material]
    }
}

/// Adds the G-buffer pass; returns its images.
pub fn add(graph: &mut FrameGraph) -> Gbuffer {
    let g = Gbuffer {
        depth: graph.create(ImageName::DEPTH, ImageInfo::screen(vk::Format::D32_SFLOAT)),
        // fp32: with near 1e-4 and far 1e5, half floats would lose the depth order.
        // Depth and its change across one pixel (for the occluder test's tolerance).
        view_depth: graph.create(ImageName::VIEW_DEPTH, ImageInfo::screen(vk::Format::R32G32_SFLOAT)),
        normal: graph.create(ImageName::NORMAL, ImageInfo::screen(vk::Format::R16G16B16A16_SFLOAT)),
        albedo: graph.create(ImageName::ALBEDO, ImageInfo::screen(vk::Format::R8G8B8A8_SRGB)),
        material: graph.create(ImageName::MATERIAL, ImageInfo::screen(vk::Format::R8G8B8A8_UNORM)),
    };
    let mut pass = graph.pass(NAME);
    for c in g.colors() {
        pass = pass.write(c);
    }
    pass.depth(g.depth).build(move |ctx| Ok(Box::new(GbufferPass::new(ctx, &g)?)));
    g
}

impl GbufferPass {
    pub fn new(ctx: &BuildCtx<'_>, g: &Gbuffer) -> Result<GbufferPass> {
        let far = ctx.scene.camera.far;
        // An empty pixel lies at the far plane, so no sample can be behind it.
        let clears = [[far, 0.0, 0.0, 0.0], [0.0; 4], [0.0; 4], [0.0; 4]];
        let colors: Vec<(vk::Format, [f32; 4])> =
            g.colors().iter().zip(clears).map(|(t, c)| (ctx.format(*t), c)).collect();
        let mut views: Vec<vk::ImageView> = g.colors().iter().map(|t| ctx.image(*t).view).collect();
        views.push(ctx.image(g.depth).view);
        let meshes = MeshPipeline::new(
            ctx,
            &MeshDesc {
                name: "gbuffer",
                vertex_spirv: crate::shaders::GBUFFER_VERT,
                fragment_spirv: Some(crate::shaders::GBUFFER_FRAG),
                colors: &colors,
                depth_format: Some(ctx.format(g.depth)),
                reversed_depth: true,
                blend: crate::vk::Blend::None,
                framebuffers: &[views],
                extent: ctx.extent(),
                cull: vk::CullModeFlags::BACK,
                textured: true,
                depth_bias: None,
                position_only: false,
                triangles: crate::render::geometry::Triangles::Mesh,
            },
        )?;
        Ok(GbufferPass { meshes })
    }
}

impl Pass for GbufferPass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        self.meshes.record(ctx, 0, 0, &|_| true);
    }
}
