//! The frame's images as the graph and the passes both see them: handles and
//! descriptions (device-free, what the graph plans with), the uses a pass declares, and
//! the images a compiled frame allocated for them. It imports neither the graph nor the
//! passes, so that each can import it.

use std::cell::RefCell;
use std::rc::Rc;
use std::sync::Arc;

use ash::vk;

use super::names::ImageName;
use crate::vk::{Access, Image, ImageState};

/// An image of one frame graph.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ImageHandle(pub(crate) usize);

/// The size of a frame: the visible image and the guard band around it, `guard`
/// pixels on each side, that the G-buffer covers so that the screen-space passes find
/// occluders just outside the view.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameSize {
    pub width: u32,
    pub height: u32,
    pub guard: u32,
}

impl FrameSize {
    /// A frame of `width`×`height` with a guard band of `fraction` of the height on each
    /// side (rounded to whole pixels).
    pub fn new(width: u32, height: u32, fraction: f32) -> FrameSize {
        // The settings keep the fraction in 0..=0.5; the product is a few thousand at most.
        let guard = (fraction.clamp(0.0, 0.5) * height as f32).round() as u32;
        FrameSize { width, height, guard }
    }

    /// Width and height of the rendered area, guard band included.
    pub fn render(&self) -> (u32, u32) {
        (self.width + 2 * self.guard, self.height + 2 * self.guard)
    }
}

/// How large an image is.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ImageSize {
    /// The size of the frame with its guard band (follows the window). Only the
    /// G-buffer passes fill the band; the others write the visible part.
    Screen,
    /// The visible part of the frame (what is shown and presented).
    Visible,
    /// Half the width and height of `Screen`, rounded up: texel (x, y) stands for the
    /// frame's pixel (2x, 2y). Passes write the half of the visible part.
    HalfScreen,
    /// A size of its own (shadow maps, the sample tile).
    Fixed { width: u32, height: u32 },
}

/// What an image is: everything its allocation depends on but the usage.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct ImageInfo {
    pub format: vk::Format,
    pub size: ImageSize,
    pub layers: u32,
    /// Viewed as a 2D array (sampler2DArray), whatever its layer count.
    pub array: bool,
    /// One view per layer besides the whole (layered render targets: cube faces).
    pub layer_views: bool,
    /// Mip levels at most (fewer where the image is smaller than 2^(mips-1) texels).
    /// A pass writing the image renders level 0 and makes the others from it.
    pub mips: u32,
}

impl ImageInfo {
    /// A frame-sized 2D image.
    pub fn screen(format: vk::Format) -> ImageInfo {
        ImageInfo { format, size: ImageSize::Screen, layers: 1, array: false, layer_views: false, mips: 1 }
    }

    /// A `width`×`height` 2D array of `layers` layers.
    pub fn fixed_array(format: vk::Format, width: u32, height: u32, layers: u32) -> ImageInfo {
        ImageInfo {
            format,
            size: ImageSize::Fixed { width, height },
            layers: layers.max(1),
            array: true,
            layer_views: false,
            mips: 1,
        }
    }

    /// The same with up to `mips` mip levels.
    pub fn with_mips(mut self, mips: u32) -> ImageInfo {
        self.mips = mips.max(1);
        self
    }

    /// The mip levels of an image of `width`×`height`: down to 1×1 at most.
    pub fn levels(&self, (width, height): (u32, u32)) -> u32 {
        let full = 32 - width.max(height).max(1).leading_zeros();
        self.mips.min(full)
    }

    /// The same with a view of every layer.
    pub fn with_layer_views(mut self) -> ImageInfo {
        self.layer_views = true;
        self
    }

    /// A 2D image of half the frame's width and height.
    pub fn half_screen(format: vk::Format) -> ImageInfo {
        ImageInfo { size: ImageSize::HalfScreen, ..ImageInfo::screen(format) }
    }

    /// A 2D image of the visible part of the frame.
    pub fn visible(format: vk::Format) -> ImageInfo {
        ImageInfo { size: ImageSize::Visible, ..ImageInfo::screen(format) }
    }

