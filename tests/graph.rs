//! The frame graph: a post pass added from outside in one call, persistent images,
//! rebuilds that allocate only what changed, settings that rebuild nothing. On lavapipe
//! with validation and synchronization validation on.

mod common;

use std::sync::Arc;

use ash::vk;
use common::*;
use ssdo::render::graph::{FrameGraph, ImageHandle, ImageInfo};
use ssdo::render::names::{ImageName, PassName};
use ssdo::render::passes::{BuildCtx, FullscreenPipeline, Pass, RecordCtx};
use ssdo::render::plan::{DoExtension, DoStage, FrameExtension, Stages};
use ssdo::render::readback::TargetPixels;
use ssdo::shaders::HalveCoveredRatioFragInputs;
use ssdo::vk::Device;
use ssdo::{Renderer, RendererOptions, Scene};

/// The example post pass of docs/design/architecture.md: the luminance of the frame's radiance. This
/// struct, its `add`, and `glsl/examples/luminance.frag` are all a new pass needs.
struct LuminancePass {
    fullscreen: FullscreenPipeline,
}

const LUMINANCE: ImageName = ImageName("luminance");
const LUMINANCE_PASS: PassName = PassName("luminance");

impl LuminancePass {
    fn add(graph: &mut FrameGraph, radiance: ImageHandle) -> ImageHandle {
        let out = graph.create(LUMINANCE, ImageInfo::screen(vk::Format::R16_SFLOAT));
        graph.pass(LUMINANCE_PASS).read(radiance).write(out).build(move |ctx: &BuildCtx<'_>| {
            let fullscreen =
                FullscreenPipeline::new(ctx, "luminance", ssdo::shaders::LUMINANCE_FRAG, &[radiance], &[out], 0, &[])?;
            Ok(Box::new(LuminancePass { fullscreen }) as Box<dyn Pass>)
        });
        out
    }
}

impl Pass for LuminancePass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        self.fullscreen.record(ctx, None);
    }
}

/// Adds one to a persistent image every frame (read-modify-write by blending).
struct CountPass {
    fullscreen: FullscreenPipeline,
}

const FRAMES_SEEN: ImageName = ImageName("frames_seen");
const COUNT_PASS: PassName = PassName("count_frames");

impl CountPass {
    fn add(graph: &mut FrameGraph) -> ImageHandle {
        let count = graph.persistent(FRAMES_SEEN, ImageInfo::screen(vk::Format::R16G16B16A16_SFLOAT));
        graph.pass(COUNT_PASS).read_write(count).build(move |ctx: &BuildCtx<'_>| {
            let fullscreen = FullscreenPipeline::accumulating(
                ctx,
                "count_frames",
                ssdo::shaders::COUNT_FRAMES_FRAG,
                &[],
                &[count],
                &[],
            )?;
            Ok(Box::new(CountPass { fullscreen }) as Box<dyn Pass>)
        });
        count
    }
}

impl Pass for CountPass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        self.fullscreen.record(ctx, None);
    }
}

/// The example pass between DO and the blur of docs/design/architecture.md: the DO
/// ratio halved where a surface was drawn. Two reads, one write, at the ratio's size.
struct HalveRatioPass {
    fullscreen: FullscreenPipeline,
}

const HALVED_RATIO: ImageName = ImageName("do_ratio_halved");
const HALVE_PASS: PassName = PassName("halve_covered_ratio");

impl HalveRatioPass {
    fn add(graph: &mut FrameGraph, ratio: ImageHandle, albedo: ImageHandle) -> ImageHandle {
        // At the ratio's size (half-sized at half resolution), as the blur expects.
        let out = graph.create(HALVED_RATIO, graph.image(ratio).info);
        // By the shader's names: a pass and a shader that disagree do not build.
        let inputs = HalveCoveredRatioFragInputs { do_ratio: ratio, albedo }.in_order();
        graph.pass(HALVE_PASS).reads(&inputs).write(out).build(move |ctx: &BuildCtx<'_>| {
            let spirv = ssdo::shaders::HALVE_COVERED_RATIO_FRAG;
            let fullscreen = FullscreenPipeline::new(ctx, HALVE_PASS.0, spirv, &inputs, &[out], 0, &[])?;
            Ok(Box::new(HalveRatioPass { fullscreen }) as Box<dyn Pass>)
        });
        out
    }
}

impl Pass for HalveRatioPass {
    fn record(&self, ctx: &RecordCtx<'_>) {
        self.fullscreen.record(ctx, None);
    }
}

fn with_extension(extension: FrameExtension) -> RendererOptions {
    RendererOptions { extension: Some(extension), ..RendererOptions::default() }
}

