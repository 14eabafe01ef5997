//! What a [`Renderer`] tells of itself (its camera, settings, frame, memory, timings)
//! and the small changes that need no rebuild.

use std::sync::Arc;

use super::Renderer;
use crate::error::Result;
use crate::render::frame::FrameTimings;
use crate::render::graph::FramePlan;
use crate::render::names::ImageName;
use crate::scene::{Camera, Scene};
use crate::settings::Settings;
use crate::vk::Device;

impl Renderer {
    /// Moves the camera (orbit, zoom, fly).
    pub fn set_camera(&mut self, camera: Camera) {
        self.camera = camera;
    }

    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    pub fn scene(&self) -> &Scene {
        &self.scene.info
    }

    pub fn device(&self) -> &Arc<Device> {
        &self.device
    }

    pub fn plan(&self) -> &FramePlan {
        &self.frame.plan
    }

    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// Whether this frame has the image `name`.
    pub fn has_target(&self, name: ImageName) -> bool {
        self.frame.image(name).is_some()
    }

    /// Names of the frame's images (those with memory), in the order they were declared.
    pub fn image_names(&self) -> Vec<ImageName> {
        self.frame.image_names()
    }

    /// The depth views the shadow-map and sky-camera passes have drawn since the
    /// renderer began (cube faces, sky cameras): a static scene draws them once.
    pub fn views_drawn(&self) -> (u64, u64) {
        (self.views_drawn.shadow_faces.get(), self.views_drawn.sky_cameras.get())
    }

    /// GPU timings of the last frame that completed.
    pub fn last_timings(&self) -> Option<&FrameTimings> {
        self.last_timings.as_ref()
    }

    /// Waits until the frame-in-flight slot the next [`Renderer::submit_frame`] uses is
    /// free, and returns its index (for per-slot objects such as acquire semaphores).
    pub fn wait_next_slot(&mut self) -> Result<usize> {
        self.contexts[self.next_context].fence.wait()?;
        Ok(self.next_context)
    }

    /// Number of frames in flight.
    pub fn frames_in_flight(&self) -> usize {
        self.contexts.len()
    }

    /// Brackets every pass with timestamps (or only the frame) from the next frame on.
    pub fn set_pass_timestamps(&mut self, on: bool) {
        self.options.pass_timestamps = on;
    }

    /// Turns the main model without rebuilding the frame (the viewer's R key).
    pub fn set_main_rotation(&mut self, degrees: f32) {
        // What the history and a resting frame's kept images show has turned with it.
        if self.settings.main_rotation != degrees {
            self.restart_history();
        }
        self.settings.main_rotation = degrees;
    }

    /// Waits for all submitted frames and collects the latest timings.
    pub fn finish(&mut self) -> Result<()> {
        let n = self.contexts.len();
        // Oldest first, so that the last timings are the newest frame's.
        for k in 0..n {
            let c = &mut self.contexts[(self.next_context + k) % n];
            c.fence.wait()?;
            if let Some(stamps) = c.pending.take() {
                let ns = c.timestamps.read_ns()?;
                self.last_timings = Some(stamps.resolve(&ns));
            }
        }
        Ok(())
    }

    /// Bytes of GPU memory by what holds them: every image, the scene, the sky.
    pub fn memory(&self) -> Vec<(String, u64)> {
        let mut rows: Vec<(String, u64)> =
            self.frame.images.memory().into_iter().map(|(t, b)| (t.name().to_string(), b)).collect();
        rows.push(("scene geometry and textures".into(), self.scene.geometry.bytes()));
        rows.push(("sky map".into(), self.scene.sky_image.bytes));
        rows.push(("uniform buffers".into(), self.contexts.iter().map(|c| c.uniforms.bytes()).sum()));
        rows
    }
}
