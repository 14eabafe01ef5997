//! The Vulkan layer: device, memory, RAII objects, barriers by intent, timestamps.
//! It knows nothing of SSDO; the renderer in `render/` is built on it.

pub mod commands;
pub mod device;
pub mod mips;
mod physical;
pub mod pipeline;
pub mod record;
pub mod resources;
pub mod swapchain;
pub mod sync;
pub mod timing;
pub mod upload;

pub use device::{validation_requested, Device, DeviceOptions};
pub use pipeline::{AttachmentDesc, Binding, Blend, GraphicsDesc, Load, VertexLayout, Write};
pub use record::Recorder;
pub use resources::{
    Buffer, CommandPool, DescriptorPool, DescriptorSetLayout, Fence, Framebuffer, Image, ImageDesc, ImageView,
    Pipeline, PipelineLayout, QueryPool, RenderPass, Sampler, Semaphore, ShaderModule,
};
pub use sync::{Access, ImageState, ImageTransition};
pub use timing::Timestamps;
