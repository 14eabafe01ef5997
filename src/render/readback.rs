//! Read-backs: any image of the frame copied to the host as floats, and the shown
//! picture as sRGB bytes.

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::colour::{linear_to_srgb8, srgb8_to_linear};
use super::graph::ImageSize;
use super::names::ImageName;
use super::renderer::Renderer;
use crate::error::{Error, Result};
use crate::vk::{commands, Buffer};

/// A target read back to the host: `channels` floats per texel, row-major, top row first.
#[derive(Clone, Debug)]
pub struct TargetPixels {
    pub target: ImageName,
    pub width: u32,
    pub height: u32,
    pub channels: u32,
    pub data: Vec<f32>,
}

impl TargetPixels {
    /// Writes the values as an RGBA EXR at `path` (whole or not at all). Every channel
    /// count maps to RGBA by its own rule: one channel is grey, two (view depth and its
    /// change) fill R and G, three leave alpha opaque. The frame's alpha is coverage,
    /// not a value, so its EXR is opaque.
    pub fn write_exr(&self, path: &std::path::Path) -> Result<()> {
        let mut rgba = Vec::with_capacity((self.width * self.height * 4) as usize);
        for t in self.data.chunks_exact(self.channels.max(1) as usize) {
            let texel = match *t {
                [v] => [v, v, v, 1.0],
                [r, g] => [r, g, 0.0, 1.0],
                [r, g, b] => [r, g, b, 1.0],
                [r, g, b, a, ..] => [r, g, b, if self.target == ImageName::FINAL { 1.0 } else { a }],
                [] => [0.0, 0.0, 0.0, 1.0],
            };
            rgba.extend_from_slice(&texel);
        }
        let img = image::Rgba32FImage::from_raw(self.width, self.height, rgba)
            .ok_or_else(|| Error::input(path, None, "the read-back has the wrong size for an EXR"))?;
        crate::write_atomically(path, |tmp| {
            img.save_with_format(tmp, image::ImageFormat::OpenExr)
                .map_err(|e| Error::input(path, None, format!("cannot write EXR: {e}")))
        })
    }

    /// The `channels` values of texel (x, y).
    pub fn texel(&self, x: u32, y: u32) -> &[f32] {
        let c = self.channels as usize;
        let i = (y as usize * self.width as usize + x as usize) * c;
        &self.data[i..i + c]
    }

    /// Whether every value is finite.
    pub fn all_finite(&self) -> bool {
        self.data.iter().all(|v| v.is_finite())
    }
}

impl Renderer {
    /// Copies `target` to the host as floats. sRGB targets are decoded to linear; depth
    /// is in view units. Waits for all work first.
    pub fn read_target(&mut self, target: ImageName) -> Result<TargetPixels> {
        self.read(target, None)
    }

    /// Copies mip level `level` of `target` to the host whole (the guard band included,
    /// at the level's size), every layer: what a pass that reads that level sees.
    pub fn read_target_level(&mut self, target: ImageName, level: u32) -> Result<TargetPixels> {
        self.read(target, Some(level))
    }

    fn read(&mut self, target: ImageName, level: Option<u32>) -> Result<TargetPixels> {
        self.finish()?;
        let Some((img, info)) = self.frame.image(target) else {
            return Err(Error::Settings(format!("image {target} is not part of this frame")));
        };
        if level.is_some_and(|l| l >= img.desc.mips) {
            return Err(Error::Settings(format!("image {target} has {} mip levels", img.desc.mips)));
        }
        let device = self.device.clone();
        // A screen-sized image is read in its visible part (the guard band is the
        // G-buffer's margin, not part of the picture), a half-sized one in its half.
        let visible = match info.size {
            _ if level.is_some() => None,
            ImageSize::Screen => Some(self.frame.images.visible_rect()),
            ImageSize::HalfScreen => Some(self.frame.images.half_visible_rect()),
            _ => None,
        };
        let mip_level = level.unwrap_or(0);
        let (offset, (w, h)) = match visible {
            Some(r) => (vk::Offset3D { x: r.offset.x, y: r.offset.y, z: 0 }, (r.extent.width, r.extent.height)),
            None => {
                (vk::Offset3D::default(), ((img.desc.width >> mip_level).max(1), (img.desc.height >> mip_level).max(1)))
            }
        };
        let layers = img.desc.layers;
        let format = info.format;
        let texel = crate::vk::resources::texel_bytes(format);
        let size = w as u64 * h as u64 * layers as u64 * texel;
        let buffer = Buffer::new(
            &device,
            &format!("read {}", target.name()),
            size,
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
        )?;
        let frame = &mut self.frame;
        commands::one_shot(&device, &format!("read {}", target.name()), |rec| {
            frame.transition_image(&device, rec.raw(), target, crate::vk::Access::TransferSrc);
            let (image, _) = frame.image(target).expect("checked above");
            let region = vk::BufferImageCopy {
                buffer_offset: 0,
                buffer_row_length: 0,
                buffer_image_height: 0,
                image_subresource: vk::ImageSubresourceLayers {
                    aspect_mask: crate::vk::resources::aspect_of(format),
                    mip_level,
                    base_array_layer: 0,
                    layer_count: layers,
                },
                image_offset: offset,
                image_extent: vk::Extent3D { width: w, height: h, depth: 1 },
            };
            rec.copy_image_to_buffer(image.raw, &buffer, &[region]);
            Ok(())
        })?;
        let bytes = buffer.read()?;
        let Some((channels, data)) = decode(format, bytes) else {
            return Err(Error::Settings(format!(
                "image {target} has format {format:?}, which read-back does not decode"
            )));
        };
        Ok(TargetPixels { target, width: w, height: h * layers, channels, data })
    }

