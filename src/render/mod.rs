//! The SSDO renderer. [`plan_frame`] decides, from the settings and the scene alone,
//! which passes run in which order and which images exist; [`Renderer`] builds that
//! frame on the GPU and runs it through the executor.

pub mod executor;
pub mod geometry;
pub mod outputs;
pub mod passes;
pub mod pipelines;
pub mod samples;
pub mod targets;
pub mod uniforms;

use std::collections::BTreeMap;
use std::sync::Arc;

use ash::vk;
use gpu_allocator::MemoryLocation;

use self::executor::{FrameStamps, FrameTimings};
use self::geometry::GpuScene;
use self::outputs::View;
use self::passes::accumulate::{AccumulateInputs, AccumulatePass, DirectTerm};
use self::passes::backface::BackfacePass;
use self::passes::blur::{BlurPass, Direction};
use self::passes::bounce::BouncePass;
use self::passes::display::DisplayPass;
use self::passes::gbuffer::GbufferPass;
use self::passes::lighting::{LightingPass, LightingVariant};
use self::passes::shadow::ShadowPass;
use self::passes::shadow_map::ShadowMapPass;
use self::passes::ssao::SsaoPass;
use self::passes::ssdo::{SsdoConfig, SsdoPass};
use self::passes::{BuildCtx, Pass, PassIo, RecordCtx};
use self::samples::SamplePattern;
use self::targets::{FixedSizes, Target, Targets};
use self::uniforms::FrameUniforms;
use crate::error::{Error, Result};
use crate::scene::{Camera, Scene, Sky};
use crate::settings::{BounceSource, Mode, Settings};
use crate::vk::{
    commands, upload, Binding, Buffer, CommandPool, DescriptorPool, DescriptorSetLayout, Device, Fence, Image,
    ImageDesc, ImageState, Sampler, Timestamps, Write,
};

/// What a planned pass is.
#[derive(Clone, Debug, PartialEq)]
pub enum PassKind {
    Gbuffer,
    Backface,
    ShadowMap,
    Shadow,
    Ssdo(SsdoConfig),
    Ssao,
    Bounce { sender: Target },
    Blur { sources: Vec<Target>, dests: Vec<Target>, direction: Direction },
    Lighting(LightingVariant),
    Accumulate(AccumulateInputs),
    Display { shown: Target, view: View, gain: f32 },
}

/// One pass of the plan.
#[derive(Clone, Debug)]
pub struct PlannedPass {
    pub name: String,
    pub kind: PassKind,
    pub io: PassIo,
}

/// A pass the scene or settings do not need, and why.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct LeftOut {
    pub name: String,
    pub reason: String,
}

/// The frame as it will run.
#[derive(Clone, Debug, Default)]
pub struct FramePlan {
    pub passes: Vec<PlannedPass>,
    pub left_out: Vec<LeftOut>,
}

impl FramePlan {
    fn add(&mut self, name: &str, kind: PassKind, io: PassIo) {
        self.passes.push(PlannedPass { name: name.to_string(), kind, io });
    }

    fn leave_out(&mut self, name: &str, reason: impl Into<String>) {
        self.left_out.push(LeftOut { name: name.to_string(), reason: reason.into() });
    }

    /// Adds the two directions of a geometry-aware blur from `source` to `dest`.
    fn add_blur(&mut self, name: &str, source: Target, scratch: Target, dest: Target) {
        self.add_blur_many(name, &[source], &[scratch], &[dest]);
    }

    /// Adds the two directions of a blur of several buffers sharing its weights.
    fn add_blur_many(&mut self, name: &str, sources: &[Target], scratch: &[Target], dests: &[Target]) {
        for (suffix, s, d, direction) in
            [("h", sources, scratch, Direction::Horizontal), ("v", scratch, dests, Direction::Vertical)]
        {
            self.add(
                &format!("{name}_{suffix}"),
                PassKind::Blur { sources: s.to_vec(), dests: d.to_vec(), direction },
                BlurPass::io(s, d),
            );
        }
    }

    /// Whether some pass writes `target` (or it is the uploaded sample array).
    pub fn produces(&self, target: Target) -> bool {
        self.passes.iter().any(|p| p.io.writes.contains(&target))
    }

    /// Every target the plan touches, with the usage its accesses need.
    pub fn target_usage(&self) -> BTreeMap<Target, vk::ImageUsageFlags> {
        let mut usage: BTreeMap<Target, vk::ImageUsageFlags> = BTreeMap::new();
        for p in &self.passes {
            for t in &p.io.reads {
                *usage.entry(*t).or_default() |= vk::ImageUsageFlags::SAMPLED;
            }
            for t in &p.io.writes {
                *usage.entry(*t).or_default() |= if crate::vk::resources::is_depth_format(t.format()) {
                    vk::ImageUsageFlags::DEPTH_STENCIL_ATTACHMENT
                } else {
                    vk::ImageUsageFlags::COLOR_ATTACHMENT
                };
            }
        }
        usage
    }

