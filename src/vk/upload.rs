//! One-shot uploads from host memory to device-local buffers and images.

use std::sync::Arc;

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::sync::{image_barrier, Access, ImageState};
use super::{commands, Buffer, Device, Image};
use crate::error::Result;

/// A device-local buffer of `usage` holding `bytes`.
pub fn buffer(device: &Arc<Device>, name: &str, usage: vk::BufferUsageFlags, bytes: &[u8]) -> Result<Buffer> {
    let mut staging = Buffer::new(
        device,
        &format!("{name} staging"),
        bytes.len() as u64,
        vk::BufferUsageFlags::TRANSFER_SRC,
        MemoryLocation::CpuToGpu,
    )?;
    staging.write(0, bytes)?;
    let dst = Buffer::new(
        device,
        name,
        bytes.len() as u64,
        usage | vk::BufferUsageFlags::TRANSFER_DST,
        MemoryLocation::GpuOnly,
    )?;
    commands::one_shot(device, name, |rec| {
        let region = vk::BufferCopy { src_offset: 0, dst_offset: 0, size: bytes.len().max(4) as u64 };
        rec.copy_buffer(&staging, &dst, &[region]);
        Ok(())
    })?;
    Ok(dst)
}

/// The copy of a tightly packed buffer at `offset` into every layer of colour image
/// `image`'s mip level `mip`, whole.
pub fn level_region(image: &Image, mip: u32, offset: u64) -> vk::BufferImageCopy {
    vk::BufferImageCopy {
        buffer_offset: offset,
        buffer_row_length: 0,
        buffer_image_height: 0,
        image_subresource: vk::ImageSubresourceLayers {
            aspect_mask: vk::ImageAspectFlags::COLOR,
            mip_level: mip,
            base_array_layer: 0,
            layer_count: image.desc.layers,
        },
        image_offset: vk::Offset3D::default(),
        image_extent: vk::Extent3D {
            width: (image.desc.width >> mip).max(1),
            height: (image.desc.height >> mip).max(1),
            depth: 1,
        },
    }
}

/// Fills every mip level and layer of `image` from `levels` (one byte vector per mip,
/// layers consecutive), leaving it ready for fragment sampling. Returns its state.
pub fn image(device: &Arc<Device>, image: &Image, levels: &[Vec<u8>]) -> Result<ImageState> {
    let total: usize = levels.iter().map(Vec::len).sum();
    let mut staging = Buffer::new(
        device,
        &format!("{} staging", image.desc.name),
        total as u64,
        vk::BufferUsageFlags::TRANSFER_SRC,
        MemoryLocation::CpuToGpu,
    )?;
    let mut offsets = Vec::new();
    let mut offset = 0u64;
    for level in levels {
        staging.write(offset, level)?;
        offsets.push(offset);
        offset += level.len() as u64;
    }
    let mut state = ImageState::default();
    commands::one_shot(device, &image.desc.name, |rec| {
        let to_dst = state.transition(Access::TransferDst, true).expect("first use needs a barrier");
        rec.image_barriers(&[image_barrier(image.raw, image.full_range(), &to_dst)]);
        let regions: Vec<vk::BufferImageCopy> =
            offsets.iter().enumerate().map(|(mip, off)| level_region(image, mip as u32, *off)).collect();
        rec.copy_buffer_to_image(&staging, image.raw, &regions);
        let to_read = state.transition(Access::FragmentSampled, false).expect("a write needs a barrier before reads");
        rec.image_barriers(&[image_barrier(image.raw, image.full_range(), &to_read)]);
        Ok(())
    })?;
    Ok(state)
}
