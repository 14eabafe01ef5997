//! Temporal accumulation on lavapipe, validation on: a resting view converges towards the
//! image of many more samples, and a moving camera leaves no ghost where it uncovers a
//! surface.

mod common;

use common::*;
use glam::Vec3;
use ssdo::render::names::ImageName;
use ssdo::render::readback::TargetPixels;
use ssdo::Scene;

fn mean_abs_difference(a: &TargetPixels, b: &TargetPixels, mask: Option<&[bool]>) -> f64 {
    let mut sum = 0.0f64;
    let mut n = 0usize;
    for i in 0..(a.width * a.height) as usize {
        if mask.is_some_and(|m| !m[i]) {
            continue;
        }
        let c = a.channels as usize;
        sum += (luminance(&a.data[i * c..i * c + 3]) - luminance(&b.data[i * c..i * c + 3])).abs() as f64;
        n += 1;
    }
    sum / n.max(1) as f64
}

/// A resting view: the change between successive accumulated frames falls as the
/// history grows (to under a quarter of the second frame's by the 16th, the cap; measured
/// 0.09), and 16 frames of 2x4 directions come closer to the image of 16x16 directions
/// than one frame of 2x4 does (measured 0.27 of its difference, the test allows 0.5;
/// 0.71 while the neighbourhood clamp ran at rest too and held each frame's noise; the
/// 16x16 image has noise of its own). The blur is off so that what is measured is the
/// sampling.
#[test]
fn a_resting_view_converges_within_the_history_cap() {
    let device = device();
    let scene = Scene::builtin().unwrap();
    let (w, h) = (240, 135);
    let target = ImageName::FINAL;
    let base = ["blur=off", "samples=2x4"];
    let mut many = rendered(&device, &scene, &settings(&scene, &["blur=off", "samples=16x16"]), w, h);
    let reference = many.read_target(target).unwrap();
    drop(many);
    let mut single = rendered(&device, &scene, &settings(&scene, &base), w, h);
    let one = single.read_target(target).unwrap();
    drop(single);

    let mut r = rendered(&device, &scene, &settings(&scene, &[base[0], base[1], "accumulate=16"]), w, h);
    r.restart_history();
    let mut frames = Vec::new();
    for _ in 0..16 {
        r.render().unwrap();
        let px = r.read_target(target).unwrap();
        assert!(px.all_finite());
        frames.push(px);
    }
    let change = |k: usize| mean_abs_difference(&frames[k], &frames[k - 1], None);
    let (early, late) = (change(1), change(15));
    let error_one = mean_abs_difference(&one, &reference, None);
    let error_accumulated = mean_abs_difference(&frames[15], &reference, None);
    println!(
        "change between frames 1-2 {early:.5}, 15-16 {late:.5}; against 16x16: one frame {error_one:.5}, \
         16 accumulated {error_accumulated:.5}"
    );
    assert!(late < 0.25 * early, "the accumulated image should settle: {early} -> {late}");
    assert!(
        error_accumulated < 0.5 * error_one,
        "16 frames of 2x4 should be closer to 16x16 than one: {error_one} -> {error_accumulated}"
    );
    assert_clean(&device);
}

/// At rest the history is the mean of its frames: after 64 frames of a resting view (the
/// cap), each texel's accumulated DO ratio and L_ind equal the mean of the 64 raw
/// frames' values at that texel, read back one by one. In half precision the history
/// drifted: lavapipe's conversion to half rounds toward zero, each blend lost half a
/// unit in the last place, and the running mean settled below its frames by up to the
/// cap's count of them (measured with RGBA16F: the bunny floor's DO ratio 0.9431 against
/// 0.9509 at 64 frames, the bunny's FLIP at 128 frames of 8x8 directions 0.0320 against
/// one frame's 0.0301; here the ratio's mean difference -3.7e-3, its largest 1.1e-2). In
/// single precision the difference is rounding (measured: mean 4.5e-8, largest 6.0e-7).
#[test]
fn the_history_is_the_mean_of_its_frames() {
    // With the bounce the temporal pass blends a resting view; without it the DO pass
    // does, and the temporal pass is left out at rest.
    history_is_the_mean_of_its_frames(&[], true);
    history_is_the_mean_of_its_frames(&["bounce=off"], false);
}