    /// Bytes each target of the plan takes at `width`×`height` with `samples` layers in
    /// the sample array of side `tile` (an estimate from the formats; the allocator's
    /// figures are in [`Renderer::memory`]).
    pub fn estimated_bytes(
        &self,
        width: u32,
        height: u32,
        settings: &Settings,
        fixed: FixedSizes,
    ) -> Vec<(Target, u64)> {
        self.target_usage()
            .keys()
            .map(|t| {
                let texels = match t {
                    Target::SampleDirections => {
                        settings.tile as u64 * settings.tile as u64 * settings.sample_count() as u64
                    }
                    Target::ShadowMap => {
                        fixed.shadow_map_size as u64 * fixed.shadow_map_size as u64 * fixed.shadow_layers as u64
                    }
                    _ => width as u64 * height as u64,
                };
                (*t, texels * crate::vk::resources::texel_bytes(t.format()))
            })
            .collect()
    }
}

/// Decides the frame from the settings: the passes in order, what each reads and
/// writes, and the passes left out with the reason. Adding a pass is one line here.
pub fn plan_frame(settings: &Settings, shadowed_lights: usize) -> Result<FramePlan> {
    let mut plan = FramePlan::default();
    plan.add("gbuffer", PassKind::Gbuffer, GbufferPass::io());
    let mode = settings.mode;
    let blur = settings.blur;
    match mode {
        Mode::Ssdo => {
            // The DO pass runs for L_dir (key 4) and for the bounce, which reuses its
            // occluders and its L_dir as the senders' radiance.
            let run_do = settings.directional_occlusion || settings.bounce;
            let correction = shadowed_lights > 0 && settings.shadow_correction;
            let backface = settings.backface && (run_do || correction);
            if backface {
                plan.add("backface", PassKind::Backface, BackfacePass::io());
            } else if !settings.backface {
                plan.leave_out("backface", "backface=off: no depth peeling");
            } else {
                plan.leave_out(
                    "backface",
                    "no occluder test runs (directional_occlusion, bounce, shadow_correction off)",
                );
            }
            // Shadows come before DO: each light's shadow factor scales that light's own
            // term inside L_dir and L_specular (equation 4 per light), and the bounce
            // then sends shadowed light only.
            let shadow = if shadowed_lights > 0 {
                plan.add("shadow_map", PassKind::ShadowMap, ShadowMapPass::io());
                plan.add("shadow", PassKind::Shadow, ShadowPass::io(backface));
                if blur {
                    plan.add_blur("blur_shadow", Target::ShadowRaw, Target::BlurScratch, Target::ShadowBlurred);
                    Some(Target::ShadowBlurred)
                } else {
                    plan.leave_out("blur_shadow", "blur=off");
                    Some(Target::ShadowRaw)
                }
            } else {
                let reason = if settings.shadows { "no shadow-casting light is on" } else { "shadows=off" };
                for name in ["shadow_map", "shadow", "blur_shadow"] {
                    plan.leave_out(name, reason);
                }
                None
            };
            // The lighting pass needs only the G-buffer and the shadows: it runs before DO
            // so that a bounce reading blurred L_dir can use its diffuse term.
            let pbr = settings.output == "lpbr";
            let lighting = LightingVariant::Full { shadow, pbr };
            plan.add("lighting", PassKind::Lighting(lighting), LightingPass::io(lighting));
            // With the bounce reading raw L_dir, the bounce runs first and one blur (of the
            // DO ratio and L_ind together, sharing its weights) serves both.
            let joint_blur = blur && settings.bounce && settings.bounce_source == BounceSource::Raw;
            let ratio = if run_do {
                let ldir = settings.bounce || settings.output == "ldir_raw";
                let ssdo = SsdoConfig { backface, shadow, occluder_mask: settings.bounce, ldir };
                plan.add("ssdo", PassKind::Ssdo(ssdo), SsdoPass::io(ssdo));
                if joint_blur {
                    Some(Target::DoRatioBlurred)
                } else if blur {
                    plan.add_blur("blur_do", Target::DoRatio, Target::BlurScratch, Target::DoRatioBlurred);
                    Some(Target::DoRatioBlurred)
                } else {
                    plan.leave_out("blur_do", "blur=off");
                    Some(Target::DoRatio)
                }
            } else {
                plan.leave_out("ssdo", "directional_occlusion=off and bounce=off");
                plan.leave_out("blur_do", "directional_occlusion=off and bounce=off");
                None
            };
            let indirect = match ratio {
                Some(ratio) if settings.bounce => {
                    // A blurred sender is its blurred ratio times its diffuse term.
                    let sender = match settings.bounce_source {
                        BounceSource::Blurred => ratio,
                        BounceSource::Raw => Target::LdirRaw,
                    };
                    plan.add("bounce", PassKind::Bounce { sender }, BouncePass::io(sender, backface));
                    if joint_blur {
                        plan.add_blur_many(
                            "blur_do_bounce",
                            &[Target::DoRatio, Target::LindRaw],
                            &[Target::BlurScratch, Target::BlurScratch2],
                            &[Target::DoRatioBlurred, Target::LindBlurred],
                        );
                        Some(Target::LindBlurred)
                    } else if blur {
                        plan.add_blur("blur_bounce", Target::LindRaw, Target::BlurScratch, Target::LindBlurred);
                        Some(Target::LindBlurred)
                    } else {
                        plan.leave_out("blur_bounce", "blur=off");
                        Some(Target::LindRaw)
                    }
                }
                _ => {
                    plan.leave_out("bounce", "bounce=off");
                    plan.leave_out("blur_bounce", "bounce=off");
                    None
                }
            };
            // Key 4: the DO ratio times the diffuse term, or the diffuse term alone.
            let direct = match ratio {
                Some(ratio) if settings.directional_occlusion => DirectTerm::Occluded(ratio),
                _ => DirectTerm::Unoccluded,
            };
            let acc = AccumulateInputs::Ssdo { direct, indirect };
            plan.add("accumulate", PassKind::Accumulate(acc), AccumulatePass::io(acc));
            plan.leave_out("ssao", "mode=ssdo");
        }
        Mode::Ssao => {
            plan.leave_out("backface", "mode=ssao: the SSAO occluder test uses no back-face depth");
            for name in ["shadow_map", "shadow", "ssdo", "bounce"] {
                plan.leave_out(name, "mode=ssao: equation 1 has no shadow, DO or bounce term");
            }
            plan.add("ssao", PassKind::Ssao, SsaoPass::io());
            let occlusion = if blur {
                plan.add_blur("blur_ssao", Target::SsaoRaw, Target::BlurScratch, Target::SsaoBlurred);
                Target::SsaoBlurred
            } else {
                plan.leave_out("blur_ssao", "blur=off");
                Target::SsaoRaw
            };
            plan.add("pbr", PassKind::Lighting(LightingVariant::PbrOnly), LightingPass::io(LightingVariant::PbrOnly));
            let acc = AccumulateInputs::Ssao { occlusion };
            plan.add("accumulate", PassKind::Accumulate(acc), AccumulatePass::io(acc));
        }
        Mode::Pbr => {
            for name in ["backface", "shadow_map", "shadow", "ssdo", "ssao", "bounce", "blur", "accumulate"] {
                plan.leave_out(name, "mode=pbr: no occlusion; L_pbr is the frame");
            }
            plan.add("pbr", PassKind::Lighting(LightingVariant::PbrOnly), LightingPass::io(LightingVariant::PbrOnly));
        }
    }

    let output = outputs::find(&settings.output).ok_or_else(|| {
        let names: Vec<&str> = outputs::OUTPUTS.iter().map(|o| o.name).collect();
        Error::Settings(format!("unknown output \"{}\"; outputs: {}", settings.output, names.join(", ")))
    })?;
    let shown = outputs::target_in(output, mode);
    if !plan.produces(shown) {
        return Err(Error::Settings(format!(
            "output \"{}\" is not produced by this frame ({}): it needs {}",
            output.name,
            plan.left_out.iter().map(|l| format!("{} left out: {}", l.name, l.reason)).collect::<Vec<_>>().join("; "),
            output.needs
        )));
    }
    plan.add("display", PassKind::Display { shown, view: output.view, gain: output.gain }, DisplayPass::io(shown));
    Ok(plan)
}

