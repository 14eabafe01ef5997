//! The split screen: a second renderer, in another mode, from the same camera each
//! frame, filling the swapchain image right of a movable divider; the first fills the
//! left. Each half is labelled with its mode and its GPU time.

use std::sync::Arc;

use egui::{Color32, Rect, Vec2};

use crate::error::Result;
use crate::scene::Scene;
use crate::settings::{Mode, Settings};
use crate::vk::{Device, Semaphore};
use crate::{Renderer, RendererOptions};

/// The right half of the split screen.
pub struct Split {
    pub renderer: Renderer,
    pub mode: Mode,
    /// The divider, as a fraction of the width.
    pub divider: f32,
    /// Signalled when the left half's frame is in the image, waited on by the right
    /// half's: one per frame in flight of the left renderer.
    pub handoff: Vec<Semaphore>,
}

/// The right half's settings: the left half's, in `mode`. An output that `mode` does not
/// produce falls back to the frame.
pub fn settings_for(left: &Settings, mode: Mode, scene: &Scene) -> Settings {
    let mut s = left.clone();
    s.mode = mode;
    if crate::render::plan_for_scene(scene, &s).is_err() {
        s.output = crate::settings::Output::Final;
    }
    s
}

impl Split {
    /// A renderer of `scene` in `mode` with the left half's other settings.
    pub fn new(
        device: &Arc<Device>,
        scene: &Scene,
        left: &Settings,
        mode: Mode,
        (width, height): (u32, u32),
        left_frames_in_flight: usize,
    ) -> Result<Split> {
        let options =
            RendererOptions { frames_in_flight: 2, present: true, reuse_at_rest: true, ..RendererOptions::default() };
        let renderer = Renderer::new(device.clone(), scene, &settings_for(left, mode, scene), width, height, options)?;
        let handoff = (0..left_frames_in_flight)
            .map(|i| Semaphore::new(device, &format!("split handoff {i}")))
            .collect::<Result<Vec<_>>>()?;
        Ok(Split { renderer, mode, divider: 0.5, handoff })
    }

    /// The first column of the right half in an image `width` wide.
    pub fn column(&self, width: u32) -> u32 {
        // Clamped: a divider dragged past an edge leaves the whole image to one half.
        (self.divider.clamp(0.0, 1.0) * width as f32).round() as u32
    }
}

/// Paints the divider at `column` points and each half's label (mode and GPU time) in
/// the foreground; returns the rectangle that holds the labels and the divider's top,
/// in points.
pub fn paint(ctx: &egui::Context, column: f32, left: (Mode, f64), right: (Mode, f64)) -> Rect {
    let painter = ctx.layer_painter(egui::LayerId::new(egui::Order::Foreground, egui::Id::new("split screen")));
    let height = ctx.content_rect().height();
    painter.line_segment(
        [egui::pos2(column, 0.0), egui::pos2(column, height)],
        egui::Stroke::new(1.0, Color32::from_rgb(255, 210, 0)),
    );
    let font = egui::FontId::proportional(13.0);
    let mut covered = Rect::NOTHING;
    for (x, (mode, ms), align) in
        [(column - 6.0, left, egui::Align2::RIGHT_TOP), (column + 6.0, right, egui::Align2::LEFT_TOP)]
    {
        let text = format!("{}  {ms:.1} ms", mode.name().to_uppercase());
        let galley = painter.layout_no_wrap(text, font.clone(), Color32::WHITE);
        let rect = align.anchor_size(egui::pos2(x, 6.0), galley.size()).expand2(Vec2::new(4.0, 2.0));
        painter.rect_filled(rect, 3.0, Color32::from_black_alpha(170));
        painter.galley(rect.min + Vec2::new(4.0, 2.0), galley, Color32::WHITE);
        covered = covered.union(rect);
    }
    covered
}
