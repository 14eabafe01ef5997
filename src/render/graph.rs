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

use super::names::{ImageName, PassName};
use super::pass::{BuildCtx, Pass};
use crate::error::Result;

pub use super::resources::{FrameSize, ImageHandle, ImageInfo, ImageSize, Lifetime, Use};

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
    pub fn pass(&mut self, name: PassName) -> PassBuilder<'_> {
        PassBuilder { graph: self, name: name.0.to_string(), uses: Vec::new(), moving_only: false }
    }

    /// Starts one part of the pass family `name` (a separable blur's `_h` and `_v`):
    /// the pass is called `{name}_{part}`, and the family is left out as a whole.
    pub fn pass_part(&mut self, name: PassName, part: &str) -> PassBuilder<'_> {
        PassBuilder { graph: self, name: format!("{name}_{part}"), uses: Vec::new(), moving_only: false }
    }

    /// Records that the pass `name` is not part of this frame, and why.
    pub fn leave_out(&mut self, name: PassName, reason: impl Into<String>) {
        self.left_out.push(LeftOut { name: name.0.to_string(), reason: reason.into() });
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