#[test]
fn a_post_pass_is_one_file_its_shader_and_one_call() {
    let device = device();
    let scene = Scene::builtin().unwrap();
    let s = settings(&scene, &[]);
    // The one call.
    let extension: FrameExtension = Arc::new(|g: &mut FrameGraph, stages: &Stages| {
        LuminancePass::add(g, stages.radiance);
        Ok(())
    });
    let mut r = Renderer::new(device.clone(), &scene, &s, 160, 90, with_extension(extension)).unwrap();
    r.render().unwrap();
    let names: Vec<&str> = r.plan().passes.iter().map(|p| p.name.as_str()).collect();
    let at = names.iter().position(|n| *n == "luminance").expect("the pass runs");
    assert_eq!(names[at - 1], "accumulate", "after the frame's radiance: {names:?}");
    let planned = &r.plan().passes[at];
    assert_eq!(
        (planned.io.reads.as_slice(), planned.io.writes.as_slice()),
        (&[ImageName::FINAL][..], &[LUMINANCE][..])
    );
    let radiance = r.read_target(ImageName::FINAL).unwrap();
    let luminance = r.read_target(LUMINANCE).unwrap();
    assert_eq!(luminance.channels, 1);
    let mut worst = 0.0f32;
    for (t, l) in radiance.data.chunks(4).zip(&luminance.data) {
        let expected = 0.2126 * t[0] + 0.7152 * t[1] + 0.0722 * t[2];
        // Half-float storage: 1/1024 relative, plus the inputs' own rounding.
        worst = worst.max((l - expected).abs() / expected.max(1e-3));
    }
    println!("luminance pass: worst relative error {worst:.5}");
    assert!(worst < 2e-3, "luminance differs from the radiance's by {worst}");
    // The frame itself is untouched by the extension.
    let plain = rendered(&device, &scene, &s, 160, 90).read_target(ImageName::FINAL).unwrap();
    assert!(plain.data.iter().zip(&radiance.data).all(|(a, b)| a.to_bits() == b.to_bits()));
    drop(r);
    assert_clean(&device);
}

fn frames_seen(r: &mut Renderer) -> f32 {
    let px = r.read_target(FRAMES_SEEN).unwrap();
    let first = px.data[0];
    assert!(px.data.chunks(4).all(|t| t[0] == first), "every pixel counts alike");
    first
}

/// The blurred DO ratio with and without the halving pass, and the albedo, of one frame.
fn halved_and_plain(
    device: &Arc<Device>,
    scene: &Scene,
    s: &ssdo::Settings,
    blurred: ImageName,
) -> (Renderer, TargetPixels, TargetPixels) {
    // The one call, at the place the SSDO builder gives it.
    let after_do: DoExtension = Arc::new(|g: &mut FrameGraph, stage: &DoStage| {
        Ok(HalveRatioPass::add(g, stage.do_ratio, stage.gbuffer.albedo))
    });
    let options = RendererOptions { after_do: Some(after_do), ..RendererOptions::default() };
    let mut r = Renderer::new(device.clone(), scene, s, 160, 90, options).unwrap();
    r.render().unwrap();
    let with = r.read_target(blurred).unwrap();
    let plain = rendered(device, scene, s, 160, 90).read_target(blurred).unwrap();
    (r, with, plain)
}

#[test]
fn a_pass_between_do_and_the_blur_is_one_file_its_shader_and_one_line() {
    let device = device();
    let scene = Scene::builtin().unwrap();
    for (half, blurred) in [(false, ImageName::DO_RATIO_BLURRED), (true, ImageName::DO_RATIO_BLURRED_HALF)] {
        let s = settings(&scene, &[&format!("half_resolution={}", if half { "on" } else { "off" })]);
        let (mut r, with, plain) = halved_and_plain(&device, &scene, &s, blurred);
        let plan = r.plan();
        let names: Vec<&str> = plan.passes.iter().map(|p| p.name.as_str()).collect();
        let at = names.iter().position(|n| *n == HALVE_PASS.0).expect("the pass runs");
        // After DO and the raw-sender bounce, before the blur that takes the ratio and L_ind.
        assert_eq!(&names[at - 2..at + 2], ["ssdo", "bounce", HALVE_PASS.0, "blur_do_bounce_h"], "{names:?}");
        let ratio = if half { ImageName::DO_RATIO_HALF } else { ImageName::DO_RATIO };
        assert_eq!(plan.passes[at].io.reads, [ratio, ImageName::ALBEDO]);
        assert_eq!(plan.passes[at].io.writes, [HALVED_RATIO]);
        assert!(plan.passes[at + 1].io.reads.contains(&HALVED_RATIO), "the blur reads what the pass wrote");
        assert!(!plan.passes[at + 1].io.reads.contains(&ratio), "and not the ratio the DO pass wrote");
        let halved_size = plan.images.iter().find(|i| i.name == HALVED_RATIO).unwrap().info.size;
        let ratio_size = plan.images.iter().find(|i| i.name == ratio).unwrap().info.size;
        assert_eq!(halved_size, ratio_size, "at the ratio's size");
        // The blur's weights depend on depth and normal alone, so a ratio halved wherever
        // the blur's taps lie is halved after it. At full size: every pixel whose blur
        // footprint is covered (at half size texel (x, y) is pixel (2x, 2y)).
        let albedo = r.read_target(ImageName::ALBEDO).unwrap();
        let reach = s.blur_radius as i32;
        let (w, h) = (with.width as i32, with.height as i32);
        let covered = |x: i32, y: i32| {
            let (px, py) = if half { (2 * x, 2 * y) } else { (x, y) };
            px < albedo.width as i32
                && py < albedo.height as i32
                && albedo.data[((py * albedo.width as i32 + px) * 4 + 3) as usize] > 0.5
        };
        let (mut checked, mut halved) = (0usize, 0usize);
        for y in reach..h - reach {
            for x in reach..w - reach {
                if !(-reach..=reach).all(|dy| (-reach..=reach).all(|dx| covered(x + dx, y + dy))) {
                    continue;
                }
                checked += 1;
                let i = ((y * w + x) * 4) as usize;
                // Half-float storage: 1/1024 relative at each of the two blur passes.
                let ok = (0..4).all(|c| {
                    (with.data[i + c] - 0.5 * plain.data[i + c]).abs() <= 3e-3 * plain.data[i + c].abs() + 1e-4
                });
                halved += ok as usize;
            }
        }
        println!("half_resolution={half}: {halved} of {checked} covered texels halved after the blur");
        assert!(checked > (w * h / 4) as usize, "{checked} texels checked");
        assert_eq!(halved, checked, "every covered texel's blurred ratio is halved");
        drop(r);
    }
    assert_clean(&device);
}

