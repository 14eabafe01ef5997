//! Leaving out what a scene does not need: a pruned frame gives the image of the full
//! frame with that effect's contribution zeroed, and allocates less.

mod common;

use std::process::Command;

use common::*;
use ssdo::render::names::ImageName;
use ssdo::{Renderer, RendererOptions, Scene, Settings};

const W: u32 = 200;
const H: u32 = 112;

struct Frame {
    image: image::RgbaImage,
    passes: Vec<String>,
    bytes: u64,
}

fn frame(device: &std::sync::Arc<ssdo::vk::Device>, scene: &Scene, s: &Settings) -> Frame {
    let mut r = Renderer::new(device.clone(), scene, s, W, H, RendererOptions::default()).unwrap();
    r.render().unwrap();
    let image = r.read_display().unwrap();
    let passes = r.plan().passes.iter().map(|p| p.name.clone()).collect();
    let bytes = r.memory().iter().map(|(_, b)| b).sum();
    Frame { image, passes, bytes }
}

fn max_difference(a: &image::RgbaImage, b: &image::RgbaImage) -> u8 {
    a.pixels().zip(b.pixels()).flat_map(|(p, q)| (0..3).map(move |c| p.0[c].abs_diff(q.0[c]))).max().unwrap()
}

/// Renders `pruned` and `full`; the images agree within 1/255 and `pruned` lacks
/// `missing` passes and allocates less.
fn check(
    device: &std::sync::Arc<ssdo::vk::Device>,
    scene: &Scene,
    full_scene: &Scene,
    pruned: &[&str],
    full: &[&str],
    missing: &[&str],
) {
    let p = frame(device, scene, &settings(scene, pruned));
    let f = frame(device, full_scene, &settings(full_scene, full));
    let d = max_difference(&p.image, &f.image);
    println!("{pruned:?} vs {full:?}: max difference {d}/255, {} vs {} bytes", p.bytes, f.bytes);
    assert!(d <= 1, "{pruned:?}: the pruned frame differs from the zeroed full frame by {d}/255");
    for m in missing {
        assert!(!p.passes.iter().any(|n| n == m), "{pruned:?} still runs {m}: {:?}", p.passes);
        assert!(f.passes.iter().any(|n| n == m), "{full:?} should run {m}: {:?}", f.passes);
    }
    assert!(p.bytes < f.bytes, "{pruned:?}: {} bytes is not less than {}", p.bytes, f.bytes);
}