fn history_is_the_mean_of_its_frames(extra: &[&str], with_bounce: bool) {
    use ssdo::render::passes::temporal::{LIND_ACCUMULATED, RATIO_ACCUMULATED};
    let device = device();
    let scene = Scene::builtin().unwrap();
    let (w, h) = (240, 135);
    let frames = 64;
    let args: Vec<&str> = ["samples=2x2", "accumulate=64", "blur=off"].iter().chain(extra).copied().collect();
    let mut r = rendered(&device, &scene, &settings(&scene, &args), w, h);
    let temporal = r.plan().passes.iter().find(|p| p.name == "temporal").expect("a temporal pass").clone();
    assert_eq!(temporal.moving_only, !with_bounce, "{args:?}: which pass blends a resting view");
    r.restart_history();
    let mut ratio_sum: Vec<f64> = Vec::new();
    let mut lind_sum: Vec<f64> = Vec::new();
    // Each texel's red, green and blue, in order.
    let rgb = |px: &TargetPixels| -> Vec<f64> {
        assert!(px.all_finite());
        px.data.chunks_exact(px.channels as usize).flat_map(|t| t[..3].to_vec()).map(f64::from).collect()
    };
    let add = |sum: &mut Vec<f64>, px: &TargetPixels| {
        let values = rgb(px);
        if sum.is_empty() {
            *sum = values;
        } else {
            sum.iter_mut().zip(values).for_each(|(s, v)| *s += v);
        }
    };
    for _ in 0..frames {
        r.render().unwrap();
        add(&mut ratio_sum, &r.read_target(ImageName::DO_RATIO_HALF).unwrap());
        if with_bounce {
            add(&mut lind_sum, &r.read_target(ImageName::LIND_HALF).unwrap());
        }
    }
    let ratio = r.read_target(RATIO_ACCUMULATED).unwrap();
    let lind = r.read_target(LIND_ACCUMULATED).unwrap();
    drop(r);
    let mut checked = vec![("DO ratio", &ratio_sum, &ratio)];
    if with_bounce {
        checked.push(("L_ind", &lind_sum, &lind));
    }
    for (name, sum, accumulated) in checked {
        let values = rgb(accumulated);
        assert_eq!(values.len(), sum.len(), "{name}: the history and the frames have the same texels");
        let n = f64::from(frames);
        let differences: Vec<f64> = values.iter().zip(sum.iter()).map(|(a, s)| a - s / n).collect();
        let mean = differences.iter().sum::<f64>() / differences.len() as f64;
        let largest = differences.iter().fold(0.0f64, |m, d| m.max(d.abs()));
        let scale = sum.iter().sum::<f64>() / (sum.len() as f64 * n);
        let peak = sum.iter().fold(0.0f64, |m, s| m.max(s / n));
        println!(
            "{args:?} {name}: mean of the frames {scale:.4} (largest {peak:.4}); history minus it: mean \
             {mean:.2e}, largest {largest:.2e}"
        );
        assert!(scale > 0.0, "{name}: the frames hold something");
        // Rounding of fp32 blends stays near 1e-7 of the values; half a unit of fp16 in
        // the last place per frame is 2.4e-4 of them. Where the DO pass blends, it
        // blends its ratio before the frame's RGBA16F image rounds it (toward zero on
        // lavapipe), and the frames read back here are the rounded ones: the history
        // is then above their mean by up to one half-float unit (2^-11 below 1;
        // measured 1.0e-4 on average, 4.8e-4 at most), and an fp16 history's drift
        // (3.7e-3 on average after 64 frames) is still eight times that bound.
        let (mean_bound, largest_bound) = if with_bounce { (1e-5, 1e-4) } else { (2.5e-4, 4.9e-4) };
        assert!(mean.abs() < mean_bound * peak, "{name}: the history drifts from its frames' mean by {mean:e}");
        assert!(largest < largest_bound * peak, "{name}: a texel's history is {largest:e} off its frames' mean");
    }
    assert_clean(&device);
}

