//! Temporal accumulation: this frame's DO ratio and L_ind blended with the
//! reprojected history, which a copy pass then keeps for the next frame.

use ash::vk;

use super::gbuffer::Gbuffer;
use super::{BuildCtx, FullscreenPipeline, Pass, RecordCtx};
use crate::error::Result;
use crate::shaders::TemporalFragInputs;
use crate::render::graph::{FrameGraph, ImageHandle, ImageInfo, Use};
use crate::render::interface::spec;
use crate::render::names::{ImageName, PassName};

/// The temporal pass's name in the frame graph.
pub const NAME: PassName = PassName("temporal");
/// The copy of the accumulated images into the history for the next frame.
pub const HISTORY_COPY: PassName = PassName("history_copy");

/// Blends the DO ratio (and L_ind) of this frame with the last frame's, reprojected
/// through the previous view-projection: the history of a pixel is dropped where the
/// previous frame showed another surface there (depth within 2 %, normal within 25°),
/// clamped to this frame's 3×3 neighbourhood while the view moves, and weighted
/// 1/(n + 1) for n frames of history, at least
/// 1/`accumulate`. With the pattern moving within its strata every frame
/// (`samples.rs` `Spread::Lattice`, uploaded by the `sample_pattern` pass), a resting view
/// converges to the mean over `accumulate` patterns. See
/// `glsl/temporal.frag`. A resting view (the last frame's view-projection, with
/// history) has a pipeline of its own: each texel's history is its own, so it blends
/// without reprojecting, testing or clamping, and reads no G-buffer; so has a history's
/// first frame, which the history becomes. Where the DO pass
/// writes the ratio alone (no bounce) it makes that blend itself ([`History`]),
/// and resting frames leave this pass out.
///
/// - Reads: `view_depth`, `normal`, `do_ratio`, `lind_raw` (with the bounce; at half
///   resolution `do_ratio_half`, `lind_half`), the history (`history_ratio`,
///   `history_lind`, `history_meta`, `history_moments`: persistent, half-sized at half
///   resolution).
/// - Writes: `do_ratio_accumulated`, `lind_accumulated`, `history_meta_next` (view
///   depth, history length, world normal), `do_ratio_moments` (the ratio's second
///   moment, and the variance of its accumulated mean that guides the blur).
pub struct TemporalPass {
    /// Reprojecting and clamping (the view moved), blending in place (a resting view;
    /// none where another pass blends at rest), and keeping the frame as a history one
    /// frame long (the history starts: `RecordCtx::history_fresh`).
    moving: FullscreenPipeline,
    resting: Option<FullscreenPipeline>,
    fresh: FullscreenPipeline,
}

/// The accumulated images (what the blur and accumulate read instead of the raw ones).
#[derive(Clone, Copy, Debug)]
pub struct Accumulated {
    pub ratio: ImageHandle,
    pub lind: Option<ImageHandle>,
    /// The variance of the accumulated ratio's luminance in y (`glsl/temporal.frag`):
    /// the blur's guide.
    pub moments: ImageHandle,
}

const HISTORY_RATIO: ImageName = ImageName("history_ratio");
const HISTORY_LIND: ImageName = ImageName("history_lind");
/// The history's depth, length and normal.
const HISTORY_META: ImageName = ImageName("history_meta");
/// The accumulated DO ratio, what the blur reads instead of the raw one.
pub const RATIO_ACCUMULATED: ImageName = ImageName("do_ratio_accumulated");
pub const LIND_ACCUMULATED: ImageName = ImageName("lind_accumulated");
const META_NEXT: ImageName = ImageName("history_meta_next");
/// The second moment of the ratio's luminance and the variance of its accumulated mean.
pub const HISTORY_MOMENTS: ImageName = ImageName("history_moments");
const MOMENTS: ImageName = ImageName("do_ratio_moments");

/// The history and the accumulated images, made before the passes that fill them. A
/// resting view's blend may be made by the DO pass as it writes the frame's ratio
/// (`SsdoConfig::resting_blend`, `glsl/common/history.glsl`, the `ssdo_resting.frag` variant of `glsl/ssdo.glsl`):
/// it then reads `kept` after its own inputs and writes `accumulated` after the ratio,
/// and the temporal pass is left out of the resting frames; while the view moves the DO
/// pass's own pipeline runs and the temporal pass makes them.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct History {
    /// Persistent: `history_ratio`, `history_lind`, `history_meta`, `history_moments`
    /// (`glsl/common/history.glsl` binds them in this order).
    pub kept: [ImageHandle; 4],
    /// This frame's: `do_ratio_accumulated`, `lind_accumulated`, `history_meta_next`,
    /// `do_ratio_moments` (the temporal pass's attachments, in this order).
    pub accumulated: [ImageHandle; 4],
    pub half_resolution: bool,
}