#[test]
fn pruned_frames_equal_full_frames_with_the_effect_zeroed() {
    let device = device();
    let scene = Scene::builtin().unwrap();
    // Bounce off = the bounce with a fixed A_s = 0 (L_ind = 0), without the sky cameras'
    // unseen occluders (their term stands for a direction's solid angle, not for A_s).
    check(
        &device,
        &scene,
        &scene,
        &["bounce=off", "sky_visibility=off"],
        &["bounce_patch=fixed", "bounce_area=0", "sky_visibility=off"],
        &["bounce", "blur_do_bounce_h"],
    );
    // Shadows off = shadow maps whose bias is the whole range (nothing shadowed). With DO
    // and the bounce off: DO occludes a light only where it has no shadow map, so with
    // DO on the two frames differ by design (tests/bounce_shadows.rs).
    check(
        &device,
        &scene,
        &scene,
        &["shadows=off", "shadow_correction=off", "directional_occlusion=off", "bounce=off"],
        &["shadow_bias_min=1", "shadow_correction=off", "directional_occlusion=off", "bounce=off"],
        &["shadow_map", "shadow", "blur_shadow_h"],
    );
    // Blur off = the blur with radius 0 (the shadow factors' blur, of its own radius, is
    // left out at 0: the plan's unit tests).
    check(
        &device,
        &scene,
        &scene,
        &["blur=off"],
        &["blur_radius=0", "shadow_blur_radius=0"],
        &["blur_do_bounce_h", "blur_do_bounce_v"],
    );
    // A disabled light = that light at zero intensity (its shadow map goes too).
    let mut dark = scene.clone();
    dark.lights[2].intensity = glam::Vec3::ZERO;
    let p = frame(&device, &scene, &settings(&scene, &["lights=0,1"]));
    let f = frame(&device, &dark, &settings(&dark, &[]));
    assert!(max_difference(&p.image, &f.image) <= 1, "light 2 off differs from light 2 at zero intensity");
    assert!(p.bytes < f.bytes, "a disabled light keeps no shadow map");
    // PBR mode = SSDO with DO, bounce and shadows off (L_pbr is the frame).
    let p = frame(&device, &scene, &settings(&scene, &["mode=pbr"]));
    let f = frame(&device, &scene, &settings(&scene, &["directional_occlusion=off", "bounce=off", "shadows=off"]));
    let d = max_difference(&p.image, &f.image);
    assert!(d <= 1, "PBR mode differs from SSDO with its effects off by {d}/255");
    assert_eq!(p.passes, ["gbuffer", "pbr", "display"]);
    // SSDO with its effects off shades in its accumulate pass (no lighting pass): both
    // hold the G-buffer, one radiance image and the display.
    assert_eq!(f.passes, ["gbuffer", "accumulate", "display"]);
    assert!(p.bytes <= f.bytes, "{} against {} bytes", p.bytes, f.bytes);
    // SSAO mode has no back-face pass (its occluder test uses no back-face depth).
    let ssao = frame(&device, &scene, &settings(&scene, &["mode=ssao"]));
    assert!(!ssao.passes.iter().any(|n| n == "backface" || n.starts_with("shadow")), "{:?}", ssao.passes);
    assert_clean(&device);
}

/// Where nothing else reads the lighting pass's images and no resting view keeps them,
/// the accumulate pass shades each pixel itself (the lighting pass left out): its frame
/// is the frame that reads the lighting pass's images (kept here by showing one of them),
/// within their half-float rounding, in every mode, at half and full resolution, with
/// shadows, with DO off, and allocates less. Measured: at most 8.2e-4 of the frame's
/// brightest value (fp16 steps of the two images summed), the test allows 2e-3.
#[test]
fn shading_in_the_accumulate_pass_gives_the_lighting_pass_frame() {
    let device = device();
    let scene = Scene::builtin().unwrap();
    let cases: &[(&[&str], &str)] = &[
        (&[], "lspecular"),
        (&["half_resolution=off"], "ldiffuse"),
        (&["directional_occlusion=off"], "lspecular"),
        (&["bounce=off", "shadows=off", "direction_steps=1"], "lspecular"),
        (&["mode=ao"], "lspecular"),
        (&["mode=ssao"], "lpbr"),
    ];
    for (cfg, shown) in cases {
        let run = |extra: &[&str]| {
            let s = settings(&scene, &[*cfg, extra].concat());
            let mut r = Renderer::new(device.clone(), &scene, &s, W, H, RendererOptions::default()).unwrap();
            r.render().unwrap();
            let passes: Vec<String> = r.plan().passes.iter().map(|p| p.name.clone()).collect();
            let bytes: u64 = r.memory().iter().map(|(_, b)| b).sum();
            (r.read_target(ImageName::FINAL).unwrap(), passes, bytes)
        };
        let (shaded, shaded_passes, shaded_bytes) = run(&[]);
        let output = format!("output={shown}");
        let (lit, lit_passes, lit_bytes) = run(&[&output]);
        let lighting = |p: &[String]| p.iter().any(|n| n == "lighting" || n == "pbr");
        assert!(!lighting(&shaded_passes) && lighting(&lit_passes), "{cfg:?}: {shaded_passes:?} / {lit_passes:?}");
        assert!(shaded_bytes < lit_bytes, "{cfg:?}: {shaded_bytes} against {lit_bytes} bytes");
        assert!(shaded.all_finite());
        let peak = lit.data.iter().cloned().fold(0.0f32, f32::max).max(1e-3);
        let worst = shaded.data.iter().zip(&lit.data).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max) / peak;
        println!("{cfg:?}: shaded against read {worst:.2e} of the peak {peak:.3}");
        assert!(worst < 2e-3, "{cfg:?}: the shaded frame differs by {worst:.2e} of its peak");
    }
    assert_clean(&device);
}

