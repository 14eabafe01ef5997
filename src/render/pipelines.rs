//! Render passes, layouts and pipelines kept across frame rebuilds. A rebuild (a viewer
//! key, a resize) recreates the images, framebuffers and descriptor sets, but a pass
//! configuration seen before gets its pipelines back instead of compiling them again:
//! toggling is quick, and memory stays steady however often it happens (the number of
//! distinct configurations is finite).

use std::cell::RefCell;
use std::collections::HashMap;
use std::sync::Arc;

use ash::vk;

use crate::error::Result;
use crate::vk::{DescriptorSetLayout, Pipeline, PipelineLayout, RenderPass};

/// What identifies a full-screen pass's pipelines.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct FullscreenKey {
    pub name: String,
    /// The embedded SPIR-V is static: its address identifies the shader.
    pub fragment: usize,
    pub inputs: usize,
    pub outputs: Vec<vk::Format>,
    pub push_bytes: u32,
    pub constants: Vec<(u32, u32)>,
    pub variants: super::passes::Variants,
}

/// The shared part of a full-screen pass.
pub struct FullscreenShared {
    pub render_passes: Vec<RenderPass>,
    pub set_layout: DescriptorSetLayout,
    pub layout: PipelineLayout,
    pub pipelines: Vec<Pipeline>,
}

/// What identifies a mesh pass's pipeline.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct MeshKey {
    pub name: String,
    pub vertex: usize,
    pub fragment: usize,
    pub colors: Vec<vk::Format>,
    pub depth: vk::Format,
    pub blend: crate::vk::Blend,
    pub cull: u32,
    pub textured: bool,
    pub depth_bias: Option<(u32, u32)>,
    pub position_only: bool,
}

/// The shared part of a mesh pass.
pub struct MeshShared {
    pub render_pass: RenderPass,
    pub layout: PipelineLayout,
    pub pipeline: Pipeline,
}

/// The store: one per renderer.
#[derive(Default)]
pub struct PipelineStore {
    fullscreen: RefCell<HashMap<FullscreenKey, Arc<FullscreenShared>>>,
    mesh: RefCell<HashMap<MeshKey, Arc<MeshShared>>>,
}

impl PipelineStore {
    /// The full-screen pipelines of `key`, made by `make` the first time.
    pub fn fullscreen(
        &self,
        key: FullscreenKey,
        make: impl FnOnce() -> Result<FullscreenShared>,
    ) -> Result<Arc<FullscreenShared>> {
        if let Some(found) = self.fullscreen.borrow().get(&key) {
            return Ok(found.clone());
        }
        let made = Arc::new(make()?);
        self.fullscreen.borrow_mut().insert(key, made.clone());
        Ok(made)
    }

    /// The mesh pipeline of `key`, made by `make` the first time.
    pub fn mesh(&self, key: MeshKey, make: impl FnOnce() -> Result<MeshShared>) -> Result<Arc<MeshShared>> {
        if let Some(found) = self.mesh.borrow().get(&key) {
            return Ok(found.clone());
        }
        let made = Arc::new(make()?);
        self.mesh.borrow_mut().insert(key, made.clone());
        Ok(made)
    }

    /// Number of distinct pipelines kept.
    pub fn len(&self) -> usize {
        self.fullscreen.borrow().values().map(|f| f.pipelines.len()).sum::<usize>() + self.mesh.borrow().len()
    }

    /// Whether nothing is kept yet.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