/// Makes the history (persistent) and the accumulated images. With `half_resolution`
/// they are half-sized, as DO's and the bounce's texels: the blur and the accumulate
/// pass's upsample then run as they do without accumulation.
pub fn history(graph: &mut FrameGraph, half_resolution: bool) -> History {
    let size = if half_resolution { ImageInfo::half_screen } else { ImageInfo::screen };
    // fp32: the history is blended with each frame's 1/n and stored back every frame.
    // Vulkan lets a conversion to a narrower float round to either neighbour (the spec's
    // floating-point conversions); lavapipe's half rounds toward zero, so in RGBA16F each
    // frame lost half a unit in the last place and the running mean settled below its
    // frames' mean by up to the cap's count of them: 0.8% of the bunny floor's DO ratio
    // at 64 frames, and 128 frames of 8x8 directions scored worse than one
    // (tests/temporal.rs the_history_is_the_mean_of_its_frames). The accumulated outputs
    // share the format: the history copy is a copy of them.
    let radiance = || size(vk::Format::R32G32B32A32_SFLOAT);
    // fp32: a view depth may exceed half precision's 65504.
    let meta = || size(vk::Format::R32G32B32A32_SFLOAT);
    // fp32: the variance is the difference of two near-equal moments.
    let moments = || size(vk::Format::R32G32_SFLOAT);
    let kept = [
        graph.persistent(HISTORY_RATIO, radiance()),
        graph.persistent(HISTORY_LIND, radiance()),
        graph.persistent(HISTORY_META, meta()),
        graph.persistent(HISTORY_MOMENTS, moments()),
    ];
    let accumulated = [
        graph.create(RATIO_ACCUMULATED, radiance()),
        graph.create(LIND_ACCUMULATED, radiance()),
        graph.create(META_NEXT, meta()),
        graph.create(MOMENTS, moments()),
    ];
    History { kept, accumulated, half_resolution }
}

/// Adds the temporal pass and the history copy to `history`; returns the accumulated
/// images. `blended_at_rest`: the DO pass that wrote `ratio` was given `history` and
/// makes a resting view's blend itself, so the temporal pass runs
/// only while the view moves.
pub fn add(
    graph: &mut FrameGraph,
    g: &Gbuffer,
    history: History,
    ratio: ImageHandle,
    lind: Option<ImageHandle>,
    blended_at_rest: bool,
) -> Accumulated {
    let half_resolution = history.half_resolution;
    let [history_ratio, history_lind, history_meta, history_moments] = history.kept;
    let [ratio_out, lind_out, meta_out, moments_out] = history.accumulated;
    let inputs = TemporalFragInputs {
        view_depth: g.view_depth,
        normals: g.normal,
        current_ratio: ratio,
        current_lind: lind.unwrap_or(ratio),
        history_ratio,
        history_lind,
        history_meta,
        history_moments,
    }
    .in_order();
    let outputs = history.accumulated;
    let indirect = lind.is_some();
    let pass = graph.pass(NAME).reads(&inputs).writes(&outputs);
    let pass = if blended_at_rest { pass.only_while_moving() } else { pass };
    pass.build(move |ctx| {
        Ok(Box::new(TemporalPass::new(ctx, &inputs, &outputs, indirect, half_resolution, !blended_at_rest)?))
    });
    let pairs = [
        (ratio_out, history_ratio),
        (lind_out, history_lind),
        (meta_out, history_meta),
        (moments_out, history_moments),
    ];
    let mut copy = graph.pass(HISTORY_COPY);
    for (from, to) in pairs {
        copy = copy.uses(from, Use::TransferSrc).uses(to, Use::TransferDst);
    }
    copy.build(move |ctx| {
        let raw = |h: ImageHandle| ctx.image(h).raw;
        let area = if half_resolution { ctx.images.half_visible_rect() } else { ctx.images.visible_rect() };
        Ok(Box::new(HistoryCopyPass { pairs: pairs.map(|(a, b)| (raw(a), raw(b))), area }))
    });
    Accumulated { ratio: ratio_out, lind: indirect.then_some(lind_out), moments: moments_out }
}

impl TemporalPass {
    pub fn new(
        ctx: &BuildCtx<'_>,
        inputs: &[ImageHandle; 8],
        outputs: &[ImageHandle; 4],
        indirect: bool,
        half_resolution: bool,
        resting: bool,
    ) -> Result<TemporalPass> {
        let pipeline = |moving: bool, fresh: bool| {
            FullscreenPipeline::new(
                ctx,
                "temporal",
                crate::shaders::TEMPORAL_FRAG,
                inputs,
                outputs,
                0,
                &[
                    (spec::HAS_INDIRECT, indirect as u32),
                    (spec::HALF_RESOLUTION, half_resolution as u32),
                    (spec::MOVING_VIEW, moving as u32),
                    (spec::FRESH_HISTORY, fresh as u32),
                ],
            )
        };
        // Without a resting pipeline (another pass blends at rest), a resting frame
        // leaves the pass out.
        Ok(TemporalPass {
            moving: pipeline(true, false)?,
            resting: if resting { Some(pipeline(false, false)?) } else { None },
            fresh: pipeline(true, true)?,
        })
    }
}

impl Pass for TemporalPass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        let pipeline = match &self.resting {
            _ if ctx.history_fresh => &self.fresh,
            Some(resting) if ctx.view_resting => resting,
            _ => &self.moving,
        };
        pipeline.record(ctx, None);
    }
}

/// Keeps this frame's accumulated images as the next frame's history: a copy of their
/// visible part, or the half-sized texels standing for it (the history is read there
/// only).
pub struct HistoryCopyPass {
    pairs: [(vk::Image, vk::Image); 4],
    area: vk::Rect2D,
}

impl Pass for HistoryCopyPass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        let layers = vk::ImageSubresourceLayers {
            aspect_mask: vk::ImageAspectFlags::COLOR,
            mip_level: 0,
            base_array_layer: 0,
            layer_count: 1,
        };
        let offset = vk::Offset3D { x: self.area.offset.x, y: self.area.offset.y, z: 0 };
        let region = vk::ImageCopy {
            src_subresource: layers,
            src_offset: offset,
            dst_subresource: layers,
            dst_offset: offset,
            extent: vk::Extent3D { width: self.area.extent.width, height: self.area.extent.height, depth: 1 },
        };
        for (from, to) in self.pairs {
            ctx.rec.copy_image(from, to, &[region]);
        }
    }
}
