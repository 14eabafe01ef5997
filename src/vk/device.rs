//! Instance, physical-device choice, logical device, queue, allocator and the
//! validation messenger. Works without a surface (headless) and with one (viewer).

use std::ffi::{c_char, c_void, CStr, CString};
use std::mem::ManuallyDrop;
use std::sync::{Arc, Mutex, MutexGuard};

use ash::vk;
use gpu_allocator::vulkan::{Allocator, AllocatorCreateDesc};

use crate::error::{Error, Result, VkContext};

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// What the caller asks of the device.
#[derive(Clone, Debug, Default)]
pub struct DeviceOptions {
    /// Khronos validation with synchronization validation. Also forced on by `SSDO_VALIDATION=1`.
    pub validation: bool,
    /// Instance extensions the window system needs (from `ash-window`).
    pub instance_extensions: Vec<&'static CStr>,
    /// Enable `VK_KHR_swapchain` (the viewer).
    pub swapchain: bool,
}

impl DeviceOptions {
    /// Options for headless use: validation as `SSDO_VALIDATION` says.
    pub fn headless() -> Self {
        DeviceOptions { validation: validation_requested(), ..Default::default() }
    }
}

/// True when the environment asks for validation (`SSDO_VALIDATION=1`).
pub fn validation_requested() -> bool {
    matches!(std::env::var("SSDO_VALIDATION").as_deref(), Ok("1") | Ok("on") | Ok("true"))
}

/// Messages the validation layer sent. Errors are kept; a test fails if there are any.
#[derive(Default)]
pub struct ValidationLog {
    errors: Mutex<Vec<String>>,
}

impl ValidationLog {
    /// Every validation error so far, oldest first.
    pub fn errors(&self) -> Vec<String> {
        lock(&self.errors).clone()
    }
    fn push(&self, message: String) {
        lock(&self.errors).push(message);
    }
}

use super::physical::pick_physical_device;

fn lock<T>(m: &Mutex<T>) -> MutexGuard<'_, T> {
    // A panic elsewhere while holding the lock leaves the data usable for our purposes.
    m.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

/// The validation layer's messages, collected for `validation_errors` and logged.
///
/// # Safety
/// Called by the loader only: `data` null or a callback-data struct valid for the call,
/// `user` the `Messages` the messenger was created with, alive as long as the device.
unsafe extern "system" fn messenger_callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    if data.is_null() {
        return vk::FALSE;
    }
    let data = &*data;
    let message = if data.p_message.is_null() {
        String::from("(no message)")
    } else {
        CStr::from_ptr(data.p_message).to_string_lossy().into_owned()
    };
    let is_validation = types.intersects(vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION);
    if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) && is_validation {
        log::error!("validation: {message}");
        if !user.is_null() {
            (*(user as *const ValidationLog)).push(message);
        }
    } else if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR)
        || severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::WARNING)
    {
        log::warn!("vulkan: {message}");
    } else {
        log::debug!("vulkan: {message}");
    }
    vk::FALSE
}

/// The logical device and everything needed to create and name objects on it.
/// Every other Vulkan object holds an `Arc<Device>`, so this is dropped last.
pub struct Device {
    pub entry: ash::Entry,
    pub instance: ash::Instance,
    pub raw: ash::Device,
    pub physical: vk::PhysicalDevice,
    pub queue: vk::Queue,
    pub queue_family: u32,
    pub properties: vk::PhysicalDeviceProperties,
    pub memory_properties: vk::PhysicalDeviceMemoryProperties,
    /// Human-readable device and driver, e.g. "llvmpipe (LLVM 15.0.6, 256 bits), Mesa 22.3.6".
    pub description: String,
    pub validation_enabled: bool,
    debug_instance: Option<ash::ext::debug_utils::Instance>,
    debug_device: Option<ash::ext::debug_utils::Device>,
    messenger: vk::DebugUtilsMessengerEXT,
    sync2: Option<ash::khr::synchronization2::Device>,
    allocator: ManuallyDrop<Mutex<Allocator>>,
    /// Shared with whoever wants to read it after the device is gone (leak reports
    /// arrive during vkDestroyDevice / vkDestroyInstance).
    validation: Arc<ValidationLog>,
    queue_lock: Mutex<()>,
    /// Images created on this device so far (allocation counts for tests and reports).
    images_created: std::sync::atomic::AtomicU64,
}

