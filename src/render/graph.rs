//! The frame graph: images are handles, passes declare what they do with them.
//!
//! A pass is added by a function that takes the handles it reads and returns the
//! handles it writes (kajiya's `rg`, screen-13's render graph): it creates its output
//! images from a description ([`ImageInfo`]), declares each access ([`Use`]), and hands
//! the graph a factory that builds the pass's pipelines once the images exist. Nothing
//! here touches the GPU: [`FrameGraph::plan`] describes the frame for `ssdo passes`,
//! and [`super::frame::Frame::compile`] allocates (or reuses) the images and builds the
//! passes. Barriers, debug labels and timestamps come from the declared uses alone.

use std::sync::Arc;

use ash::vk;

use super::names::ImageName;
use super::passes::{BuildCtx, Pass};
use crate::error::Result;
use crate::vk::Access;

/// An image of one frame graph.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ImageHandle(pub(crate) usize);

/// The size of a frame: the visible image and the guard band around it, `guard`
/// pixels on each side, that the G-buffer covers so that the screen-space passes find
/// occluders just outside the view.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameSize {
    pub width: u32,
    pub height: u32,
    pub guard: u32,
}

impl FrameSize {
    /// A frame of `width`×`height` with a guard band of `fraction` of the height on each
    /// side (rounded to whole pixels).
    pub fn new(width: u32, height: u32, fraction: f32) -> FrameSize {
        // The settings keep the fraction in 0..=0.5; the product is a few thousand at most.
        let guard = (fraction.clamp(0.0, 0.5) * height as f32).round() as u32;
        FrameSize { width, height, guard }
    }

    /// Width and height of the rendered area, guard band included.
    pub fn render(&self) -> (u32, u32) {
        (self.width + 2 * self.guard, self.height + 2 * self.guard)
    }
}

/// How large an image is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ImageSize {
    /// The size of the frame with its guard band (follows the window). Only the
    /// G-buffer passes fill the band; the others write the visible part.
    Screen,
    /// The visible part of the frame (what is shown and presented).
    Visible,
    /// Half the width and height of `Screen`, rounded up: texel (x, y) stands for the
    /// frame's pixel (2x, 2y). Passes write the half of the visible part.
    HalfScreen,
    /// A size of its own (shadow maps, the sample tile).
    Fixed { width: u32, height: u32 },
}

/// What an image is: everything its allocation depends on but the usage.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ImageInfo {
    pub format: vk::Format,
    pub size: ImageSize,
    pub layers: u32,
    /// Viewed as a 2D array (sampler2DArray), whatever its layer count.
    pub array: bool,
    /// One view per layer besides the whole (layered render targets: cube faces).
    pub layer_views: bool,
    /// Mip levels at most (fewer where the image is smaller than 2^(mips-1) texels).
    /// A pass writing the image renders level 0 and makes the others from it.
    pub mips: u32,
}

impl ImageInfo {
    /// A frame-sized 2D image.
    pub fn screen(format: vk::Format) -> ImageInfo {
        ImageInfo { format, size: ImageSize::Screen, layers: 1, array: false, layer_views: false, mips: 1 }
    }

    /// A `width`×`height` 2D array of `layers` layers.
    pub fn fixed_array(format: vk::Format, width: u32, height: u32, layers: u32) -> ImageInfo {
        ImageInfo {
            format,
            size: ImageSize::Fixed { width, height },
            layers: layers.max(1),
            array: true,
            layer_views: false,
            mips: 1,
        }
    }

    /// The same with up to `mips` mip levels.
    pub fn with_mips(mut self, mips: u32) -> ImageInfo {
        self.mips = mips.max(1);
        self
    }

    /// The mip levels of an image of `width`×`height`: down to 1×1 at most.
    pub fn levels(&self, (width, height): (u32, u32)) -> u32 {
        let full = 32 - width.max(height).max(1).leading_zeros();
        self.mips.min(full)
    }

    /// The same with a view of every layer.
    pub fn with_layer_views(mut self) -> ImageInfo {
        self.layer_views = true;
        self
    }

    /// A 2D image of half the frame's width and height.
    pub fn half_screen(format: vk::Format) -> ImageInfo {
        ImageInfo { size: ImageSize::HalfScreen, ..ImageInfo::screen(format) }
    }

    /// A 2D image of the visible part of the frame.
    pub fn visible(format: vk::Format) -> ImageInfo {
        ImageInfo { size: ImageSize::Visible, ..ImageInfo::screen(format) }
    }

    /// Width and height in a frame of `frame`.
    pub fn extent(&self, frame: FrameSize) -> (u32, u32) {
        match self.size {
            ImageSize::Screen => frame.render(),
            ImageSize::Visible => (frame.width, frame.height),
            ImageSize::HalfScreen => {
                let (w, h) = frame.render();
                (w.div_ceil(2), h.div_ceil(2))
            }
            ImageSize::Fixed { width, height } => (width, height),
        }
    }

