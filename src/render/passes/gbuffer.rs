//! G-buffer pass (report §2.1 step 1, §2.2.1).

use ash::vk;

use super::{BuildCtx, MeshDesc, MeshPipeline, Pass, PassIo, RecordCtx};
use crate::error::Result;
use crate::render::targets::Target;

/// Renders every mesh once, storing what the screen-space passes need.
///
/// - Writes: `view_depth` (linear; exactly `far` where empty), `normal` (view space;
///   w = bounce flag), `albedo` (ρ; alpha = the coverage mask of §2.2.1: 1 where a
///   surface was drawn, 0 for the background), `material` (F0, roughness), `depth`.
/// - Reads: nothing but the scene.
pub struct GbufferPass {
    meshes: MeshPipeline,
}

const COLORS: [Target; 4] = [Target::ViewDepth, Target::Normal, Target::Albedo, Target::Material];

impl GbufferPass {
    pub fn io() -> PassIo {
        let mut writes = COLORS.to_vec();
        writes.push(Target::Depth);
        PassIo { reads: vec![], writes }
    }

    pub fn new(ctx: &BuildCtx<'_>) -> Result<GbufferPass> {
        let far = ctx.scene.camera.far;
        // An empty pixel lies at the far plane, so no sample can be behind it.
        let clears = [[far, 0.0, 0.0, 0.0], [0.0; 4], [0.0; 4], [0.0; 4]];
        let colors: Vec<(vk::Format, [f32; 4])> = COLORS.iter().zip(clears).map(|(t, c)| (t.format(), c)).collect();
        let mut views: Vec<vk::ImageView> = COLORS.iter().map(|t| ctx.targets.get(*t).view).collect();
        views.push(ctx.targets.get(Target::Depth).view);
        let meshes = MeshPipeline::new(
            ctx,
            &MeshDesc {
                name: "gbuffer",
                vertex_spirv: crate::shaders::GBUFFER_VERT,
                fragment_spirv: Some(crate::shaders::GBUFFER_FRAG),
                colors: &colors,
                depth_format: Target::Depth.format(),
                framebuffers: &[views],
                extent: ctx.targets.extent(),
                cull: vk::CullModeFlags::BACK,
                textured: true,
                depth_bias: None,
                position_only: false,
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
