//! Recording and submitting a frame: the uniforms, the passes in order with their
//! barriers and timestamps, the submission, and the headless loops over frames.

use ash::vk;
use glam::Mat4;

use super::Renderer;
use crate::error::Result;
use crate::render::frame::{ExternalTarget, FrameTimings, FrameWork};
use crate::render::pass::Overlay;
use crate::render::passes::{ExternalImage, RecordCtx};
use crate::render::scene_gpu::{scene_depth_range, sky_sample_lod};
use crate::render::uniforms::{FrameUniforms, History, SceneExtent};
use crate::vk::{commands, ImageState};

/// The swapchain image a frame with the present pass is copied to, and what else it
/// does there.
pub struct Presentation<'a> {
    pub image: vk::Image,
    /// Its index in the swapchain.
    pub index: u32,
    pub extent: vk::Extent2D,
    /// What the image has been through (the executor's barriers start from it).
    pub state: &'a mut ImageState,
    /// The columns `[start, end)` the picture fills: `(0, width)`, or one side of a split
    /// screen (the other renderer fills the rest).
    pub columns: (u32, u32),
    /// What the overlay pass draws over the image, if anything.
    pub overlay: Option<&'a dyn Overlay>,
}

impl Renderer {
    /// Records and submits one frame. With the present pass, `present` is the swapchain
    /// image of this frame (and what it has been through); `wait`/`signal` are
    /// semaphores for acquire and present.
    pub fn submit_frame(
        &mut self,
        wait: &[(vk::Semaphore, vk::PipelineStageFlags2)],
        signal: &[vk::Semaphore],
        present: Option<Presentation<'_>>,
    ) -> Result<()> {
        self.submit(wait, signal, present, true)
    }

    /// `submit_frame`; without `output`, only the passes whose images the next frames
    /// read (the history) run.
    fn submit(
        &mut self,
        wait: &[(vk::Semaphore, vk::PipelineStageFlags2)],
        signal: &[vk::Semaphore],
        present: Option<Presentation<'_>>,
        output: bool,
    ) -> Result<()> {
        // The camera may have brought part of the scene out of the frame's frustum, or all
        // of it back in: the wide view comes or goes with a
        // rebuild (its images and pipelines are kept in the pool and the store).
        if self.scene.needs_wide_view(&self.camera, &self.settings, self.width, self.height) != self.wide_view {
            let settings = self.settings.clone();
            self.rebuild(&settings, self.width, self.height)?;
        }
        let index = self.next_context;
        self.next_context = (self.next_context + 1) % self.contexts.len();
        {
            let c = &mut self.contexts[index];
            c.fence.wait()?;
            if let Some(stamps) = c.pending.take() {
                let ns = c.timestamps.read_ns()?;
                self.last_timings = Some(stamps.resolve(&ns));
            }
        }
        let sky_lod = sky_sample_lod(
            self.scene.sky_base_texels,
            self.settings.sample_count() * self.settings.tile * self.settings.tile,
        );
        let previous = self.history;
        let uniforms = FrameUniforms::new(
            &self.scene.info,
            SceneExtent {
                bounds: self.scene.bounds,
                bounds_any_turn: self.scene.bounds_any_turn,
                auto_radius: self.scene.auto_radius,
            },
            &self.camera,
            &self.settings,
            self.frame.images.size(),
            sky_lod,
            &self.scene.sky_sh,
            &self.history,
        );
        let view_proj = Mat4::from_cols_array(&uniforms.proj) * Mat4::from_cols_array(&uniforms.view);
        let view_resting = previous.rests_at(view_proj);
        self.history = History {
            frame_index: self.history.frame_index + 1,
            frames: self.history.frames + 1,
            previous_view_proj: Some(view_proj),
        };
        let c = &mut self.contexts[index];
        c.uniforms.write(0, std::slice::from_ref(&uniforms))?;
        let rec = commands::begin(&self.device, c.cmd)?;
        let (external, external_state, overlay) = match present {
            Some(Presentation { image, index, extent, state, columns, overlay }) => {
                (Some(ExternalImage { raw: image, extent, index, columns }), Some(state), overlay)
            }
            None => (None, None, None),
        };
        let ctx = RecordCtx {
            views_drawn: &self.views_drawn,
            device: &self.device,
            cmd: c.cmd,
            rec,
            frame_set: c.set,
            geometry: &self.scene.geometry,
            settings: &self.settings,
            camera: &self.camera,
            depth_range: scene_depth_range(&self.camera, self.scene.bounds),
            external,
            overlay,
            view_resting,
            history_fresh: previous.frames == 0,
            slot: index,
            pattern_frame: previous.frame_index,
        };
        let target = match (external, external_state) {
            (Some(image), Some(state)) => Some(ExternalTarget { image, state }),
            _ => None,
        };
        // A resting view of an unchanged frame keeps what depends on the view alone.
        let keep_view_invariant = self.options.reuse_at_rest && view_resting && !self.fresh_frame;
        let work = FrameWork { keep_view_invariant, output };
        let stamps = self.frame.record(&ctx, &mut c.timestamps, self.options.pass_timestamps, target, work);
        // Only a frame that ran its view-invariant passes leaves them for the next.
        let plan = &self.frame.plan;
        if !keep_view_invariant && (output || plan.history_passes >= plan.kept_at_rest) {
            self.fresh_frame = false;
        }
        c.fence.reset()?;
        commands::submit(&self.device, c.cmd, wait, signal, c.fence.raw)?;
        c.pending = Some(stamps);
        Ok(())
    }

    /// Renders one frame, waits for it, and returns its GPU timings.
    pub fn render(&mut self) -> Result<FrameTimings> {
        self.submit_frame(&[], &[], None)?;
        self.finish()?;
        Ok(self.last_timings.clone().unwrap_or_default())
    }

    /// Renders `frames` frames of the resting view from a fresh history (temporal
    /// accumulation, headless): the view-invariant passes run in the first frame only,
    /// the passes after the history in the last only, as nobody reads the frames
    /// between. Returns the last frame's timings and the GPU time of all of them, ms.
    pub fn render_accumulated(&mut self, frames: u32) -> Result<(FrameTimings, f64)> {
        self.restart_history();
        let reuse = std::mem::replace(&mut self.options.reuse_at_rest, true);
        let mut total_ms = 0.0;
        let mut last = FrameTimings::default();
        for k in 0..frames.max(1) {
            let output = k + 1 == frames.max(1);
            let done = self.submit(&[], &[], None, output).and_then(|_| self.finish());
            if let Err(e) = done {
                self.options.reuse_at_rest = reuse;
                return Err(e);
            }
            last = self.last_timings.clone().unwrap_or_default();
            total_ms += last.frame_ms;
        }
        self.options.reuse_at_rest = reuse;
        Ok((last, total_ms))
    }
}