impl Device {
    /// Creates an instance and a device on the best Vulkan 1.2+ GPU, or lavapipe.
    /// `SSDO_DEVICE=<substring>` picks a device by name.
    pub fn new(options: &DeviceOptions) -> Result<Arc<Device>> {
        let validation_wanted = options.validation || validation_requested();
        // SAFETY: loading the system Vulkan loader; symbols are resolved by ash.
        let entry = unsafe { ash::Entry::load() }.map_err(|e| Error::Loader(e.to_string()))?;

        let layers = unsafe { entry.enumerate_instance_layer_properties() }.vk("vkEnumerateInstanceLayerProperties")?;
        let has_validation =
            layers.iter().any(|l| l.layer_name_as_c_str().map(|n| n == VALIDATION_LAYER).unwrap_or(false));
        if validation_wanted && !has_validation {
            return Err(Error::NoDevice(
                "validation was requested but VK_LAYER_KHRONOS_validation is not installed \
                 (Debian: apt-get install vulkan-validationlayers)"
                    .into(),
            ));
        }
        // SAFETY: queries on the live instance and a physical device it enumerated; the output is owned memory.
        let instance_exts = unsafe { entry.enumerate_instance_extension_properties(None) }
            .vk("vkEnumerateInstanceExtensionProperties")?;
        let has_ext =
            |name: &CStr| instance_exts.iter().any(|e| e.extension_name_as_c_str().map(|n| n == name).unwrap_or(false));
        let has_debug_utils = has_ext(ash::ext::debug_utils::NAME);

        let mut ext_names: Vec<*const c_char> = options.instance_extensions.iter().map(|e| e.as_ptr()).collect();
        if has_debug_utils {
            ext_names.push(ash::ext::debug_utils::NAME.as_ptr());
        }
        let layer_names: Vec<*const c_char> =
            if validation_wanted { vec![VALIDATION_LAYER.as_ptr()] } else { Vec::new() };

        let validation = Arc::new(ValidationLog::default());
        // The messenger keeps this pointer until vkDestroyInstance; the Device holds the
        // Arc until after that call (its fields drop after Drop::drop).
        let user_data = Arc::as_ptr(&validation) as *mut c_void;
        let mut messenger_info = vk::DebugUtilsMessengerCreateInfoEXT::default()
            .message_severity(
                vk::DebugUtilsMessageSeverityFlagsEXT::ERROR
                    | vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                    | vk::DebugUtilsMessageSeverityFlagsEXT::INFO,
            )
            .message_type(
                vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                    | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                    | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
            )
            .pfn_user_callback(Some(messenger_callback))
            .user_data(user_data);
        let enabled_features = [vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION];
        let mut validation_features =
            vk::ValidationFeaturesEXT::default().enabled_validation_features(&enabled_features);

        let app_name = c"ssdo";
        let app_info = vk::ApplicationInfo::default()
            .application_name(app_name)
            .application_version(vk::make_api_version(0, 0, 1, 0))
            .engine_name(app_name)
            .api_version(vk::API_VERSION_1_3);
        let mut instance_info = vk::InstanceCreateInfo::default()
            .application_info(&app_info)
            .enabled_extension_names(&ext_names)
            .enabled_layer_names(&layer_names);
        if has_debug_utils {
            // Chained so that messages from vkCreateInstance / vkDestroyInstance (leaks) arrive too.
            instance_info = instance_info.push_next(&mut messenger_info);
        }
        if validation_wanted {
            instance_info = instance_info.push_next(&mut validation_features);
        }
        // SAFETY: the create-info and the extension and layer names it points to outlive the call; the instance is destroyed by Device::drop (or just below on failure).
        let instance = unsafe { entry.create_instance(&instance_info, None) }.vk("vkCreateInstance")?;

        let (debug_instance, messenger) = if has_debug_utils {
            let di = ash::ext::debug_utils::Instance::new(&entry, &instance);
            let info = vk::DebugUtilsMessengerCreateInfoEXT::default()
                .message_severity(messenger_info.message_severity)
                .message_type(messenger_info.message_type)
                .pfn_user_callback(Some(messenger_callback))
                .user_data(user_data);
            // SAFETY: the callback is a plain function that lives as long as the program; the messenger is destroyed before the instance.
            match unsafe { di.create_debug_utils_messenger(&info, None) } {
                Ok(m) => (Some(di), m),
                Err(e) => {
                    // SAFETY: creating the device failed: nothing was made from the instance, which nothing else holds.
                    unsafe { instance.destroy_instance(None) };
                    return Err(Error::Vk { call: "vkCreateDebugUtilsMessengerEXT", result: e });
                }
            }
        } else {
            (None, vk::DebugUtilsMessengerEXT::null())
        };

        // From here on a failure must tear down what exists; a guard does it.
        let guard = InstanceGuard { instance: &instance, debug: debug_instance.as_ref(), messenger };
        let chosen = pick_physical_device(&instance, options.swapchain)?;
        let (physical, queue_family, api) = chosen;
        // SAFETY: queries on the live instance and a physical device it enumerated; the output is owned memory.
        let properties = unsafe { instance.get_physical_device_properties(physical) };
        // SAFETY: queries on the live instance and a physical device it enumerated; the output is owned memory.
        let memory_properties = unsafe { instance.get_physical_device_memory_properties(physical) };

        let mut device_exts: Vec<*const c_char> = Vec::new();
        let core13 = vk::api_version_minor(api) >= 3 || vk::api_version_major(api) > 1;
        if !core13 {
            device_exts.push(ash::khr::synchronization2::NAME.as_ptr());
        }
        if options.swapchain {
            device_exts.push(ash::khr::swapchain::NAME.as_ptr());
        }
        let priorities = [1.0f32];
        let queue_infos =
            [vk::DeviceQueueCreateInfo::default().queue_family_index(queue_family).queue_priorities(&priorities)];
        let mut sync2_features = vk::PhysicalDeviceSynchronization2Features::default().synchronization2(true);
        let features = vk::PhysicalDeviceFeatures::default();
        let device_info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queue_infos)
            .enabled_extension_names(&device_exts)
            .enabled_features(&features)
            .push_next(&mut sync2_features);
        // SAFETY: the physical device was enumerated from this instance; the create-info and the names it points to outlive the call.
        let raw = unsafe { instance.create_device(physical, &device_info, None) }.vk("vkCreateDevice")?;
        // SAFETY: the device was created with one queue of this family.
        let queue = unsafe { raw.get_device_queue(queue_family, 0) };
        let sync2 = (!core13).then(|| ash::khr::synchronization2::Device::new(&instance, &raw));
        let debug_device = debug_instance.as_ref().map(|_| ash::ext::debug_utils::Device::new(&instance, &raw));

