//! The choice of a physical device: what the renderer needs of one, and which it prefers.

use ash::vk;

use crate::error::{Error, Result, VkContext};

/// Picks a physical device: Vulkan 1.2+, a graphics queue with timestamps, synchronization2.
/// Prefers discrete, then integrated, virtual, CPU. `SSDO_DEVICE` filters by name.
pub(super) fn pick_physical_device(
    instance: &ash::Instance,
    swapchain: bool,
) -> Result<(vk::PhysicalDevice, u32, u32)> {
    // SAFETY: queries on the live instance and a physical device it enumerated; the output is owned memory.
    let devices = unsafe { instance.enumerate_physical_devices() }.vk("vkEnumeratePhysicalDevices")?;
    let wanted = std::env::var("SSDO_DEVICE").ok().map(|s| s.to_lowercase());
    let mut best: Option<(u32, vk::PhysicalDevice, u32, u32)> = None;
    let mut rejected = Vec::new();
    for pd in devices {
        // SAFETY: queries on the live instance and a physical device it enumerated; the output is owned memory.
        let props = unsafe { instance.get_physical_device_properties(pd) };
        let name = props.device_name_as_c_str().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        if let Some(w) = &wanted {
            if !name.to_lowercase().contains(w) {
                rejected.push(format!("{name}: not matching SSDO_DEVICE"));
                continue;
            }
        }
        if props.api_version < vk::API_VERSION_1_2 {
            rejected.push(format!(
                "{name}: Vulkan {}.{} < 1.2",
                vk::api_version_major(props.api_version),
                vk::api_version_minor(props.api_version)
            ));
            continue;
        }
        let mut sync2 = vk::PhysicalDeviceSynchronization2Features::default();
        let mut features2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut sync2);
        // SAFETY: queries on the live instance and a physical device it enumerated; the output is owned memory.
        unsafe { instance.get_physical_device_features2(pd, &mut features2) };
        if sync2.synchronization2 == vk::FALSE {
            rejected.push(format!("{name}: no synchronization2"));
            continue;
        }
        if swapchain {
            // SAFETY: queries on the live instance and a physical device it enumerated; the output is owned memory.
            let exts = unsafe { instance.enumerate_device_extension_properties(pd) }.unwrap_or_default();
            if !exts
                .iter()
                .any(|e| e.extension_name_as_c_str().map(|n| n == ash::khr::swapchain::NAME).unwrap_or(false))
            {
                rejected.push(format!("{name}: no VK_KHR_swapchain"));
                continue;
            }
        }
        // SAFETY: queries on the live instance and a physical device it enumerated; the output is owned memory.
        let families = unsafe { instance.get_physical_device_queue_family_properties(pd) };
        let Some(family) = families
            .iter()
            .position(|f| f.queue_flags.contains(vk::QueueFlags::GRAPHICS) && f.timestamp_valid_bits > 0)
        else {
            rejected.push(format!("{name}: no graphics queue with timestamps"));
            continue;
        };
        let rank = match props.device_type {
            vk::PhysicalDeviceType::DISCRETE_GPU => 4,
            vk::PhysicalDeviceType::INTEGRATED_GPU => 3,
            vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
            vk::PhysicalDeviceType::CPU => 1,
            _ => 0,
        };
        if best.map(|b| rank > b.0).unwrap_or(true) {
            best = Some((rank, pd, family as u32, props.api_version));
        }
    }
    best.map(|(_, pd, family, api)| (pd, family, api)).ok_or_else(|| {
        if rejected.is_empty() {
            Error::NoDevice("no Vulkan device found (Debian: apt-get install mesa-vulkan-drivers for lavapipe)".into())
        } else {
            Error::NoDevice(rejected.join("; "))
        }
    })
}
