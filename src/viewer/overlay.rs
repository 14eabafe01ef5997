//! The panel's GPU side: egui's triangles recorded by `egui-ash-renderer` into the
//! overlay pass of the frame, in a render pass that keeps the copied picture.

use std::cell::RefCell;
use std::sync::Arc;

use ash::vk;

use crate::error::{Error, Result};
use crate::render::{ExternalImage, Overlay};
use crate::vk::{AttachmentDesc, CommandPool, Device, Framebuffer, Load, Recorder, RenderPass};

/// What egui drew this frame, and the objects that draw it on the swapchain image.
pub struct EguiOverlay {
    inner: RefCell<Inner>,
}

struct Inner {
    // Dropped before the render pass its pipeline was made for.
    renderer: egui_ash_renderer::Renderer,
    /// One per swapchain image (rebuilt with the swapchain).
    framebuffers: Vec<Framebuffer>,
    render_pass: RenderPass,
    /// For egui's texture uploads (the font atlas), which wait for the queue.
    upload_pool: CommandPool,
    primitives: Vec<egui::ClippedPrimitive>,
    /// Textures egui freed in the frame last drawn, freed before the next.
    to_free: Vec<egui::TextureId>,
    pixels_per_point: f32,
    /// The first error egui's renderer returned while recording (reported after the
    /// frame's submission: a pass cannot fail while it records).
    error: Option<String>,
    device: Arc<Device>,
}

fn renderer_error(what: &str, e: egui_ash_renderer::RendererError) -> Error {
    Error::NoDevice(format!("the panel's renderer, {what}: {e}"))
}

impl EguiOverlay {
    /// The render pass and egui's pipeline for swapchain images of `format`, and a
    /// framebuffer per view.
    pub fn new(
        device: &Arc<Device>,
        format: vk::Format,
        views: &[vk::ImageView],
        extent: vk::Extent2D,
        frames_in_flight: usize,
    ) -> Result<EguiOverlay> {
        // The executor leaves the swapchain image a colour attachment with the picture
        // in it: the pass loads it and draws over it.
        let attachment = AttachmentDesc { format, load: Load::Keep, layout: vk::ImageLayout::COLOR_ATTACHMENT_OPTIMAL };
        let render_pass = RenderPass::new(device, &[attachment], None, "panel")?;
        let renderer = egui_ash_renderer::Renderer::with_default_allocator(
            &device.instance,
            device.physical,
            device.raw.clone(),
            render_pass.raw,
            egui_ash_renderer::Options {
                in_flight_frames: frames_in_flight,
                // The swapchain's format is sRGB: the shader writes linear values.
                srgb_framebuffer: matches!(format, vk::Format::B8G8R8A8_SRGB | vk::Format::R8G8B8A8_SRGB),
                ..Default::default()
            },
        )
        .map_err(|e| renderer_error("creation", e))?;
        let upload_pool = CommandPool::new(device, "panel uploads")?;
        let mut inner = Inner {
            renderer,
            framebuffers: Vec::new(),
            render_pass,
            upload_pool,
            primitives: Vec::new(),
            to_free: Vec::new(),
            pixels_per_point: 1.0,
            error: None,
            device: device.clone(),
        };
        inner.framebuffers = framebuffers(device, &inner.render_pass, views, extent)?;
        Ok(EguiOverlay { inner: RefCell::new(inner) })
    }

    /// New framebuffers for a recreated swapchain (the device is idle).
    pub fn resize(&self, views: &[vk::ImageView], extent: vk::Extent2D) -> Result<()> {
        let mut inner = self.inner.borrow_mut();
        inner.framebuffers.clear();
        let fresh = framebuffers(&inner.device, &inner.render_pass, views, extent)?;
        inner.framebuffers = fresh;
        Ok(())
    }

    /// Takes egui's output for the next frame: uploads and frees its textures (after
    /// waiting for the device, so that no frame in flight still samples them; egui
    /// changes its textures only when it needs new glyphs) and keeps its triangles.
    pub fn prepare(&self, ctx: &egui::Context, output: egui::FullOutput) -> Result<()> {
        let mut inner = self.inner.borrow_mut();
        let mut delta = output.textures_delta;
        if !delta.set.is_empty() || !inner.to_free.is_empty() {
            inner.device.wait_idle()?;
            let pool = inner.upload_pool.raw;
            let device = inner.device.clone();
            // What the last frame drew with and egui no longer needs.
            let to_free = std::mem::take(&mut inner.to_free);
            inner.renderer.free_textures(&to_free).map_err(|e| renderer_error("freeing a texture", e))?;
            device
                .with_queue(|queue| inner.renderer.set_textures(queue, pool, &delta.set))
                .map_err(|e| renderer_error("uploading a texture", e))?;
        }
        // This frame may still draw with them: they go before the next.
        inner.to_free.append(&mut delta.free);
        inner.pixels_per_point = output.pixels_per_point;
        inner.primitives = ctx.tessellate(output.shapes, output.pixels_per_point);
        Ok(())
    }

    /// Nothing to draw in the next frame.
    pub fn clear(&self) {
        self.inner.borrow_mut().primitives.clear();
    }

    /// The error recording last met, if any (taken).
    pub fn take_error(&self) -> Option<Error> {
        self.inner.borrow_mut().error.take().map(Error::NoDevice)
    }
}

fn framebuffers(
    device: &Arc<Device>,
    render_pass: &RenderPass,
    views: &[vk::ImageView],
    extent: vk::Extent2D,
) -> Result<Vec<Framebuffer>> {
    views
        .iter()
        .enumerate()
        .map(|(i, v)| Framebuffer::new(device, render_pass, &[*v], extent, &format!("panel framebuffer {i}")))
        .collect()
}

impl Overlay for EguiOverlay {
    fn record(&self, rec: &Recorder<'_>, target: &ExternalImage) {
        let mut inner = self.inner.borrow_mut();
        let Inner { renderer, primitives, pixels_per_point, error, framebuffers, render_pass, .. } = &mut *inner;
        if primitives.is_empty() {
            return;
        }
        let Some(framebuffer) = framebuffers.get(target.index as usize) else { return };
        // The render area is what egui draws over (its clip rectangles), not the whole
        // image: the pass loads and stores only those pixels.
        let scale = *pixels_per_point;
        let covered = primitives.iter().fold(egui::Rect::NOTHING, |r, p| r.union(p.clip_rect));
        let x0 = ((covered.min.x * scale).floor().max(0.0) as u32).min(target.extent.width);
        let y0 = ((covered.min.y * scale).floor().max(0.0) as u32).min(target.extent.height);
        let x1 = ((covered.max.x * scale).ceil().max(0.0) as u32).min(target.extent.width);
        let y1 = ((covered.max.y * scale).ceil().max(0.0) as u32).min(target.extent.height);
        if x1 <= x0 || y1 <= y0 {
            return;
        }
        let area = vk::Rect2D {
            offset: vk::Offset2D { x: x0 as i32, y: y0 as i32 },
            extent: vk::Extent2D { width: x1 - x0, height: y1 - y0 },
        };
        rec.begin_render_pass(render_pass, framebuffer, area, &[]);
        if let Err(e) = renderer.cmd_draw(rec.raw(), target.extent, *pixels_per_point, primitives) {
            error.get_or_insert(format!("the panel's renderer, drawing: {e}"));
        }
        rec.end_render_pass();
    }
}
