//! The renderer: one owner per lifetime. The scene on the GPU (geometry, textures, the
//! sky and its SH9, computed once at upload) lives as long as the renderer; the frame
//! (the compiled graph: images and passes) until the settings change its plan or the
//! size changes; the per-frame-in-flight data (command buffer, fence, timestamps,
//! uniforms) for ever, reused; and the view (camera, main rotation) changes every frame
//! at no cost. Each setting says what it invalidates ([`Settings::invalidation`]): a
//! uniform or push constant (radius, exposure, the blur weights) rebuilds nothing.

mod queries;
mod submit;
pub use submit::Presentation;

use std::sync::Arc;

use ash::vk;
use gpu_allocator::MemoryLocation;

use super::frame::{Frame, FrameStamps, FrameTimings, ImagePool};
use super::geometry::GpuScene;
use super::graph::{FrameGraph, FrameSize};
use super::passes::BuildBase;
use super::passes::ViewsDrawn;
use super::pipelines::PipelineStore;
use super::plan::{build_graph, DoExtension, FrameExtension, GraphOptions};
use super::scene_gpu::{upload_sky, SceneOnGpu};
use super::uniforms::{self, FrameUniforms, History};
use crate::error::{Error, Result};
use crate::scene::{Camera, Scene};
use crate::settings::{Invalidation, Settings};
use crate::vk::{
    Binding, Buffer, CommandPool, DescriptorPool, DescriptorSetLayout, Device, Fence, Sampler, Timestamps, Write,
};

/// Options of a renderer that do not change the image.
#[derive(Clone)]
pub struct RendererOptions {
    /// Frames the CPU may record ahead of the GPU (the viewer uses 2).
    pub frames_in_flight: usize,
    /// Bracket every pass with timestamps (on lavapipe each forces a flush).
    pub pass_timestamps: bool,
    /// End each frame with the present pass (a swapchain image is then given to
    /// [`Renderer::submit_frame`]).
    pub present: bool,
    /// Passes added after the frame's radiance (post-processing).
    pub extension: Option<FrameExtension>,
    /// A pass between DO and the blur (SSDO mode).
    pub after_do: Option<DoExtension>,
    /// A frame of a resting view (the previous frame's view-projection and settings)
    /// keeps the G-buffer, shadows, lighting and pyramid of the frame before instead of
    /// running those passes again (`FramePlan::kept_at_rest`). The viewer does; the
    /// bench does not, so that it times the frame of a moving view.
    pub reuse_at_rest: bool,
}

impl Default for RendererOptions {
    fn default() -> Self {
        RendererOptions {
            frames_in_flight: 1,
            pass_timestamps: true,
            present: false,
            extension: None,
            after_do: None,
            reuse_at_rest: false,
        }
    }
}

/// Per frame in flight: command buffer, fence, timestamps, uniforms, set 0.
struct FrameContext {
    _pool: CommandPool,
    cmd: vk::CommandBuffer,
    fence: Fence,
    timestamps: Timestamps,
    uniforms: Buffer,
    set: vk::DescriptorSet,
    pending: Option<FrameStamps>,
}

/// What every build of the frame shares: set 0's layout, the sampler of the screen-
/// space inputs, the pipelines built so far, the images kept between builds.
struct FrameShared {
    frame_layout: DescriptorSetLayout,
    _frame_pool: DescriptorPool,
    nearest: Sampler,
    /// Pipelines of every configuration built so far.
    store: PipelineStore,
    /// Images between builds (transient ones to reuse, persistent ones to keep).
    pool: ImagePool,
    /// Frames in flight (the contexts).
    frames_in_flight: usize,
}