/// A camera moving past an occluder for 30 frames (the default scene: the camera slides
/// 4 units sideways past the blue sphere) leaves no ghost: where the floor and the wall
/// were hidden by the sphere in an earlier frame and are seen in the last, the
/// accumulated frame is within 0.008 (mean luminance difference; the surfaces there are
/// about 0.12) of a single frame of the same view, and within 0.005 on average in sign
/// of what the same history converges to once the view rests there (24 frames more): no
/// dark or bright trail left by the motion. The single frame is the mean of four, one per
/// pattern seed: one draw's own noise over the few hundred pixels uncovered moved their
/// mean by up to 0.003. Measured: |difference| 0.0071, trail -0.0018 with bilinear
/// history reads and variance clipping; 0.0087 and -0.0017 with the nearest texel and
/// clipping; 0.0098 and -0.0015 with the nearest texel and the 3x3 min/max clamp.
#[test]
fn a_moving_camera_leaves_no_ghost() {
    let device = device();
    let scene = Scene::builtin().unwrap();
    let (w, h) = (320, 180);
    let (centre, radius) = (Vec3::new(1.15, 0.9, 1.9), 0.9);
    let start = scene.camera.eye;
    let eye_at = |k: u32| start + Vec3::new(-2.0 + 4.0 * k as f32 / 29.0, 0.0, 0.0);
    let mut r = rendered(&device, &scene, &settings(&scene, &["accumulate=16"]), w, h);
    r.restart_history();
    for k in 0..30 {
        let mut camera = scene.camera;
        camera.eye = eye_at(k);
        r.set_camera(camera);
        r.render().unwrap();
    }
    let accumulated = r.read_target(ImageName::FINAL).unwrap();
    assert!(accumulated.all_finite());
    for _ in 0..24 {
        r.render().unwrap();
    }
    let rested = r.read_target(ImageName::FINAL).unwrap();
    let pos = world_positions(&mut r);
    let last = *r.camera();
    drop(r);
    let mut one: Option<TargetPixels> = None;
    for seed in 1..=4 {
        let mut single = rendered(&device, &scene, &settings(&scene, &[&format!("seed={seed}")]), w, h);
        single.set_camera(last);
        single.render().unwrap();
        let frame = single.read_target(ImageName::FINAL).unwrap();
        match &mut one {
            None => one = Some(frame),
            Some(sum) => sum.data.iter_mut().zip(&frame.data).for_each(|(s, v)| *s += v),
        }
    }
    let mut one = one.expect("four frames");
    one.data.iter_mut().for_each(|v| *v *= 0.25);

    // Points the sphere hid from an earlier eye (with a margin) and no longer hides.
    let hidden_from = |e: Vec3, p: Vec3, margin: f32| {
        let d = p - e;
        let t = ((centre - e).dot(d) / d.length_squared()).clamp(0.0, 1.0);
        (e + d * t - centre).length() < radius + margin
    };
    let uncovered: Vec<bool> = pos
        .iter()
        .map(|p| {
            p.is_some_and(|p| {
                (p - centre).length() > radius + 0.05
                    && !hidden_from(last.eye, p, 0.1)
                    && (0..20).any(|k| hidden_from(eye_at(k), p, -0.05))
            })
        })
        .collect();
    assert!(count(&uncovered) > 200, "{} uncovered pixels", count(&uncovered));
    let difference = mean_abs_difference(&accumulated, &one, Some(&uncovered));
    let signed = mean_over(&accumulated, &uncovered, luminance) - mean_over(&rested, &uncovered, luminance);
    let level = mean_over(&one, &uncovered, luminance);
    println!(
        "uncovered: {} px at mean luminance {level:.4} (accumulated {:.4}, rested {:.4}); mean |difference| from the \
         single frame {difference:.4}, mean difference from the rested view {signed:.4}",
        count(&uncovered),
        mean_over(&accumulated, &uncovered, luminance),
        mean_over(&rested, &uncovered, luminance),
    );
    assert!(difference < 0.008, "a ghost where the sphere was: mean difference {difference}");
    assert!(signed.abs() < 0.005, "a trail where the sphere was: mean signed difference {signed}");
    assert_clean(&device);
}