    /// The shown image as sRGB bytes.
    pub fn read_display(&mut self) -> Result<image::RgbaImage> {
        let px = self.read_target(ImageName::DISPLAY)?;
        if px.channels != 4 {
            return Err(Error::Settings(format!("display read-back has {} channels, not RGBA", px.channels)));
        }
        // read_target decodes sRGB to linear; encode back for the 8-bit picture.
        let bytes: Vec<u8> = px
            .data
            .chunks_exact(4)
            .flat_map(|c| {
                [
                    linear_to_srgb8(c[0]),
                    linear_to_srgb8(c[1]),
                    linear_to_srgb8(c[2]),
                    (c[3].clamp(0.0, 1.0) * 255.0).round() as u8,
                ]
            })
            .collect();
        image::RgbaImage::from_raw(px.width, px.height, bytes)
            .ok_or_else(|| Error::Settings("display read-back has the wrong size".into()))
    }
}

/// Texel bytes to floats, by format: (channels, values), or None for a format the
/// frame does not read back (rather than a guess at its layout: RGBA32F and R8 once fell
/// to the 8-bit RGBA case and came back as bytes).
fn decode(format: vk::Format, bytes: &[u8]) -> Option<(u32, Vec<f32>)> {
    let f16 = |b: &[u8]| half::f16::from_le_bytes([b[0], b[1]]).to_f32();
    let f32v = |b: &[u8]| f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
    let u32v = |b: &[u8]| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32;
    let unorm8 = |b: &u8| *b as f32 / 255.0;
    Some(match format {
        vk::Format::R32_SFLOAT | vk::Format::D32_SFLOAT => (1, bytes.chunks_exact(4).map(f32v).collect()),
        vk::Format::R16_SFLOAT => (1, bytes.chunks_exact(2).map(f16).collect()),
        vk::Format::D16_UNORM => {
            (1, bytes.chunks_exact(2).map(|b| u16::from_le_bytes([b[0], b[1]]) as f32 / 65535.0).collect())
        }
        vk::Format::R32G32_SFLOAT => (2, bytes.chunks_exact(4).map(f32v).collect()),
        vk::Format::R32_UINT => (1, bytes.chunks_exact(4).map(u32v).collect()),
        vk::Format::R32G32_UINT => (2, bytes.chunks_exact(4).map(u32v).collect()),
        vk::Format::R32G32B32A32_SFLOAT => (4, bytes.chunks_exact(4).map(f32v).collect()),
        vk::Format::R32G32B32A32_UINT => (4, bytes.chunks_exact(4).map(u32v).collect()),
        vk::Format::R8_UNORM => (1, bytes.iter().map(unorm8).collect()),
        vk::Format::R16G16B16A16_SFLOAT => (4, bytes.chunks_exact(2).map(f16).collect()),
        vk::Format::R8G8B8A8_SRGB => (
            4,
            bytes
                .chunks_exact(4)
                .flat_map(|c| {
                    [srgb8_to_linear(c[0]), srgb8_to_linear(c[1]), srgb8_to_linear(c[2]), c[3] as f32 / 255.0]
                })
                .collect(),
        ),
        // The shadow factors, the material.
        vk::Format::R8G8B8A8_UNORM => (4, bytes.iter().map(unorm8).collect()),
        _ => return None,
    })
}
