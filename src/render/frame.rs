//! A compiled frame graph: its images on the GPU (allocated, or taken back from the
//! pool of an earlier build), its passes built, and the executor that records them:
//! before each pass one batched barrier derived from the uses it declared and the
//! state of each image; around each, a debug label and (optionally) a timestamp pair.

use std::cell::RefCell;
use std::rc::Rc;
use std::sync::Arc;

use ash::vk;

use super::graph::{FrameGraph, FramePlan, FrameSize, GraphImage, ImageHandle, ImageInfo, Lifetime, Use};
use super::names::ImageName;
use super::pass::{BuildBase, BuildCtx, ExternalImage, Pass, RecordCtx};
pub use super::resources::{FrameImage, FrameImages, LayerContents};
use crate::error::{Error, Result};
use crate::vk::sync::image_barrier;
use crate::vk::{commands, upload, Access, Device, Image, ImageDesc, ImageState, Timestamps};

/// What an image in the pool fits: its description, size and usage.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
struct PoolKey {
    info: ImageInfo,
    width: u32,
    height: u32,
    usage: vk::ImageUsageFlags,
}

/// Images kept between builds of the frame: transient ones to reuse where a new build
/// asks for the same description, persistent ones with their contents.
#[derive(Default)]
pub struct ImagePool {
    transient: Vec<(PoolKey, Image)>,
    persistent: Vec<(ImageName, PoolKey, Image, ImageState, LayerContents)>,
}

impl ImagePool {
    fn take_transient(&mut self, key: &PoolKey) -> Option<Image> {
        let i = self.transient.iter().position(|(k, _)| k == key)?;
        Some(self.transient.swap_remove(i).1)
    }

    fn take_persistent(&mut self, name: ImageName, key: &PoolKey) -> Option<(Image, ImageState, LayerContents)> {
        let i = self.persistent.iter().position(|(n, k, ..)| *n == name && k == key)?;
        let (_, _, image, state, contents) = self.persistent.swap_remove(i);
        Some((image, state, contents))
    }

    /// Frees what the last build did not take back.
    fn drop_unused(&mut self) {
        self.transient.clear();
        self.persistent.clear();
    }
}

/// A built pass with its declared uses.
struct CompiledPass {
    name: String,
    uses: Vec<(ImageHandle, Use)>,
    /// Left out of a resting view's frames (`GraphPass::moving_only`).
    moving_only: bool,
    pass: Box<dyn Pass>,
}

/// Which of its passes a frame runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameWork {
    /// Leave out the leading passes a resting view keeps from the frame before
    /// (`FramePlan::kept_at_rest`: G-buffer, shadows, lighting, pyramid).
    pub keep_view_invariant: bool,
    /// Run the passes after the history's (without, only what the next frames read
    /// is made: `FramePlan::history_passes`).
    pub output: bool,
}

/// The timestamp indices of one recorded pass.
#[derive(Clone, Debug)]
pub struct PassStamps {
    pub name: String,
    pub start: Option<u32>,
    pub end: Option<u32>,
}

/// What one recorded frame will report once its fence signals.
#[derive(Clone, Debug, Default)]
pub struct FrameStamps {
    pub frame_start: Option<u32>,
    pub frame_end: Option<u32>,
    pub passes: Vec<PassStamps>,
}

/// Per-pass and whole-frame GPU times of one frame, in milliseconds.
#[derive(Clone, Debug, Default)]
pub struct FrameTimings {
    /// (pass name, ms), in the order the passes ran; empty without per-pass stamps.
    pub passes: Vec<(String, f64)>,
    pub frame_ms: f64,
}

impl FrameStamps {
    /// Turns timestamp values (ns, by index) into milliseconds.
    pub fn resolve(&self, ns: &[f64]) -> FrameTimings {
        let at = |i: Option<u32>| i.and_then(|i| ns.get(i as usize)).copied();
        let span = |a: Option<u32>, b: Option<u32>| match (at(a), at(b)) {
            // Timestamps never run backwards on a conformant device; max guards the
            // report against a wrapped counter rather than printing a negative time.
            (Some(a), Some(b)) => Some(((b - a) / 1e6).max(0.0)),
            _ => None,
        };
        FrameTimings {
            passes: self.passes.iter().filter_map(|p| span(p.start, p.end).map(|ms| (p.name.clone(), ms))).collect(),
            frame_ms: span(self.frame_start, self.frame_end).unwrap_or(0.0),
        }
    }
}

/// The external image of one recorded frame and what it has been through.
pub struct ExternalTarget<'a> {
    pub image: ExternalImage,
    pub state: &'a mut ImageState,
}

/// A frame graph on the GPU.
pub struct Frame {
    pub plan: FramePlan,
    // Passes hold framebuffers and descriptor sets of the images: dropped first.
    passes: Vec<CompiledPass>,
    pub images: FrameImages,
    exports: Vec<(ImageHandle, Use)>,
}