/// A resting view keeps its view-invariant passes (G-buffer, shadows, lighting, pyramid)
/// from the frame before, and a headless accumulation runs the passes after the history
/// in its last frame only: the image is the same, bit for bit, as that of frames that
/// run every pass, and a move of the camera runs them all again.
#[test]
fn a_resting_view_keeps_what_depends_on_the_view_alone() {
    let device = device();
    let scene = Scene::builtin().unwrap();
    let (w, h) = (160, 90);
    let s = settings(&scene, &["accumulate=8", "samples=2x2"]);
    let mut every = rendered(&device, &scene, &s, w, h);
    every.restart_history();
    for _ in 0..8 {
        every.render().unwrap();
    }
    let full = every.read_target(ImageName::FINAL).unwrap();
    let mut kept = rendered(&device, &scene, &s, w, h);
    let (last, total_ms) = kept.render_accumulated(8).unwrap();
    let accumulated = kept.read_target(ImageName::FINAL).unwrap();
    assert!(accumulated.all_finite());
    assert_eq!(accumulated.data, full.data, "keeping the view-invariant passes changed the image");
    let ran = |t: &ssdo::render::frame::FrameTimings, name: &str| t.passes.iter().any(|(n, _)| n == name);
    assert!(!ran(&last, "gbuffer") && !ran(&last, "lighting") && ran(&last, "ssdo") && ran(&last, "display"));
    assert!(total_ms > 0.0);
    drop(kept);

    // The viewer's renderer (reuse at rest on): a resting frame leaves the G-buffer
    // out, a moved camera draws it again, and the image is that of a renderer that
    // runs every pass through the same frames.
    let options = ssdo::RendererOptions { reuse_at_rest: true, ..Default::default() };
    let mut viewer = ssdo::Renderer::new(device.clone(), &scene, &s, w, h, options).unwrap();
    let mut camera = scene.camera;
    for r in [&mut viewer, &mut every] {
        r.restart_history();
        r.set_camera(scene.camera);
    }
    for k in 0..6 {
        if k == 3 {
            camera.eye += Vec3::new(0.3, 0.0, 0.0);
        }
        let a = {
            viewer.set_camera(camera);
            viewer.render().unwrap()
        };
        every.set_camera(camera);
        every.render().unwrap();
        // Frame 0 starts the history, frame 3 moved: both draw the G-buffer.
        assert_eq!(ran(&a, "gbuffer"), k == 0 || k == 3, "frame {k}");
    }
    let moved_kept = viewer.read_target(ImageName::FINAL).unwrap();
    let moved_full = every.read_target(ImageName::FINAL).unwrap();
    assert_eq!(moved_kept.data, moved_full.data, "after a move the kept frame differs");
    drop(viewer);
    drop(every);
    assert_clean(&device);
}