        let allocator = Allocator::new(&AllocatorCreateDesc {
            instance: instance.clone(),
            device: raw.clone(),
            physical_device: physical,
            debug_settings: Default::default(),
            buffer_device_address: false,
            allocation_sizes: Default::default(),
        });
        let allocator = match allocator {
            Ok(a) => a,
            Err(source) => {
                // SAFETY: nothing made from the device outlives this failure path; nothing else holds it.
                unsafe { raw.destroy_device(None) };
                return Err(Error::Alloc { what: "the allocator".into(), source });
            }
        };
        std::mem::forget(guard);

        let name = properties
            .device_name_as_c_str()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|_| "unknown device".into());
        let description = format!(
            "{name}, Vulkan {}.{}.{}",
            vk::api_version_major(api),
            vk::api_version_minor(api),
            vk::api_version_patch(api)
        );
        log::info!("device: {description}; validation {}", if validation_wanted { "on" } else { "off" });
        Ok(Arc::new(Device {
            entry,
            instance,
            raw,
            physical,
            queue,
            queue_family,
            properties,
            memory_properties,
            description,
            validation_enabled: validation_wanted,
            debug_instance,
            debug_device,
            messenger,
            sync2,
            allocator: ManuallyDrop::new(Mutex::new(allocator)),
            validation,
            queue_lock: Mutex::new(()),
            images_created: std::sync::atomic::AtomicU64::new(0),
        }))
    }

    /// The GPU memory allocator.
    pub fn allocator(&self) -> MutexGuard<'_, Allocator> {
        lock(&self.allocator)
    }

    /// The validation log, readable after the device is dropped (for leak reports).
    pub fn validation_log(&self) -> Arc<ValidationLog> {
        self.validation.clone()
    }

    /// Validation errors reported so far (empty when validation is off).
    pub fn validation_errors(&self) -> Vec<String> {
        self.validation.errors()
    }

    /// Fails if the validation layer has reported any error.
    pub fn check_validation(&self) -> Result<()> {
        let errors = self.validation_errors();
        match errors.first() {
            None => Ok(()),
            Some(first) => Err(Error::Validation { count: errors.len(), first: first.clone() }),
        }
    }

    /// Gives a Vulkan object a debug name (shown by validation messages and tools).
    /// Number of images created on this device so far.
    pub fn images_created(&self) -> u64 {
        self.images_created.load(std::sync::atomic::Ordering::Relaxed)
    }

    /// Counts one more image (called by `Image::new`).
    pub(crate) fn count_image(&self) {
        self.images_created.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    }

    pub fn set_name<H: vk::Handle>(&self, handle: H, name: &str) {
        if let Some(debug) = &self.debug_device {
            let Ok(name) = CString::new(name) else { return };
            let info = vk::DebugUtilsObjectNameInfoEXT::default().object_handle(handle).object_name(&name);
            // Naming is a debugging aid; a failure here changes nothing else.
            // SAFETY: the handle named is a live object of this device; a failure to name is harmless.
            let _ = unsafe { debug.set_debug_utils_object_name(&info) };
        }
    }

    /// Opens a named region in a command buffer (debug label).
    pub fn begin_label(&self, cmd: vk::CommandBuffer, name: &str) {
        if let Some(debug) = &self.debug_device {
            let Ok(name) = CString::new(name) else { return };
            let label = vk::DebugUtilsLabelEXT::default().label_name(&name);
            // SAFETY: a recording command buffer of this device; labels are balanced by the caller (begin_label/end_label).
            unsafe { debug.cmd_begin_debug_utils_label(cmd, &label) };
        }
    }

    /// Closes the region opened by [`Device::begin_label`].
    pub fn end_label(&self, cmd: vk::CommandBuffer) {
        if let Some(debug) = &self.debug_device {
            // SAFETY: a recording command buffer of this device; labels are balanced by the caller (begin_label/end_label).
            unsafe { debug.cmd_end_debug_utils_label(cmd) };
        }
    }

    /// `vkCmdPipelineBarrier2`, core or through `VK_KHR_synchronization2`.
    pub fn cmd_pipeline_barrier2(&self, cmd: vk::CommandBuffer, info: &vk::DependencyInfo<'_>) {
        // SAFETY: a recording command buffer of this device (the callers' recorder or
        // one-shot); the barriers name live images of it.
        unsafe {
            match &self.sync2 {
                Some(ext) => ext.cmd_pipeline_barrier2(cmd, info),
                None => self.raw.cmd_pipeline_barrier2(cmd, info),
            }
        }
    }

    /// `vkCmdWriteTimestamp2`, core or through `VK_KHR_synchronization2`.
    pub fn cmd_write_timestamp2(
        &self,
        cmd: vk::CommandBuffer,
        stage: vk::PipelineStageFlags2,
        pool: vk::QueryPool,
        query: u32,
    ) {
        // SAFETY: a recording command buffer of this device; the query is in the pool's
        // range and was reset this frame (Timestamps).
        unsafe {
            match &self.sync2 {
                Some(ext) => ext.cmd_write_timestamp2(cmd, stage, pool, query),
                None => self.raw.cmd_write_timestamp2(cmd, stage, pool, query),
            }
        }
    }

    /// `vkQueueSubmit2`, core or through `VK_KHR_synchronization2`. Serialised: the queue is shared.
    pub fn queue_submit2(&self, submits: &[vk::SubmitInfo2<'_>], fence: vk::Fence) -> Result<()> {
        let _guard = lock(&self.queue_lock);
        // SAFETY: the queue is this device's and held by the lock; the command buffers
        // submitted were ended (commands::submit), the fence is unsignalled or null.
        unsafe {
            match &self.sync2 {
                Some(ext) => ext.queue_submit2(self.queue, submits, fence),
                None => self.raw.queue_submit2(self.queue, submits, fence),
            }
        }
        .vk("vkQueueSubmit2")
    }

    /// Runs `f` with the queue locked (present, wait idle).
    pub fn with_queue<R>(&self, f: impl FnOnce(vk::Queue) -> R) -> R {
        let _guard = lock(&self.queue_lock);
        f(self.queue)
    }

    /// Waits until the device has finished all work.
    pub fn wait_idle(&self) -> Result<()> {
        let _guard = lock(&self.queue_lock);
        // SAFETY: a live device; waiting has no other requirement.
        unsafe { self.raw.device_wait_idle() }.vk("vkDeviceWaitIdle")
    }

    /// The largest 2D image side the device supports.
    pub fn max_image_dimension_2d(&self) -> u32 {
        self.properties.limits.max_image_dimension2_d
    }

    /// The most layers a 2D-array image may have.
    pub fn max_array_layers(&self) -> u32 {
        self.properties.limits.max_image_array_layers
    }

    /// Every live allocation: (name, bytes), sorted by name.
    pub fn allocations(&self) -> Vec<(String, u64)> {
        let mut v: Vec<(String, u64)> =
            self.allocator().generate_report().allocations.into_iter().map(|a| (a.name, a.size)).collect();
        v.sort();
        v
    }

    /// Whether colour attachments of `format` (optimal tiling) can be blended into.
    pub fn can_blend(&self, format: vk::Format) -> bool {
        // SAFETY: the physical device belongs to this instance.
        let properties = unsafe { self.instance.get_physical_device_format_properties(self.physical, format) };
        properties.optimal_tiling_features.contains(vk::FormatFeatureFlags::COLOR_ATTACHMENT_BLEND)
    }

    /// Bytes of GPU memory the allocator holds in live allocations.
    pub fn allocated_bytes(&self) -> u64 {
        self.allocator().generate_report().total_allocated_bytes
    }
}

impl Drop for Device {
    fn drop(&mut self) {
        // SAFETY: the last Arc<Device> is gone, so every object made from it (each holds
        // one) has been destroyed; the wait drains what the queue still runs.
        unsafe {
            // Nothing may be in flight when the device goes away.
            let _ = self.raw.device_wait_idle();
            ManuallyDrop::drop(&mut self.allocator);
            self.raw.destroy_device(None);
            if let Some(debug) = &self.debug_instance {
                debug.destroy_debug_utils_messenger(self.messenger, None);
            }
            self.instance.destroy_instance(None);
        }
    }
}

/// Destroys the instance if device creation fails half-way.
struct InstanceGuard<'a> {
    instance: &'a ash::Instance,
    debug: Option<&'a ash::ext::debug_utils::Instance>,
    messenger: vk::DebugUtilsMessengerEXT,
}

impl Drop for InstanceGuard<'_> {
    fn drop(&mut self) {
        // SAFETY: creating the device failed: nothing was made from the instance, which nothing else holds.
        unsafe {
            if let Some(debug) = self.debug {
                debug.destroy_debug_utils_messenger(self.messenger, None);
            }
            self.instance.destroy_instance(None);
        }
    }
}
