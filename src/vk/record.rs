//! Command recording without `unsafe` outside this layer: a command buffer in the
//! recording state and the device it belongs to, with one method per command the
//! renderer records. Objects the layer owns (render passes, framebuffers, pipelines,
//! layouts, buffers) are taken by reference, so that they are alive while the call is
//! recorded; images are taken by raw handle, as passes keep them, and must belong to the
//! same device.

use ash::vk;

use super::{Buffer, Device, Framebuffer, Pipeline, PipelineLayout, RenderPass};

/// A command buffer being recorded on `device`.
#[derive(Clone, Copy)]
pub struct Recorder<'a> {
    device: &'a Device,
    cmd: vk::CommandBuffer,
}

impl<'a> Recorder<'a> {
    /// The recorder of `cmd`, which must be a command buffer of `device` in the
    /// recording state (begun by `commands::begin` or `commands::one_shot`) for as long
    /// as the recorder is used.
    ///
    /// # Safety
    /// `cmd` must have been allocated from a pool of `device` and be in the recording
    /// state; every method records into it.
    pub unsafe fn new(device: &'a Device, cmd: vk::CommandBuffer) -> Recorder<'a> {
        Recorder { device, cmd }
    }

    /// The device the commands are recorded for.
    pub fn device(&self) -> &'a Device {
        self.device
    }

    /// The raw command buffer (for the layer's own helpers that take one).
    pub fn raw(&self) -> vk::CommandBuffer {
        self.cmd
    }

    /// Records a pipeline barrier (synchronization2, or its 1.1 translation).
    pub fn barrier(&self, info: &vk::DependencyInfo<'_>) {
        self.device.cmd_pipeline_barrier2(self.cmd, info);
    }