/// The DO blur under accumulation is guided by the variance of each pixel's accumulated
/// mean (SVGF's luminance weight, `blur_variance_sigma`): the variance is unknown (-1)
/// for histories of fewer than four frames and while the view moves (the next resting
/// frame knows it again: the moments went on), finite and at least 0 once known, and falls
/// as the history grows (16 frames against 4: measured 0.30, the test allows 1/2; 1/4
/// for a 1/n fall of a known variance, but four frames' sample variance runs low); and so
/// the guided blur takes less from the accumulated image than the plain one, which
/// blurs 16 frames as much as one (the blurred frame's mean luminance difference from
/// the unblurred accumulated frame, guided against plain: measured 0.87, the test
/// allows 0.95; at sigma_l = 4 only differences of several standard deviations are
/// kept, mostly at contact shadows' edges).
#[test]
fn the_blur_fades_as_the_history_converges() {
    use ssdo::render::passes::temporal::HISTORY_MOMENTS;
    let device = device();
    let scene = Scene::builtin().unwrap();
    let (w, h) = (240, 135);
    let accumulated = |extra: &str, moments_at: &[u32]| {
        let mut r = rendered(&device, &scene, &settings(&scene, &["samples=2x2", "accumulate=16", extra]), w, h);
        r.restart_history();
        let mut moments = Vec::new();
        for k in 1..=16 {
            r.render().unwrap();
            if moments_at.contains(&k) {
                moments.push(r.read_target(HISTORY_MOMENTS).unwrap());
            }
        }
        let frame = r.read_target(ImageName::FINAL).unwrap();
        assert!(frame.all_finite());
        (frame, moments)
    };
    let (guided, moments) = accumulated("blur_variance_sigma=4", &[2, 4, 16]);
    // While the view moves the blur is by geometry alone; the moments go on, and the
    // next resting frame knows its variance again.
    let mut r = rendered(&device, &scene, &settings(&scene, &["samples=2x2", "accumulate=16"]), w, h);
    for _ in 0..6 {
        r.render().unwrap();
    }
    let mut camera = *r.camera();
    camera.eye += Vec3::new(0.02, 0.0, 0.0);
    r.set_camera(camera);
    r.render().unwrap();
    let moving = r.read_target(HISTORY_MOMENTS).unwrap();
    r.render().unwrap();
    let resting = r.read_target(HISTORY_MOMENTS).unwrap();
    drop(r);
    let variance = |m: &TargetPixels| -> Vec<f32> { m.data.chunks_exact(m.channels as usize).map(|t| t[1]).collect() };
    let (v2, v4, v16) = (variance(&moments[0]), variance(&moments[1]), variance(&moments[2]));
    assert!(v2.iter().all(|v| *v == -1.0), "two frames are too few for a variance");
    for v in [&v4, &v16] {
        assert!(v.iter().all(|v| v.is_finite() && (*v == -1.0 || *v >= 0.0)), "a variance is -1 or finite and >= 0");
    }
    // Once four frames are in, only the background (the room's outside, left and right:
    // about half of this 16:9 view) has none.
    let known: Vec<usize> = (0..v4.len()).filter(|&i| v4[i] >= 0.0).collect();
    assert!(variance(&moving).iter().all(|v| *v == -1.0), "a moving view's variance is unknown");
    let known_again = variance(&resting).iter().filter(|v| **v >= 0.0).count();
    assert!(known_again > known.len() * 9 / 10, "at rest again: {known_again} of {} known", known.len());
    assert!(known.iter().all(|&i| v16[i] >= 0.0), "a known variance stays known at rest");
    assert_eq!(v16.iter().filter(|v| **v >= 0.0).count(), known.len(), "the same texels are known at 4 and 16 frames");
    assert!(known.len() > v4.len() / 4, "the room's surfaces have a variance: {} of {}", known.len(), v4.len());
    let mean = |v: &[f32]| known.iter().map(|&i| v[i] as f64).sum::<f64>() / known.len() as f64;
    let (mean4, mean16) = (mean(&v4), mean(&v16));
    assert!(mean4 > 0.0, "2x2 directions over four frames vary");
    let (plain, _) = accumulated("blur_variance_sigma=0", &[]);
    let (unblurred, _) = accumulated("blur=off", &[]);
    let taken_guided = mean_abs_difference(&guided, &unblurred, None);
    let taken_plain = mean_abs_difference(&plain, &unblurred, None);
    println!(
        "variance of the mean: 4 frames {mean4:.3e}, 16 frames {mean16:.3e}; what the blur takes: guided \
         {taken_guided:.5}, plain {taken_plain:.5}"
    );
    assert!(mean16 < 0.5 * mean4, "the variance of the mean should fall with the history: {mean4} -> {mean16}");
    assert!(
        taken_guided < 0.95 * taken_plain,
        "the guided blur should take less from a 16-frame history: {taken_guided} against {taken_plain}"
    );
    assert_clean(&device);
}

