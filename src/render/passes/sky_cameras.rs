//! Sky-camera pass: the scene's depth from S×S directions, for world-space sky
//! visibility (the report's "additional cameras", §1.2.2, placed where the sky is).

use ash::vk;
use std::cell::Cell;

use super::{BuildCtx, DepthShaders, MeshDesc, MeshPipeline, Pass, RecordCtx};
use crate::error::Result;
use crate::render::graph::{FrameGraph, ImageHandle, ImageInfo, Use};
use crate::render::names::{ImageName, PassName};
use crate::render::resources::LayerContents;

/// The pass's name in the frame graph.
pub const NAME: PassName = PassName("sky_cameras");

/// Renders the scene's depth into one orthographic view per sky direction: the S×S
/// cell centres of an octahedral map of the sphere (`glsl/common/sky_cameras.glsl`),
/// each framing the sphere around the scene's bounds at every turn of the main model.
/// DO tests each of its directions against the camera nearest it (a point is open to
/// the sky only if nothing stands between it and the sky there), so that occluders no
/// view of the eye contains (a roof over the camera, the walls behind it) still hide
/// the sky; AO and GTAO multiply their screen-space visibility by the same cameras'
/// cosine-weighted visibility.
///
/// - Reads: nothing but the scene.
/// - Writes: `sky_cameras` (S² layers of `size`² D16 texels), a persistent image drawn
///   again only when what it shows may have changed: a turn of the main model, or a new
///   image (the first build, a new S or size). A rebuild of the frame that keeps the
///   image (a change of mode, of the bounce, of the sample count) keeps its views: the
///   rotation each was drawn with goes with the image (`LayerContents`). While the
///   model keeps turning (a new rotation every frame: the viewer's R key) a frame
///   redraws `VIEWS_WHILE_TURNING` of the views, the most out of date first, and the
///   first frame at rest redraws the rest, so that a turning model costs a sixteenth
///   of the views per frame and a model at rest is exact.
pub struct SkyCamerasPass {
    meshes: MeshPipeline,
    /// The main model's rotation (its bits) each view was last drawn with: the image's
    /// own record, kept with it across rebuilds.
    drawn_for: LayerContents,
    /// The rotation of the frame before.
    last_rotation: Cell<Option<u32>>,
    /// Where the next partial redraw starts.
    cursor: Cell<usize>,
}

/// Triangles the sky cameras may draw over all their views (each mesh's proxy times S²):
/// about 3 s on lavapipe. A scene beyond it (a mesh of ten million triangles, which has
/// no proxy) is built without them, the reason in the plan, rather than stalling its
/// first frame for minutes; fewer cameras bring it under.
pub const MAX_TRIANGLES: u64 = 1 << 26;

/// Views a frame redraws while the main model turns: lavapipe draws the default scene's
/// 256 in 0.9 s, 16 in about 60 ms.
pub const VIEWS_WHILE_TURNING: usize = 16;

/// Adds the sky-camera pass: `side`² cameras of `size`² texels; returns the layered
/// depth image.
pub fn add(graph: &mut FrameGraph, side: u32, size: u32) -> ImageHandle {
    // 16 bits: the depth is linear across the scene's bounding sphere, so a scene 100
    // units across resolves 1.5 mm, far below a texel's width; half the memory of D32.
    let info = ImageInfo::fixed_array(vk::Format::D16_UNORM, size, size, side * side).with_layer_views();
    let depths = graph.persistent(ImageName::SKY_CAMERAS, info);
    graph
        .pass(NAME)
        .uses(depths, Use::DepthKeep)
        .build(move |ctx| Ok(Box::new(SkyCamerasPass::new(ctx, depths)?)));
    depths
}

impl SkyCamerasPass {
    pub fn new(ctx: &BuildCtx<'_>, depths: ImageHandle) -> Result<SkyCamerasPass> {
        let image = ctx.image(depths);
        let framebuffers: Vec<Vec<vk::ImageView>> = image.layer_views.iter().map(|v| vec![*v]).collect();
        let shaders = DepthShaders::choose(
            ctx,
            (crate::shaders::SKY_CAMERA_VERT, None),
            (crate::shaders::SKY_CAMERA_MASKED_VERT, crate::shaders::SKY_CAMERA_MASKED_FRAG),
        );
        let meshes = MeshPipeline::new(
            ctx,
            &MeshDesc {
                name: "sky_cameras",
                vertex_spirv: shaders.vertex,
                fragment_spirv: shaders.fragment,
                colors: &[],
                depth_format: Some(ctx.format(depths)),
                reversed_depth: false,
                blend: crate::vk::Blend::None,
                framebuffers: &framebuffers,
                extent: image.extent(),
                // Both sides: a roof is a roof seen from above or below.
                cull: vk::CullModeFlags::NONE,
                textured: shaders.textured,
                depth_bias: None,
                position_only: shaders.position_only,
                // Each mesh's coarse proxy (within 0.1 % of its extent, a quarter of a
                // texel at the default 256 texels across the scene): the bunny's 70k
                // triangles, drawn 256 times, cost lavapipe 2.8 s at load.
                triangles: crate::render::geometry::Triangles::DepthProxy,
            },
        )?;
        let drawn_for = ctx.contents(depths);
        debug_assert_eq!(drawn_for.borrow().len(), meshes.views(), "a record per layer");
        Ok(SkyCamerasPass {
            meshes,
            drawn_for,
            last_rotation: Cell::new(None),
            cursor: Cell::new(0),
        })
    }
}

impl Pass for SkyCamerasPass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        // Kept depths of the same main-model rotation: nothing to draw (the executor's
        // barrier keeps their contents).
        let key = ctx.settings.main_rotation.to_bits();
        let mut drawn_for = self.drawn_for.borrow_mut();
        let views = drawn_for.len();
        let stale: Vec<usize> = (0..views).filter(|v| drawn_for[*v] != Some(key)).collect();
        if stale.is_empty() {
            self.last_rotation.set(Some(key));
            return;
        }
        // Turning: the rotation changed since the frame before, and the views hold some
        // rotation already (a first frame draws them all).
        let turning = self.last_rotation.get().is_some_and(|last| last != key) && drawn_for.iter().all(|d| d.is_some());
        self.last_rotation.set(Some(key));
        let chosen: Vec<usize> = if turning {
            // The next views in turn from the cursor: each is at most S² / 16 frames old.
            let start = self.cursor.get();
            let chosen = (0..VIEWS_WHILE_TURNING.min(views)).map(|k| (start + k) % views).collect();
            self.cursor.set((start + VIEWS_WHILE_TURNING) % views);
            chosen
        } else {
            stale
        };
        // One render pass per layer; each writes its own layer, so they need no barriers
        // between them. Every mesh lies inside every camera's view.
        for view in &chosen {
            self.meshes.record(ctx, *view, *view as u32, &|_| true);
            drawn_for[*view] = Some(key);
        }
        let drawn = &ctx.views_drawn.sky_cameras;
        drawn.set(drawn.get() + chosen.len() as u64);
    }
}
