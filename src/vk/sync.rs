//! Access intents and the barriers between them.
//!
//! A pass says what it does with an image (`Access`); one table maps each intent to
//! its pipeline stage, access mask and layout. [`barrier_between`] turns the last
//! intent and the next into an image barrier, or none when both only read in the
//! same layout. Masks are never derived from layouts: a layout cannot tell a
//! fragment read from a compute read.

use ash::vk;

/// What a command does with an image.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Access {
    /// Nothing yet: contents undefined.
    Nothing,
    /// Written as a colour attachment (clear, draw).
    ColorWrite,
    /// Written and tested as a depth attachment.
    DepthWrite,
    /// Sampled or fetched in a fragment shader.
    FragmentSampled,
    /// Sampled or fetched in a compute shader.
    ComputeSampled,
    /// Source of a copy.
    TransferSrc,
    /// Destination of a copy or clear.
    TransferDst,
    /// Handed to the presentation engine.
    Present,
}

/// Stage, access mask and layout of an intent.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct AccessInfo {
    pub stage: vk::PipelineStageFlags2,
    pub access: vk::AccessFlags2,
    pub layout: vk::ImageLayout,
}

impl Access {
    /// The one table from intent to stage, mask and layout.
    pub fn info(self) -> AccessInfo {
        use vk::AccessFlags2 as A;
        use vk::ImageLayout as L;
        use vk::PipelineStageFlags2 as S;
        let (stage, access, layout) = match self {
            Access::Nothing => (S::NONE, A::NONE, L::UNDEFINED),
            Access::ColorWrite => (
                S::COLOR_ATTACHMENT_OUTPUT,
                A::COLOR_ATTACHMENT_READ | A::COLOR_ATTACHMENT_WRITE,
                L::COLOR_ATTACHMENT_OPTIMAL,
            ),
            Access::DepthWrite => (
                S::EARLY_FRAGMENT_TESTS | S::LATE_FRAGMENT_TESTS,
                A::DEPTH_STENCIL_ATTACHMENT_READ | A::DEPTH_STENCIL_ATTACHMENT_WRITE,
                L::DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
            ),
            Access::FragmentSampled => (S::FRAGMENT_SHADER, A::SHADER_SAMPLED_READ, L::SHADER_READ_ONLY_OPTIMAL),
            Access::ComputeSampled => (S::COMPUTE_SHADER, A::SHADER_SAMPLED_READ, L::SHADER_READ_ONLY_OPTIMAL),
            // Copies, blits and clears alike.
            Access::TransferSrc => (S::ALL_TRANSFER, A::TRANSFER_READ, L::TRANSFER_SRC_OPTIMAL),
            Access::TransferDst => (S::ALL_TRANSFER, A::TRANSFER_WRITE, L::TRANSFER_DST_OPTIMAL),
            // The presentation engine synchronises through the acquire/present semaphores;
            // the barrier only changes the layout.
            Access::Present => (S::NONE, A::NONE, L::PRESENT_SRC_KHR),
        };
        AccessInfo { stage, access, layout }
    }

    /// True when the intent writes the image.
    pub fn writes(self) -> bool {
        matches!(self, Access::ColorWrite | Access::DepthWrite | Access::TransferDst)
    }
}

/// The synchronisation one image needs between what came before and the next intent.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ImageTransition {
    pub src: AccessInfo,
    pub dst: AccessInfo,
    /// Whether the old contents may be dropped (the next intent overwrites everything).
    pub discard: bool,
}

/// What an image has been through since its last write: the executor keeps one per image.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ImageState {
    /// The layout the image is in now.
    pub layout: vk::ImageLayout,
    /// Stage and access of the last write (NONE before the first).
    pub write_stage: vk::PipelineStageFlags2,
    pub write_access: vk::AccessFlags2,
    /// Stages that have read the image since that write, each already made to wait for it.
    pub read_stages: vk::PipelineStageFlags2,
}