impl Frame {
    /// Allocates the graph's images (taking back from `pool` what fits) and builds its
    /// passes. What the pool held and this frame did not take is freed.
    pub(crate) fn compile(
        graph: FrameGraph,
        base: &BuildBase<'_>,
        pool: &mut ImagePool,
        size: FrameSize,
    ) -> Result<Frame> {
        let plan = graph.plan();
        let FrameGraph { images: graph_images, passes, exports, .. } = graph;
        let mut usage = vec![vk::ImageUsageFlags::empty(); graph_images.len()];
        for (h, u) in passes.iter().flat_map(|p| p.uses.iter()).chain(exports.iter()) {
            usage[h.0] |= u.usage();
        }
        let device = base.device;
        let mut images = Vec::with_capacity(graph_images.len());
        for (GraphImage { name, info, lifetime }, mut usage) in graph_images.into_iter().zip(usage) {
            // Every image can be read back (tests, --output, eval).
            usage |= vk::ImageUsageFlags::TRANSFER_SRC;
            // Levels 1 and up are blitted from level 0 (vk::mips).
            if info.mips > 1 {
                usage |= vk::ImageUsageFlags::TRANSFER_DST;
            }
            match lifetime {
                Lifetime::Uploaded(_) => usage |= vk::ImageUsageFlags::TRANSFER_DST,
                Lifetime::Persistent => usage |= vk::ImageUsageFlags::TRANSFER_DST,
                _ => {}
            }
            let (w, h) = info.extent(size);
            let key = PoolKey { info, width: w, height: h, usage };
            let make = || {
                let mut desc = if info.array {
                    ImageDesc::new_array(name.name(), info.format, w, h, info.layers, usage)
                } else {
                    ImageDesc::new_2d(name.name(), info.format, w, h, usage)
                };
                desc.layer_views = info.layer_views;
                desc.mips = info.levels((w, h));
                Image::new(device, desc)
            };
            let nothing = LayerContents::default;
            let (image, state, contents) = match &lifetime {
                Lifetime::External => (None, ImageState::default(), nothing()),
                Lifetime::Transient | Lifetime::Scratch => {
                    let mut image = match pool.take_transient(&key) {
                        Some(i) => i,
                        None => make()?,
                    };
                    image.rename(name.name());
                    // A transient image's contents mean nothing at a frame's start.
                    (Some(image), ImageState::default(), nothing())
                }
                Lifetime::Persistent => match pool.take_persistent(name, &key) {
                    Some((image, state, contents)) => (Some(image), state, contents),
                    None => {
                        let image = make()?;
                        let state = clear(device, &image)?;
                        let layers = if info.array { info.layers as usize } else { 1 };
                        (Some(image), state, Rc::new(RefCell::new(vec![None; layers])))
                    }
                },
                Lifetime::Uploaded(bytes) => {
                    let image = make()?;
                    let state = upload::image(device, &image, &[bytes.as_ref().clone()])?;
                    (Some(image), state, nothing())
                }
            };
            images.push(FrameImage { name, info, lifetime, image, state, usage, contents });
        }
        pool.drop_unused();
        let images = FrameImages { images, size };
        let mut compiled = Vec::with_capacity(passes.len());
        {
            let ctx = BuildCtx { base: *base, images: &images };
            for p in passes {
                let pass = (p.factory)(&ctx).map_err(|e| match e {
                    Error::Vk { .. } | Error::Alloc { .. } | Error::Limit(_) => {
                        Error::Limit(format!("building pass {}: {e}", p.name))
                    }
                    other => other,
                })?;
                compiled.push(CompiledPass { name: p.name, uses: p.uses, moving_only: p.moving_only, pass });
            }
        }
        Ok(Frame { plan, passes: compiled, images, exports })
    }

    /// Gives the frame's images back to `pool` for the next build (the GPU must be done
    /// with them), leaving the frame without passes or images.
    pub(crate) fn release(&mut self, pool: &mut ImagePool) {
        // The passes' framebuffers and descriptor sets go before the images they view.
        self.passes.clear();
        self.exports.clear();
        for entry in std::mem::take(&mut self.images.images) {
            let Some(image) = entry.image else { continue };
            let (w, h) = (image.desc.width, image.desc.height);
            let key = PoolKey { info: entry.info, width: w, height: h, usage: entry.usage };
            match entry.lifetime {
                Lifetime::Transient | Lifetime::Scratch => pool.transient.push((key, image)),
                Lifetime::Persistent => pool.persistent.push((entry.name, key, image, entry.state, entry.contents)),
                Lifetime::Uploaded(_) | Lifetime::External => {}
            }
        }
    }

