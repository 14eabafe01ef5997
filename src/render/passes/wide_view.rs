//! Wide-view pass: the additional camera of the SSDO paper (report §1.2.2: sample
//! points outside the view frustum have no surface point; "not implemented in my
//! codes").

use crate::render::names::PassName;
use ash::vk;

use super::{BuildCtx, DepthShaders, MeshDesc, MeshPipeline, Pass, RecordCtx};
use crate::error::{Error, Result};
use crate::render::graph::{FrameGraph, ImageHandle};
use crate::vk::Blend;

/// The pass's name in the frame graph.
pub const NAME: PassName = PassName("wide_view");

/// Renders every mesh from the eye through a frustum `wide_view` times wider (in
/// tan(fov/2)) than the rendered one, keeping the nearest front face's and the nearest
/// back face's linear depth, into layer 1 of the depth pyramid at the size of its level
/// 0. A DO sample whose point projects outside the G-buffer is tested against these
/// depths as a point inside it is against layer 0 (depth peeling, fig. 5): a roof above
/// the view or a floor below it then occludes what it hides from the sky.
///
/// One draw, with neither culling nor a depth test: each fragment writes its depth to
/// the channel of its facing (front r, back b) and `far` to the others, and MIN
/// blending keeps the nearest of each, the two depths the G-buffer and back-face passes
/// get from two draws with depth tests. A frame whose frustum holds the scene's bounds
/// has no wide view (the renderer leaves the pass out: `uniforms::wide_view_needed`).
///
/// - Writes: `depth_pyramid` layer 1 (r: front, b: back; g, a and a missing face: `far`),
///   after the pyramid pass, keeping its layer 0.
/// - Reads: nothing but the scene.
pub struct WideViewPass {
    meshes: MeshPipeline,
}

/// Adds the wide-view pass, writing layer 1 of `pyramid` (made with a wide view by
/// `depth_pyramid::add`).
pub fn add(graph: &mut FrameGraph, pyramid: ImageHandle) {
    graph.pass(NAME).read_write(pyramid).build(move |ctx| Ok(Box::new(WideViewPass::new(ctx, pyramid)?)));
}

impl WideViewPass {
    pub fn new(ctx: &BuildCtx<'_>, pyramid: ImageHandle) -> Result<WideViewPass> {
        let format = ctx.format(pyramid);
        // MIN blending needs a blendable format (R32G32B32A32_SFLOAT is on lavapipe and
        // desktop GPUs; the spec does not require it).
        if !ctx.device.can_blend(format) {
            return Err(Error::Limit(format!(
                "wide_view: this device cannot blend into {format:?}; set wide_view=off"
            )));
        }
        let far = ctx.scene.camera.far;
        let image = ctx.image(pyramid);
        let layer = *image.layer_views.get(1).expect("the pyramid of a wide view has two layers");
        let extent = vk::Extent2D { width: image.desc.width, height: image.desc.height };
        let shaders = DepthShaders::choose(
            ctx,
            (crate::shaders::WIDE_VIEW_VERT, Some(crate::shaders::WIDE_VIEW_FRAG)),
            (crate::shaders::WIDE_VIEW_MASKED_VERT, crate::shaders::WIDE_VIEW_MASKED_FRAG),
        );
        let meshes = MeshPipeline::new(
            ctx,
            &MeshDesc {
                name: "wide_view",
                vertex_spirv: shaders.vertex,
                fragment_spirv: shaders.fragment,
                colors: &[(format, [far; 4])],
                depth_format: None,
                reversed_depth: false,
                blend: Blend::Min,
                framebuffers: &[vec![layer]],
                extent,
                cull: vk::CullModeFlags::NONE,
                textured: shaders.textured,
                depth_bias: None,
                position_only: shaders.position_only,
                triangles: crate::render::geometry::Triangles::Mesh,
            },
        )?;
        Ok(WideViewPass { meshes })
    }
}

impl Pass for WideViewPass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        self.meshes.record(ctx, 0, 0, &|_| true);
    }
}
