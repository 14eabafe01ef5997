//! Window surface and swapchain, recreated on resize and when out of date.

use std::sync::Arc;

use ash::vk;

use super::sync::ImageState;
use super::{Device, ImageView, Semaphore};
use crate::error::{Error, Result, VkContext};

/// A presentable surface of a window.
pub struct Surface {
    device: Arc<Device>,
    loader: ash::khr::surface::Instance,
    pub raw: vk::SurfaceKHR,
}

impl Surface {
    /// Creates the surface of a window from its raw handles.
    ///
    /// # Safety
    /// The handles must stay valid for the surface's lifetime (the window outlives it).
    pub unsafe fn new(
        device: &Arc<Device>,
        display: raw_window_handle::RawDisplayHandle,
        window: raw_window_handle::RawWindowHandle,
    ) -> Result<Surface> {
        let raw = ash_window::create_surface(&device.entry, &device.instance, display, window, None)
            .vk("vkCreate*SurfaceKHR")?;
        let loader = ash::khr::surface::Instance::new(&device.entry, &device.instance);
        let supported = loader
            .get_physical_device_surface_support(device.physical, device.queue_family, raw)
            .vk("vkGetPhysicalDeviceSurfaceSupportKHR")?;
        if !supported {
            loader.destroy_surface(raw, None);
            return Err(Error::NoDevice(format!("{} cannot present to this window", device.description)));
        }
        Ok(Surface { device: device.clone(), loader, raw })
    }
}

impl Drop for Surface {
    fn drop(&mut self) {
        let _ = &self.device;
        // SAFETY: owned by self; the owner waited for the GPU work that used it.
        unsafe { self.loader.destroy_surface(self.raw, None) };
    }
}

/// The swapchain and what each of its images has been through.
pub struct Swapchain {
    device: Arc<Device>,
    loader: ash::khr::swapchain::Device,
    pub raw: vk::SwapchainKHR,
    pub images: Vec<vk::Image>,
    pub states: Vec<ImageState>,
    pub format: vk::Format,
    pub extent: vk::Extent2D,
    /// Signalled when each image's frame is done, waited on by present. One per image,
    /// so a semaphore is never reused while the presentation engine may still hold it.
    pub rendered: Vec<Semaphore>,
    /// A colour view of each image, for a render pass that draws over the copied frame
    /// (the viewer's panel).
    pub views: Vec<ImageView>,
}

/// The stage that waits on an acquire semaphore: the copy of the frame into the image.
pub const ACQUIRE_WAIT_STAGE: vk::PipelineStageFlags2 = vk::PipelineStageFlags2::ALL_TRANSFER;

/// Outcome of acquiring an image.
pub enum Acquired {
    Image(u32),
    /// The swapchain no longer matches the surface: recreate it and try again.
    OutOfDate,
}