/// The sizes of the targets that do not follow the window, for `settings` and `scene`.
pub fn fixed_sizes(scene: &Scene, settings: &Settings) -> FixedSizes {
    let shadowed = uniforms::shadowed_lights(scene, settings).len() as u32;
    FixedSizes { shadow_map_size: settings.shadow_map_size, shadow_layers: 6 * shadowed }
}

/// The plan of `settings` for `scene` (which lights get shadow maps).
pub fn plan_for_scene(scene: &Scene, settings: &Settings) -> Result<FramePlan> {
    settings.lights.check(scene.lights.len()).map_err(Error::Settings)?;
    plan_frame(settings, uniforms::shadowed_lights(scene, settings).len())
}

/// A target read back to the host: `channels` floats per texel, row-major, top row first.
#[derive(Clone, Debug)]
pub struct TargetPixels {
    pub target: Target,
    pub width: u32,
    pub height: u32,
    pub channels: u32,
    pub data: Vec<f32>,
}

impl TargetPixels {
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

/// Options of a renderer that do not change the image.
#[derive(Clone, Copy, Debug)]
pub struct RendererOptions {
    /// Frames the CPU may record ahead of the GPU (the viewer uses 2).
    pub frames_in_flight: usize,
    /// Bracket every pass with timestamps (on lavapipe each forces a flush).
    pub pass_timestamps: bool,
}

impl Default for RendererOptions {
    fn default() -> Self {
        RendererOptions { frames_in_flight: 1, pass_timestamps: true }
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

/// The GPU objects of one frame plan: its targets and passes.
struct Frame {
    plan: FramePlan,
    targets: Targets,
    passes: Vec<(String, PassIo, Box<dyn Pass>)>,
}

/// The renderer: a scene on the GPU, the frame built from the settings, and the frames
/// in flight. The headless path and the viewer both drive this.
pub struct Renderer {
    device: Arc<Device>,
    /// The scene without its geometry (on the GPU in `geometry`).
    scene: Scene,
    /// The scene's bounds, from the geometry.
    bounds: (glam::Vec3, glam::Vec3),
    camera: Camera,
    settings: Settings,
    geometry: GpuScene,
    frame_layout: DescriptorSetLayout,
    _frame_pool: DescriptorPool,
    nearest: Sampler,
    sky_sampler: Sampler,
    sky_image: Image,
    sky_base_texels: f32,
    frame: Frame,
    /// Pipelines of every configuration built so far (dropped after `frame`).
    store: pipelines::PipelineStore,
    contexts: Vec<FrameContext>,
    next_context: usize,
    options: RendererOptions,
    width: u32,
    height: u32,
    last_timings: Option<FrameTimings>,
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
        let samples = settings.sample_count();
        if samples > device.max_array_layers() {
            return Err(Error::Settings(format!(
                "samples: {samples} directions need {samples} array layers; this device allows {}",
                device.max_array_layers()
            )));
        }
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
        // What the renderer keeps of the scene: all but the geometry, which is on the GPU
        // now (a ten-million-triangle mesh need not stay in host memory twice).
        let bounds = scene.bounds();
        let scene = Scene {
            source: scene.source.clone(),
            meshes: Vec::new(),
            materials: scene.materials.clone(),
            textures: Vec::new(),
            camera: scene.camera,
            lights: scene.lights.clone(),
            sky: scene.sky.clone(),
            settings: scene.settings.clone(),
        };
        let store = pipelines::PipelineStore::default();
        let frame = Self::build_frame(
            &device,
            &scene,
            bounds,
            settings,
            &geometry,
            &frame_layout,
            &nearest,
            &store,
            width,
            height,
        )?;
        let renderer = Renderer {
            camera: scene.camera,
            device,
            scene,
            bounds,
            settings: settings.clone(),
            geometry,
            frame_layout,
            _frame_pool: frame_pool,
            nearest,
            sky_sampler,
            sky_image,
            sky_base_texels,
            frame,
            store,
            contexts,
            next_context: 0,
            options,
            width,
            height,
            last_timings: None,
        };
        renderer.write_frame_sets();
        Ok(renderer)
    }

    #[allow(clippy::too_many_arguments)]
    fn build_frame(
        device: &Arc<Device>,
        scene: &Scene,
        bounds: (glam::Vec3, glam::Vec3),
        settings: &Settings,
        geometry: &GpuScene,
        frame_layout: &DescriptorSetLayout,
        nearest: &Sampler,
        store: &pipelines::PipelineStore,
        width: u32,
        height: u32,
    ) -> Result<Frame> {
        let shadowed = uniforms::shadowed_lights(scene, settings);
        let plan = plan_frame(settings, shadowed.len())?;
        let fixed = fixed_sizes(scene, settings);
        let mut targets = Targets::new(device, width, height, fixed, &plan.target_usage())?;
        if plan.target_usage().contains_key(&Target::SampleDirections) {
            // M×M×N texels: independent of the window (issue: memory does not grow).
            let pattern =
                SamplePattern::generate(settings.samples_phi, settings.samples_theta, settings.tile, settings.seed);
            let sample_image = Image::new(
                device,
                ImageDesc::new_array(
                    Target::SampleDirections.name(),
                    Target::SampleDirections.format(),
                    pattern.tile,
                    pattern.tile,
                    pattern.count(),
                    vk::ImageUsageFlags::SAMPLED
                        | vk::ImageUsageFlags::TRANSFER_DST
                        | vk::ImageUsageFlags::TRANSFER_SRC,
                ),
            )?;
            let half = pattern.as_half();
            // SAFETY: f16 is a 2-byte plain value.
            let bytes = unsafe { std::slice::from_raw_parts(half.as_ptr() as *const u8, half.len() * 2) }.to_vec();
            let state: ImageState = upload::image(device, &sample_image, &[bytes])?;
            targets.insert(Target::SampleDirections, sample_image, state);
        }

        let (lo, hi) = scene_depth_range(&scene.camera, bounds);
        let mut passes: Vec<(String, PassIo, Box<dyn Pass>)> = Vec::new();
        {
            let ctx = BuildCtx { device, targets: &targets, frame_layout, nearest, settings, scene, geometry, store };
            for p in &plan.passes {
                let pass: Box<dyn Pass> = match &p.kind {
                    PassKind::Gbuffer => Box::new(GbufferPass::new(&ctx)?),
                    PassKind::Backface => Box::new(BackfacePass::new(&ctx)?),
                    PassKind::ShadowMap => Box::new(ShadowMapPass::new(&ctx)?),
                    PassKind::Shadow => Box::new(ShadowPass::new(&ctx)?),
                    PassKind::Ssdo(c) => Box::new(SsdoPass::new(&ctx, *c)?),
                    PassKind::Ssao => Box::new(SsaoPass::new(&ctx)?),
                    PassKind::Bounce { sender } => Box::new(BouncePass::new(&ctx, *sender)?),
                    PassKind::Blur { sources, dests, direction } => {
                        Box::new(BlurPass::new(&ctx, &p.name, sources, dests, *direction)?)
                    }
                    PassKind::Lighting(v) => Box::new(LightingPass::new(&ctx, *v)?),
                    PassKind::Accumulate(a) => Box::new(AccumulatePass::new(&ctx, *a)?),
                    PassKind::Display { shown, view, gain } => {
                        Box::new(DisplayPass::new(&ctx, *shown, *view, *gain, (lo, hi))?)
                    }
                };
                passes.push((p.name.clone(), p.io.clone(), pass));
            }
        }
        Ok(Frame { plan, targets, passes })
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
                Write::Image { binding: 1, view: self.sky_image.view, sampler: self.sky_sampler.raw },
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

    /// Rebuilds the frame (passes and images) for new settings. Nothing is kept for a
    /// pass the new settings leave out.
    pub fn set_settings(&mut self, settings: &Settings) -> Result<()> {
        // The main model's rotation is a push constant: no rebuild for it alone.
        let mut unturned = settings.clone();
        unturned.main_rotation = self.settings.main_rotation;
        if unturned == self.settings {
            self.settings.main_rotation = settings.main_rotation;
            return Ok(());
        }
        let samples = settings.sample_count();
        if samples > self.device.max_array_layers() {
            return Err(Error::Settings(format!(
                "samples: {samples} directions exceed this device's {} array layers",
                self.device.max_array_layers()
            )));
        }
        // Plan first, so that a bad output name leaves the renderer as it was.
        plan_for_scene(&self.scene, settings)?;
        self.wait_all()?;
        let frame = Self::build_frame(
            &self.device,
            &self.scene,
            self.bounds,
            settings,
            &self.geometry,
            &self.frame_layout,
            &self.nearest,
            &self.store,
            self.width,
            self.height,
        )?;
        self.frame = frame;
        self.settings = settings.clone();
        Ok(())
    }

    /// Recreates every size-dependent image and the passes that use them.
    pub fn resize(&mut self, width: u32, height: u32) -> Result<()> {
        if (width, height) == (self.width, self.height) {
            return Ok(());
        }
        check_size(&self.device, width, height)?;
        self.wait_all()?;
        self.frame = Self::build_frame(
            &self.device,
            &self.scene,
            self.bounds,
            &self.settings,
            &self.geometry,
            &self.frame_layout,
            &self.nearest,
            &self.store,
            width,
            height,
        )?;
        self.width = width;
        self.height = height;
        Ok(())
    }

    /// Moves the camera (orbit, zoom, fly).
    pub fn set_camera(&mut self, camera: Camera) {
        self.camera = camera;
    }

    pub fn camera(&self) -> &Camera {
        &self.camera
    }

    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    pub fn device(&self) -> &Arc<Device> {
        &self.device
    }

    pub fn plan(&self) -> &FramePlan {
        &self.frame.plan
    }

    pub fn size(&self) -> (u32, u32) {
        (self.width, self.height)
    }

    /// The image shown (sRGB), for the viewer to copy to the swapchain.
    pub fn display_image(&self) -> &Image {
        self.frame.targets.get(Target::Display)
    }

    /// GPU timings of the last frame that completed.
    pub fn last_timings(&self) -> Option<&FrameTimings> {
        self.last_timings.as_ref()
    }

    /// Waits until the frame-in-flight slot the next [`Renderer::submit_frame`] uses is
    /// free, and returns its index (for per-slot objects such as acquire semaphores).
    pub fn wait_next_slot(&mut self) -> Result<usize> {
        self.contexts[self.next_context].fence.wait()?;
        Ok(self.next_context)
    }

    /// Number of frames in flight.
    pub fn frames_in_flight(&self) -> usize {
        self.contexts.len()
    }

    /// Brackets every pass with timestamps (or only the frame) from the next frame on.
    pub fn set_pass_timestamps(&mut self, on: bool) {
        self.options.pass_timestamps = on;
    }

    /// Turns the main model without rebuilding the frame (the viewer's R key).
    pub fn set_main_rotation(&mut self, degrees: f32) {
        self.settings.main_rotation = degrees;
    }

    /// Records and submits one frame. `before_end` may add commands after the frame
    /// (the viewer's copy to the swapchain); `wait`/`signal` are semaphores for present.
    pub fn submit_frame(
        &mut self,
        wait: &[(vk::Semaphore, vk::PipelineStageFlags2)],
        signal: &[vk::Semaphore],
        before_end: &mut dyn FnMut(&Device, vk::CommandBuffer, &mut Targets),
    ) -> Result<()> {
        let index = self.next_context;
        self.next_context = (self.next_context + 1) % self.contexts.len();
        {
            let c = &mut self.contexts[index];
            c.fence.wait()?;
            if let Some(stamps) = c.pending.take() {
                let ns = c.timestamps.read_ns()?;
                self.last_timings = Some(stamps.resolve(&ns));
            }
        }
        let sky_lod = sky_sample_lod(self.sky_base_texels, self.settings.sample_count());
        let uniforms = FrameUniforms::new(
            &self.scene,
            self.bounds,
            &self.camera,
            &self.settings,
            self.width,
            self.height,
            sky_lod,
        );
        let c = &mut self.contexts[index];
        c.uniforms.write(0, uniforms.as_bytes())?;
        commands::begin(&self.device, c.cmd)?;
        let ctx = RecordCtx {
            device: &self.device,
            cmd: c.cmd,
            frame_set: c.set,
            geometry: &self.geometry,
            settings: &self.settings,
        };
        let stamps = executor::record_frame(
            &ctx,
            &mut self.frame.targets,
            &self.frame.passes,
            &mut c.timestamps,
            self.options.pass_timestamps,
        );
        before_end(&self.device, c.cmd, &mut self.frame.targets);
        c.fence.reset()?;
        commands::submit(&self.device, c.cmd, wait, signal, c.fence.raw)?;
        c.pending = Some(stamps);
        Ok(())
    }

    /// Renders one frame, waits for it, and returns its GPU timings.
    pub fn render(&mut self) -> Result<FrameTimings> {
        self.submit_frame(&[], &[], &mut |_, _, _| {})?;
        self.finish()?;
        Ok(self.last_timings.clone().unwrap_or_default())
    }

    /// Waits for all submitted frames and collects the latest timings.
    pub fn finish(&mut self) -> Result<()> {
        let n = self.contexts.len();
        // Oldest first, so that the last timings are the newest frame's.
        for k in 0..n {
            let c = &mut self.contexts[(self.next_context + k) % n];
            c.fence.wait()?;
            if let Some(stamps) = c.pending.take() {
                let ns = c.timestamps.read_ns()?;
                self.last_timings = Some(stamps.resolve(&ns));
            }
        }
        Ok(())
    }

    /// Whether this frame has `target`.
    pub fn has_target(&self, target: Target) -> bool {
        self.frame.targets.contains(target)
    }

    /// Copies `target` to the host as floats. sRGB targets are decoded to linear; depth
    /// is in view units. Waits for all work first.
    pub fn read_target(&mut self, target: Target) -> Result<TargetPixels> {
        self.finish()?;
        if !self.frame.targets.contains(target) {
            return Err(Error::Settings(format!("target {} is not part of this frame", target.name())));
        }
        let device = self.device.clone();
        let (w, h, layers) = {
            let img = self.frame.targets.get(target);
            (img.desc.width, img.desc.height, img.desc.layers)
        };
        let format = target.format();
        let texel = crate::vk::resources::texel_bytes(format);
        let size = w as u64 * h as u64 * layers as u64 * texel;
        let buffer = Buffer::new(
            &device,
            &format!("read {}", target.name()),
            size,
            vk::BufferUsageFlags::TRANSFER_DST,
            MemoryLocation::GpuToCpu,
        )?;
        let targets = &mut self.frame.targets;
        commands::one_shot(&device, &format!("read {}", target.name()), |cmd| {
            executor::transition_one(&device, cmd, targets, target, crate::vk::Access::TransferSrc);
            let entry = targets.entry_mut(target).expect("checked above");
            let region = vk::BufferImageCopy {
                buffer_offset: 0,
                buffer_row_length: 0,
                buffer_image_height: 0,
                image_subresource: vk::ImageSubresourceLayers {
                    aspect_mask: crate::vk::resources::aspect_of(format),
                    mip_level: 0,
                    base_array_layer: 0,
                    layer_count: layers,
                },
                image_offset: vk::Offset3D::default(),
                image_extent: vk::Extent3D { width: w, height: h, depth: 1 },
            };
            unsafe {
                device.raw.cmd_copy_image_to_buffer(
                    cmd,
                    entry.image.raw,
                    vk::ImageLayout::TRANSFER_SRC_OPTIMAL,
                    buffer.raw,
                    &[region],
                )
            };
            Ok(())
        })?;
        let bytes = buffer.read()?;
        let (channels, data) = decode(format, bytes);
        Ok(TargetPixels { target, width: w, height: h * layers, channels, data })
    }

    /// The shown image as sRGB bytes.
    pub fn read_display(&mut self) -> Result<image::RgbaImage> {
        let px = self.read_target(Target::Display)?;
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

    /// Bytes of GPU memory by what holds them: every target, the scene, the sky.
    pub fn memory(&self) -> Vec<(String, u64)> {
        let mut rows: Vec<(String, u64)> =
            self.frame.targets.memory().into_iter().map(|(t, b)| (t.name().to_string(), b)).collect();
        rows.push(("scene geometry and textures".into(), self.geometry.bytes()));
        rows.push(("sky map".into(), self.sky_image.bytes));
        rows.push(("uniform buffers".into(), self.contexts.iter().map(|c| c.uniforms.bytes()).sum()));
        rows
    }
}

impl Drop for Renderer {
    fn drop(&mut self) {
        // Nothing a command buffer still uses may be destroyed before it completes.
        let _ = self.device.wait_idle();
    }
}

/// The sky as a sampled image: the map with its mips, or a 1×1 texel for a constant
/// sky (set 0 always binds one). Returns the image and its base texel count.
fn upload_sky(device: &Arc<Device>, sky: &Sky) -> Result<(Image, f32)> {
    let (name, levels, w, h) = match sky {
        Sky::Constant(_) => ("sky (constant)".to_string(), vec![(1, 1, vec![[1.0f32; 4]])], 1, 1),
        Sky::Map { map, .. } => (format!("sky {}", map.name), map.mip_chain(), map.width, map.height),
    };
    let mut desc = ImageDesc::new_2d(
        name,
        vk::Format::R16G16B16A16_SFLOAT,
        w,
        h,
        vk::ImageUsageFlags::SAMPLED | vk::ImageUsageFlags::TRANSFER_DST,
    );
    desc.mips = levels.len() as u32;
    let image = Image::new(device, desc)?;
    let bytes: Vec<Vec<u8>> = levels
        .iter()
        .map(|(_, _, texels)| texels.iter().flatten().flat_map(|v| half::f16::from_f32(*v).to_le_bytes()).collect())
        .collect();
    upload::image(device, &image, &bytes)?;
    Ok((image, (w * h) as f32))
}

/// Mip level of the sky map whose texels cover one DO sample's solid angle 2π/N:
/// a base texel covers 4π/(W·H) on average, so lod = ½·log2(W·H / (2N)).
fn sky_sample_lod(base_texels: f32, samples: u32) -> f32 {
    (0.5 * (base_texels / (2.0 * samples.max(1) as f32)).log2()).max(0.0)
}

/// Nearest and farthest distance from the eye to the scene's bounding box corners,
/// for the depth views. Never zero, never inverted.
fn scene_depth_range(camera: &Camera, bounds: (glam::Vec3, glam::Vec3)) -> (f32, f32) {
    let (lo, hi) = bounds;
    let eye = camera.eye;
    let mut far = 0.0f32;
    for i in 0..8 {
        let c = glam::Vec3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        );
        far = far.max((c - eye).length());
    }
    let closest = eye.clamp(lo, hi);
    let near = (closest - eye).length().max(camera.near);
    let far = far.min(camera.far).max(near * 1.01);
    (near, far)
}

/// Texel bytes to floats, by format.
fn decode(format: vk::Format, bytes: &[u8]) -> (u32, Vec<f32>) {
    let f16 = |b: &[u8]| half::f16::from_le_bytes([b[0], b[1]]).to_f32();
    let f32v = |b: &[u8]| f32::from_le_bytes([b[0], b[1], b[2], b[3]]);
    match format {
        vk::Format::R32_SFLOAT | vk::Format::D32_SFLOAT => (1, bytes.chunks_exact(4).map(f32v).collect()),
        vk::Format::R16_SFLOAT => (1, bytes.chunks_exact(2).map(f16).collect()),
        vk::Format::R32G32_SFLOAT => (2, bytes.chunks_exact(4).map(f32v).collect()),
        vk::Format::R32G32_UINT => {
            (2, bytes.chunks_exact(4).map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as f32).collect())
        }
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
        // R8G8B8A8_UNORM (the shadow factors, the material) and any other 4×8-bit format.
        _ => (4, bytes.iter().map(|b| *b as f32 / 255.0).collect()),
    }
}

/// The sRGB transfer function, 8-bit to linear.
pub fn srgb8_to_linear(v: u8) -> f32 {
    let c = v as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Linear to 8-bit sRGB, rounding to nearest: the inverse of [`srgb8_to_linear`].
pub fn linear_to_srgb8(v: f32) -> u8 {
    let c = if v.is_finite() { v.clamp(0.0, 1.0) } else { 0.0 };
    let s = if c <= 0.003_130_8 { c * 12.92 } else { 1.055 * c.powf(1.0 / 2.4) - 0.055 };
    (s * 255.0).round() as u8
}

#[cfg(test)]
#[allow(clippy::field_reassign_with_default)]
mod tests {
    use super::*;

    fn names(plan: &FramePlan) -> Vec<&str> {
        plan.passes.iter().map(|p| p.name.as_str()).collect()
    }

    #[test]
    fn ssdo_frame_runs_the_report_passes_in_order() {
        let plan = plan_frame(&Settings::default(), 3).unwrap();
        assert_eq!(
            names(&plan),
            [
                "gbuffer",
                "backface",
                "shadow_map",
                "shadow",
                "blur_shadow_h",
                "blur_shadow_v",
                "lighting",
                "ssdo",
                "bounce",
                "blur_do_bounce_h",
                "blur_do_bounce_v",
                "accumulate",
                "display"
            ]
        );
        assert!(plan.left_out.iter().any(|l| l.name == "ssao"));
    }

    #[test]
    fn switches_leave_passes_and_images_out() {
        let mut s = Settings::default();
        s.blur = false;
        s.backface = false;
        let plan = plan_frame(&s, 3).unwrap();
        assert_eq!(
            names(&plan),
            ["gbuffer", "shadow_map", "shadow", "lighting", "ssdo", "bounce", "accumulate", "display"]
        );
        let usage = plan.target_usage();
        assert!(!usage.contains_key(&Target::BackfaceDepth));
        assert!(!usage.contains_key(&Target::DoRatioBlurred));
        assert!(plan.left_out.iter().any(|l| l.name == "backface" && l.reason.contains("backface=off")));

        s.bounce = false;
        let plan = plan_frame(&s, 0).unwrap();
        assert_eq!(names(&plan), ["gbuffer", "lighting", "ssdo", "accumulate", "display"]);
        let usage = plan.target_usage();
        for t in [Target::ShadowMap, Target::ShadowRaw, Target::OccluderMask, Target::LindRaw] {
            assert!(!usage.contains_key(&t), "{}", t.name());
        }
        assert!(plan.left_out.iter().any(|l| l.name == "shadow_map" && l.reason.contains("no shadow-casting light")));
        assert!(plan.left_out.iter().any(|l| l.name == "bounce" && l.reason == "bounce=off"));
    }

    #[test]
    fn pbr_mode_needs_only_the_gbuffer_and_pbr() {
        let mut s = Settings::default();
        s.mode = Mode::Pbr;
        let plan = plan_frame(&s, 3).unwrap();
        assert_eq!(names(&plan), ["gbuffer", "pbr", "display"]);
        assert!(!plan.target_usage().contains_key(&Target::SampleDirections));
    }

    #[test]
    fn ssao_mode_has_no_backface_pass() {
        let mut s = Settings::default();
        s.mode = Mode::Ssao;
        let plan = plan_frame(&s, 3).unwrap();
        assert_eq!(names(&plan), ["gbuffer", "ssao", "blur_ssao_h", "blur_ssao_v", "pbr", "accumulate", "display"]);
    }

    #[test]
    fn outputs_that_the_frame_does_not_produce_are_refused() {
        let mut s = Settings::default();
        s.output = "ssao_raw".into();
        let e = plan_frame(&s, 3).unwrap_err().to_string();
        assert!(e.contains("mode=ssao"), "{e}");
        s.output = "nope".into();
        assert!(plan_frame(&s, 3).unwrap_err().to_string().contains("unknown output"));
    }

    #[test]
    fn every_pass_reads_only_what_an_earlier_pass_wrote() {
        for mode in [Mode::Ssdo, Mode::Ssao, Mode::Pbr] {
            for blur in [false, true] {
                let mut s = Settings::default();
                s.mode = mode;
                s.blur = blur;
                let plan = plan_frame(&s, 3).unwrap();
                let mut written = vec![Target::SampleDirections];
                for p in &plan.passes {
                    for r in &p.io.reads {
                        assert!(
                            written.contains(r),
                            "{mode:?} blur={blur}: {} reads {} before it is written",
                            p.name,
                            r.name()
                        );
                    }
                    written.extend(&p.io.writes);
                }
            }
        }
    }

    #[test]
    fn srgb_round_trips() {
        for v in 0..=255u8 {
            assert_eq!(linear_to_srgb8(srgb8_to_linear(v)), v);
        }
    }
}