    /// Bytes of the image in a frame of `frame`.
    pub fn bytes(&self, frame: FrameSize) -> u64 {
        let (w, h) = self.extent(frame);
        let texels: u64 = (0..self.levels((w, h))).map(|l| (w >> l).max(1) as u64 * (h >> l).max(1) as u64).sum();
        texels * self.layers as u64 * crate::vk::resources::texel_bytes(self.format)
    }
}

/// How long an image lives.
#[derive(Clone, Debug)]
pub enum Lifetime {
    /// Made for the frame; its contents mean nothing before its first write in a frame.
    /// Rebuilds reuse a transient image whose description and usage still fit.
    Transient,
    /// Shared by several passes of one frame that use it one after another (the
    /// half-way result of each separable blur): one image for all of them.
    Scratch,
    /// Kept across frames and across rebuilds that keep its description (history for
    /// temporal accumulation); cleared to zero when it is first made.
    Persistent,
    /// Filled from the host once, when the frame is built (the sample directions).
    Uploaded(Arc<Vec<u8>>),
    /// Supplied from outside for each frame (the swapchain image being presented).
    External,
}

impl Lifetime {
    /// A word for listings.
    pub fn word(&self) -> &'static str {
        match self {
            Lifetime::Transient => "transient",
            Lifetime::Scratch => "scratch",
            Lifetime::Persistent => "persistent",
            Lifetime::Uploaded(_) => "uploaded",
            Lifetime::External => "external",
        }
    }
}

/// What a pass does with an image.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Use {
    /// Sampled or fetched in the fragment shader.
    Sampled,
    /// Written as a colour attachment, all of it: the old contents are dropped.
    ColorWrite,
    /// Written and tested as a depth attachment, cleared first.
    DepthWrite,
    /// The same by a pass that may draw nothing in a frame: the old contents are kept
    /// until it draws (a cache such as the shadow maps of a static scene).
    DepthKeep,
    /// Read-modify-write as a colour attachment: the old contents are kept (loaded).
    ColorReadWrite,
    /// Source of a copy or blit.
    TransferSrc,
    /// Destination of a copy or blit, all of it.
    TransferDst,
    /// Destination of a copy or blit of part of it: the rest is kept (the viewer's split
    /// screen, where two frames fill one swapchain image).
    TransferDstPart,
    /// Handed to the presentation engine (an export, after the last pass).
    Present,
}

impl Use {
    /// The access intent the executor synchronises.
    pub fn access(self) -> Access {
        match self {
            Use::Sampled => Access::FragmentSampled,
            Use::ColorWrite | Use::ColorReadWrite => Access::ColorWrite,
            Use::DepthWrite | Use::DepthKeep => Access::DepthWrite,
            Use::TransferSrc => Access::TransferSrc,
            Use::TransferDst | Use::TransferDstPart => Access::TransferDst,
            Use::Present => Access::Present,
        }
    }

    /// Whether the use overwrites the whole image (so the old contents may go).
    pub fn discards(self) -> bool {
        matches!(self, Use::ColorWrite | Use::DepthWrite | Use::TransferDst)
    }

    /// Whether the use writes the image.
    pub fn writes(self) -> bool {
        matches!(
            self,
            Use::ColorWrite
                | Use::DepthWrite
                | Use::DepthKeep
                | Use::ColorReadWrite
                | Use::TransferDst
                | Use::TransferDstPart
        )
    }

    /// Whether the use reads the image.
    pub fn reads(self) -> bool {
        matches!(self, Use::Sampled | Use::ColorReadWrite | Use::TransferSrc)
    }

    /// The image usage the access needs.
    pub fn usage(self) -> vk::ImageUsageFlags {
        match self {
            Use::Sampled => vk::ImageUsageFlags::SAMPLED,
            Use::ColorWrite | Use::ColorReadWrite => vk::ImageUsageFlags::COLOR_ATTACHMENT,
            Use::DepthWrite | Use::DepthKeep => vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
            Use::TransferSrc => vk::ImageUsageFlags::TRANSFER_SRC,
            Use::TransferDst | Use::TransferDstPart => vk::ImageUsageFlags::TRANSFER_DST,
            Use::Present => vk::ImageUsageFlags::empty(),
        }
    }
}

/// Builds a pass's GPU objects once its images exist.
pub type PassFactory = Box<dyn FnOnce(&BuildCtx<'_>) -> Result<Box<dyn Pass>>>;

/// One image of the graph.
#[derive(Clone, Debug)]
pub struct GraphImage {
    pub name: ImageName,
    pub info: ImageInfo,
    pub lifetime: Lifetime,
}

/// One pass of the graph.
pub struct GraphPass {
    pub name: String,
    pub uses: Vec<(ImageHandle, Use)>,
    /// Run only in frames whose view moved (or that have no history): a resting view's
    /// frame leaves the pass out, because another pass does its work at rest.
    pub moving_only: bool,
    pub(crate) factory: PassFactory,
}

/// A pass the scene or settings do not need, and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LeftOut {
    pub name: String,
    pub reason: String,
}