    /// Emits the barriers that bring `uses` about, in one batch.
    fn transition(
        &mut self,
        device: &Device,
        cmd: vk::CommandBuffer,
        uses: &[(ImageHandle, Use)],
        external: &mut Option<ExternalTarget<'_>>,
    ) {
        let mut barriers = Vec::new();
        for (h, u) in uses {
            let entry = &mut self.images.images[h.0];
            match (&entry.image, external.as_mut()) {
                (Some(image), _) => {
                    if let Some(t) = entry.state.transition(u.access(), u.discards()) {
                        barriers.push(image_barrier(image.raw, image.full_range(), &t));
                    }
                }
                (None, Some(ext)) => {
                    if let Some(t) = ext.state.transition(u.access(), u.discards()) {
                        barriers.push(image_barrier(ext.image.raw, color_range(), &t));
                    }
                }
                (None, None) => {}
            }
        }
        if !barriers.is_empty() {
            device.cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().image_memory_barriers(&barriers));
        }
    }

    /// Records the passes `work` asks for into `ctx.cmd`, then the exports; a resting
    /// view (`ctx.view_resting`) leaves out the passes that run only while it moves. A
    /// pass left out emits no barrier either: its images keep their contents and their
    /// state.
    pub fn record(
        &mut self,
        ctx: &RecordCtx<'_>,
        timestamps: &mut Timestamps,
        per_pass: bool,
        mut external: Option<ExternalTarget<'_>>,
        work: FrameWork,
    ) -> FrameStamps {
        let mut stamps = FrameStamps::default();
        timestamps.reset(ctx.cmd);
        stamps.frame_start = timestamps.write(ctx.cmd, vk::PipelineStageFlags2::TOP_OF_PIPE);
        let passes = std::mem::take(&mut self.passes);
        let first = if work.keep_view_invariant { self.plan.kept_at_rest } else { 0 };
        let end = if work.output { passes.len() } else { self.plan.history_passes };
        for p in passes.iter().take(end).skip(first).filter(|p| !(p.moving_only && ctx.view_resting)) {
            self.transition(ctx.device, ctx.cmd, &p.uses, &mut external);
            ctx.device.begin_label(ctx.cmd, &p.name);
            let start = if per_pass { timestamps.write(ctx.cmd, vk::PipelineStageFlags2::TOP_OF_PIPE) } else { None };
            p.pass.record(ctx);
            // The end stamp waits for all earlier work, so start..end is the pass's span.
            let end = if per_pass { timestamps.write(ctx.cmd, vk::PipelineStageFlags2::ALL_COMMANDS) } else { None };
            ctx.device.end_label(ctx.cmd);
            stamps.passes.push(PassStamps { name: p.name.clone(), start, end });
        }
        self.passes = passes;
        let exports = self.exports.clone();
        self.transition(ctx.device, ctx.cmd, &exports, &mut external);
        stamps.frame_end = timestamps.write(ctx.cmd, vk::PipelineStageFlags2::ALL_COMMANDS);
        stamps
    }

    /// Brings the image `name` to `access` outside the passes (read-backs).
    pub fn transition_image(&mut self, device: &Device, cmd: vk::CommandBuffer, name: ImageName, access: Access) {
        let Some(entry) = self.images.entry_mut(name) else { return };
        let Some(image) = &entry.image else { return };
        if let Some(t) = entry.state.transition(access, access.writes()) {
            let barriers = [image_barrier(image.raw, image.full_range(), &t)];
            device.cmd_pipeline_barrier2(cmd, &vk::DependencyInfo::default().image_memory_barriers(&barriers));
        }
    }

    /// The image named `name` with its description, if the frame has it.
    pub fn image(&self, name: ImageName) -> Option<(&Image, &ImageInfo)> {
        let h = self.images.find(name)?;
        let entry = &self.images.images[h.0];
        entry.image.as_ref().map(|i| (i, &entry.info))
    }

    /// Names of every image with an allocation, in graph order.
    pub fn image_names(&self) -> Vec<ImageName> {
        self.images.images.iter().filter(|i| i.image.is_some()).map(|i| i.name).collect()
    }
}

fn color_range() -> vk::ImageSubresourceRange {
    vk::ImageSubresourceRange {
        aspect_mask: vk::ImageAspectFlags::COLOR,
        base_mip_level: 0,
        level_count: 1,
        base_array_layer: 0,
        layer_count: 1,
    }
}

/// Clears a new persistent image to zero (a depth image to 1: nothing nearer than the
/// far end); returns its state after.
fn clear(device: &Arc<Device>, image: &Image) -> Result<ImageState> {
    let mut state = ImageState::default();
    commands::one_shot(device, &format!("clear {}", image.desc.name), |rec| {
        if let Some(t) = state.transition(Access::TransferDst, true) {
            rec.image_barriers(&[image_barrier(image.raw, image.full_range(), &t)]);
        }
        if crate::vk::resources::is_depth_format(image.desc.format) {
            rec.clear_depth_image(image.raw, image.full_range(), 1.0);
        } else {
            rec.clear_color_image(image.raw, image.full_range(), [0.0; 4]);
        }
        Ok(())
    })?;
    Ok(state)
}
