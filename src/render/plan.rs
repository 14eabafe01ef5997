//! The frame, built in one function from the settings: [`build_graph`] makes every
//! decision once ([`FramePolicy`], `plan/policy.rs`), then the builder of the mode's
//! family (`plan/ssdo.rs`, `plan/baselines.rs`) calls each pass's `add` in order,
//! passing the handles one pass returns to the next, and leaves out (with the
//! policy's reason) every pass and image a configuration does not need. Adding a pass
//! is its file, its shader, and one call in its family's builder.

use std::sync::Arc;

use super::graph::{FrameGraph, FramePlan, ImageHandle};
use super::outputs;
use super::passes::gbuffer::{self, Gbuffer};
use super::passes::{display, overlay, present, upsample};
use super::uniforms;
use crate::error::{Error, Result};
use crate::scene::Scene;
use crate::settings::Settings;

/// The images of a built frame that a [`FrameExtension`] may read.
#[derive(Clone, Copy, Debug)]
pub struct Stages {
    pub gbuffer: Gbuffer,
    /// The frame's radiance (`final`, or `lpbr` in PBR mode).
    pub radiance: ImageHandle,
}

/// Passes added after the frame's radiance and before the display: post-processing
/// of a user of the library, or a test's.
pub type FrameExtension = Arc<dyn Fn(&mut FrameGraph, &Stages) -> Result<()> + Send + Sync>;

/// What the frame is built for besides the settings.
#[derive(Clone, Default)]
pub struct GraphOptions {
    /// Add the present pass (the viewer's copy to the swapchain image).
    pub present: bool,
    pub extension: Option<FrameExtension>,
    /// The renderer's camera sees the whole scene inside the frame's frustum: a wide view
    /// would add nothing (`uniforms::wide_view_needed`), so it is left out.
    pub wide_view_hidden: bool,
    /// The scene's sky is black (no radiance anywhere): the sky cameras would find no
    /// light to occlude, so they are left out.
    pub sky_black: bool,
    /// Nothing in the scene rises above any of its points (`Scene::nothing_above`): the
    /// sky cameras would find every direction open, so they are left out.
    pub sky_open: bool,
    /// Triangles the sky cameras would draw per view (each mesh's depth proxy): beyond
    /// `sky_cameras::MAX_TRIANGLES` over all views they are left out.
    pub sky_triangles: u64,
    /// A pass between DO and the blur (SSDO mode).
    pub after_do: Option<DoExtension>,
}

/// The frame so far at the place between the DO pass and the blur (after the
/// upsample and the temporal pass where they run), for a [`DoExtension`].
#[derive(Clone, Copy, Debug)]
pub struct DoStage {
    pub gbuffer: Gbuffer,
    /// The DO ratio the blur would read: half-sized at half resolution.
    pub do_ratio: ImageHandle,
    /// L_ind, where a raw-sender bounce has run by then.
    pub lind: Option<ImageHandle>,
}

/// A pass between DO and the blur (SSDO mode): it reads what [`DoStage`] holds and
/// returns the ratio the blur and the frame read instead.
pub type DoExtension = Arc<dyn Fn(&mut FrameGraph, &DoStage) -> Result<ImageHandle> + Send + Sync>;

mod baselines;
mod parts;
pub mod policy;
mod ssdo;

pub use policy::{Family, FramePolicy};

/// Builds the frame graph of `settings` with `shadowed_lights` shadow-casting lights:
/// the G-buffer, the mode family's passes as its builder adds them from the
/// [`FramePolicy`], the extension, and the view of the buffer shown.
pub fn build_graph(settings: &Settings, shadowed_lights: usize, options: &GraphOptions) -> Result<FrameGraph> {
    let policy = FramePolicy::new(settings, shadowed_lights, options);
    let mut graph = FrameGraph::new();
    let g = &mut graph;
    let gb = gbuffer::add(g);
    let radiance = match &policy.family {
        Family::Ssdo(p) => ssdo::build(g, &gb, settings, &policy, p, options)?,
        Family::Ssao => baselines::ssao_frame(g, &gb, settings, &policy),
        Family::Ao => baselines::ao_frame(g, &gb, settings, &policy),
        Family::Gtao => baselines::gtao_frame(g, &gb, settings, &policy),
        Family::Pbr => baselines::pbr_frame(g, &gb),
    };
    if let Some(extension) = &options.extension {
        extension(g, &Stages { gbuffer: gb, radiance })?;
    }

    let output = outputs::info(settings.output);
    let shown_name = outputs::target_in(output, settings.mode);
    // A buffer made at half resolution that the frame uses only after the blur and the
    // upsample: the view upsamples it on its own.
    let produced = g.find(shown_name).is_some_and(|h| g.written(h));
    let half_sized = shown_name.half_sized().and_then(|n| g.find(n)).filter(|h| g.written(*h));
    match half_sized {
        Some(half) if !produced => {
            upsample::add(g, upsample::VIEW, &[half], &[shown_name], gb.normal);
        }
        _ => g.leave_out(upsample::VIEW, "the view shows a buffer the frame makes at full size"),
    }
    let shown = match g.find(shown_name) {
        Some(h) if g.written(h) => h,
        _ => {
            return Err(Error::Settings(format!(
                "output \"{}\" is not produced by this frame ({}): it needs {}",
                output.name,
                g.left_out.iter().map(|l| format!("{} left out: {}", l.name, l.reason)).collect::<Vec<_>>().join("; "),
                output.needs
            )))
        }
    };
    let picture = display::add(g, shown, output.view, output.gain);
    if options.present {
        let swapchain = present::add(g, picture);
        overlay::add(g, swapchain);
    }
    Ok(graph)
}

/// The plan of `settings` with `shadowed_lights` shadow-casting lights (no device).
pub fn plan_frame(settings: &Settings, shadowed_lights: usize) -> Result<FramePlan> {
    Ok(build_graph(settings, shadowed_lights, &GraphOptions::default())?.plan())
}

/// The plan of `settings` for `scene` (which lights get shadow maps).
pub fn plan_for_scene(scene: &Scene, settings: &Settings) -> Result<FramePlan> {
    settings.lights.check(scene.lights.len()).map_err(Error::Settings)?;
    let options = GraphOptions {
        sky_black: scene.sky.is_black(),
        sky_open: scene.nothing_above(),
        sky_triangles: scene.triangle_count() as u64,
        ..GraphOptions::default()
    };
    Ok(build_graph(settings, uniforms::shadowed_lights(scene, settings).len(), &options)?.plan())
}

#[cfg(test)]
mod tests;
