//! Every image a frame may use, named by what it holds, with its format and size.
//! Only the targets the frame plan names are created; size-dependent ones are recreated
//! on resize.

use std::collections::BTreeMap;
use std::sync::Arc;

use ash::vk;

use crate::error::Result;
use crate::vk::{Device, Image, ImageDesc, ImageState};

/// An image of the frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Target {
    /// Hardware depth of the G-buffer pass, reused by the back-face pass.
    Depth,
    /// Linear view depth of the nearest front face (−z in view space; `far` where empty)
    /// and its change across one pixel.
    ViewDepth,
    /// View-space normal (xyz) and linear depth at half precision (w; 0 where empty,
    /// negative where the surface sends no indirect light).
    Normal,
    /// Albedo ρ (sRGB-encoded) and the coverage mask of §2.2.1 in alpha.
    Albedo,
    /// Specular F0 (rgb) and GGX roughness (a).
    Material,
    /// Linear view depth of the nearest back face (depth peeling, report fig. 5).
    BackfaceDepth,
    /// λ_i·ω_i per tile pixel, one layer per sample (§2.2.2).
    SampleDirections,
    /// L_dir of equation 2 (rgb) and plain DO visibility (a).
    LdirRaw,
    /// L_dir over the same sum with every direction visible (rgb, per channel; 1 where
    /// nothing is occluded) and visibility (a): the part of L_dir the blur may smooth.
    DoRatio,
    /// The ratio after the geometry-aware blur.
    DoRatioBlurred,
    /// Lambertian radiance of the lights (each with its shadow factor) and the whole
    /// sky, no occlusion: the blurred ratio times this is the frame's L_dir.
    Ldiffuse,
    /// Bit i set where DO found sample i occluded (samples 0..64), for the bounce.
    OccluderMask,
    /// L_ind of equation 3.
    LindRaw,
    LindBlurred,
    /// Cube shadow maps: six layers per shadow-casting light, light distance / range.
    ShadowMap,
    /// Per-light shadow factor (channel = shadow slot; 1 = in shadow).
    ShadowRaw,
    ShadowBlurred,
    /// SSAO occlusion of equation 1.
    SsaoRaw,
    SsaoBlurred,
    /// The half-way result of every separable blur (after the horizontal pass), shared:
    /// the blurs run one after another.
    BlurScratch,
    /// The second buffer's half-way result in a blur of two buffers.
    BlurScratch2,
    /// GGX specular radiance of the point lights and the sky.
    Lspecular,
    /// PBR reference radiance, no occlusion.
    Lpbr,
    /// fColor: the frame's radiance (equation 4, or 1 in SSAO mode).
    Final,
    /// What is shown, sRGB: the final frame or a test-rendering output.
    Display,
}

impl Target {
    /// Every target, in frame order.
    pub const ALL: [Target; 25] = [
        Target::Depth,
        Target::ViewDepth,
        Target::Normal,
        Target::Albedo,
        Target::Material,
        Target::BackfaceDepth,
        Target::SampleDirections,
        Target::LdirRaw,
        Target::DoRatio,
        Target::DoRatioBlurred,
        Target::Ldiffuse,
        Target::OccluderMask,
        Target::LindRaw,
        Target::LindBlurred,
        Target::ShadowMap,
        Target::ShadowRaw,
        Target::ShadowBlurred,
        Target::SsaoRaw,
        Target::SsaoBlurred,
        Target::BlurScratch,
        Target::BlurScratch2,
        Target::Lspecular,
        Target::Lpbr,
        Target::Final,
        Target::Display,
    ];

