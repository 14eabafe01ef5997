//! The frame graph: a post pass added from outside in one call, persistent images,
//! rebuilds that allocate only what changed, settings that rebuild nothing. On lavapipe
//! with validation and synchronization validation on.

mod common;

use std::sync::Arc;

use ash::vk;
use common::*;
use ssdo::render::graph::{FrameGraph, ImageHandle, ImageInfo};
use ssdo::render::names::ImageName;
use ssdo::render::passes::{BuildCtx, FullscreenPipeline, Pass, RecordCtx};
use ssdo::render::plan::{FrameExtension, Stages};
use ssdo::{Renderer, RendererOptions, Scene};

/// The example post pass of docs/design/architecture.md: the luminance of the frame's radiance. This
/// struct, its `add`, and `glsl/examples/luminance.frag` are all a new pass needs.
struct LuminancePass {
    fullscreen: FullscreenPipeline,
}

const LUMINANCE: ImageName = ImageName("luminance");

impl LuminancePass {
    fn add(graph: &mut FrameGraph, radiance: ImageHandle) -> ImageHandle {
        let out = graph.create(LUMINANCE, ImageInfo::screen(vk::Format::R16_SFLOAT));
        graph.pass("luminance").read(radiance).write(out).build(move |ctx: &BuildCtx<'_>| {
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

impl CountPass {
    fn add(graph: &mut FrameGraph) -> ImageHandle {
        let count = graph.persistent(FRAMES_SEEN, ImageInfo::screen(vk::Format::R16G16B16A16_SFLOAT));
        graph.pass("count_frames").read_write(count).build(move |ctx: &BuildCtx<'_>| {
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