    /// Width and height in a frame of `frame`.
    pub fn extent(&self, frame: FrameSize) -> (u32, u32) {
        match self.size {
            ImageSize::Screen => frame.render(),
            ImageSize::Visible => (frame.width, frame.height),
            ImageSize::HalfScreen => {
                let (w, h) = frame.render();
                (w.div_ceil(2), h.div_ceil(2))
            }
            ImageSize::Fixed { width, height } => (width, height),
        }
    }

    /// Bytes of the image in a frame of `frame`.
    pub fn bytes(&self, frame: FrameSize) -> u64 {
        let (w, h) = self.extent(frame);
        let texels: u64 = (0..self.levels((w, h))).map(|l| (w >> l).max(1) as u64 * (h >> l).max(1) as u64).sum();
        texels * self.layers as u64 * crate::vk::resources::texel_bytes(self.format)
    }
}

/// How long an image lives.
#[derive(Clone, Debug)]
pub enum Lifetime {
    /// Made for the frame; its contents mean nothing before its first write in a frame.
    /// Rebuilds reuse a transient image whose description and usage still fit.
    Transient,
    /// Shared by several passes of one frame that use it one after another (the
    /// half-way result of each separable blur): one image for all of them.
    Scratch,
    /// Kept across frames and across rebuilds that keep its description (history for
    /// temporal accumulation); cleared to zero when it is first made.
    Persistent,
    /// Filled from the host once, when the frame is built (the sample directions).
    Uploaded(Arc<Vec<u8>>),
    /// Supplied from outside for each frame (the swapchain image being presented).
    External,
}

impl Lifetime {
    /// A word for listings.
    pub fn word(&self) -> &'static str {
        match self {
            Lifetime::Transient => "transient",
            Lifetime::Scratch => "scratch",
            Lifetime::Persistent => "persistent",
            Lifetime::Uploaded(_) => "uploaded",
            Lifetime::External => "external",
        }
    }
}

/// What a pass does with an image.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Use {
    /// Sampled or fetched in the fragment shader.
    Sampled,
    /// Written as a colour attachment, all of it: the old contents are dropped.
    ColorWrite,
    /// Written and tested as a depth attachment, cleared first.
    DepthWrite,
    /// The same by a pass that may draw nothing in a frame: the old contents are kept
    /// until it draws (a cache such as the shadow maps of a static scene).
    DepthKeep,
    /// Read-modify-write as a colour attachment: the old contents are kept (loaded).
    ColorReadWrite,
    /// Source of a copy or blit.
    TransferSrc,
    /// Destination of a copy or blit, all of it.
    TransferDst,
    /// Destination of a copy or blit of part of it: the rest is kept (the viewer's split
    /// screen, where two frames fill one swapchain image).
    TransferDstPart,
    /// Handed to the presentation engine (an export, after the last pass).
    Present,
}

impl Use {
    /// The access intent the executor synchronises.
    pub fn access(self) -> Access {
        match self {
            Use::Sampled => Access::FragmentSampled,
            Use::ColorWrite | Use::ColorReadWrite => Access::ColorWrite,
            Use::DepthWrite | Use::DepthKeep => Access::DepthWrite,
            Use::TransferSrc => Access::TransferSrc,
            Use::TransferDst | Use::TransferDstPart => Access::TransferDst,
            Use::Present => Access::Present,
        }
    }

    /// Whether the use overwrites the whole image (so the old contents may go).
    pub fn discards(self) -> bool {
        matches!(self, Use::ColorWrite | Use::DepthWrite | Use::TransferDst)
    }

    /// Whether the use writes the image.
    pub fn writes(self) -> bool {
        matches!(
            self,
            Use::ColorWrite
                | Use::DepthWrite
                | Use::DepthKeep
                | Use::ColorReadWrite
                | Use::TransferDst
                | Use::TransferDstPart
        )
    }

    /// Whether the use reads the image.
    pub fn reads(self) -> bool {
        matches!(self, Use::Sampled | Use::ColorReadWrite | Use::TransferSrc)
    }

