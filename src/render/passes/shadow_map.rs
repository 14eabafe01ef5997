//! Shadow-map pass (report §2.1 step 9): omnidirectional, six views per light.

use ash::vk;
use std::cell::Cell;

use glam::Vec3;

use super::{BuildCtx, DepthShaders, MeshDesc, MeshPipeline, Pass, RecordCtx};
use crate::error::Result;
use crate::render::graph::{FrameGraph, ImageHandle, ImageInfo, Use};
use crate::render::names::{ImageName, PassName};

/// The pass's name in the frame graph.
pub const NAME: PassName = PassName("shadow_map");

/// Renders the scene into six 90° views (a cube, as six layers of a layered depth image)
/// for each shadow-casting light that is on, storing distance / range as depth. Lights
/// that are off or cast no shadow get no layers.
///
/// - Reads: nothing but the scene.
/// - Writes: `shadow_map` (6 layers per shadowed light); with `shadow_cache` only when
///   the main model has turned since it last drew (a persistent image).
pub struct ShadowMapPass {
    meshes: MeshPipeline,
    /// World position of each shadow slot's light.
    lights: Vec<Vec3>,
    /// Keep the maps while nothing they show changes.
    cache: bool,
    /// The main model's rotation (its bits) the kept maps were drawn with.
    drawn_for: Cell<Option<u32>>,
}

/// Whether a sphere reaches into cube face `face` (+X −X +Y −Y +Z −Z) of a light at
/// `light`: inside the face's 90° pyramid d·F ≥ |d·A|, |d·B| up to the sphere's radius.
pub fn sphere_meets_face(light: Vec3, face: usize, centre: Vec3, radius: f32) -> bool {
    let axis = face / 2;
    let sign = if face.is_multiple_of(2) { 1.0 } else { -1.0 };
    let d = centre - light;
    let forward = d[axis] * sign;
    (1..3).all(|k| {
        let other = d[(axis + k) % 3];
        // Distances to the planes forward = ±other, whose unit normals are (F ∓ A)/√2.
        (forward - other) * std::f32::consts::FRAC_1_SQRT_2 >= -radius
            && (forward + other) * std::f32::consts::FRAC_1_SQRT_2 >= -radius
    })
}

/// Adds the shadow-map pass: cube faces of `size`² texels for `lights` shadow-casting
/// lights; returns the layered depth image.
/// With `cache`, the maps are kept across frames (a persistent image) and drawn again
/// only when what they show may have changed: the first frame after a build, or a turn
/// of the main model (the lights, the other meshes and the maps' settings rebuild the
/// frame).
pub fn add(graph: &mut FrameGraph, size: u32, lights: u32, cache: bool) -> ImageHandle {
    let info = ImageInfo::fixed_array(vk::Format::D32_SFLOAT, size, size, 6 * lights).with_layer_views();
    if cache {
        let map = graph.persistent(ImageName::SHADOW_MAP, info);
        graph
            .pass(NAME)
            .uses(map, Use::DepthKeep)
            .build(move |ctx| Ok(Box::new(ShadowMapPass::new(ctx, map, true)?)));
        map
    } else {
        let map = graph.create(ImageName::SHADOW_MAP, info);
        graph.pass(NAME).depth(map).build(move |ctx| Ok(Box::new(ShadowMapPass::new(ctx, map, false)?)));
        map
    }
}

impl ShadowMapPass {
    pub fn new(ctx: &BuildCtx<'_>, map: ImageHandle, cache: bool) -> Result<ShadowMapPass> {
        let image = ctx.image(map);
        let framebuffers: Vec<Vec<vk::ImageView>> = image.layer_views.iter().map(|v| vec![*v]).collect();
        let shaders = DepthShaders::choose(
            ctx,
            (crate::shaders::SHADOW_MAP_VERT, Some(crate::shaders::SHADOW_MAP_FRAG)),
            (crate::shaders::SHADOW_MAP_MASKED_VERT, crate::shaders::SHADOW_MAP_MASKED_FRAG),
        );
        let meshes = MeshPipeline::new(
            ctx,
            &MeshDesc {
                name: "shadow_map",
                vertex_spirv: shaders.vertex,
                fragment_spirv: shaders.fragment,
                colors: &[],
                depth_format: Some(ctx.format(map)),
                reversed_depth: false,
                blend: crate::vk::Blend::None,
                framebuffers: &framebuffers,
                extent: image.extent(),
                // Both sides: the room's walls are single-sided and may face away.
                cull: vk::CullModeFlags::NONE,
                textured: shaders.textured,
                depth_bias: None,
                position_only: shaders.position_only,
                triangles: crate::render::geometry::Triangles::Mesh,
            },
        )?;
        let lights = crate::render::uniforms::shadowed_lights(ctx.scene, ctx.settings)
            .iter()
            .map(|i| ctx.scene.lights[*i].position)
            .collect();
        Ok(ShadowMapPass { meshes, lights, cache, drawn_for: Cell::new(None) })
    }
}

impl Pass for ShadowMapPass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        // Kept maps of the same main-model rotation: nothing to draw (the executor's
        // barrier keeps their contents).
        let key = ctx.settings.main_rotation.to_bits();
        if self.cache && self.drawn_for.get() == Some(key) {
            return;
        }
        self.drawn_for.set(Some(key));
        // One render pass per layer; each writes its own layer, so they need no
        // barriers between them. Meshes outside a face's frustum are not drawn into it.
        for view in 0..self.meshes.views() {
            let light = self.lights[view / 6];
            let face = view % 6;
            self.meshes.record(ctx, view, view as u32, &|d| sphere_meets_face(light, face, d.bounds.0, d.bounds.1));
        }
        let drawn = &ctx.views_drawn.shadow_faces;
        drawn.set(drawn.get() + self.meshes.views() as u64);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spheres_meet_the_faces_they_reach() {
        let l = Vec3::ZERO;
        // Straight ahead of +X only.
        let hits: Vec<usize> = (0..6).filter(|f| sphere_meets_face(l, *f, Vec3::new(5.0, 0.0, 0.0), 0.5)).collect();
        assert_eq!(hits, [0]);
        // Near the +X/+Y edge: both faces.
        let hits: Vec<usize> = (0..6).filter(|f| sphere_meets_face(l, *f, Vec3::new(5.0, 5.0, 0.0), 0.5)).collect();
        assert_eq!(hits, [0, 2]);
        // Around the light: every face.
        assert!((0..6).all(|f| sphere_meets_face(l, f, Vec3::new(0.1, 0.0, 0.0), 1.0)));
        // Behind -Z, not +Z.
        assert!(!sphere_meets_face(l, 4, Vec3::new(0.0, 0.0, -5.0), 1.0));
        assert!(sphere_meets_face(l, 5, Vec3::new(0.0, 0.0, -5.0), 1.0));
    }
}
