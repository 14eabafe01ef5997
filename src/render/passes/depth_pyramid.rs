//! Depth pyramid pass: the far field of the occluder test (Scalable Ambient Obscurance,
//! McGuire, Mara and Luebke, HPG 2012).

use ash::vk;

use super::gbuffer::Gbuffer;
use super::{BuildCtx, FullscreenPipeline, Pass, RecordCtx};
use crate::error::Result;
use crate::shaders::DepthPyramidFragInputs;
use crate::render::graph::{FrameGraph, ImageHandle, ImageInfo, ImageSize};
use crate::render::interface::spec;
use crate::render::names::{ImageName, PassName};
use crate::vk::mips;

/// The pass's name in the frame graph.
pub const NAME: PassName = PassName("depth_pyramid");

/// Levels of the pyramid at most: level 5 is 1/32 of the frame (40×23 at 1280×720),
/// where SAO stops too; a tap farther than 16·2⁵ pixels reads it.
pub const MAX_LEVELS: u32 = 6;

/// Packs what the occluder test of equations 2 and 3 reads at a pixel — front depth,
/// its change across one pixel, back-face depth — into one texel of level 0 (of level 1,
/// the image's first, at half resolution: see `add`), then makes the coarser levels
/// from it. Each texel of level k is one texel of its 2×2 block in level k − 1, chosen
/// on SAO's rotated grid (`glsl/depth_pyramid_level.frag`): a coarse level holds real
/// surface depths, never an average of a near and a far one, and its texels sit on
/// average at the centres of the blocks they stand for. (A nearest-texel blit keeps the
/// same corner of every block: level k's texels then sit up to 2^k − 1 pixels off, all
/// in one direction, a bias the frames cannot average out.) The DO pass and the bounce read a tap at the level
/// its screen distance from P asks for
/// (`glsl/common/occlusion.glsl`): taps near P at full resolution (contact detail),
/// distant ones from a small level that stays in the cache, so a room-scale r_max and
/// several points per direction cost about what a local radius did. One fetch per tap
/// instead of two (front, back) at every level.
///
/// - Reads: `view_depth`, `backface_depth` (when depth peeling is on).
/// - Writes: `depth_pyramid` (RGBA32F, a 2D array: layer 0, r: front depth, g: its
///   change across one level-0 pixel, b: back-face depth; `levels` mip levels; with a
///   wide view, layer 1 is that pass's, written after this one).
pub struct DepthPyramidPass {
    fullscreen: FullscreenPipeline,
    chain: mips::ShaderChain,
}

/// Adds the pyramid pass with up to `levels` levels of the full chain (1: level 0 alone,
/// the full-resolution test); returns the pyramid. With `half_base` (half resolution and
/// the far field) the image leaves level 0 out and starts at level 1, half-sized: a
/// half-resolution DO texel stands for its 2×2 block, and its taps near P read level 1
/// at no measured cost in error (FLIP at the defaults within 0.001 of level 0's on all
/// eight references), so level 0 would be written every frame for nothing.
pub fn add(
    graph: &mut FrameGraph,
    g: &Gbuffer,
    backface: Option<ImageHandle>,
    levels: u32,
    half_base: bool,
    wide_view: bool,
) -> ImageHandle {
    // fp32: the depths are compared with a tolerance of 1e-4 of the depth.
    let format = vk::Format::R32G32B32A32_SFLOAT;
    let levels = levels.clamp(1, MAX_LEVELS);
    let info = if half_base && levels > 1 {
        ImageInfo::half_screen(format).with_mips(levels - 1)
    } else {
        ImageInfo::screen(format).with_mips(levels)
    };
    // Layer 1 holds the wide view's depths (src/render/passes/wide_view.rs): in the same
    // image, one fetch serves a tap on either side of the frame's border (lavapipe runs
    // both sides of a divergent branch, fetches included: a second image made the DO
    // pass 1.5x as costly, against 1.09x without its fetch).
    let info = ImageInfo { layers: if wide_view { 2 } else { 1 }, array: true, layer_views: wide_view, ..info };
    let pyramid = graph.create(ImageName::DEPTH_PYRAMID, info);
    // Without depth peeling the view depth stands in for the back face; the shader's
    // USE_BACKFACE constant then never reads it.
    let inputs =
        DepthPyramidFragInputs { view_depth: g.view_depth, backface_depth: backface.unwrap_or(g.view_depth) }.in_order();
    let mut pass = graph.pass(NAME).read(g.view_depth);
    if let Some(b) = backface {
        pass = pass.read(b);
    }
    pass.write(pyramid).build(move |ctx| Ok(Box::new(DepthPyramidPass::new(ctx, &inputs, pyramid)?)));
    pyramid
}

impl DepthPyramidPass {
    pub fn new(ctx: &BuildCtx<'_>, inputs: &[ImageHandle; 2], pyramid: ImageHandle) -> Result<DepthPyramidPass> {
        // The guard band too: the occluder test reads it.
        let fullscreen = FullscreenPipeline::new(
            ctx,
            "depth_pyramid",
            crate::shaders::DEPTH_PYRAMID_FRAG,
            inputs,
            &[pyramid],
            0,
            &[(spec::PYRAMID_HALF_BASE, half_base(ctx, pyramid) as u32)],
        )?
        .whole_frame();
        // The coarser levels of layer 0 only: the wide view (layer 1) is read at level 0.
        let chain = mips::ShaderChain::new(
            ctx.device,
            ctx.frame_layout,
            ctx.image(pyramid),
            0,
            crate::shaders::FULLSCREEN_VERT,
            crate::shaders::DEPTH_PYRAMID_LEVEL_FRAG,
            ctx.nearest.raw,
            "depth_pyramid levels",
        )?;
        Ok(DepthPyramidPass { fullscreen, chain })
    }
}

/// Whether `pyramid` starts at level 1 (the PYRAMID_HALF_BASE constant of the passes
/// that read it).
pub fn half_base(ctx: &BuildCtx<'_>, pyramid: ImageHandle) -> bool {
    ctx.images.info(pyramid).size == ImageSize::HalfScreen
}

/// Whether `pyramid` holds a wide view in its layer 1 (the WIDE_VIEW constant).
pub fn has_wide_view(ctx: &BuildCtx<'_>, pyramid: ImageHandle) -> bool {
    ctx.images.info(pyramid).layers > 1
}

impl Pass for DepthPyramidPass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        self.fullscreen.record(ctx, None);
        self.chain.record(ctx.device, ctx.cmd, ctx.frame_set);
    }
}
