//! The SSDO renderer. [`plan::build_graph`] builds the frame graph from the settings
//! alone: which passes run in which order, which images exist; [`Renderer`] compiles
//! that graph on the GPU and runs it.

pub mod colour;
pub mod frame;
pub mod geometry;
pub mod graph;
pub mod interface;
pub mod names;
pub mod outputs;
pub mod pass;
pub mod passes;
pub mod pipelines;
pub mod plan;
pub mod readback;
pub mod renderer;
pub mod resources;
pub mod samples;
pub mod scene_gpu;
pub mod uniforms;

pub use colour::{linear_to_srgb8, srgb8_to_linear};
pub use frame::FrameTimings;
pub use graph::{FramePlan, LeftOut, PassIo, PlannedPass};
pub use pass::ExternalImage;
pub use pass::Overlay;
pub use plan::{plan_for_scene, plan_frame};
pub use readback::TargetPixels;
pub use renderer::{check_size, Presentation, Renderer, RendererOptions};