impl Default for ImageState {
    fn default() -> Self {
        ImageState {
            layout: vk::ImageLayout::UNDEFINED,
            write_stage: vk::PipelineStageFlags2::NONE,
            write_access: vk::AccessFlags2::NONE,
            read_stages: vk::PipelineStageFlags2::NONE,
        }
    }
}

impl ImageState {
    /// The state of an image just brought to `access` outside the executor (e.g. an upload).
    pub fn after(access: Access) -> Self {
        let mut state = ImageState::default();
        state.transition(access, true);
        state
    }

    /// Records `next` and returns the barrier it needs, or `None` for a read that is
    /// already ordered after the last write in the same layout (read after read).
    /// `discard` says `next` overwrites the whole image, so the old layout may be
    /// UNDEFINED; the stage dependency is kept, since a write must still wait for
    /// earlier reads and writes.
    pub fn transition(&mut self, next: Access, discard: bool) -> Option<ImageTransition> {
        let dst = next.info();
        let first_use = self.layout == vk::ImageLayout::UNDEFINED;
        if next.writes() {
            let t = ImageTransition {
                src: AccessInfo {
                    // Earlier reads need only an execution dependency; the last write
                    // must also be made available (write-after-write).
                    stage: self.write_stage | self.read_stages,
                    access: self.write_access,
                    layout: self.layout,
                },
                dst,
                discard: discard || first_use,
            };
            *self = ImageState {
                layout: dst.layout,
                write_stage: dst.stage,
                write_access: dst.access & WRITE_ACCESSES,
                read_stages: vk::PipelineStageFlags2::NONE,
            };
            return Some(t);
        }
        if self.layout == dst.layout && !first_use && self.read_stages.contains(dst.stage) {
            return None;
        }
        let t = ImageTransition {
            src: AccessInfo {
                stage: self.write_stage
                    | if self.layout != dst.layout { self.read_stages } else { vk::PipelineStageFlags2::NONE },
                access: self.write_access,
                layout: self.layout,
            },
            dst,
            discard: first_use,
        };
        if self.layout != dst.layout {
            // A layout change is itself a write: later readers wait for it through the
            // stages this barrier names.
            self.read_stages = vk::PipelineStageFlags2::NONE;
        }
        self.layout = dst.layout;
        self.read_stages |= dst.stage;
        Some(t)
    }
}

const WRITE_ACCESSES: vk::AccessFlags2 = vk::AccessFlags2::from_raw(
    vk::AccessFlags2::COLOR_ATTACHMENT_WRITE.as_raw()
        | vk::AccessFlags2::DEPTH_STENCIL_ATTACHMENT_WRITE.as_raw()
        | vk::AccessFlags2::TRANSFER_WRITE.as_raw()
        | vk::AccessFlags2::SHADER_STORAGE_WRITE.as_raw(),
);

