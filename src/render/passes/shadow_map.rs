//! Shadow-map pass (report §2.1 step 9): omnidirectional, six views per light.

use ash::vk;

use super::{BuildCtx, MeshDesc, MeshPipeline, Pass, PassIo, RecordCtx};
use crate::error::Result;
use crate::render::targets::Target;

/// Renders the scene into six 90° views (a cube, as six layers of a layered depth image)
/// for each shadow-casting light that is on, storing distance / range as depth. Lights
/// that are off or cast no shadow get no layers.
///
/// - Reads: nothing but the scene.
/// - Writes: `shadow_map` (6 layers per shadowed light).
pub struct ShadowMapPass {
    meshes: MeshPipeline,
}

impl ShadowMapPass {
    pub fn io() -> PassIo {
        PassIo { reads: vec![], writes: vec![Target::ShadowMap] }
    }

    pub fn new(ctx: &BuildCtx<'_>) -> Result<ShadowMapPass> {
        let image = ctx.targets.get(Target::ShadowMap);
        let framebuffers: Vec<Vec<vk::ImageView>> = image.layer_views.iter().map(|v| vec![*v]).collect();
        let meshes = MeshPipeline::new(
            ctx,
            &MeshDesc {
                name: "shadow_map",
                vertex_spirv: crate::shaders::SHADOW_MAP_VERT,
                fragment_spirv: Some(crate::shaders::SHADOW_MAP_FRAG),
                colors: &[],
                depth_format: Target::ShadowMap.format(),
                framebuffers: &framebuffers,
                extent: image.extent(),
                // Both sides: the room's walls are single-sided and may face away.
                cull: vk::CullModeFlags::NONE,
                textured: false,
                depth_bias: None,
                extra_sets: &[],
                position_only: true,
            },
        )?;
        Ok(ShadowMapPass { meshes })
    }
}

impl Pass for ShadowMapPass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        // One render pass per layer; each writes its own layer, so they need no
        // barriers between them.
        for view in 0..self.meshes.views() {
            self.meshes.record(ctx, view, &[], view as u32);
        }
    }
}