#[test]
fn a_persistent_image_keeps_its_contents_across_frames_settings_and_rebuilds() {
    let device = device();
    let scene = Scene::builtin().unwrap();
    let extension: FrameExtension = Arc::new(|g: &mut FrameGraph, _: &Stages| {
        CountPass::add(g);
        Ok(())
    });
    let s = settings(&scene, &[]);
    let mut r = Renderer::new(device.clone(), &scene, &s, 96, 54, with_extension(extension)).unwrap();
    assert_eq!(frames_seen(&mut r), 0.0, "a new persistent image starts at zero");
    for _ in 0..5 {
        r.render().unwrap();
    }
    assert_eq!(frames_seen(&mut r), 5.0);
    // A uniform: no rebuild at all.
    r.set_settings(&settings(&scene, &["radius=1.2"])).unwrap();
    for _ in 0..3 {
        r.render().unwrap();
    }
    assert_eq!(frames_seen(&mut r), 8.0, "kept across a radius change");
    // A rebuild of the frame (other passes and images) keeps an unchanged persistent image.
    r.set_settings(&settings(&scene, &["radius=1.2", "blur=off", "bounce=off"])).unwrap();
    for _ in 0..2 {
        r.render().unwrap();
    }
    assert_eq!(frames_seen(&mut r), 10.0, "kept across a rebuild that keeps its description");
    // A new size is a new description: the history starts again.
    r.resize(80, 40).unwrap();
    r.render().unwrap();
    assert_eq!(frames_seen(&mut r), 1.0, "a resized persistent image starts again");
    drop(r);
    assert_clean(&device);
}

#[test]
fn record_time_settings_rebuild_and_allocate_nothing() {
    let device = device();
    let scene = Scene::builtin().unwrap();
    let mut r = rendered(&device, &scene, &settings(&scene, &[]), 120, 68);
    let passes_before = r.plan().passes.len();
    for change in [
        &["radius=1.1"][..],
        &["radius=1.1", "exposure=2"],
        &["radius=1.1", "exposure=2", "blur_radius=6", "blur_depth_sigma=0.1"],
        &["radius=1.1", "exposure=2", "blur_radius=6", "blur_depth_sigma=0.1", "shadow_bias_min=0.001"],
    ] {
        let s = settings(&scene, change);
        let images = device.images_created();
        r.set_settings(&s).unwrap();
        r.render().unwrap();
        assert_eq!(device.images_created(), images, "{change:?} allocated images");
        assert_eq!(r.plan().passes.len(), passes_before);
        // The frame is the one a renderer built with those settings from the start draws.
        let fresh = rendered(&device, &scene, &s, 120, 68).read_target(ImageName::DISPLAY).unwrap();
        let got = r.read_target(ImageName::DISPLAY).unwrap();
        assert!(got.data.iter().zip(&fresh.data).all(|(a, b)| a.to_bits() == b.to_bits()), "{change:?}");
    }
    drop(r);
    assert_clean(&device);
}

#[test]
fn a_rebuild_reuses_the_images_that_still_fit() {
    let device = device();
    let scene = Scene::builtin().unwrap();
    let mut r = rendered(&device, &scene, &settings(&scene, &[]), 120, 68);
    let before = device.images_created();
    // A specialisation constant: new pipelines, the same images (but the uploaded
    // sample directions, made anew with every build).
    r.set_settings(&settings(&scene, &["direction_steps=2"])).unwrap();
    r.render().unwrap();
    assert_eq!(device.images_created() - before, 1, "only the sample array is made again");
    // Fewer images: nothing new; back again: what was dropped is made anew.
    let before = device.images_created();
    r.set_settings(&settings(&scene, &["direction_steps=2", "bounce=off"])).unwrap();
    r.render().unwrap();
    assert_eq!(device.images_created() - before, 1);
    drop(r);
    assert_clean(&device);
}
