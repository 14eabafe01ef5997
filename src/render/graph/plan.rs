//! The frame as planned, without a device: its passes with what they read and write,
//! what was left out and why, and its images.

use ash::vk;

use super::{FrameSize, ImageInfo, LeftOut};
use crate::render::names::ImageName;

/// What a planned pass reads and writes (a read-modify-write is in both).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PassIo {
    pub reads: Vec<ImageName>,
    pub writes: Vec<ImageName>,
}

/// One pass of the plan.
#[derive(Clone, Debug)]
pub struct PlannedPass {
    pub name: String,
    pub io: PassIo,
    /// Left out of a resting view's frames (`PassBuilder::only_while_moving`).
    pub moving_only: bool,
}

/// One image of the plan.
#[derive(Clone, Debug)]
pub struct PlannedImage {
    pub name: ImageName,
    pub info: ImageInfo,
    pub lifetime: &'static str,
}

/// The frame as it will run: what `ssdo passes` prints.
#[derive(Clone, Debug, Default)]
pub struct FramePlan {
    pub passes: Vec<PlannedPass>,
    pub left_out: Vec<LeftOut>,
    /// Leading passes a frame of a resting view keeps from the frame before (their
    /// outputs depend on the scene, the view and the settings only).
    pub kept_at_rest: usize,
    /// Leading passes a frame needs whose image is not read (the frames of a headless
    /// accumulation before its last): those up to the last writer of a persistent image.
    pub history_passes: usize,
    pub images: Vec<PlannedImage>,
}

impl FramePlan {
    /// Whether some pass writes the image `name`.
    pub fn produces(&self, name: ImageName) -> bool {
        self.passes.iter().any(|p| p.io.writes.contains(&name))
            || self.images.iter().any(|i| i.name == name && i.lifetime == "uploaded")
    }

    /// Every image of the plan with its format and bytes in a frame of `frame`.
    pub fn image_bytes(&self, frame: FrameSize) -> Vec<(ImageName, vk::Format, u64)> {
        self.images.iter().map(|i| (i.name, i.info.format, i.info.bytes(frame))).collect()
    }
}
