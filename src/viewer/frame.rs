//! One frame of the viewer: the panel's pass of egui and what it asks for, the frame (or
//! the two halves of a split screen) recorded and presented, and what the console and
//! the title report.

use std::time::Instant;

use super::panel::{PanelAction, PanelView};
use super::split::{self, Split};
use super::{screenshot, App};
use crate::error::Result;
use crate::render::{Overlay, Presentation};
use crate::settings::{Mode, Output, Settings};
use crate::vk::swapchain::{Acquired, ACQUIRE_WAIT_STAGE};

/// How close to the divider, in pixels, a press drags it.
const DIVIDER_GRIP: f64 = 6.0;

impl App {
    pub(super) fn draw(&mut self) -> Result<()> {
        if self.minimized {
            return Ok(());
        }
        if self.needs_recreate {
            self.recreate()?;
            if self.minimized {
                return Ok(());
            }
        }
        let now = Instant::now();
        let dt = now.duration_since(self.last_frame).as_secs_f32();
        self.last_frame = now;
        let camera = self.controls.camera();
        if camera != self.last_camera {
            self.last_camera = camera;
            self.rest_frames = 0;
        }
        self.run_panel()?;
        let Some(gpu) = self.gpu.as_mut() else { return Ok(()) };
        if self.state.rotate {
            // 30 degrees per second of wall time.
            self.angle = (self.angle + 30.0 * dt) % 360.0;
            let degrees = self.state.settings.main_rotation + self.angle;
            gpu.renderer.set_main_rotation(degrees);
            if let Some(split) = gpu.split.as_mut() {
                split.renderer.set_main_rotation(degrees);
            }
            self.rest_frames = 0;
        }
        gpu.renderer.set_camera(camera);
        let slot = gpu.renderer.wait_next_slot()?;
        let index = match gpu.swapchain.acquire(gpu.acquire[slot].raw)? {
            Acquired::Image(i) => i,
            Acquired::OutOfDate => {
                self.needs_recreate = true;
                return Ok(());
            }
        };
        let i = index as usize;
        let image = gpu.swapchain.images[i];
        let extent = gpu.swapchain.extent;
        let rendered = gpu.swapchain.rendered[i].raw;
        let acquired = [(gpu.acquire[slot].raw, ACQUIRE_WAIT_STAGE)];
        let overlay: &dyn Overlay = &gpu.overlay;
        // The frame, or with a split screen its left half, then the right half over the
        // same image waiting for the left's copy. The panel and the labels are drawn by
        // whichever submission is last.
        let column = gpu.split.as_ref().map_or(extent.width, |s| s.column(extent.width));
        let handoff = gpu.split.as_ref().map(|s| s.handoff[slot].raw);
        gpu.renderer.submit_frame(
            &acquired,
            &[handoff.unwrap_or(rendered)],
            Some(Presentation {
                image,
                index,
                extent,
                state: &mut gpu.swapchain.states[i],
                columns: (0, column),
                overlay: handoff.is_none().then_some(overlay),
            }),
        )?;
        if let (Some(split), Some(handoff)) = (gpu.split.as_mut(), handoff) {
            split.renderer.set_camera(camera);
            split.renderer.wait_next_slot()?;
            split.renderer.submit_frame(
                &[(handoff, ACQUIRE_WAIT_STAGE)],
                &[rendered],
                Some(Presentation {
                    image,
                    index,
                    extent,
                    state: &mut gpu.swapchain.states[i],
                    columns: (column, extent.width),
                    overlay: Some(overlay),
                }),
            )?;
        }
        if let Some(e) = gpu.overlay.take_error() {
            return Err(e);
        }
        if !gpu.swapchain.present(index)? {
            self.needs_recreate = true;
        }
        self.frames += 1;
        self.rest_frames += 1;
        if let Some(t) = gpu.renderer.last_timings() {
            self.times.add(t);
        }
        if let Some(t) = gpu.split.as_ref().and_then(|s| s.renderer.last_timings()) {
            self.right_times.add(t);
        }
        if self.options.log_frames {
            println!("[ssdo] frame {} presented", self.frames);
        }
        if self.last_title.elapsed().as_secs_f32() >= 1.0 {
            self.last_title = Instant::now();
            if let (Some(t), Some(w)) = (gpu.renderer.last_timings(), self.window.as_ref()) {
                let mut passes = t.passes.clone();
                passes.sort_by(|a, b| b.1.total_cmp(&a.1));
                let top: Vec<String> = passes.iter().take(3).map(|(n, ms)| format!("{n} {ms:.1}")).collect();
                w.set_title(&format!("ssdo - {:.1} ms/frame - {}", t.frame_ms, top.join(", ")));
                if self.options.log_timings {
                    let all: Vec<String> = t.passes.iter().map(|(n, ms)| format!("{n} {ms:.3}")).collect();
                    println!("[ssdo] GPU ms: frame {:.3}; {}", t.frame_ms, all.join(", "));
                }
            }
        }
        Ok(())
    }

