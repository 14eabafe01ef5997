//! Back-face depth pass (report §2.1 step 2, fig. 5).

use ash::vk;

use super::gbuffer::Gbuffer;
use super::{BuildCtx, DepthShaders, MeshDesc, MeshPipeline, Pass, RecordCtx};
use crate::error::Result;
use crate::render::geometry::Triangles;
use crate::render::graph::{FrameGraph, ImageHandle, ImageInfo};
use crate::render::names::{ImageName, PassName};

/// The pass's name in the frame graph.
pub const NAME: PassName = PassName("backface");

/// Renders every mesh again with front faces culled, keeping the nearest back face's
/// linear depth. With the front depth it bounds each object's thickness, so that depth
/// peeling can tell a sample inside an object from one behind it. By default it draws
/// each mesh's depth proxy (`scene::proxy`, within 0.1 % of the mesh's extent): on
/// lavapipe this pass costs its triangles, not its pixels.
///
/// - Writes: `backface_depth` (`far` where there is no back face), `depth` (reused:
///   the G-buffer pass no longer needs it).
/// - Reads: nothing but the scene.
pub struct BackfacePass {
    meshes: MeshPipeline,
}

/// Adds the back-face pass (reusing the G-buffer's depth image), drawing each mesh's
/// depth proxy if `proxy`; returns the back-face depth.
pub fn add(graph: &mut FrameGraph, g: &Gbuffer, proxy: bool) -> ImageHandle {
    let backface = graph.create(ImageName::BACKFACE_DEPTH, ImageInfo::screen(vk::Format::R32_SFLOAT));
    let depth = g.depth;
    graph
        .pass(NAME)
        .write(backface)
        .depth(depth)
        .build(move |ctx| Ok(Box::new(BackfacePass::new(ctx, backface, depth, proxy)?)));
    backface
}

impl BackfacePass {
    pub fn new(ctx: &BuildCtx<'_>, backface: ImageHandle, depth: ImageHandle, proxy: bool) -> Result<BackfacePass> {
        let far = ctx.scene.camera.far;
        let views = vec![ctx.image(backface).view, ctx.image(depth).view];
        let shaders = DepthShaders::choose(
            ctx,
            (crate::shaders::BACKFACE_VERT, Some(crate::shaders::BACKFACE_FRAG)),
            (crate::shaders::BACKFACE_MASKED_VERT, crate::shaders::BACKFACE_MASKED_FRAG),
        );
        let meshes = MeshPipeline::new(
            ctx,
            &MeshDesc {
                name: "backface",
                vertex_spirv: shaders.vertex,
                fragment_spirv: shaders.fragment,
                colors: &[(ctx.format(backface), [far, 0.0, 0.0, 0.0])],
                depth_format: Some(ctx.format(depth)),
                reversed_depth: true,
                blend: crate::vk::Blend::None,
                framebuffers: &[views],
                extent: ctx.extent(),
                cull: vk::CullModeFlags::FRONT,
                textured: shaders.textured,
                depth_bias: None,
                position_only: shaders.position_only,
                triangles: if proxy { Triangles::DepthProxy } else { Triangles::Mesh },
            },
        )?;
        Ok(BackfacePass { meshes })
    }
}

impl Pass for BackfacePass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        self.meshes.record(ctx, 0, 0, &|_| true);
    }
}