/// The frame being declared.
#[derive(Default)]
pub struct FrameGraph {
    pub(crate) images: Vec<GraphImage>,
    pub(crate) passes: Vec<GraphPass>,
    pub(crate) left_out: Vec<LeftOut>,
    /// Uses after the last pass (the swapchain image handed to present).
    pub(crate) exports: Vec<(ImageHandle, Use)>,
    /// The leading passes whose outputs depend on the scene, the view and the settings
    /// only (`view_invariant_so_far`).
    pub(crate) view_invariant: usize,
}

impl FrameGraph {
    pub fn new() -> FrameGraph {
        FrameGraph::default()
    }

    fn add_image(&mut self, name: ImageName, info: ImageInfo, lifetime: Lifetime) -> ImageHandle {
        assert!(self.find(name).is_none(), "the frame graph already has an image named {name}");
        self.images.push(GraphImage { name, info, lifetime });
        ImageHandle(self.images.len() - 1)
    }

    /// A transient image for this frame.
    pub fn create(&mut self, name: ImageName, info: ImageInfo) -> ImageHandle {
        self.add_image(name, info, Lifetime::Transient)
    }

    /// The scratch image `name`: the same handle for every caller asking with the same
    /// description, so passes that run one after another share one image.
    pub fn scratch(&mut self, name: ImageName, info: ImageInfo) -> ImageHandle {
        match self.find(name) {
            Some(h) => {
                let existing = &self.images[h.0];
                assert!(
                    matches!(existing.lifetime, Lifetime::Scratch) && existing.info == info,
                    "scratch image {name} asked for with another description"
                );
                h
            }
            None => self.add_image(name, info, Lifetime::Scratch),
        }
    }

    /// The persistent image `name`: its contents survive frames and rebuilds that keep
    /// its description. A new one is cleared to zero (a depth image to 1, the far end).
    pub fn persistent(&mut self, name: ImageName, info: ImageInfo) -> ImageHandle {
        self.add_image(name, info, Lifetime::Persistent)
    }

    /// An image filled once from `bytes` (every layer, tightly packed) when the frame is
    /// built.
    pub fn upload(&mut self, name: ImageName, info: ImageInfo, bytes: Vec<u8>) -> ImageHandle {
        self.add_image(name, info, Lifetime::Uploaded(Arc::new(bytes)))
    }

    /// An image supplied for each frame from outside (the swapchain image).
    pub fn external(&mut self, name: ImageName, info: ImageInfo) -> ImageHandle {
        self.add_image(name, info, Lifetime::External)
    }