    /// The image's debug name.
    pub fn name(self) -> &'static str {
        match self {
            Target::Depth => "depth",
            Target::ViewDepth => "view_depth",
            Target::Normal => "normal",
            Target::Albedo => "albedo",
            Target::Material => "material",
            Target::BackfaceDepth => "backface_depth",
            Target::SampleDirections => "sample_directions",
            Target::LdirRaw => "ldir_raw",
            Target::DoRatio => "do_ratio",
            Target::DoRatioBlurred => "do_ratio_blurred",
            Target::Ldiffuse => "ldiffuse",
            Target::OccluderMask => "occluder_mask",
            Target::LindRaw => "lind_raw",
            Target::LindBlurred => "lind_blurred",
            Target::ShadowMap => "shadow_map",
            Target::ShadowRaw => "shadow_raw",
            Target::ShadowBlurred => "shadow_blurred",
            Target::SsaoRaw => "ssao_raw",
            Target::SsaoBlurred => "ssao_blurred",
            Target::BlurScratch => "blur_scratch",
            Target::BlurScratch2 => "blur_scratch_2",
            Target::Lspecular => "lspecular",
            Target::Lpbr => "lpbr",
            Target::Final => "final",
            Target::Display => "display",
        }
    }

    /// The image format.
    pub fn format(self) -> vk::Format {
        match self {
            Target::Depth | Target::ShadowMap => vk::Format::D32_SFLOAT,
            // 64 bits: one per sample for N <= 64; the bounce re-tests samples beyond.
            Target::OccluderMask => vk::Format::R32G32_UINT,
            // Shadow factors in [0, 1]: 8 bits resolve the blur's soft edges well enough.
            Target::ShadowRaw | Target::ShadowBlurred => vk::Format::R8G8B8A8_UNORM,
            // fp32: with near 1e-4 and far 1e5, half floats would lose the depth order.
            // Depth and its change across one pixel (for the occluder test's tolerance).
            Target::ViewDepth => vk::Format::R32G32_SFLOAT,
            Target::BackfaceDepth => vk::Format::R32_SFLOAT,
            Target::Normal => vk::Format::R16G16B16A16_SFLOAT,
            Target::Albedo => vk::Format::R8G8B8A8_SRGB,
            Target::Material => vk::Format::R8G8B8A8_UNORM,
            Target::SampleDirections => vk::Format::R16G16B16A16_SFLOAT,
            Target::SsaoRaw | Target::SsaoBlurred => vk::Format::R16_SFLOAT,
            Target::LdirRaw
            | Target::DoRatio
            | Target::DoRatioBlurred
            | Target::Ldiffuse
            | Target::LindRaw
            | Target::BlurScratch
            | Target::BlurScratch2
            | Target::LindBlurred
            | Target::Lspecular
            | Target::Lpbr
            | Target::Final => vk::Format::R16G16B16A16_SFLOAT,
            Target::Display => vk::Format::R8G8B8A8_SRGB,
        }
    }

    /// Whether the image follows the window size.
    pub fn is_screen_sized(self) -> bool {
        !matches!(self, Target::SampleDirections | Target::ShadowMap)
    }
}

/// The sizes of the targets that do not follow the window.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct FixedSizes {
    /// Side of each cube face of the shadow maps.
    pub shadow_map_size: u32,
    /// Six per shadow-casting light.
    pub shadow_layers: u32,
}

/// One live image and what it has been through.
pub struct TargetImage {
    pub image: Image,
    pub state: ImageState,
}

/// The frame's images.
pub struct Targets {
    pub width: u32,
    pub height: u32,
    images: BTreeMap<Target, TargetImage>,
}

impl Targets {
    /// Creates the targets in `wanted` (but the uploaded sample array) with the usage each
    /// needs.
    pub fn new(
        device: &Arc<Device>,
        width: u32,
        height: u32,
        fixed: FixedSizes,
        wanted: &BTreeMap<Target, vk::ImageUsageFlags>,
    ) -> Result<Targets> {
        let mut images = BTreeMap::new();
        for (target, usage) in wanted {
            let usage = *usage | vk::ImageUsageFlags::TRANSFER_SRC;
            let desc = match target {
                Target::SampleDirections => continue,
                Target::ShadowMap => {
                    let s = fixed.shadow_map_size;
                    let mut d = ImageDesc::new_array(target.name(), target.format(), s, s, fixed.shadow_layers, usage);
                    d.layer_views = true;
                    d
                }
                _ => ImageDesc::new_2d(target.name(), target.format(), width, height, usage),
            };
            images.insert(*target, TargetImage { image: Image::new(device, desc)?, state: ImageState::default() });
        }
        Ok(Targets { width, height, images })
    }

    /// Adds an image made elsewhere (the sample array), in `state`.
    pub fn insert(&mut self, target: Target, image: Image, state: ImageState) {
        self.images.insert(target, TargetImage { image, state });
    }

    /// The image of `target`. The plan guarantees every target a pass names exists.
    pub fn get(&self, target: Target) -> &Image {
        &self.images.get(&target).unwrap_or_else(|| panic!("target {} is not part of this frame", target.name())).image
    }

    /// The image and its state, if this frame has it.
    pub fn entry_mut(&mut self, target: Target) -> Option<&mut TargetImage> {
        self.images.get_mut(&target)
    }

    /// Whether this frame has `target`.
    pub fn contains(&self, target: Target) -> bool {
        self.images.contains_key(&target)
    }

    /// Every live target with its bytes.
    pub fn memory(&self) -> Vec<(Target, u64)> {
        self.images.iter().map(|(t, i)| (*t, i.image.bytes)).collect()
    }

    /// The extent of the screen-sized targets.
    pub fn extent(&self) -> vk::Extent2D {
        vk::Extent2D { width: self.width, height: self.height }
    }
}