    /// egui's pass for the next frame: the panel (when shown) and the split screen's
    /// labels, and what the user did on the panel.
    fn run_panel(&mut self) -> Result<()> {
        let (Some(gpu), Some(window), Some(egui)) = (self.gpu.as_ref(), self.window.as_ref(), self.egui.as_mut())
        else {
            return Ok(());
        };
        let split = gpu.split.as_ref().map(|s| (s.mode, s.divider));
        if !self.panel_shown && split.is_none() {
            // egui still gathers the window's events: they are dropped, not kept.
            drop(egui.winit.take_egui_input(window));
            gpu.overlay.clear();
            return Ok(());
        }
        let key = self.state.settings.to_string();
        if self.producible.as_ref().is_none_or(|(k, _)| *k != key) {
            let ok = Output::ALL
                .iter()
                .map(|o| {
                    let mut s = self.state.settings.clone();
                    s.output = *o;
                    crate::render::plan_for_scene(&self.scene, &s).is_ok()
                })
                .collect();
            self.producible = Some((key, ok));
        }
        let input = egui.winit.take_egui_input(window);
        egui.ctx.begin_pass(input);
        let mut actions = Vec::new();
        let mut panel_rect = None;
        if self.panel_shown {
            let view = PanelView {
                state: &self.state,
                producible: self.producible.as_ref().map(|p| p.1.as_slice()).unwrap_or(&[]),
                times: &self.times,
                camera: self.last_camera,
                rest_frames: self.rest_frames,
                split,
                error: self.panel_error.as_deref(),
            };
            let (a, rect) = self.panel.show(&egui.ctx, &view);
            actions = a;
            panel_rect = rect;
        }
        let ppp = egui.ctx.pixels_per_point();
        let labels = gpu.split.as_ref().map(|s| {
            let column = s.column(gpu.swapchain.extent.width) as f32 / ppp;
            let left = (self.state.settings.mode, self.times.frame_ms());
            split::paint(&egui.ctx, column, left, (s.mode, self.right_times.frame_ms()))
        });
        let mut output = egui.ctx.end_pass();
        let platform = std::mem::take(&mut output.platform_output);
        egui.winit.handle_platform_output(window, platform);
        gpu.overlay.prepare(&egui.ctx, output)?;
        // What the tests compare around: the rectangles drawn over the frame, in pixels.
        let pixels = |r: egui::Rect| {
            let r = r.expand(1.0);
            [
                (r.min.x * ppp).floor() as i32,
                (r.min.y * ppp).floor() as i32,
                (r.max.x * ppp).ceil() as i32,
                (r.max.y * ppp).ceil() as i32,
            ]
        };
        // The labels' widths follow their times: the split screen is reported by its
        // column and the rows its labels cover, which change only with the divider.
        let split_line = labels.map(pixels).zip(gpu.split.as_ref()).map(|([_, _, _, y1], s)| {
            let column = s.column(gpu.swapchain.extent.width);
            (column, y1, s.mode)
        });
        let reported = (
            panel_rect.map(pixels),
            split_line.map(|(c, y1, m)| [c as i32, y1, m as i32, self.state.settings.mode as i32]),
        );
        if reported.0 != self.reported.0 {
            if let Some([x0, y0, x1, y1]) = reported.0 {
                println!("[ssdo] panel shown over pixels x {x0}..{x1}, y {y0}..{y1}");
            }
        }
        if reported.1 != self.reported.1 {
            if let Some((column, y1, right)) = split_line {
                println!(
                    "[ssdo] split screen: {} left of column {column}, {} from it on; labels in rows 0..{y1}",
                    self.state.settings.mode.name(),
                    right.name()
                );
            }
        }
        self.reported = reported;
        for a in actions {
            self.act(a)?;
        }
        Ok(())
    }