#[test]
fn shadows_without_casters_leave_no_images_behind() {
    let device = device();
    let mut scene = Scene::builtin().unwrap();
    for l in &mut scene.lights {
        l.casts_shadows = false;
    }
    let mut r =
        Renderer::new(device.clone(), &scene, &settings(&scene, &["shadows=on"]), W, H, RendererOptions::default())
            .unwrap();
    r.render().unwrap();
    for t in [ImageName::SHADOW_MAP, ImageName::SHADOW_RAW, ImageName::SHADOW_BLURRED] {
        assert!(!r.has_target(t), "{} exists without a shadow-casting light", t.name());
    }
    assert!(r.plan().left_out.iter().any(|l| l.name == "shadow_map" && l.reason.contains("no shadow-casting light")));
    drop(r);
    assert_clean(&device);
}

fn ssdo_cmd(args: &[&str]) -> std::process::Output {
    setup();
    Command::new(env!("CARGO_BIN_EXE_ssdo")).args(args).env("SSDO_VALIDATION", "1").output().unwrap()
}

#[test]
fn bench_json_and_passes_list_only_what_runs() {
    let dir = std::env::temp_dir().join(format!("ssdo-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut reports = Vec::new();
    for bounce in ["on", "off"] {
        let json = dir.join(format!("bounce-{bounce}.json"));
        let o = ssdo_cmd(&[
            "bench",
            "--size",
            "96x54",
            "--frames",
            "2",
            "--warmup",
            "1",
            "--set",
            &format!("bounce={bounce}"),
            "--json",
            json.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let table = String::from_utf8_lossy(&o.stdout).to_string();
        assert!(table.contains("median ms") && table.contains("GPU memory"), "{table}");
        let v: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        for key in ["frame_ms", "passes", "left_out", "memory_bytes", "size", "samples", "device"] {
            assert!(v.get(key).is_some(), "the JSON lacks {key}");
        }
        for key in ["median", "min", "max"] {
            assert!(v["frame_ms"][key].as_f64().unwrap() > 0.0);
        }
        let names: Vec<String> =
            v["passes"].as_array().unwrap().iter().map(|p| p["name"].as_str().unwrap().to_string()).collect();
        for p in v["passes"].as_array().unwrap() {
            let (lo, mid, hi) =
                (p["min_ms"].as_f64().unwrap(), p["median_ms"].as_f64().unwrap(), p["max_ms"].as_f64().unwrap());
            assert!(lo <= mid && mid <= hi && lo >= 0.0);
        }
        assert_eq!(names.first().map(String::as_str), Some("gbuffer"));
        assert_eq!(names.last().map(String::as_str), Some("display"));
        let left: Vec<String> =
            v["left_out"].as_array().unwrap().iter().map(|l| l["name"].as_str().unwrap().to_string()).collect();
        if bounce == "off" {
            assert!(
                !names.contains(&"bounce".to_string()) && left.contains(&"bounce".to_string()),
                "{names:?} / {left:?}"
            );
        } else {
            assert!(names.contains(&"bounce".to_string()) && !left.contains(&"bounce".to_string()));
        }
        reports.push(v["memory_bytes"].as_u64().unwrap());
        let o = ssdo_cmd(&["passes", "--size", "96x54", "--set", &format!("bounce={bounce}")]);
        assert!(o.status.success());
        let listing = String::from_utf8_lossy(&o.stdout).to_string();
        let runs_bounce = listing
            .lines()
            .any(|l| l.trim_start().split_once(". ").map(|(_, r)| r.starts_with("bounce ")).unwrap_or(false));
        assert_eq!(runs_bounce, bounce == "on", "{listing}");
        assert!(listing.contains("images:") && listing.contains("total"));
    }
    assert!(reports[1] < reports[0], "bounce=off allocates less: {} vs {}", reports[1], reports[0]);
}