/// The guided blur reads each texel's variance through SVGF's 3 x 3 prefilter: where
/// every sample of every frame of a texel agreed (all unoccluded: its own variance is
/// 0), its own variance made the luminance tolerance the floor's and kept the texel out
/// of the blur, which left it as its few samples had it: single dark texels in the
/// blurred L_ind of the default scene's spheres (2x2 directions over 8 frames). Counted
/// here: texels of the blurred L_ind darker than a quarter of the median of their 7 x 7
/// neighbours on the same surface (normals within 25 degrees, depths within 5 %: what
/// the blur averages) where that median is lit, and where the texel's blurred DO ratio
/// is within a quarter of its neighbours' (measured at 640x360: 18 before the
/// prefilter, 20 without it under the lattice pattern, 0 with it; counted against all
/// neighbours, the lattice pattern had 1, a sliver of wall one texel high between a
/// sphere and the floor, whose bounce is rightly a fifth of theirs). With cosine-
/// distributed directions two texels of floor in the bunny's contact shadow have a
/// fifth of their neighbours' L_ind and half their DO ratio (0.38 and 0.35 against
/// 0.72): the guide keeps them apart as it should, hence the ratio's condition (which
/// still finds 105 texels with the prefilter taken out).
#[test]
fn the_guided_blur_leaves_no_texel_unblurred() {
    let device = device();
    let scene = Scene::builtin().unwrap();
    let (w, h) = (640, 360);
    let mut r = rendered(&device, &scene, &settings(&scene, &["samples=2x2", "accumulate=8"]), w, h);
    r.restart_history();
    for _ in 0..8 {
        r.render().unwrap();
    }
    let lind = r.read_target(ImageName::LIND_BLURRED_HALF).unwrap();
    let ratio = r.read_target(ImageName::DO_RATIO_BLURRED_HALF).unwrap();
    let ratio: Vec<f32> = ratio.data.chunks_exact(ratio.channels as usize).map(luminance).collect();
    // Texel t stands for pixel 2t (half resolution).
    let normals = r.read_target(ImageName::NORMAL).unwrap();
    let depths = r.read_target(ImageName::VIEW_DEPTH).unwrap();
    drop(r);
    assert!(lind.all_finite());
    let (tw, th) = (lind.width as i32, lind.height as i32);
    let l: Vec<f32> = lind.data.chunks_exact(lind.channels as usize).map(luminance).collect();
    let surface = |x: i32, y: i32| {
        let i = ((2 * y) as u32 * normals.width + (2 * x) as u32) as usize;
        let n = &normals.data[i * normals.channels as usize..][..3];
        (Vec3::new(n[0], n[1], n[2]), depths.data[i * depths.channels as usize])
    };
    let same_surface = |a: (Vec3, f32), b: (Vec3, f32)| a.0.dot(b.0) > 0.9 && (a.1 - b.1).abs() < 0.05 * a.1;
    let mut dark = Vec::new();
    let mut lit = 0usize;
    for y in 3..th - 3 {
        for x in 3..tw - 3 {
            let centre = surface(x, y);
            let neighbours: Vec<usize> = (-3..=3)
                .flat_map(|dy| (-3..=3).map(move |dx| (x + dx, y + dy)))
                .filter(|&(qx, qy)| same_surface(centre, surface(qx, qy)))
                .map(|(qx, qy)| (qy * tw + qx) as usize)
                .collect();
            // The background (no normal) has no surface to blur over.
            if neighbours.is_empty() {
                continue;
            }
            let median_of = |v: &[f32]| {
                let mut w: Vec<f32> = neighbours.iter().map(|&i| v[i]).collect();
                w.sort_by(f32::total_cmp);
                w[w.len() / 2]
            };
            let median = median_of(&l);
            // The guide keeps a texel whose DO ratio stands apart from its neighbours'
            // (a contact shadow: signal), and L_ind shares its weights; a texel the bug
            // left out had its neighbours' ratio and its own few samples' L_ind.
            let ratio_median = median_of(&ratio);
            let ratio_like_neighbours = (ratio[(y * tw + x) as usize] - ratio_median).abs() < 0.25 * ratio_median;
            // A tenth of the scene's typical bounce (about 0.03 on lit surfaces).
            if median > 0.003 {
                lit += 1;
                if l[(y * tw + x) as usize] < 0.25 * median && ratio_like_neighbours {
                    dark.push((x, y));
                }
            }
        }
    }
    println!("dark texels in the blurred L_ind: {} of {lit} lit", dark.len());
    assert!(lit > (tw * th) as usize / 4, "the room bounces light: {lit} lit texels");
    assert!(dark.is_empty(), "texels left out of the blur: {:?}", &dark[..dark.len().min(10)]);
    assert_clean(&device);
}

/// Under accumulation the DO kernel's tile is a lattice (samples.rs `Spread::Lattice`),
/// which the temporal pass's frames continue; a kernel nothing accumulates keeps the
/// report's independent pattern: AO mode with `accumulate` 8 uploads the same sample
/// directions as SSDO in a single frame, SSDO with `accumulate` 8 others.
#[test]
fn only_an_accumulated_kernel_takes_the_lattice() {
    let device = device();
    let scene = Scene::builtin().unwrap();
    let (w, h) = (160, 90);
    let directions = |extra: &[&str]| {
        let mut r = rendered(&device, &scene, &settings(&scene, extra), w, h);
        let px = r.read_target(ImageName::SAMPLE_DIRECTIONS).unwrap();
        assert!(px.all_finite());
        px.data
    };
    let single = directions(&["accumulate=1"]);
    let ao = directions(&["mode=ao", "accumulate=8"]);
    let accumulated = directions(&["accumulate=8"]);
    assert_eq!(single.len(), accumulated.len());
    assert_eq!(ao, single, "AO, which nothing accumulates, keeps the independent pattern");
    assert_ne!(accumulated, single, "accumulated DO takes the lattice");
    assert_clean(&device);
}