/// Builds the `vk::ImageMemoryBarrier2` of a transition.
pub fn image_barrier(
    image: vk::Image,
    range: vk::ImageSubresourceRange,
    t: &ImageTransition,
) -> vk::ImageMemoryBarrier2<'static> {
    vk::ImageMemoryBarrier2::default()
        .src_stage_mask(t.src.stage)
        .src_access_mask(t.src.access)
        .dst_stage_mask(t.dst.stage)
        .dst_access_mask(t.dst.access)
        .old_layout(if t.discard { vk::ImageLayout::UNDEFINED } else { t.src.layout })
        .new_layout(t.dst.layout)
        .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
        .image(image)
        .subresource_range(range)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn written(access: Access) -> ImageState {
        let mut s = ImageState::default();
        s.transition(access, true);
        s
    }

    #[test]
    fn read_after_read_needs_no_barrier() {
        let mut s = written(Access::ColorWrite);
        assert!(s.transition(Access::FragmentSampled, false).is_some());
        assert_eq!(s.transition(Access::FragmentSampled, false), None);
    }

    #[test]
    fn fragment_and_compute_reads_differ_in_stage_not_layout() {
        let f = Access::FragmentSampled.info();
        let c = Access::ComputeSampled.info();
        assert_eq!(f.layout, c.layout);
        assert_ne!(f.stage, c.stage);
        // A compute read after a fragment read still has to wait for the last write.
        let mut s = written(Access::ColorWrite);
        s.transition(Access::FragmentSampled, false);
        let t = s.transition(Access::ComputeSampled, false).expect("the compute stage is not yet ordered");
        assert_eq!(t.src.stage, vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT);
        assert_eq!(t.dst.stage, vk::PipelineStageFlags2::COMPUTE_SHADER);
        assert_eq!(t.src.layout, t.dst.layout);
    }

    #[test]
    fn write_then_read_makes_the_write_visible() {
        let mut s = written(Access::ColorWrite);
        let t = s.transition(Access::FragmentSampled, false).expect("a barrier");
        assert_eq!(t.src.stage, vk::PipelineStageFlags2::COLOR_ATTACHMENT_OUTPUT);
        assert!(t.src.access.contains(vk::AccessFlags2::COLOR_ATTACHMENT_WRITE));
        assert!(!t.src.access.contains(vk::AccessFlags2::COLOR_ATTACHMENT_READ));
        assert_eq!(t.dst.stage, vk::PipelineStageFlags2::FRAGMENT_SHADER);
        assert_eq!(t.dst.access, vk::AccessFlags2::SHADER_SAMPLED_READ);
        assert_eq!(t.src.layout, vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL);
        assert_eq!(t.dst.layout, vk::ImageLayout::SHADER_READ_ONLY_OPTIMAL);
        assert!(!t.discard);
    }

    #[test]
    fn write_after_reads_waits_for_every_reader() {
        let mut s = written(Access::ColorWrite);
        s.transition(Access::FragmentSampled, false);
        s.transition(Access::ComputeSampled, false);
        let t = s.transition(Access::ColorWrite, true).expect("a barrier");
        assert!(t.src.stage.contains(vk::PipelineStageFlags2::FRAGMENT_SHADER));
        assert!(t.src.stage.contains(vk::PipelineStageFlags2::COMPUTE_SHADER));
        assert!(t.discard);
        let b = image_barrier(vk::Image::null(), vk::ImageSubresourceRange::default(), &t);
        assert_eq!(b.old_layout, vk::ImageLayout::UNDEFINED);
    }

    #[test]
    fn first_use_discards() {
        let mut s = ImageState::default();
        let t = s.transition(Access::DepthWrite, false).expect("a barrier");
        assert!(t.discard);
        assert_eq!(t.dst.layout, vk::ImageLayout::DEPTH_STENCIL_ATTACHMENT_OPTIMAL);
        assert_eq!(t.src.stage, vk::PipelineStageFlags2::NONE);
    }

    #[test]
    fn write_after_write_is_ordered() {
        let mut s = written(Access::ColorWrite);
        let t = s.transition(Access::ColorWrite, true).expect("a barrier");
        assert!(t.src.access.contains(vk::AccessFlags2::COLOR_ATTACHMENT_WRITE));
        assert!(t.dst.access.contains(vk::AccessFlags2::COLOR_ATTACHMENT_WRITE));
    }

    #[test]
    fn layout_change_between_reads_waits_for_the_readers() {
        let mut s = written(Access::ColorWrite);
        s.transition(Access::FragmentSampled, false);
        let t = s.transition(Access::TransferSrc, false).expect("a layout change");
        assert!(t.src.stage.contains(vk::PipelineStageFlags2::FRAGMENT_SHADER));
        assert_eq!(t.dst.layout, vk::ImageLayout::TRANSFER_SRC_OPTIMAL);
        // Back to sampling: a new layout change.
        assert!(s.transition(Access::FragmentSampled, false).is_some());
    }
}