impl Swapchain {
    /// Creates a FIFO swapchain of `width`×`height` (clamped to what the surface allows),
    /// preferring an sRGB format, replacing `old` if given.
    pub fn new(
        device: &Arc<Device>,
        surface: &Surface,
        width: u32,
        height: u32,
        old: Option<&Swapchain>,
    ) -> Result<Swapchain> {
        // SAFETY: queries on the live instance and a physical device it enumerated; the output is owned memory.
        let caps = unsafe { surface.loader.get_physical_device_surface_capabilities(device.physical, surface.raw) }
            .vk("vkGetPhysicalDeviceSurfaceCapabilitiesKHR")?;
        // SAFETY: queries on the live instance and a physical device it enumerated; the output is owned memory.
        let formats = unsafe { surface.loader.get_physical_device_surface_formats(device.physical, surface.raw) }
            .vk("vkGetPhysicalDeviceSurfaceFormatsKHR")?;
        let chosen = formats
            .iter()
            .find(|f| f.format == vk::Format::B8G8R8A8_SRGB || f.format == vk::Format::R8G8B8A8_SRGB)
            .or_else(|| formats.first())
            .copied()
            .ok_or_else(|| Error::NoDevice("the surface offers no format".into()))?;
        if !matches!(chosen.format, vk::Format::B8G8R8A8_SRGB | vk::Format::R8G8B8A8_SRGB) {
            log::warn!("no sRGB swapchain format; the window will look darker than the PNGs ({:?})", chosen.format);
        }
        let extent = if caps.current_extent.width != u32::MAX {
            caps.current_extent
        } else {
            vk::Extent2D {
                width: width.clamp(caps.min_image_extent.width, caps.max_image_extent.width),
                height: height.clamp(caps.min_image_extent.height, caps.max_image_extent.height),
            }
        };
        let mut count = (caps.min_image_count + 1).max(2);
        if caps.max_image_count > 0 {
            count = count.min(caps.max_image_count);
        }
        let loader = ash::khr::swapchain::Device::new(&device.instance, &device.raw);
        let info = vk::SwapchainCreateInfoKHR::default()
            .surface(surface.raw)
            .min_image_count(count)
            .image_format(chosen.format)
            .image_color_space(chosen.color_space)
            .image_extent(extent)
            .image_array_layers(1)
            .image_usage(vk::ImageUsageFlags::TRANSFER_DST | vk::ImageUsageFlags::COLOR_ATTACHMENT)
            .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
            .pre_transform(caps.current_transform)
            .composite_alpha(vk::CompositeAlphaFlagsKHR::OPAQUE)
            .present_mode(vk::PresentModeKHR::FIFO)
            .clipped(true)
            .old_swapchain(old.map(|o| o.raw).unwrap_or_default());
        // SAFETY: a valid create-info built above, whose pointers outlive the call; the handle returned is owned by the value made from it.
        let raw = unsafe { loader.create_swapchain(&info, None) }.vk("vkCreateSwapchainKHR")?;
        device.set_name(raw, "swapchain");
        // SAFETY: a swapchain created just above.
        let images = unsafe { loader.get_swapchain_images(raw) }.vk("vkGetSwapchainImagesKHR")?;
        let mut rendered = Vec::new();
        let mut views = Vec::new();
        for (i, image) in images.iter().enumerate() {
            device.set_name(*image, &format!("swapchain image {i}"));
            rendered.push(Semaphore::new(device, &format!("swapchain image {i} rendered"))?);
            let info = vk::ImageViewCreateInfo::default()
                .image(*image)
                .view_type(vk::ImageViewType::TYPE_2D)
                .format(chosen.format)
                .subresource_range(vk::ImageSubresourceRange {
                    aspect_mask: vk::ImageAspectFlags::COLOR,
                    base_mip_level: 0,
                    level_count: 1,
                    base_array_layer: 0,
                    layer_count: 1,
                });
            // SAFETY: a valid create-info of an image of this swapchain; the view is
            // dropped before the swapchain (Drop below).
            let view = unsafe { device.raw.create_image_view(&info, None) }.vk("vkCreateImageView")?;
            // SAFETY: created just above on this device, owned by nothing else.
            views.push(unsafe { ImageView::from_raw(device, view, &format!("swapchain image {i} view")) });
        }
        let states = vec![acquired_state(); images.len()];
        Ok(Swapchain {
            device: device.clone(),
            loader,
            raw,
            images,
            states,
            format: chosen.format,
            extent,
            rendered,
            views,
        })
    }

    /// Acquires the next image, signalling `ready` when it may be written.
    pub fn acquire(&self, ready: vk::Semaphore) -> Result<Acquired> {
        // SAFETY: a live swapchain; the semaphore is unsignalled (its last wait has completed).
        match unsafe { self.loader.acquire_next_image(self.raw, u64::MAX, ready, vk::Fence::null()) } {
            Ok((index, false)) => Ok(Acquired::Image(index)),
            // Suboptimal: the image is usable (and `ready` will be signalled), but the
            // caller should recreate after presenting it.
            Ok((index, true)) => Ok(Acquired::Image(index)),
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(Acquired::OutOfDate),
            Err(e) => Err(Error::Vk { call: "vkAcquireNextImageKHR", result: e }),
        }
    }

    /// Presents image `index` once its `rendered` semaphore signals. Returns false when
    /// the swapchain is out of date or suboptimal and should be recreated.
    pub fn present(&mut self, index: u32) -> Result<bool> {
        let waits = [self.rendered[index as usize].raw];
        let swapchains = [self.raw];
        let indices = [index];
        let info =
            vk::PresentInfoKHR::default().wait_semaphores(&waits).swapchains(&swapchains).image_indices(&indices);
        // SAFETY: the image was acquired and rendered; the wait semaphore is signalled by that frame's submission; the queue is held by with_queue.
        let result = self.device.with_queue(|queue| unsafe { self.loader.queue_present(queue, &info) });
        // The next use of this image starts after another acquire.
        self.states[index as usize] = acquired_state();
        match result {
            Ok(false) => Ok(true),
            Ok(true) | Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(false),
            Err(e) => Err(Error::Vk { call: "vkQueuePresentKHR", result: e }),
        }
    }
}

/// The state of a freshly acquired image: contents undefined, and the only thing to wait
/// for is the acquire semaphore, waited on at [`ACQUIRE_WAIT_STAGE`]. Naming that stage
/// as the "previous write" makes the first barrier chain after the semaphore wait.
pub fn acquired_state() -> ImageState {
    ImageState { write_stage: ACQUIRE_WAIT_STAGE, ..ImageState::default() }
}

impl Drop for Swapchain {
    fn drop(&mut self) {
        // The caller waits for the device to be idle before replacing or dropping it.
        // The views of its images go first.
        self.views.clear();
        // SAFETY: owned by self; the owner waited for the GPU work that used it.
        unsafe { self.loader.destroy_swapchain(self.raw, None) };
    }
}