/// The renderer: a scene on the GPU, the frame built from the settings, and the frames
/// in flight. The headless path and the viewer both drive this.
pub struct Renderer {
    pub(super) device: Arc<Device>,
    // Field order is drop order: the frame (its passes and images) before the shared
    // pipelines and pool, before the scene.
    pub(super) frame: Frame,
    shared: FrameShared,
    contexts: Vec<FrameContext>,
    scene: SceneOnGpu,
    next_context: usize,
    camera: Camera,
    settings: Settings,
    options: RendererOptions,
    width: u32,
    height: u32,
    /// The frame has the wide view (`uniforms::wide_view_needed` for the camera it was
    /// built for): submit_frame rebuilds when that changes.
    wide_view: bool,
    last_timings: Option<FrameTimings>,
    /// Depth views the kept-depth passes have drawn.
    views_drawn: ViewsDrawn,
    /// Frame count and last view-projection, for temporal accumulation.
    history: History,
    /// The frame was built since the last frame ran: its images hold nothing a resting
    /// frame could keep.
    fresh_frame: bool,
}

/// Bindings of set 0 (mirrored in `glsl/common/frame.glsl`).
const FRAME_BINDINGS: [Binding; 2] = [
    Binding {
        binding: 0,
        kind: vk::DescriptorType::UNIFORM_BUFFER,
        count: 1,
        stages: vk::ShaderStageFlags::from_raw(
            vk::ShaderStageFlags::VERTEX.as_raw() | vk::ShaderStageFlags::FRAGMENT.as_raw(),
        ),
    },
    Binding::fragment_image(1),
];

/// Checks a requested size against the device.
pub fn check_size(device: &Device, width: u32, height: u32) -> Result<()> {
    let max = device.max_image_dimension_2d();
    if width == 0 || height == 0 || width > max || height > max {
        return Err(Error::Settings(format!(
            "size {width}x{height} is outside what this device renders: 1x1 to {max}x{max}"
        )));
    }
    Ok(())
}

/// Checks the sample count against the device's array layers.
fn check_samples(device: &Device, settings: &Settings) -> Result<()> {
    let samples = settings.sample_count();
    if samples > device.max_array_layers() {
        return Err(Error::Settings(format!(
            "samples: {samples} directions need {samples} array layers; this device allows {}",
            device.max_array_layers()
        )));
    }
    Ok(())
}

impl Renderer {
    /// Uploads `scene` and builds the frame for `settings` at `width`×`height`.
    pub fn new(
        device: Arc<Device>,
        scene: &Scene,
        settings: &Settings,
        width: u32,
        height: u32,
        options: RendererOptions,
    ) -> Result<Renderer> {
        check_size(&device, width, height)?;
        settings.lights.check(scene.lights.len()).map_err(Error::Settings)?;
        check_samples(&device, settings)?;
        let geometry = GpuScene::new(&device, scene)?;
        let nearest = Sampler::new(&device, false, false, false, "nearest sampler")?;
        let sky_sampler = Sampler::new(&device, true, true, false, "sky sampler")?;
        let (sky_image, sky_base_texels) = upload_sky(&device, &scene.sky)?;
        let frame_layout = DescriptorSetLayout::new(&device, &FRAME_BINDINGS, "frame set layout")?;
        let frames = options.frames_in_flight.max(1);
        let frame_pool = DescriptorPool::new(&device, frames as u32, &FRAME_BINDINGS, "frame set pool")?;
        let mut contexts = Vec::new();
        for i in 0..frames {
            let pool = CommandPool::new(&device, &format!("frame {i} commands"))?;
            let cmd = pool.allocate(&format!("frame {i}"))?;
            let uniforms = Buffer::new(
                &device,
                &format!("frame {i} uniforms"),
                std::mem::size_of::<FrameUniforms>() as u64,
                vk::BufferUsageFlags::UNIFORM_BUFFER,
                MemoryLocation::CpuToGpu,
            )?;
            let set = frame_pool.allocate(&frame_layout, &format!("frame {i} set"))?;
            contexts.push(FrameContext {
                _pool: pool,
                cmd,
                fence: Fence::new(&device, true, &format!("frame {i} fence"))?,
                timestamps: Timestamps::new(&device, 64, &format!("frame {i} timestamps"))?,
                uniforms,
                set,
                pending: None,
            });
        }
        let info = Scene {
            source: scene.source.clone(),
            meshes: Vec::new(),
            materials: scene.materials.clone(),
            textures: Vec::new(),
            camera: scene.camera,
            lights: scene.lights.clone(),
            sky: scene.sky.clone(),
            settings: scene.settings.clone(),
        };
        let scene_gpu = SceneOnGpu {
            info,
            bounds: scene.bounds(),
            bounds_any_turn: bounds_at_any_turn(scene.bounds(), &geometry),
            auto_radius: scene.auto_radius(),
            geometry,
            sky_image,
            sky_sampler,
            sky_base_texels,
            sky_sh: scene.sky.irradiance_sh9(),
        };
        let mut shared = FrameShared {
            frame_layout,
            _frame_pool: frame_pool,
            nearest,
            store: PipelineStore::default(),
            pool: ImagePool::default(),
            frames_in_flight: frames,
        };
        let wide_view = scene_gpu.needs_wide_view(&scene.camera, settings, width, height);
        let graph = Self::graph(&scene_gpu, settings, &options, wide_view)?;
        let frame = Self::compile(&device, &scene_gpu, &mut shared, graph, settings, width, height)?;
        let renderer = Renderer {
            camera: scene.camera,
            device,
            frame,
            shared,
            contexts,
            scene: scene_gpu,
            next_context: 0,
            settings: settings.clone(),
            options,
            width,
            height,
            wide_view,
            last_timings: None,
            views_drawn: ViewsDrawn::default(),
            history: History::default(),
            fresh_frame: true,
        };
        renderer.write_frame_sets();
        Ok(renderer)
    }