    /// Records image barriers alone.
    pub fn image_barriers(&self, barriers: &[vk::ImageMemoryBarrier2<'_>]) {
        self.barrier(&vk::DependencyInfo::default().image_memory_barriers(barriers));
    }

    /// Copies `regions` of buffer `src` into `dst`.
    pub fn copy_buffer(&self, src: &Buffer, dst: &Buffer, regions: &[vk::BufferCopy]) {
        // SAFETY: live buffers of this device with transfer usage (their owners' choice;
        // the validation layer checks).
        unsafe { self.device.raw.cmd_copy_buffer(self.cmd, src.raw, dst.raw, regions) };
    }

    /// Begins `render_pass` on `framebuffer` over `area`, inline contents, clearing the
    /// attachments the pass clears to `clears`.
    pub fn begin_render_pass(
        &self,
        render_pass: &RenderPass,
        framebuffer: &Framebuffer,
        area: vk::Rect2D,
        clears: &[vk::ClearValue],
    ) {
        let begin = vk::RenderPassBeginInfo::default()
            .render_pass(render_pass.raw)
            .framebuffer(framebuffer.raw)
            .render_area(area)
            .clear_values(clears);
        // SAFETY: the pass and framebuffer are live objects of this device (borrowed for
        // the call); the command buffer is recording (Recorder::new's contract).
        unsafe { self.device.raw.cmd_begin_render_pass(self.cmd, &begin, vk::SubpassContents::INLINE) };
    }

    /// Ends the render pass begun last.
    pub fn end_render_pass(&self) {
        // SAFETY: the command buffer is recording; the validation layer reports an end
        // without a begin.
        unsafe { self.device.raw.cmd_end_render_pass(self.cmd) };
    }

    /// Binds a graphics pipeline.
    pub fn bind_graphics_pipeline(&self, pipeline: &Pipeline) {
        // SAFETY: a live pipeline of this device, a recording command buffer.
        unsafe { self.device.raw.cmd_bind_pipeline(self.cmd, vk::PipelineBindPoint::GRAPHICS, pipeline.raw) };
    }

    /// Binds `sets` from set number `first` on for graphics pipelines of `layout`.
    pub fn bind_graphics_sets(&self, layout: &PipelineLayout, first: u32, sets: &[vk::DescriptorSet]) {
        // SAFETY: a live layout of this device; the sets were allocated on it by their
        // owners, whose pools outlive the frame's recording.
        unsafe {
            self.device.raw.cmd_bind_descriptor_sets(
                self.cmd,
                vk::PipelineBindPoint::GRAPHICS,
                layout.raw,
                first,
                sets,
                &[],
            )
        };
    }

    /// Pushes `bytes` at offset 0 of `layout`'s range (vertex and fragment stages).
    pub fn push_constants(&self, layout: &PipelineLayout, bytes: &[u8]) {
        // SAFETY: a live layout of this device; its push range covers both stages
        // (PipelineLayout::new), the validation layer checks the size.
        unsafe {
            self.device.raw.cmd_push_constants(
                self.cmd,
                layout.raw,
                vk::ShaderStageFlags::VERTEX | vk::ShaderStageFlags::FRAGMENT,
                0,
                bytes,
            )
        };
    }

    /// Sets a viewport over all of `extent` and the scissor `scissor`.
    pub fn set_viewport_scissor(&self, extent: vk::Extent2D, scissor: vk::Rect2D) {
        super::pipeline::set_viewport_scissor(self.device, self.cmd, extent, scissor);
    }

    /// Sets a viewport and scissor over all of `extent`.
    pub fn set_viewport(&self, extent: vk::Extent2D) {
        super::pipeline::set_viewport(self.device, self.cmd, extent);
    }

    /// Draws `vertices` vertices of one instance (the full-screen triangle: 3).
    pub fn draw(&self, vertices: u32) {
        // SAFETY: a recording command buffer; the bound pipeline has no vertex inputs or
        // its buffers are bound (the validation layer checks).
        unsafe { self.device.raw.cmd_draw(self.cmd, vertices, 1, 0, 0) };
    }

    /// Binds `vertices` at binding 0 and `indices` (u32) for indexed draws.
    pub fn bind_mesh_buffers(&self, vertices: &Buffer, indices: &Buffer) {
        // SAFETY: live buffers of this device, made with vertex and index usage by the
        // scene's upload.
        unsafe {
            self.device.raw.cmd_bind_vertex_buffers(self.cmd, 0, &[vertices.raw], &[0]);
            self.device.raw.cmd_bind_index_buffer(self.cmd, indices.raw, 0, vk::IndexType::UINT32);
        }
    }

    /// Draws `count` indices from `first` on, `vertex_offset` added to each.
    pub fn draw_indexed(&self, count: u32, first: u32, vertex_offset: i32) {
        // SAFETY: a recording command buffer with index and vertex buffers bound
        // (bind_mesh_buffers); the ranges are the upload's own.
        unsafe { self.device.raw.cmd_draw_indexed(self.cmd, count, 1, first, vertex_offset, 0) };
    }

    /// Copies `regions` of `buffer` into `image` (in `TRANSFER_DST_OPTIMAL`).
    pub fn copy_buffer_to_image(&self, buffer: &Buffer, image: vk::Image, regions: &[vk::BufferImageCopy]) {
        // SAFETY: a live buffer of this device; the image is one of its images, left in
        // TRANSFER_DST_OPTIMAL by the barrier the caller's access declared.
        unsafe {
            self.device.raw.cmd_copy_buffer_to_image(
                self.cmd,
                buffer.raw,
                image,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                regions,
            )
        };
    }

    /// Copies `regions` of `image` (in `TRANSFER_SRC_OPTIMAL`) into `buffer`.
    pub fn copy_image_to_buffer(&self, image: vk::Image, buffer: &Buffer, regions: &[vk::BufferImageCopy]) {
        // SAFETY: as copy_buffer_to_image, the other way.
        unsafe {
            self.device.raw.cmd_copy_image_to_buffer(
                self.cmd,
                image,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                buffer.raw,
                regions,
            )
        };
    }

    /// Copies `regions` from `src` (in `TRANSFER_SRC_OPTIMAL`) to `dst` (in
    /// `TRANSFER_DST_OPTIMAL`).
    pub fn copy_image(&self, src: vk::Image, dst: vk::Image, regions: &[vk::ImageCopy]) {
        // SAFETY: images of this device in the layouts named, by the caller's barriers.
        unsafe {
            self.device.raw.cmd_copy_image(
                self.cmd,
                src,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                dst,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                regions,
            )
        };
    }

    /// Blits `regions` from `src` (in `TRANSFER_SRC_OPTIMAL`) to `dst` (in
    /// `TRANSFER_DST_OPTIMAL`) with `filter`.
    pub fn blit_image(&self, src: vk::Image, dst: vk::Image, regions: &[vk::ImageBlit], filter: vk::Filter) {
        // SAFETY: as copy_image; the formats support blits (the caller's choice).
        unsafe {
            self.device.raw.cmd_blit_image(
                self.cmd,
                src,
                vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                dst,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                regions,
                filter,
            )
        };
    }

    /// Clears `range` of a colour image (in `TRANSFER_DST_OPTIMAL`) to `value`.
    pub fn clear_color_image(&self, image: vk::Image, range: vk::ImageSubresourceRange, value: [f32; 4]) {
        let colour = vk::ClearColorValue { float32: value };
        // SAFETY: an image of this device in TRANSFER_DST_OPTIMAL (the caller's barrier).
        unsafe {
            self.device.raw.cmd_clear_color_image(
                self.cmd,
                image,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &colour,
                &[range],
            )
        };
    }

    /// Clears `range` of a depth image (in `TRANSFER_DST_OPTIMAL`) to `depth`.
    pub fn clear_depth_image(&self, image: vk::Image, range: vk::ImageSubresourceRange, depth: f32) {
        let value = vk::ClearDepthStencilValue { depth, stencil: 0 };
        // SAFETY: as clear_color_image.
        unsafe {
            self.device.raw.cmd_clear_depth_stencil_image(
                self.cmd,
                image,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &value,
                &[range],
            )
        };
    }
}