    /// Starts a pass named `name`; [`PassBuilder::build`] adds it.
    pub fn pass(&mut self, name: impl Into<String>) -> PassBuilder<'_> {
        PassBuilder { graph: self, name: name.into(), uses: Vec::new(), moving_only: false }
    }

    /// Records that the pass `name` is not part of this frame, and why.
    pub fn leave_out(&mut self, name: &str, reason: impl Into<String>) {
        self.left_out.push(LeftOut { name: name.to_string(), reason: reason.into() });
    }

    /// Leaves an image in `usage` after the frame (the swapchain image: present).
    pub fn export(&mut self, image: ImageHandle, usage: Use) {
        self.exports.push((image, usage));
    }

    /// The image named `name`, if the graph has one.
    pub fn find(&self, name: ImageName) -> Option<ImageHandle> {
        self.images.iter().position(|i| i.name == name).map(ImageHandle)
    }

    /// The description of `image`.
    pub fn image(&self, image: ImageHandle) -> &GraphImage {
        &self.images[image.0]
    }

    /// Whether some pass writes `image`.
    pub fn written(&self, image: ImageHandle) -> bool {
        self.passes.iter().any(|p| p.uses.iter().any(|(h, u)| *h == image && u.writes()))
    }

    /// Marks every pass added so far as depending on the scene, the view and the
    /// settings only, not on the frame's sample pattern or on history: a frame of a
    /// resting view (the previous frame's view-projection and settings) may keep their
    /// outputs from the frame before instead of running them.
    pub fn view_invariant_so_far(&mut self) {
        self.view_invariant = self.passes.len();
    }

    /// How many leading passes a resting frame may leave out: the view-invariant ones,
    /// unless a later pass reads an image they wrote before any later pass writes it
    /// while some later pass does write it (a scratch image shared with a later blur):
    /// what that reader finds in a resting frame would be the later writer's. Then none.
    fn kept_at_rest(&self) -> usize {
        let (kept, rest) = self.passes.split_at(self.view_invariant);
        let safe = kept.iter().flat_map(|p| p.uses.iter()).filter(|(_, u)| u.writes()).all(|(h, _)| {
            let uses: Vec<Use> =
                rest.iter().flat_map(|p| p.uses.iter()).filter(|(i, _)| i == h).map(|(_, u)| *u).collect();
            let rewritten = uses.iter().any(|u| u.writes());
            // A use that reads (a read-modify-write too) before any write of the later passes.
            let read_first = uses.iter().take_while(|u| !u.writes() || u.reads()).any(|u| u.reads());
            !(rewritten && read_first)
        });
        if safe {
            self.view_invariant
        } else {
            0
        }
    }

    /// How many leading passes a frame whose image nobody reads needs: up to the last
    /// that writes a persistent image (the history, kept shadow maps), which the next
    /// frames read.
    fn history_passes(&self) -> usize {
        let persistent = |h: &ImageHandle| matches!(self.images[h.0].lifetime, Lifetime::Persistent);
        self.passes.iter().rposition(|p| p.uses.iter().any(|(h, u)| u.writes() && persistent(h))).map_or(0, |i| i + 1)
    }

    /// The frame as it will run, for listings and tests.
    pub fn plan(&self) -> FramePlan {
        let names = |pass: &GraphPass, pick: fn(Use) -> bool| {
            let mut v: Vec<ImageName> = Vec::new();
            for (h, u) in &pass.uses {
                let name = self.images[h.0].name;
                if pick(*u) && !v.contains(&name) {
                    v.push(name);
                }
            }
            v
        };
        FramePlan {
            passes: self
                .passes
                .iter()
                .map(|p| PlannedPass {
                    name: p.name.clone(),
                    io: PassIo { reads: names(p, Use::reads), writes: names(p, Use::writes) },
                    moving_only: p.moving_only,
                })
                .collect(),
            left_out: self.left_out.clone(),
            kept_at_rest: self.kept_at_rest(),
            history_passes: self.history_passes(),
            images: self
                .images
                .iter()
                .filter(|i| !matches!(i.lifetime, Lifetime::External))
                .map(|i| PlannedImage { name: i.name, info: i.info, lifetime: i.lifetime.word() })
                .collect(),
        }
    }
}

/// Declares one pass's uses; `build` adds it to the graph.
pub struct PassBuilder<'g> {
    graph: &'g mut FrameGraph,
    name: String,
    uses: Vec<(ImageHandle, Use)>,
    moving_only: bool,
}

impl PassBuilder<'_> {
    /// Declares `image` used as `usage` by the pass.
    pub fn uses(mut self, image: ImageHandle, usage: Use) -> Self {
        self.uses.push((image, usage));
        self
    }

    /// Sampled in the fragment shader.
    pub fn read(self, image: ImageHandle) -> Self {
        self.uses(image, Use::Sampled)
    }

    /// Each of `images` sampled in the fragment shader.
    pub fn reads(self, images: &[ImageHandle]) -> Self {
        images.iter().fold(self, |pass, i| pass.read(*i))
    }

    /// Written whole as a colour attachment.
    pub fn write(self, image: ImageHandle) -> Self {
        self.uses(image, Use::ColorWrite)
    }

    /// Each of `images` written whole as a colour attachment, in attachment order.
    pub fn writes(self, images: &[ImageHandle]) -> Self {
        images.iter().fold(self, |pass, o| pass.write(*o))
    }

    /// Written and tested as the depth attachment.
    pub fn depth(self, image: ImageHandle) -> Self {
        self.uses(image, Use::DepthWrite)
    }

    /// Left out of a resting view's frames (`GraphPass::moving_only`): an earlier pass
    /// declares this pass's writes too and makes them itself at rest.
    pub fn only_while_moving(mut self) -> Self {
        self.moving_only = true;
        self
    }

    /// Loaded and written as a colour attachment (read-modify-write).
    pub fn read_write(self, image: ImageHandle) -> Self {
        self.uses(image, Use::ColorReadWrite)
    }

    /// Adds the pass; `factory` builds its pipelines once the images exist.
    pub fn build(self, factory: impl FnOnce(&BuildCtx<'_>) -> Result<Box<dyn Pass>> + 'static) {
        let PassBuilder { graph, name, uses, moving_only } = self;
        for (h, _) in &uses {
            assert!(h.0 < graph.images.len(), "pass {name} uses an image of another graph");
        }
        graph.passes.push(GraphPass { name, uses, moving_only, factory: Box::new(factory) });
    }
}

mod plan;
pub use plan::{FramePlan, PassIo, PlannedImage, PlannedPass};

#[cfg(test)]
mod tests;