    /// The frame graph of `settings` (which lights get shadow maps, the present pass and
    /// the extension as the options say). No GPU work: a bad setting fails here.
    /// `wide_view` says whether the camera needs the wide view (`uniforms::wide_view_needed`).
    fn graph(
        scene: &SceneOnGpu,
        settings: &Settings,
        options: &RendererOptions,
        wide_view: bool,
    ) -> Result<FrameGraph> {
        let shadowed = uniforms::shadowed_lights(&scene.info, settings).len();
        let graph_options = GraphOptions {
            present: options.present,
            extension: options.extension.clone(),
            after_do: options.after_do.clone(),
            wide_view_hidden: !wide_view,
            sky_black: scene.info.sky.is_black(),
            sky_open: scene.info.nothing_above(),
            sky_triangles: scene.geometry.draws.iter().map(|d| u64::from(d.proxy_index_count) / 3).sum(),
        };
        build_graph(settings, shadowed, &graph_options)
    }

    /// Compiles `graph`, taking back from the pool the images that fit.
    fn compile(
        device: &Arc<Device>,
        scene: &SceneOnGpu,
        shared: &mut FrameShared,
        graph: FrameGraph,
        settings: &Settings,
        width: u32,
        height: u32,
    ) -> Result<Frame> {
        let base = BuildBase {
            device,
            frame_layout: &shared.frame_layout,
            nearest: &shared.nearest,
            settings,
            scene: &scene.info,
            geometry: &scene.geometry,
            store: &shared.store,
            frames_in_flight: shared.frames_in_flight,
        };
        Frame::compile(graph, &base, &mut shared.pool, FrameSize::new(width, height, settings.guard_band))
    }