/// Under accumulation each frame's directions are the lattice continued
/// (`SamplePattern::generate_frame`), uploaded by the `sample_pattern` pass from the
/// host into the array the kernels read: read back after each frame, with two frames in
/// flight (each with its staging buffer), the array is frame k's pattern to the bit, and
/// no two frames' patterns are the same.
#[test]
fn each_accumulated_frame_reads_its_own_pattern() {
    use ssdo::render::samples::{SamplePattern, Spread};
    let device = device();
    let scene = Scene::builtin().unwrap();
    let s = settings(&scene, &["accumulate=8", "samples=2x4"]);
    let options = ssdo::RendererOptions { frames_in_flight: 2, ..Default::default() };
    let mut r = ssdo::Renderer::new(device.clone(), &scene, &s, 160, 90, options).expect("renderer");
    r.restart_history();
    let mut seen: Vec<Vec<f32>> = Vec::new();
    for k in 0..4u64 {
        r.render().unwrap();
        let array = r.read_target(ImageName::SAMPLE_DIRECTIONS).unwrap();
        let expected =
            SamplePattern::generate_frame(s.samples.phi, s.samples.theta, s.tile, s.seed, Spread::Lattice, k);
        let expected: Vec<f32> = expected.as_half().iter().map(|h| h.to_f32()).collect();
        assert_eq!(array.data, expected, "frame {k}'s directions");
        assert!(!seen.contains(&array.data), "frame {k} repeats an earlier frame's directions");
        seen.push(array.data);
    }
    assert_clean(&device);
}

/// A camera turning by a quarter of a pixel per frame, accumulated over 48 frames,
/// ends where a resting accumulation at its last view ends. The history is read where
/// each surface point was in the last frame, between texel centres: a read of the
/// nearest texel instead keeps returning the texel the point started in, so the
/// history trails the view by the sum of the sub-pixel steps it rounded away. The blur
/// is off, so that what is compared is what the accumulation holds. Measured: 0.27 of
/// one frame's difference from the rested view with bilinear reads and variance
/// clipping, 0.36 with the nearest texel and clipping, 0.42 with the nearest texel and
/// the 3x3 min/max clamp.
#[test]
fn a_slowly_turning_camera_does_not_drag_its_history() {
    let device = device();
    let scene = Scene::builtin().unwrap();
    let (w, h) = (320, 180);
    let base = scene.camera;
    // A quarter of a pixel of the view's height per frame: fov / h / 4 radians.
    let step = base.fov_y_deg.to_radians() / h as f32 / 4.0;
    let turned = |k: u32| {
        let mut c = base;
        let forward = c.target - c.eye;
        let rotation = glam::Quat::from_axis_angle(c.up.normalize(), step * k as f32);
        c.target = c.eye + rotation * forward;
        c
    };
    let extra = ["accumulate=16", "blur=off"];
    let frames = 48;
    let mut moving = rendered(&device, &scene, &settings(&scene, &extra), w, h);
    moving.restart_history();
    for k in 0..frames {
        moving.set_camera(turned(k));
        moving.render().unwrap();
    }
    let panned = moving.read_target(ImageName::FINAL).unwrap();
    assert!(panned.all_finite());
    drop(moving);
    let mut resting = rendered(&device, &scene, &settings(&scene, &extra), w, h);
    resting.set_camera(turned(frames - 1));
    resting.restart_history();
    for _ in 0..frames {
        resting.render().unwrap();
    }
    let rested = resting.read_target(ImageName::FINAL).unwrap();
    let pos = world_positions(&mut resting);
    drop(resting);
    let mut single = rendered(&device, &scene, &settings(&scene, &["blur=off"]), w, h);
    single.set_camera(turned(frames - 1));
    single.render().unwrap();
    let one = single.read_target(ImageName::FINAL).unwrap();
    drop(single);
    let surfaces: Vec<bool> = pos.iter().map(|p| p.is_some()).collect();
    let dragged = mean_abs_difference(&panned, &rested, Some(&surfaces));
    let noise = mean_abs_difference(&one, &rested, Some(&surfaces));
    println!("turning view against the rested one: {dragged:.4}; one frame against it: {noise:.4}");
    assert!(dragged < 0.33 * noise, "the history trails the view: {dragged:.4} against one frame's {noise:.4}");
    assert_clean(&device);
}