    fn act(&mut self, action: PanelAction) -> Result<()> {
        match action {
            PanelAction::Set(key, value) => self.set_setting(&key, &value),
            PanelAction::PrintCamera => {
                println!("{}", screenshot::camera_flags(&self.last_camera));
                Ok(())
            }
            PanelAction::Split(mode) => self.set_split(mode),
            PanelAction::Divider(d) => {
                if let Some(split) = self.gpu.as_mut().and_then(|g| g.split.as_mut()) {
                    split.divider = d.clamp(0.0, 1.0);
                }
                Ok(())
            }
            PanelAction::Screenshot => self.screenshot(),
        }
    }

    /// A change from the panel: the same settings table and invalidation as `--set`.
    fn set_setting(&mut self, key: &str, value: &str) -> Result<()> {
        let scene = &self.scene;
        let check = |s: &Settings| crate::render::plan_for_scene(scene, s).map(|_| ()).map_err(|e| e.to_string());
        match self.state.set(key, value, &check) {
            Ok(changed) => {
                self.panel_error = None;
                if changed {
                    println!("[ssdo] set {key}={value}");
                    self.print_state();
                    self.apply_settings()?;
                }
            }
            Err(e) => self.panel_error = Some(e),
        }
        Ok(())
    }

    pub(super) fn toggle_panel(&mut self) {
        self.panel_shown = !self.panel_shown;
        self.reported.0 = None;
        println!("[ssdo] panel {} [Press key F1 to switch]", if self.panel_shown { "shown" } else { "hidden" });
    }

    /// The split screen with `right` on the right, or none.
    pub(super) fn set_split(&mut self, right: Option<Mode>) -> Result<()> {
        let Some(gpu) = self.gpu.as_mut() else { return Ok(()) };
        match (right, gpu.split.as_mut()) {
            (None, None) => return Ok(()),
            (None, Some(_)) => {
                gpu.device.wait_idle()?;
                gpu.split = None;
                println!("[ssdo] split screen off [Press key F2 to switch]");
            }
            (Some(mode), Some(split)) => {
                split.mode = mode;
                split.renderer.set_settings(&split::settings_for(gpu.renderer.settings(), mode, &self.scene))?;
            }
            (Some(mode), None) => {
                let extent = gpu.swapchain.extent;
                let frames = gpu.renderer.frames_in_flight();
                let left = gpu.renderer.settings().clone();
                gpu.split =
                    Some(Split::new(&gpu.device, &self.scene, &left, mode, (extent.width, extent.height), frames)?);
            }
        }
        self.right_times = Default::default();
        self.reported.1 = None;
        Ok(())
    }

    pub(super) fn screenshot(&mut self) -> Result<()> {
        let dir = self.options.screenshot_dir.clone();
        let camera = self.last_camera;
        let Some(gpu) = self.gpu.as_mut() else { return Ok(()) };
        let width = gpu.swapchain.extent.width;
        let right = gpu.split.as_mut().map(|s| {
            let column = s.column(width);
            (&mut s.renderer, column)
        });
        let written = screenshot::write(&dir, &mut gpu.renderer, right, &camera)?;
        let exrs: Vec<String> = written.exr.iter().map(|p| p.display().to_string()).collect();
        println!(
            "[ssdo] screenshot {} ({}; settings and camera in {})",
            written.png.display(),
            exrs.join(", "),
            written.sidecar.display()
        );
        Ok(())
    }

    /// Whether the cursor is on the split screen's divider.
    pub(super) fn near_divider(&self) -> bool {
        let (Some(gpu), Some((x, _))) = (self.gpu.as_ref(), self.cursor) else { return false };
        gpu.split.as_ref().is_some_and(|s| (x - s.column(gpu.swapchain.extent.width) as f64).abs() <= DIVIDER_GRIP)
    }

    pub(super) fn drag_divider(&mut self, x: f64) {
        let Some(gpu) = self.gpu.as_mut() else { return };
        let width = gpu.swapchain.extent.width.max(1) as f64;
        if let Some(split) = gpu.split.as_mut() {
            split.divider = (x / width).clamp(0.0, 1.0) as f32;
            self.reported.1 = None;
        }
    }
}