    /// Replaces the frame by one for `settings` at `width`×`height`: the old frame's
    /// images go back to the pool first, so that the new one reuses what fits.
    fn rebuild(&mut self, settings: &Settings, width: u32, height: u32) -> Result<()> {
        // The graph is built before anything is released: a bad setting leaves the
        // renderer as it was.
        let wide_view = self.scene.needs_wide_view(&self.camera, settings, width, height);
        let graph = Self::graph(&self.scene, settings, &self.options, wide_view)?;
        self.wait_all()?;
        self.frame.release(&mut self.shared.pool);
        self.fresh_frame = true;
        match Self::compile(&self.device, &self.scene, &mut self.shared, graph, settings, width, height) {
            Ok(frame) => {
                self.frame = frame;
                self.wide_view = wide_view;
                Ok(())
            }
            Err(e) => {
                // Put the last working configuration back (its images were freed with
                // the pool's leftovers), so that the renderer stays usable.
                let graph = Self::graph(&self.scene, &self.settings, &self.options, self.wide_view)?;
                self.frame = Self::compile(
                    &self.device,
                    &self.scene,
                    &mut self.shared,
                    graph,
                    &self.settings,
                    self.width,
                    self.height,
                )?;
                Err(e)
            }
        }
    }

    /// Points every frame-in-flight's set 0 at its uniforms and the sky.
    fn write_frame_sets(&self) {
        for c in &self.contexts {
            let writes = [
                Write::Uniform {
                    binding: 0,
                    buffer: c.uniforms.raw,
                    offset: 0,
                    range: std::mem::size_of::<FrameUniforms>() as u64,
                },
                Write::Image { binding: 1, view: self.scene.sky_image.view, sampler: self.scene.sky_sampler.raw },
            ];
            crate::vk::pipeline::write_set(&self.device, c.set, &writes);
        }
    }

    /// Waits for every frame in flight.
    fn wait_all(&mut self) -> Result<()> {
        for c in &self.contexts {
            c.fence.wait()?;
        }
        Ok(())
    }

    /// Applies new settings. What changed decides the cost: settings read as uniforms or
    /// push constants take effect in the next frame and rebuild nothing; any other
    /// rebuilds the frame (its images reused where they still fit).
    pub fn set_settings(&mut self, settings: &Settings) -> Result<()> {
        // Any change restarts the accumulated history: it holds the old settings' image.
        if self.settings != *settings {
            self.restart_history();
        }
        match self.settings.invalidation(settings) {
            Invalidation::Nothing => {
                self.settings = settings.clone();
                return Ok(());
            }
            Invalidation::Frame => {}
        }
        check_samples(&self.device, settings)?;
        settings.lights.check(self.scene.info.lights.len()).map_err(Error::Settings)?;
        // rebuild builds the graph before it releases anything: a bad output name leaves
        // the renderer as it was.
        self.rebuild(settings, self.width, self.height)?;
        self.settings = settings.clone();
        Ok(())
    }

    /// Drops the accumulated history: the next frame starts it again (temporal
    /// accumulation; the renderer does this itself on a change of settings or size).
    /// The sample pattern's sequence starts again too, so that N accumulated frames of
    /// a view are the same image however many frames came before.
    pub fn restart_history(&mut self) {
        self.history.frames = 0;
        self.history.frame_index = 0;
    }

    /// Recreates every size-dependent image and the passes that use them.
    pub fn resize(&mut self, width: u32, height: u32) -> Result<()> {
        if (width, height) == (self.width, self.height) {
            return Ok(());
        }
        check_size(&self.device, width, height)?;
        let settings = self.settings.clone();
        self.restart_history();
        self.rebuild(&settings, width, height)?;
        self.width = width;
        self.height = height;
        Ok(())
    }
}

impl Drop for Renderer {
    fn drop(&mut self) {
        // Nothing a command buffer still uses may be destroyed before it completes.
        let _ = self.device.wait_idle();
    }
}

/// `bounds` grown to hold each draw of the main model at every turn (its bounding
/// sphere about the pivot).
fn bounds_at_any_turn(bounds: (glam::Vec3, glam::Vec3), geometry: &GpuScene) -> (glam::Vec3, glam::Vec3) {
    geometry.draws.iter().filter(|d| d.main).fold(bounds, |(lo, hi), d| {
        let (centre, radius) = d.bounds;
        (lo.min(centre - glam::Vec3::splat(radius)), hi.max(centre + glam::Vec3::splat(radius)))
    })
}
