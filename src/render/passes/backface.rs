//! Back-face depth pass (report §2.1 step 2, fig. 5).

use ash::vk;

use super::{BuildCtx, MeshDesc, MeshPipeline, Pass, PassIo, RecordCtx};
use crate::error::Result;
use crate::render::targets::Target;

/// Renders every mesh again with front faces culled, keeping the nearest back face's
/// linear depth. With the front depth it bounds each object's thickness, so that depth
/// peeling can tell a sample inside an object from one behind it.
///
/// - Writes: `backface_depth` (`far` where there is no back face), `depth` (reused:
///   the G-buffer pass no longer needs it).
/// - Reads: nothing but the scene.
pub struct BackfacePass {
    meshes: MeshPipeline,
}

impl BackfacePass {
    pub fn io() -> PassIo {
        PassIo { reads: vec![], writes: vec![Target::BackfaceDepth, Target::Depth] }
    }

    pub fn new(ctx: &BuildCtx<'_>) -> Result<BackfacePass> {
        let far = ctx.scene.camera.far;
        let views = vec![ctx.targets.get(Target::BackfaceDepth).view, ctx.targets.get(Target::Depth).view];
        let meshes = MeshPipeline::new(
            ctx,
            &MeshDesc {
                name: "backface",
                vertex_spirv: crate::shaders::BACKFACE_VERT,
                fragment_spirv: Some(crate::shaders::BACKFACE_FRAG),
                colors: &[(Target::BackfaceDepth.format(), [far, 0.0, 0.0, 0.0])],
                depth_format: Target::Depth.format(),
                framebuffers: &[views],
                extent: ctx.targets.extent(),
                cull: vk::CullModeFlags::FRONT,
                textured: false,
                depth_bias: None,
                position_only: true,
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
