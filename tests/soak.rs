//! A long run: 1,000 frames headless at low resolution (10,000 with SSDO_SOAK_FRAMES=10000,
//! the long soak before a release), toggling every feature (temporal
//! accumulation too: its history images are kept across frames; half resolution; the kept
//! shadow maps, drawn again every frame since the model turns) and rotating the main
//! model every frame, with steady memory: resident memory and GPU allocations at the end
//! within 1 % of those after frame 100, both measured in the starting configuration.
//!
//! The toggles cycle through the features; two cycles bring every feature back, so the
//! run visits 32 configurations over and over. The first 100 frames toggle every 3 frames
//! and so visit each once (the renderer keeps the pipelines of a configuration it has
//! built: that memory is a cache, filled once); after that, one toggle every 100 frames
//! revisits them for the rest of the run: in 1,000 frames, 9 toggles after frame 100
//! come back to 9 of the 32 configurations, each rendered 100 frames; the long soak
//! comes back to all of them, three times over.

mod common;

use common::*;
use ssdo::{Renderer, RendererOptions, Scene};

fn resident_bytes() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").expect("/proc/self/statm");
    let pages: u64 = statm.split_whitespace().nth(1).and_then(|p| p.parse().ok()).expect("resident pages");
    pages * 4096
}

#[test]
fn a_long_run_of_frames_keeps_memory_steady() {
    let device = device();
    let scene = Scene::builtin().unwrap();
    // Small shadow maps and few, small sky cameras: the model turns every frame, and
    // every frame redraws them.
    let base = settings(
        &scene,
        &["samples=2x2", "shadow_map_size=32", "shadow_samples=2", "sky_cameras=4", "sky_camera_size=32"],
    );
    let toggles: &[&str] = &[
        "blur",
        "bounce",
        "shadows",
        "shadow_correction",
        "directional_occlusion",
        "backface",
        "lights0",
        "lights1",
        "mode_ssao",
        "mode_pbr",
        "samples",
        "size",
        "bounce_source",
        "accumulate",
        "half_resolution",
        "shadow_cache",
    ];
    let frames = std::env::var("SSDO_SOAK_FRAMES").ok().and_then(|v| v.parse().ok()).unwrap_or(1_000u32);
    let mut r = Renderer::new(device.clone(), &scene, &base, 32, 18, RendererOptions::default()).unwrap();
    let mut s = base.clone();
    let mut size = (32, 18);
    let mut at_100 = None;
    let mut toggle_count = 0usize;
    let measure = |r: &mut Renderer| {
        r.set_settings(&base).unwrap();
        r.resize(32, 18).unwrap();
        r.render().unwrap();
        (resident_bytes(), r.device().allocated_bytes(), r.device().allocations())
    };
    for frame in 1..=frames {
        let toggle = if frame <= 100 { frame % 3 == 0 } else { frame % 100 == 50 };
        if toggle {
            toggle_count += 1;
            match toggles[(toggle_count - 1) % toggles.len()] {
                "lights0" => s.lights.toggle(0, scene.lights.len()),
                "lights1" => s.lights.toggle(1, scene.lights.len()),
                "mode_ssao" => s.mode = if s.mode == ssdo::Mode::Ssao { ssdo::Mode::Ssdo } else { ssdo::Mode::Ssao },
                "mode_pbr" => s.mode = if s.mode == ssdo::Mode::Pbr { ssdo::Mode::Ssdo } else { ssdo::Mode::Pbr },
                "samples" => {
                    let next = if s.sample_count() == 4 { "4x2" } else { "2x2" };
                    s.set("samples", next).unwrap();
                }
                "size" => {
                    size = if size == (32, 18) { (40, 24) } else { (32, 18) };
                    r.resize(size.0, size.1).unwrap();
                }
                "accumulate" => {
                    let next = if s.accumulate == 1 { "8" } else { "1" };
                    s.set("accumulate", next).unwrap();
                }
                "bounce_source" => {
                    let next = if s.get("bounce_source").unwrap() == "raw" { "blurred" } else { "raw" };
                    s.set("bounce_source", next).unwrap();
                }
                flag => {
                    let on = s.get(flag).unwrap() == "on";
                    s.set(flag, if on { "off" } else { "on" }).unwrap();
                }
            }
            r.set_settings(&s).unwrap();
        }
        r.set_main_rotation(frame as f32 * 0.5);
        r.render().unwrap();
        if frame == 100 {
            at_100 = Some(measure(&mut r));
            r.set_settings(&s).unwrap();
            r.resize(size.0, size.1).unwrap();
        }
    }
    let (rss_100, gpu_100, list_100) = at_100.expect("at least 100 frames");
    let (rss_end, gpu_end, list_end) = measure(&mut r);
    for (a, b) in list_100.iter().zip(&list_end) {
        if a != b {
            println!("allocation differs: {a:?} after frame 100, {b:?} at the end");
        }
    }
    println!(
        "after frame 100: {rss_100} B resident, {gpu_100} B on the GPU; after frame {frames}: {rss_end} B, {gpu_end} B"
    );
    // The same image can come back a few bytes larger or smaller: lavapipe pads some
    // allocations differently from one creation to the next (48 bytes seen here), so
    // the GPU figure gets the same 1 % tolerance as the resident one.
    let gpu_growth = gpu_end as f64 / gpu_100 as f64 - 1.0;
    assert!(gpu_growth.abs() <= 0.01, "GPU allocations changed by {:.2} %", gpu_growth * 100.0);
    assert_eq!(list_100.len(), list_end.len(), "the same number of allocations");
    let growth = rss_end as f64 / rss_100 as f64 - 1.0;
    assert!(growth.abs() <= 0.01, "resident memory changed by {:.2} %", growth * 100.0);
    drop(r);
    assert_clean(&device);
}
