//! RAII images, buffers, samplers and the small handle types. Each holds an `Arc<Device>`
//! and destroys itself (and frees its memory) on drop.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::vulkan::{Allocation, AllocationCreateDesc, AllocationScheme};
use gpu_allocator::MemoryLocation;

use super::Device;
use crate::error::{Error, Result, VkContext};

/// Defines a struct that owns one Vulkan handle and destroys it on drop.
macro_rules! owned_handle {
    ($(#[$meta:meta])* $name:ident, $raw:ty, $destroy:ident) => {
        $(#[$meta])*
        pub struct $name {
            pub(crate) device: Arc<Device>,
            pub raw: $raw,
        }
        impl $name {
            /// Takes ownership of `raw` and names it; dropping the result destroys it.
            ///
            /// # Safety
            /// `raw` must be a live handle created on `device` that nothing else owns
            /// (adopting one twice would destroy it twice).
            pub unsafe fn from_raw(device: &Arc<Device>, raw: $raw, name: &str) -> Self {
                device.set_name(raw, name);
                $name { device: device.clone(), raw }
            }
        }
        impl Drop for $name {
            fn drop(&mut self) {
                // SAFETY: the handle was created on this device and the executor waits for
                // the frame's fence before dropping anything a command buffer used.
                unsafe { self.device.raw.$destroy(self.raw, None) };
            }
        }
    };
}

owned_handle!(
    /// A render pass.
    RenderPass, vk::RenderPass, destroy_render_pass);
owned_handle!(
    /// A framebuffer.
    Framebuffer, vk::Framebuffer, destroy_framebuffer);
owned_handle!(
    /// A graphics or compute pipeline.
    Pipeline, vk::Pipeline, destroy_pipeline);
owned_handle!(
    /// A pipeline layout.
    PipelineLayout, vk::PipelineLayout, destroy_pipeline_layout);
owned_handle!(
    /// A descriptor-set layout.
    DescriptorSetLayout, vk::DescriptorSetLayout, destroy_descriptor_set_layout);
owned_handle!(
    /// A descriptor pool; its sets are freed with it.
    DescriptorPool, vk::DescriptorPool, destroy_descriptor_pool);
owned_handle!(
    /// A sampler.
    Sampler, vk::Sampler, destroy_sampler);
owned_handle!(
    /// A shader module (dropped once its pipelines exist).
    ShaderModule, vk::ShaderModule, destroy_shader_module);
owned_handle!(
    /// A fence.
    Fence, vk::Fence, destroy_fence);
owned_handle!(
    /// A binary semaphore.
    Semaphore, vk::Semaphore, destroy_semaphore);
owned_handle!(
    /// A command pool; its command buffers are freed with it.
    CommandPool, vk::CommandPool, destroy_command_pool);
owned_handle!(
    /// A query pool.
    QueryPool, vk::QueryPool, destroy_query_pool);
owned_handle!(
    /// An image view not owned by an [`Image`] (e.g. a swapchain view).
    ImageView, vk::ImageView, destroy_image_view);

impl Fence {
    /// A new fence, signalled or not.
    pub fn new(device: &Arc<Device>, signalled: bool, name: &str) -> Result<Fence> {
        let flags = if signalled { vk::FenceCreateFlags::SIGNALED } else { vk::FenceCreateFlags::empty() };
        // SAFETY: a valid create-info built above, whose pointers outlive the call; the handle returned is owned by the value made from it.
        let raw = unsafe { device.raw.create_fence(&vk::FenceCreateInfo::default().flags(flags), None) }
            .vk("vkCreateFence")?;
        // SAFETY: created just above on this device, owned by nothing else.
        Ok(unsafe { Fence::from_raw(device, raw, name) })
    }

    /// Waits for the fence without a time limit.
    pub fn wait(&self) -> Result<()> {
        // SAFETY: a live fence of this device (reset only once waited for).
        unsafe { self.device.raw.wait_for_fences(&[self.raw], true, u64::MAX) }.vk("vkWaitForFences")
    }

    /// Returns the fence to the unsignalled state.
    pub fn reset(&self) -> Result<()> {
        // SAFETY: a live fence of this device (reset only once waited for).
        unsafe { self.device.raw.reset_fences(&[self.raw]) }.vk("vkResetFences")
    }
}

impl Semaphore {
    /// A new binary semaphore.
    pub fn new(device: &Arc<Device>, name: &str) -> Result<Semaphore> {
        // SAFETY: a valid create-info built above, whose pointers outlive the call; the handle returned is owned by the value made from it.
        let raw = unsafe { device.raw.create_semaphore(&vk::SemaphoreCreateInfo::default(), None) }
            .vk("vkCreateSemaphore")?;
        // SAFETY: created just above on this device, owned by nothing else.
        Ok(unsafe { Semaphore::from_raw(device, raw, name) })
    }
}

impl Sampler {
    /// A sampler, `linear` or nearest (mipmaps likewise), clamped to the edge except in u
    /// when `repeat_u` (equirectangular maps wrap around in longitude) and in v when
    /// `repeat_v` (surface textures tile in both).
    pub fn new(device: &Arc<Device>, linear: bool, repeat_u: bool, repeat_v: bool, name: &str) -> Result<Sampler> {
        let filter = if linear { vk::Filter::LINEAR } else { vk::Filter::NEAREST };
        let mip = if linear { vk::SamplerMipmapMode::LINEAR } else { vk::SamplerMipmapMode::NEAREST };
        let mode =
            |repeat: bool| if repeat { vk::SamplerAddressMode::REPEAT } else { vk::SamplerAddressMode::CLAMP_TO_EDGE };
        let info = vk::SamplerCreateInfo::default()
            .mag_filter(filter)
            .min_filter(filter)
            .mipmap_mode(mip)
            .address_mode_u(mode(repeat_u))
            .address_mode_v(mode(repeat_v))
            .address_mode_w(vk::SamplerAddressMode::CLAMP_TO_EDGE)
            .max_lod(vk::LOD_CLAMP_NONE);
        // SAFETY: a valid create-info built above, whose pointers outlive the call; the handle returned is owned by the value made from it.
        let raw = unsafe { device.raw.create_sampler(&info, None) }.vk("vkCreateSampler")?;
        // SAFETY: created just above on this device, owned by nothing else.
        Ok(unsafe { Sampler::from_raw(device, raw, name) })
    }
}

/// What an image is created with.
#[derive(Clone, Debug)]
pub struct ImageDesc {
    pub name: String,
    pub format: vk::Format,
    pub width: u32,
    pub height: u32,
    pub layers: u32,
    pub mips: u32,
    pub usage: vk::ImageUsageFlags,
    /// Also create one 2D view of level 0 per layer (for rendering into single layers).
    pub layer_views: bool,
    /// The type of the view of all layers (2D, 2D array, cube...).
    pub view_type: vk::ImageViewType,
}

impl ImageDesc {
    /// A single-layer, single-mip 2D image.
    pub fn new_2d(
        name: impl Into<String>,
        format: vk::Format,
        width: u32,
        height: u32,
        usage: vk::ImageUsageFlags,
    ) -> Self {
        ImageDesc {
            name: name.into(),
            format,
            width,
            height,
            layers: 1,
            mips: 1,
            usage,
            layer_views: false,
            view_type: vk::ImageViewType::TYPE_2D,
        }
    }

    /// A 2D-array image of `layers` layers, viewed as an array even with one layer.
    pub fn new_array(
        name: impl Into<String>,
        format: vk::Format,
        width: u32,
        height: u32,
        layers: u32,
        usage: vk::ImageUsageFlags,
    ) -> Self {
        ImageDesc {
            layers,
            view_type: vk::ImageViewType::TYPE_2D_ARRAY,
            ..ImageDesc::new_2d(name, format, width, height, usage)
        }
    }
}

/// A GPU image with its memory and views.
pub struct Image {
    device: Arc<Device>,
    pub raw: vk::Image,
    /// The view of all layers and mips, of `desc.view_type`.
    pub view: vk::ImageView,
    /// One 2D view of level 0 per layer, when asked for.
    pub layer_views: Vec<vk::ImageView>,
    /// One view per mip level, when there are several (rendering into one level).
    pub mip_views: Vec<vk::ImageView>,
    allocation: Option<Allocation>,
    pub desc: ImageDesc,
    /// Bytes of device memory this image holds.
    pub bytes: u64,
}

/// True for depth formats.
pub fn is_depth_format(format: vk::Format) -> bool {
    matches!(
        format,
        vk::Format::D16_UNORM | vk::Format::D32_SFLOAT | vk::Format::D24_UNORM_S8_UINT | vk::Format::D32_SFLOAT_S8_UINT
    )
}

/// The aspect a view of `format` covers.
pub fn aspect_of(format: vk::Format) -> vk::ImageAspectFlags {
    if is_depth_format(format) {
        vk::ImageAspectFlags::DEPTH
    } else {
        vk::ImageAspectFlags::COLOR
    }
}

/// Bytes per texel of the formats the renderer uses.
pub fn texel_bytes(format: vk::Format) -> u64 {
    match format {
        vk::Format::R8_UNORM => 1,
        vk::Format::R16_SFLOAT => 2,
        vk::Format::R8G8B8A8_UNORM
        | vk::Format::R8G8B8A8_SRGB
        | vk::Format::B8G8R8A8_UNORM
        | vk::Format::B8G8R8A8_SRGB
        | vk::Format::R32_SFLOAT
        | vk::Format::R32_UINT
        | vk::Format::D32_SFLOAT
        | vk::Format::R16G16_SFLOAT
        | vk::Format::A2B10G10R10_UNORM_PACK32 => 4,
        vk::Format::R16G16B16A16_SFLOAT | vk::Format::R32G32_SFLOAT | vk::Format::R32G32_UINT => 8,
        vk::Format::R32G32B32A32_SFLOAT | vk::Format::R32G32B32A32_UINT => 16,
        _ => 16,
    }
}

impl Image {
    /// Creates the image, binds device-local memory and creates its views.
    pub fn new(device: &Arc<Device>, desc: ImageDesc) -> Result<Image> {
        let max = device.max_image_dimension_2d();
        if desc.width == 0 || desc.height == 0 || desc.width > max || desc.height > max {
            return Err(Error::Limit(format!(
                "image {} of {}x{} is outside this device's range 1..={max}",
                desc.name, desc.width, desc.height
            )));
        }
        if desc.layers == 0 || desc.layers > device.max_array_layers() {
            return Err(Error::Limit(format!(
                "image {} needs {} layers; this device allows 1..={}",
                desc.name,
                desc.layers,
                device.max_array_layers()
            )));
        }
        let info = vk::ImageCreateInfo::default()
            .image_type(vk::ImageType::TYPE_2D)
            .format(desc.format)
            .extent(vk::Extent3D { width: desc.width, height: desc.height, depth: 1 })
            .mip_levels(desc.mips)
            .array_layers(desc.layers)
            .samples(vk::SampleCountFlags::TYPE_1)
            .tiling(vk::ImageTiling::OPTIMAL)
            .usage(desc.usage)
            .sharing_mode(vk::SharingMode::EXCLUSIVE)
            .initial_layout(vk::ImageLayout::UNDEFINED);
        // SAFETY: a valid create-info built above, whose pointers outlive the call; the handle returned is owned by the value made from it.
        let raw = unsafe { device.raw.create_image(&info, None) }.vk("vkCreateImage")?;
        device.count_image();
        device.set_name(raw, &desc.name);
        let mut image = Image {
            device: device.clone(),
            raw,
            view: vk::ImageView::null(),
            layer_views: Vec::new(),
            mip_views: Vec::new(),
            allocation: None,
            bytes: 0,
            desc,
        };
        // SAFETY: a live handle created just above.
        let requirements = unsafe { device.raw.get_image_memory_requirements(raw) };
        let allocation = device
            .allocator()
            .allocate(&AllocationCreateDesc {
                name: &image.desc.name,
                requirements,
                location: MemoryLocation::GpuOnly,
                linear: false,
                allocation_scheme: AllocationScheme::GpuAllocatorManaged,
            })
            .map_err(|source| Error::Alloc {
                what: format!("image {} ({} bytes)", image.desc.name, requirements.size),
                source,
            })?;
        // SAFETY: the allocation is fresh, sized and aligned by its requirements, and not bound to anything else.
        unsafe { device.raw.bind_image_memory(raw, allocation.memory(), allocation.offset()) }
            .vk("vkBindImageMemory")?;
        image.bytes = allocation.size();
        image.allocation = Some(allocation);

        let all_mips = (0, image.desc.mips);
        image.view = image.create_view(image.desc.view_type, 0, image.desc.layers, all_mips)?;
        if image.desc.layer_views {
            for layer in 0..image.desc.layers {
                // Level 0 alone: a layer view is a render target (a cube face, a layer of
                // a layered image whose other levels a blit makes).
                let v = image.create_view(vk::ImageViewType::TYPE_2D, layer, 1, (0, 1))?;
                image.layer_views.push(v);
            }
        }
        if image.desc.mips > 1 {
            for level in 0..image.desc.mips {
                let v = image.create_view(image.desc.view_type, 0, image.desc.layers, (level, 1))?;
                image.mip_views.push(v);
            }
        }
        Ok(image)
    }

    fn create_view(
        &self,
        view_type: vk::ImageViewType,
        base_layer: u32,
        layers: u32,
        (base_mip, mips): (u32, u32),
    ) -> Result<vk::ImageView> {
        let info = vk::ImageViewCreateInfo::default()
            .image(self.raw)
            .view_type(view_type)
            .format(self.desc.format)
            .subresource_range(vk::ImageSubresourceRange {
                aspect_mask: aspect_of(self.desc.format),
                base_mip_level: base_mip,
                level_count: mips,
                base_array_layer: base_layer,
                layer_count: layers,
            });
        // SAFETY: a valid create-info built above, whose pointers outlive the call; the handle returned is owned by the value made from it.
        let view = unsafe { self.device.raw.create_image_view(&info, None) }.vk("vkCreateImageView")?;
        self.device.set_name(view, &format!("{} view {base_layer}+{layers} mip {base_mip}+{mips}", self.desc.name));
        Ok(view)
    }

    /// A 2D view of one layer at one level, owned by the caller (a pass that renders
    /// into one level of a layered chain and samples the level above it).
    pub fn level_view(&self, layer: u32, level: u32) -> Result<ImageView> {
        let raw = self.create_view(vk::ImageViewType::TYPE_2D, layer, 1, (level, 1))?;
        Ok(ImageView { device: self.device.clone(), raw })
    }

    /// The view a render pass writes: level 0 of an image with several levels (the
    /// others are made from it), the whole image otherwise.
    pub fn attachment_view(&self) -> vk::ImageView {
        self.mip_views.first().copied().unwrap_or(self.view)
    }

    /// The whole image as a subresource range.
    /// Gives the image (and its debug label) a new name, when a frame reuses it for
    /// another purpose.
    pub fn rename(&mut self, name: &str) {
        if self.desc.name != name {
            self.desc.name = name.to_string();
            self.device.set_name(self.raw, name);
        }
    }

    pub fn full_range(&self) -> vk::ImageSubresourceRange {
        vk::ImageSubresourceRange {
            aspect_mask: aspect_of(self.desc.format),
            base_mip_level: 0,
            level_count: self.desc.mips,
            base_array_layer: 0,
            layer_count: self.desc.layers,
        }
    }

    /// Width and height as an extent.
    pub fn extent(&self) -> vk::Extent2D {
        vk::Extent2D { width: self.desc.width, height: self.desc.height }
    }
}

impl Drop for Image {
    fn drop(&mut self) {
        // SAFETY: the views and the image are owned by self; the owner (the frame's pool,
        // a pass) waited for the GPU work that used them.
        unsafe {
            for v in self.layer_views.drain(..).chain(self.mip_views.drain(..)) {
                self.device.raw.destroy_image_view(v, None);
            }
            self.device.raw.destroy_image_view(self.view, None);
            self.device.raw.destroy_image(self.raw, None);
        }
        if let Some(a) = self.allocation.take() {
            // Freeing can only fail for a foreign allocation, which this is not.
            let _ = self.device.allocator().free(a);
        }
    }
}

/// A GPU buffer with its memory; host-visible buffers stay mapped.
pub struct Buffer {
    device: Arc<Device>,
    pub raw: vk::Buffer,
    allocation: Option<Allocation>,
    pub size: u64,
    pub name: String,
}

impl Buffer {
    /// Creates a buffer of `size` bytes in `location`.
    pub fn new(
        device: &Arc<Device>,
        name: &str,
        size: u64,
        usage: vk::BufferUsageFlags,
        location: MemoryLocation,
    ) -> Result<Buffer> {
        let size = size.max(4);
        let info = vk::BufferCreateInfo::default().size(size).usage(usage).sharing_mode(vk::SharingMode::EXCLUSIVE);
        // SAFETY: a valid create-info built above, whose pointers outlive the call; the handle returned is owned by the value made from it.
        let raw = unsafe { device.raw.create_buffer(&info, None) }.vk("vkCreateBuffer")?;
        device.set_name(raw, name);
        let mut buffer = Buffer { device: device.clone(), raw, allocation: None, size, name: name.to_string() };
        // SAFETY: a live handle created just above.
        let requirements = unsafe { device.raw.get_buffer_memory_requirements(raw) };
        let allocation = device
            .allocator()
            .allocate(&AllocationCreateDesc {
                name,
                requirements,
                location,
                linear: true,
                allocation_scheme: AllocationScheme::GpuAllocatorManaged,
            })
            .map_err(|source| Error::Alloc { what: format!("buffer {name} ({size} bytes)"), source })?;
        // SAFETY: the allocation is fresh, sized and aligned by its requirements, and not bound to anything else.
        unsafe { device.raw.bind_buffer_memory(raw, allocation.memory(), allocation.offset()) }
            .vk("vkBindBufferMemory")?;
        buffer.allocation = Some(allocation);
        Ok(buffer)
    }

    /// Bytes of device memory this buffer holds.
    pub fn bytes(&self) -> u64 {
        self.allocation.as_ref().map(|a| a.size()).unwrap_or(0)
    }

    /// Copies `data` into a host-visible buffer at `offset`.
    pub fn write<T: bytemuck::Pod>(&mut self, offset: u64, data: &[T]) -> Result<()> {
        let bytes = std::mem::size_of_val(data) as u64;
        if offset + bytes > self.size {
            return Err(Error::Limit(format!(
                "write of {bytes} bytes at {offset} overflows buffer {} of {} bytes",
                self.name, self.size
            )));
        }
        let allocation = self.allocation.as_mut().expect("a live buffer has memory");
        let slice = allocation
            .mapped_slice_mut()
            .ok_or_else(|| Error::Limit(format!("buffer {} is not host-visible", self.name)))?;
        let src: &[u8] = bytemuck::cast_slice(data);
        slice[offset as usize..(offset + bytes) as usize].copy_from_slice(src);
        Ok(())
    }

    /// The contents of a host-visible buffer.
    pub fn read(&self) -> Result<&[u8]> {
        let allocation = self.allocation.as_ref().expect("a live buffer has memory");
        allocation
            .mapped_slice()
            .map(|s| &s[..self.size as usize])
            .ok_or_else(|| Error::Limit(format!("buffer {} is not host-visible", self.name)))
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        // SAFETY: owned by self; the owner waited for the GPU work that used it.
        unsafe { self.device.raw.destroy_buffer(self.raw, None) };
        if let Some(a) = self.allocation.take() {
            let _ = self.device.allocator().free(a);
        }
    }
}