    /// The image usage the access needs.
    pub fn usage(self) -> vk::ImageUsageFlags {
        match self {
            Use::Sampled => vk::ImageUsageFlags::SAMPLED,
            Use::ColorWrite | Use::ColorReadWrite => vk::ImageUsageFlags::COLOR_ATTACHMENT,
            Use::DepthWrite | Use::DepthKeep => vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT,
            Use::TransferSrc => vk::ImageUsageFlags::TRANSFER_SRC,
            Use::TransferDst | Use::TransferDstPart => vk::ImageUsageFlags::TRANSFER_DST,
            Use::Present => vk::ImageUsageFlags::empty(),
        }
    }
}

/// What each layer of a persistent image holds, as a key its writer chooses (the sky
/// cameras: the main model's rotation each view was drawn with); `None` for a layer that
/// holds nothing yet. It goes with the image through the rebuilds that keep it, so that
/// the new build's writer knows what the kept contents are and draws only what is out of
/// date; a new image starts with every layer `None`. Other lifetimes have an empty one.
pub type LayerContents = Rc<RefCell<Vec<Option<u32>>>>;

/// One image of a compiled frame.
pub struct FrameImage {
    pub name: ImageName,
    pub info: ImageInfo,
    pub lifetime: Lifetime,
    /// `None` for an external image (supplied at record time).
    pub image: Option<Image>,
    pub state: ImageState,
    pub(super) usage: vk::ImageUsageFlags,
    /// What its layers hold (persistent images: `LayerContents`).
    pub(super) contents: LayerContents,
}

/// The images of a compiled frame, by handle.
pub struct FrameImages {
    pub(super) images: Vec<FrameImage>,
    pub(super) size: FrameSize,
}

impl FrameImages {
    /// The image of `handle`. External images have none until record time.
    pub fn get(&self, handle: ImageHandle) -> &Image {
        let entry = &self.images[handle.0];
        entry.image.as_ref().unwrap_or_else(|| panic!("{} is external: it exists only while recording", entry.name))
    }

    /// What the layers of `handle` hold (`LayerContents`), shared with the image.
    pub fn contents(&self, handle: ImageHandle) -> LayerContents {
        self.images[handle.0].contents.clone()
    }

    /// The description of `handle`.
    pub fn info(&self, handle: ImageHandle) -> &ImageInfo {
        &self.images[handle.0].info
    }

    /// The image named `name`, if the frame has one.
    pub fn find(&self, name: ImageName) -> Option<ImageHandle> {
        self.images.iter().position(|i| i.name == name).map(ImageHandle)
    }

    /// The size of the screen-sized images (the guard band included).
    pub fn extent(&self) -> vk::Extent2D {
        let (width, height) = self.size.render();
        vk::Extent2D { width, height }
    }

    /// The frame's size and guard band.
    pub fn size(&self) -> FrameSize {
        self.size
    }

    /// The visible part of a screen-sized image: what a pass that does not fill the
    /// guard band renders.
    pub fn visible_rect(&self) -> vk::Rect2D {
        let g = self.size.guard as i32;
        vk::Rect2D {
            offset: vk::Offset2D { x: g, y: g },
            extent: vk::Extent2D { width: self.size.width, height: self.size.height },
        }
    }

    /// The part of a half-sized image whose texels stand for visible pixels: texel
    /// (x, y) stands for pixel (2x, 2y), so the first texel column is the one holding
    /// the first visible column or the one just before it, and the last the one holding
    /// the last visible column.
    pub fn half_visible_rect(&self) -> vk::Rect2D {
        let g = self.size.guard;
        let lo = g / 2;
        let hi_x = (g + self.size.width).div_ceil(2);
        let hi_y = (g + self.size.height).div_ceil(2);
        vk::Rect2D {
            offset: vk::Offset2D { x: lo as i32, y: lo as i32 },
            extent: vk::Extent2D { width: hi_x - lo, height: hi_y - lo },
        }
    }

    /// Every image with a GPU allocation, with its bytes.
    pub fn memory(&self) -> Vec<(ImageName, u64)> {
        self.images.iter().filter_map(|i| i.image.as_ref().map(|im| (i.name, im.bytes))).collect()
    }

    /// The entry of the image named `name`.
    pub fn entry_mut(&mut self, name: ImageName) -> Option<&mut FrameImage> {
        self.images.iter_mut().find(|i| i.name == name)
    }
}
