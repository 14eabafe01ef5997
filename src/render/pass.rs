//! What every pass is built and recorded with, and the trait it implements: the
//! interface between the frame (which compiles and records the passes), the graph
//! (which holds their factories) and the passes themselves. It imports none of them.

use std::sync::Arc;

use ash::vk;

use super::geometry::GpuScene;
use super::interface::spec;
use super::names::ImageName;
use super::pipelines::PipelineStore;
use super::resources::{FrameImages, ImageHandle, LayerContents};
use crate::scene::{Camera, Scene};
use crate::settings::Settings;
use crate::vk::{DescriptorSetLayout, Device, Image, Recorder, Sampler};

/// The renderer-wide objects every pass is built with (the same for all the passes of
/// a frame, and across rebuilds).
#[derive(Clone, Copy)]
pub struct BuildBase<'a> {
    pub device: &'a Arc<Device>,
    /// Layout of set 0: frame uniforms, sky map.
    pub frame_layout: &'a DescriptorSetLayout,
    /// Nearest-filtering sampler for the screen-space inputs (fetched with texelFetch).
    pub nearest: &'a Sampler,
    pub settings: &'a Settings,
    pub scene: &'a Scene,
    pub geometry: &'a GpuScene,
    /// Pipelines kept across rebuilds.
    pub store: &'a PipelineStore,
    /// Frames the renderer may have in flight (`RecordCtx::slot` is below it): a pass
    /// that writes host memory every frame keeps one buffer per frame.
    pub frames_in_flight: usize,
}

/// What a pass is built with: the renderer's objects (`BuildBase`, reached through
/// this context's fields) and the frame's images.
pub struct BuildCtx<'a> {
    pub base: BuildBase<'a>,
    /// The frame's images, by handle.
    pub images: &'a FrameImages,
}

impl<'a> std::ops::Deref for BuildCtx<'a> {
    type Target = BuildBase<'a>;
    fn deref(&self) -> &BuildBase<'a> {
        &self.base
    }
}

impl BuildCtx<'_> {
    /// The image of `handle`.
    pub fn image(&self, handle: ImageHandle) -> &Image {
        self.images.get(handle)
    }

    /// What the layers of persistent image `handle` hold, kept across the rebuilds that
    /// keep the image (`LayerContents`).
    pub fn contents(&self, handle: ImageHandle) -> LayerContents {
        self.images.contents(handle)
    }

    /// The format of `handle`.
    pub fn format(&self, handle: ImageHandle) -> vk::Format {
        self.images.info(handle).format
    }

    /// The size of the frame's screen-sized images.
    pub fn extent(&self) -> vk::Extent2D {
        self.images.extent()
    }

    /// Specialisation constants every screen-space shader may declare (ids 0, 1 and 9 of
    /// `glsl/common`): the sky kind, depth peeling and the scene's light count (the
    /// light loops' bound, lights on or off).
    pub fn common_constants(&self) -> Vec<(u32, u32)> {
        let sky_is_map = matches!(self.scene.sky, crate::scene::Sky::Map { .. });
        // Depth peeling where the frame has the back-face pass (the plan may leave it out
        // although `backface` is on, when nothing runs the occluder test).
        let backface = self.images.find(ImageName::BACKFACE_DEPTH).is_some();
        vec![
            (spec::SKY_IS_MAP, sky_is_map as u32),
            (spec::USE_BACKFACE, backface as u32),
            (spec::LIGHT_SLOTS, self.scene.lights.len().min(crate::render::interface::MAX_LIGHTS) as u32),
        ]
    }
}

/// An image supplied for one frame from outside the graph (the swapchain image).
#[derive(Clone, Copy, Debug)]
pub struct ExternalImage {
    pub raw: vk::Image,
    pub extent: vk::Extent2D,
    /// Its index in the swapchain (what a drawer over it keeps one framebuffer per).
    pub index: u32,
    /// The columns `[start, end)` of the image that this frame's picture fills: all of
    /// them, or one side of the viewer's split screen.
    pub columns: (u32, u32),
}

/// Views drawn by the passes that keep their depths across frames, since the renderer
/// began: what shows that a static scene draws them once.
#[derive(Debug, Default)]
pub struct ViewsDrawn {
    /// Cube faces of the shadow maps.
    pub shadow_faces: std::cell::Cell<u64>,
    /// Sky cameras.
    pub sky_cameras: std::cell::Cell<u64>,
}

/// Everything a pass needs to record itself into a frame.
pub struct RecordCtx<'a> {
    /// The renderer's count of the depth views drawn (`ViewsDrawn`).
    pub views_drawn: &'a ViewsDrawn,
    pub device: &'a Device,
    /// The frame's command buffer (`rec.raw()`), for the layer's helpers that take one.
    pub cmd: vk::CommandBuffer,
    /// The commands a pass records, without `unsafe`.
    pub rec: Recorder<'a>,
    /// Set 0 of this frame in flight.
    pub frame_set: vk::DescriptorSet,
    pub geometry: &'a GpuScene,
    pub settings: &'a Settings,
    /// The camera of this frame.
    pub camera: &'a Camera,
    /// Nearest and farthest distance from the eye to the scene's bounds this frame (the
    /// display pass's depth scale).
    pub depth_range: (f32, f32),
    /// The swapchain image of this frame, when there is one.
    pub external: Option<ExternalImage>,
    /// What the overlay pass draws over it this frame (the viewer's panel), if anything.
    pub overlay: Option<&'a dyn Overlay>,
    /// The view-projection is the previous frame's and the history holds frames: a
    /// resting view (every setting change restarts the history).
    pub view_resting: bool,
    /// The history starts with this frame (none was kept, or a change restarted it).
    pub history_fresh: bool,
    /// Which frame in flight this is (below `BuildCtx::frames_in_flight`): its host
    /// memory is free, the renderer having waited for the frame that last used it.
    pub slot: usize,
    /// The frame of the sample pattern under temporal accumulation (frames since the
    /// renderer began, or since the history restarted).
    pub pattern_frame: u64,
}

/// A pass of the frame.
pub trait Pass {
    /// Records the pass. Its inputs and outputs are already in the layouts it declared.
    fn record(&self, ctx: &RecordCtx<'_>);
}

/// A drawer over the swapchain image, supplied per frame (`RecordCtx::overlay`). It
/// records its own render pass instance: the executor has brought the image to a colour
/// attachment whose contents (the copied picture) are kept.
pub trait Overlay {
    fn record(&self, rec: &Recorder<'_>, target: &ExternalImage);
}
