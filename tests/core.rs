//! The core renderer on lavapipe, with the Khronos validation layer and synchronization
//! validation on in every test.

mod common;

use common::*;
use glam::Vec3;
use ssdo::render::names::ImageName;
use ssdo::render::outputs::{self, OUTPUTS};
use ssdo::{Renderer, RendererOptions, Scene};

fn on_floor(p: Vec3) -> bool {
    p.y < 0.02
}

/// The crease between floor and side walls and the floor around the bunny are darker
/// with directional occlusion than with plain PBR shading; an open floor area is not.
/// At the report's local radius (0.6): the open floor is farther than r_max from
/// everything. (At the default, room-scale radius the room's walls do occlude it, as
/// the path tracer says they should.)
#[test]
fn ssdo_darkens_creases_and_contacts_but_not_open_floor() {
    let device = device();
    let scene = Scene::builtin().unwrap();
    let (w, h) = (480, 270);
    // The screen-space near field alone: the sky cameras would occlude the open floor by
    // the room's far walls and ceiling, as the path tracer does (tests/sky_visibility.rs).
    let near_field = ["mode=ssdo", "radius=0.6", "sky_visibility=off"];
    let mut ssdo_r = rendered(&device, &scene, &settings(&scene, &near_field), w, h);
    let pos = world_positions(&mut ssdo_r);
    let ssdo_final = ssdo_r.read_target(ImageName::FINAL).unwrap();
    let mut pbr_r = rendered(&device, &scene, &settings(&scene, &["mode=pbr"]), w, h);
    let pbr_final = pbr_r.read_target(ImageName::LPBR).unwrap();

    // Within 0.25 of the red (x = 5.5) or green (x = 0) wall, behind the spheres.
    let crease = region(&pos, |p| on_floor(p) && (p.x > 5.25 || p.x < 0.3) && p.z > 2.5);
    // The floor around the bunny's base (x 2..4, z 2.3..4.6 holds its footprint).
    let contact = region(&pos, |p| on_floor(p) && p.x > 2.0 && p.x < 4.0 && p.z > 2.3 && p.z < 4.6);
    // In front, more than r_max from every object and wall.
    let open = region(&pos, |p| on_floor(p) && p.x > 2.4 && p.x < 3.4 && p.z > 0.3 && p.z < 1.0);
    assert!(count(&crease) > 20 && count(&contact) > 200 && count(&open) > 200);

    let ratio = |m: &[bool]| mean_over(&ssdo_final, m, luminance) / mean_over(&pbr_final, m, luminance);
    let (crease_r, contact_r, open_r) = (ratio(&crease), ratio(&contact), ratio(&open));
    println!("SSDO/PBR luminance: crease {crease_r:.3}, around the bunny {contact_r:.3}, open floor {open_r:.3}");
    assert!(crease_r < 0.9, "the floor-wall crease should be darker with DO: ratio {crease_r}");
    assert!(contact_r < 0.95, "the floor around the bunny should be darker with DO: ratio {contact_r}");
    assert!((open_r - 1.0).abs() < 0.03, "open floor should change by less than 3 %: ratio {open_r}");
    drop((ssdo_r, pbr_r));
    assert_clean(&device);
}

/// Report fig. 5: without depth peeling a thin object darkens the distant wall behind
/// it (samples near the wall project onto the object); with the back-face test it does
/// not.
#[test]
fn backface_test_removes_the_halo_of_a_thin_object() {
    let device = device();
    let scene = Scene::load(&asset("tests/scenes/thin_plate.toml")).unwrap();
    let (w, h) = (320, 180);
    let measure = |backface: &str| {
        let mut r = rendered(&device, &scene, &settings(&scene, &[&format!("backface={backface}"), "blur=off"]), w, h);
        let pos = world_positions(&mut r);
        let fin = r.read_target(ImageName::FINAL).unwrap();
        let radial = |p: Vec3| (p.x * p.x + p.y * p.y).sqrt();
        let wall = |p: Vec3| p.z.abs() < 0.01;
        // The wall right around the sphere's silhouette, and far from it.
        let near = region(&pos, |p| wall(p) && radial(p) > 0.5 && radial(p) < 1.5);
        let far = region(&pos, |p| wall(p) && radial(p) > 3.0 && radial(p) < 4.5);
        (mean_over(&fin, &near, luminance), mean_over(&fin, &far, luminance))
    };
    let (on_near, on_far) = measure("on");
    let (off_near, off_far) = measure("off");
    println!("wall near/far the sphere: backface on {on_near:.4}/{on_far:.4}, off {off_near:.4}/{off_far:.4}");
    assert!((on_near / on_far - 1.0).abs() < 0.01, "with depth peeling the wall behind is not darkened");
    assert!(off_near / off_far < 0.97, "without depth peeling the halo appears (ratio {})", off_near / off_far);
    assert_clean(&device);
}

/// The back-face pass draws the bunny's depth proxy (a fifth of its triangles, within
/// 0.1 % of its extent, about 1.6 mm): the back-face depth moves by a fraction of a
/// pixel's footprint and the frame does not change where it could be seen. Measured at
/// 480×270: 4140 back-face pixels moved, by 0.82 mm at the median, 0.68 % of them by
/// more than 1 cm (at creases seen edge-on); the frame moves by 3.5e-6 of its mean
/// (8.3e-7 with the report's uniform directions). The test allows 2 mm, 5 % and 1e-4.
#[test]
fn the_back_face_proxy_keeps_the_back_face_depth() {
    let device = device();
    let scene = Scene::builtin().unwrap();
    let (w, h) = (480, 270);
    let far = scene.camera.far;
    let run = |proxy: &str| {
        let mut r = rendered(&device, &scene, &settings(&scene, &[&format!("backface_proxy={proxy}")]), w, h);
        (r.read_target(ImageName::BACKFACE_DEPTH).unwrap(), r.read_target(ImageName::FINAL).unwrap())
    };
    let (proxy_depth, proxy_final) = run("on");
    let (mesh_depth, mesh_final) = run("off");
    assert!(proxy_depth.all_finite() && proxy_final.all_finite());
    let mut diffs: Vec<f32> = proxy_depth
        .data
        .iter()
        .zip(&mesh_depth.data)
        .filter(|(a, b)| **a < far * 0.999 && **b < far * 0.999 && a != b)
        .map(|(a, b)| (a - b).abs())
        .collect();
    let only_one = proxy_depth
        .data
        .iter()
        .zip(&mesh_depth.data)
        .filter(|(a, b)| (**a < far * 0.999) != (**b < far * 0.999))
        .count();
    diffs.sort_by(f32::total_cmp);
    // Where the proxy is drawn (the bunny and the spheres; the room's walls are their own
    // proxies), its back faces differ from the mesh's by a little everywhere.
    assert!(diffs.len() > 1000, "the proxy moves the back faces of {} pixels only", diffs.len());
    let median = diffs[diffs.len() / 2];
    let off = diffs.iter().filter(|d| **d > 0.01).count() as f32 / diffs.len() as f32;
    let mean = mesh_final.data.iter().sum::<f32>() / mesh_final.data.len() as f32;
    let frame = proxy_final.data.iter().zip(&mesh_final.data).map(|(a, b)| (a - b).abs()).sum::<f32>()
        / mesh_final.data.len() as f32
        / mean;
    println!(
        "{} back faces moved: median difference {median:.2e}, {:.2} % more than 1 cm off, {only_one} pixels with one only; frame {frame:.2e} of its mean",
        diffs.len(),
        off * 100.0
    );
    assert!(median < 2e-3, "median back-face difference {median}");
    assert!(off < 0.05, "{:.2} % of the back faces more than 1 cm off", off * 100.0);
    assert!(only_one * 100 < diffs.len(), "{only_one} pixels with a back face in one only");
    assert!(frame < 1e-4, "the frame moves by {frame:.2e} of its mean");
    assert_clean(&device);
}

/// Every intermediate buffer of every mode is finite; visibilities and occlusion lie in
/// [0, 1]; radiance is non-negative.
#[test]
fn no_nan_or_inf_in_any_buffer() {
    let device = device();
    let scene = Scene::builtin().unwrap();
    let configs: &[&[&str]] = &[
        &["mode=ssdo"],
        &["mode=ssdo", "blur=off", "backface=off"],
        &["mode=ssao"],
        &["mode=ssao", "blur=off"],
        &["mode=ao"],
        &["mode=ao", "blur=off", "shadows=off"],
        &["mode=pbr"],
    ];
    for cfg in configs {
        let mut r = rendered(&device, &scene, &settings(&scene, cfg), 200, 120);
        for px in all_targets(&mut r) {
            assert!(px.all_finite(), "{cfg:?}: {} has a NaN or Inf", px.target.name());
            let min = px.data.iter().cloned().fold(f32::MAX, f32::min);
            match px.target {
                ImageName::LDIR_RAW
                | ImageName::LDIFFUSE
                | ImageName::LSPECULAR
                | ImageName::LPBR
                | ImageName::FINAL => {
                    assert!(min >= 0.0, "{cfg:?}: {} has negative radiance {min}", px.target.name());
                }
                _ => {}
            }
            if matches!(px.target, ImageName::LDIR_RAW | ImageName::DO_RATIO | ImageName::DO_RATIO_BLURRED) {
                assert!(px.data.chunks(4).all(|t| (0.0..=1.0).contains(&t[3])), "{cfg:?}: visibility outside [0,1]");
            }
            if matches!(px.target, ImageName::SSAO_RAW | ImageName::SSAO_BLURRED) {
                assert!(px.data.iter().all(|v| (0.0..=1.0).contains(v)), "{cfg:?}: occlusion outside [0,1]");
            }
        }
    }
    assert_clean(&device);
}

/// Same settings, same bits: across renderers and across frames of one renderer.
#[test]
fn two_renders_with_the_same_settings_are_bit_identical() {
    let device = device();
    let scene = Scene::builtin().unwrap();
    let s = settings(&scene, &[]);
    let mut a = rendered(&device, &scene, &s, 160, 90);
    let mut b = rendered(&device, &scene, &s, 160, 90);
    let fa = a.read_target(ImageName::FINAL).unwrap();
    let fb = b.read_target(ImageName::FINAL).unwrap();
    assert!(fa.data.iter().zip(&fb.data).all(|(x, y)| x.to_bits() == y.to_bits()), "two renderers differ");
    a.render().unwrap();
    let fa2 = a.read_target(ImageName::FINAL).unwrap();
    assert!(
        fa.data.iter().zip(&fa2.data).all(|(x, y)| x.to_bits() == y.to_bits()),
        "the second frame differs from the first"
    );
    let mut seeded = s.clone();
    seeded.seed = 99;
    a.set_settings(&seeded).unwrap();
    a.render().unwrap();
    let fc = a.read_target(ImageName::FINAL).unwrap();
    assert!(fa.data != fc.data, "another seed gives another noise pattern");
    drop((a, b));
    assert_clean(&device);
}

/// Every output of `--list-outputs` renders to a non-empty, non-uniform picture.
#[test]
fn every_output_gives_a_non_uniform_image() {
    let device = device();
    let scene = Scene::builtin().unwrap();
    let mut r = Renderer::new(device.clone(), &scene, &scene.settings, 160, 90, RendererOptions::default()).unwrap();
    for o in OUTPUTS {
        let mut s = scene.settings.clone();
        // `needs` reads like "mode=ssao, blur=on".
        for need in o.needs.split(", ").filter(|n| n.contains('=')) {
            s.apply(need).unwrap();
        }
        s.set("output", o.name).unwrap();
        r.set_settings(&s).unwrap_or_else(|e| panic!("{}: {e}", o.name));
        r.render().unwrap();
        let img = r.read_display().unwrap();
        let lum: Vec<f32> =
            img.pixels().map(|p| p.0[0] as f32 * 0.3 + p.0[1] as f32 * 0.6 + p.0[2] as f32 * 0.1).collect();
        let mean = lum.iter().sum::<f32>() / lum.len() as f32;
        let var = lum.iter().map(|v| (v - mean) * (v - mean)).sum::<f32>() / lum.len() as f32;
        let max = lum.iter().cloned().fold(0.0, f32::max);
        println!("{:20} mean {mean:6.1} stddev {:6.2}", o.name, var.sqrt());
        assert!(max > 0.0, "{}: the picture is black", o.name);
        assert!(var.sqrt() > 2.0, "{}: the picture is uniform (stddev {})", o.name, var.sqrt());
        assert_eq!(outputs::target_in(o, s.mode) == ImageName::FINAL, o.name == "final" && s.mode != ssdo::Mode::Pbr);
    }
    drop(r);
    assert_clean(&device);
}

/// GPU timestamps cover every pass that ran, in order, and the frame.
#[test]
fn per_pass_gpu_times_are_reported_for_every_pass() {
    let device = device();
    let scene = Scene::builtin().unwrap();
    for mode in ["ssdo", "ssao", "pbr"] {
        let mut r = Renderer::new(
            device.clone(),
            &scene,
            &settings(&scene, &[&format!("mode={mode}")]),
            160,
            90,
            RendererOptions::default(),
        )
        .unwrap();
        let t = r.render().unwrap();
        let ran: Vec<&str> = r.plan().passes.iter().map(|p| p.name.as_str()).collect();
        let timed: Vec<&str> = t.passes.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(ran, timed, "{mode}");
        assert!(t.passes.iter().all(|(_, ms)| ms.is_finite() && *ms >= 0.0));
        let sum: f64 = t.passes.iter().map(|(_, ms)| ms).sum();
        assert!(
            t.frame_ms > 0.0 && sum <= t.frame_ms * 1.01 + 0.01,
            "{mode}: passes {sum} ms within frame {} ms",
            t.frame_ms
        );
    }
    assert_clean(&device);
}

/// The messenger really turns validation errors into a failure: provoke one.
#[test]
fn the_messenger_catches_validation_errors() {
    let device = device();
    let info = ash::vk::BufferCreateInfo::default()
        .size(0) // VUID-VkBufferCreateInfo-size-00912: size must be greater than 0
        .usage(ash::vk::BufferUsageFlags::UNIFORM_BUFFER);
    if let Ok(buffer) = unsafe { device.raw.create_buffer(&info, None) } {
        unsafe { device.raw.destroy_buffer(buffer, None) };
    }
    let errors = device.validation_errors();
    assert!(errors.iter().any(|e| e.contains("size")), "the deliberate error was not reported: {errors:?}");
    assert!(device.check_validation().is_err());
}

/// The light loops run over the scene's lights (a specialisation constant) and mask
/// those switched off: the built-in scene with its third light off renders, in SSDO and
/// AO mode alike, the frame of the same scene without that light, while the light
/// itself is not negligible.
#[test]
fn a_light_switched_off_gives_the_frame_of_a_scene_without_it() {
    let device = device();
    let scene = Scene::builtin().unwrap();
    let mut two_lights = Scene::builtin().unwrap();
    two_lights.lights.truncate(2);
    let (w, h) = (320, 180);
    let frame = |scene: &Scene, assignments: &[&str]| {
        let mut r = rendered(&device, scene, &settings(scene, assignments), w, h);
        r.read_target(ImageName::FINAL).unwrap()
    };
    let mean = |t: &ssdo::TargetPixels| {
        t.data.chunks(t.channels as usize).map(luminance).sum::<f32>() / (t.width * t.height) as f32
    };
    for mode in ["mode=ssdo", "mode=ao"] {
        let off = frame(&scene, &[mode, "lights=0,1"]);
        let without = frame(&two_lights, &[mode]);
        let all = frame(&scene, &[mode]);
        let largest = off.data.iter().zip(&without.data).map(|(a, b)| (a - b).abs()).fold(0.0f32, f32::max);
        let (m_off, m_all) = (mean(&off), mean(&all));
        println!("{mode}: largest difference {largest:e}; mean luminance {m_off:.4} (two lights), {m_all:.4} (three)");
        assert!(off.all_finite(), "{mode}: a non-finite value with a light off");
        // Float sums in another order would differ in the last bits only.
        assert!(largest <= 1e-4 * m_off.max(1e-3), "{mode}: a light switched off still shows: {largest}");
        assert!(m_all > m_off * 1.02, "{mode}: the third light should add light: {m_all} vs {m_off}");
    }
    assert_clean(&device);
}

/// The AO mode, the fair baseline: AO scales the sky's diffuse light only,
/// and the point lights are shadowed by the same shadow maps as in SSDO mode. Lit by the
/// lights alone it is SSDO with DO and the bounce off; lit by the sky alone it is never
/// brighter than the unoccluded PBR frame, and darker in the room's creases.
#[test]
fn ao_mode_occludes_the_sky_only_and_shadows_the_lights_like_ssdo() {
    let device = device();
    let mut scene = Scene::builtin().unwrap();
    let sky = scene.sky.clone();
    scene.sky = ssdo::scene::Sky::Constant(Vec3::ZERO);
    let (w, h) = (200, 112);
    let picture =
        |scene: &Scene, cfg: &[&str]| rendered(&device, scene, &settings(scene, cfg), w, h).read_display().unwrap();
    let direct = picture(&scene, &["mode=ssdo", "directional_occlusion=off", "bounce=off", "shadow_correction=off"]);
    // The DO correction of the shadows tests occluders with depth peeling in SSDO mode
    // and without in AO mode (no back-face pass): compare without it.
    let ao_plain = picture(&scene, &["mode=ao", "shadow_correction=off"]);
    let worst = ao_plain.as_raw().iter().zip(direct.as_raw()).map(|(a, b)| a.abs_diff(*b)).max().unwrap();
    assert!(worst <= 1, "lights only: AO mode differs from the shadowed direct light by {worst}/255");
    scene.sky = sky;
    let ao_sky = rendered(&device, &scene, &settings(&scene, &["mode=ao", "lights=none"]), w, h)
        .read_target(ImageName::FINAL)
        .unwrap();
    let open = rendered(&device, &scene, &settings(&scene, &["mode=pbr", "lights=none"]), w, h)
        .read_target(ImageName::LPBR)
        .unwrap();
    let (mut darker, mut brighter) = (0, 0);
    for (a, b) in ao_sky.data.chunks(4).zip(open.data.chunks(4)) {
        // Half-float storage rounds to 1/1024 relative.
        if luminance(a) > luminance(b) * (1.0 + 2e-3) + 1e-4 {
            brighter += 1;
        }
        if luminance(a) < luminance(b) * 0.95 {
            darker += 1;
        }
    }
    println!("sky only: {darker} pixels darker than unoccluded by 5 %, {brighter} brighter");
    assert_eq!(brighter, 0, "AO only darkens");
    assert!(darker > (w * h / 50) as usize, "AO darkens the creases ({darker} pixels)");
    assert_clean(&device);
}

/// Mean DO visibility (alpha of the ratio) of the floor beside a wall's extent (z 0..0.6)
/// in the 8 pixel columns at the left and at the right border of a `w`×`h` view, in
/// `without` and `with`: ((left without, left with), (right without, right with)).
fn border_visibility(
    pos: &[Option<Vec3>],
    without: &ssdo::render::readback::TargetPixels,
    with: &ssdo::render::readback::TargetPixels,
    w: u32,
    h: u32,
) -> ((f32, f32), (f32, f32)) {
    let strip = |left: bool| -> Vec<bool> {
        (0..(w * h) as usize)
            .map(|i| {
                let x = i as u32 % w;
                let border = if left { x < 8 } else { x >= w - 8 };
                border && pos[i].is_some_and(|p| p.y < 0.01 && p.z > 0.0 && p.z < 0.6)
            })
            .collect()
    };
    let (left, right) = (strip(true), strip(false));
    assert!(count(&left) > 20 && count(&right) > 20, "{} {}", count(&left), count(&right));
    let mean = |px: &ssdo::render::readback::TargetPixels, m: &[bool]| mean_over(px, m, |t| t[3]);
    ((mean(without, &left), mean(with, &left)), (mean(without, &right), mean(with, &right)))
}

/// The guard band: the G-buffer covers a margin beyond the view, so that the
/// floor at the left border finds the wall standing just outside it
/// (tests/scenes/guard_band.toml). Without the band those samples leave the frustum and
/// count as open sky (report §2.2.3). The right border, with nothing beyond it, keeps
/// its visibility; the band changes nothing visible but the border's occlusion.
#[test]
fn the_guard_band_finds_an_occluder_just_outside_the_view() {
    let device = device();
    let scene = Scene::load(&asset("tests/scenes/guard_band.toml")).unwrap();
    let (w, h) = (320, 180);
    let visibility = |guard: &str, half: &str| {
        // The do_ratio_raw view: at half resolution the raw ratio upsampled on its own.
        let guard = format!("guard_band={guard}");
        let half = format!("half_resolution={half}");
        // The band alone: the wide view (on by default) would find the wall too.
        // The sky cameras off: they see the wall beyond the border whatever the band. The
        // radius the view's height at the target (the scene was laid out for it; its mean
        // free path, 8, spreads a direction's points past the wall's foot).
        let s = settings(
            &scene,
            &["blur=off", "output=do_ratio_raw", "wide_view=off", "sky_visibility=off", "radius=4.88", &guard, &half],
        );
        let mut r = rendered(&device, &scene, &s, w, h);
        let pos = world_positions(&mut r);
        let ratio = r.read_target(ImageName::DO_RATIO).unwrap();
        assert!(ratio.all_finite());
        (pos, ratio)
    };
    // Full resolution, where the test is per pixel, and the defaults' half resolution,
    // where a quarter of the pixels run it. The visibility is cosine-weighted (the
    // directions are cosine-distributed: samples.rs), the share of the sky's irradiance
    // the wall takes: a wall low on the horizon takes little of it (measured 0.031 at
    // full and 0.033 at half resolution; 0.055 and 0.042 when each direction counted
    // alike, whatever its cosine).
    for (half, least) in [("off", 0.02), ("on", 0.02)] {
        let (pos, without) = visibility("0", half);
        let (pos_with, with) = visibility("0.1", half);
        // The widened frustum rasterises the same surfaces (to rounding).
        let moved = pos.iter().zip(&pos_with).filter(|(a, b)| match (a, b) {
            (Some(a), Some(b)) => (*a - *b).length() > 1e-3 * (1.0 + a.length()),
            (None, None) => false,
            _ => true,
        });
        assert!(moved.count() < 10, "the band should leave the visible G-buffer as it was");
        let ((left_without, left_with), (right_without, right_with)) = border_visibility(&pos, &without, &with, w, h);
        println!(
            "half_resolution={half}: DO visibility at the left border {left_without:.3} -> {left_with:.3} \
             with the band; right border {right_without:.3} -> {right_with:.3}"
        );
        assert!(
            left_with < left_without - least,
            "the wall beyond the border should occlude: {left_without} -> {left_with}"
        );
        assert!(
            (right_with - right_without).abs() < 0.02,
            "nothing beyond the right border: {right_without} -> {right_with}"
        );
    }
    assert_clean(&device);
}

/// The wide view (the SSDO paper's additional camera): a wall beyond the guard band's
/// reach occludes the floor at the left border only when a wider view from the eye
/// sees it (tests/scenes/wide_view.toml); the right border, with nothing beyond it,
/// keeps its visibility. In the Cornell box, whose bounds lie inside the view, the wide
/// view has nothing to add: the DO ratio is bit-identical with it and without.
#[test]
fn the_wide_view_finds_an_occluder_beyond_the_guard_band() {
    let device = device();
    let scene = Scene::load(&asset("tests/scenes/wide_view.toml")).unwrap();
    let (w, h) = (320, 180);
    let render = |scene: &Scene, wide: &str, half: &str| {
        let wide = format!("wide_view={wide}");
        let half = format!("half_resolution={half}");
        let s = settings(scene, &["blur=off", "output=do_ratio_raw", "guard_band=0.1", &wide, &half]);
        let mut r = rendered(&device, scene, &s, w, h);
        let pos = world_positions(&mut r);
        let ratio = r.read_target(ImageName::DO_RATIO).unwrap();
        assert!(ratio.all_finite());
        (pos, ratio)
    };
    for half in ["off", "on"] {
        let (pos, without) = render(&scene, "off", half);
        let (_, with) = render(&scene, "3", half);
        let ((left_without, left_with), (right_without, right_with)) = border_visibility(&pos, &without, &with, w, h);
        println!(
            "half_resolution={half}: DO visibility at the left border {left_without:.3} -> {left_with:.3} \
             with the wide view; right border {right_without:.3} -> {right_with:.3}"
        );
        assert!(
            left_with < left_without - 0.03,
            "the wall beyond the band should occlude: {left_without} -> {left_with}"
        );
        assert!(
            (right_with - right_without).abs() < 0.01,
            "nothing beyond the right border: {right_without} -> {right_with}"
        );
    }
    let cornell = Scene::load(&asset("tests/scenes/cornell.toml")).unwrap();
    let (_, without) = render(&cornell, "off", "on");
    let (_, with) = render(&cornell, "3", "on");
    assert!(without.data == with.data, "the Cornell box lies inside the view: nothing to add");
    // The renderer leaves the pass out there, and brings it in (a rebuild) when the
    // camera moves into the box, where walls and ceiling leave the frustum.
    let has_wide = |r: &Renderer| r.plan().passes.iter().any(|p| p.name == "wide_view");
    let mut r = rendered(&device, &cornell, &settings(&cornell, &[]), w, h);
    assert!(!has_wide(&r), "the box lies inside the view");
    let outside = *r.camera();
    let mut inside = outside;
    inside.eye = glam::Vec3::new(2.78, 2.73, 2.0);
    r.set_camera(inside);
    r.render().unwrap();
    assert!(has_wide(&r), "from inside the box the walls leave the frustum");
    let inside_frame = r.read_target(ImageName::FINAL).unwrap();
    assert!(inside_frame.all_finite());
    r.set_camera(outside);
    r.render().unwrap();
    assert!(!has_wide(&r), "back outside: left out again");
    assert_clean(&device);
}

/// A wall facing the camera, in front of a floor under a uniform sky, `thickness` deep
/// (its front and back faces; wider and taller than the view, so that nothing but those
/// two faces is seen or peeled).
fn wall_scene(thickness: f32) -> Scene {
    let text = format!(
        r#"
[camera]
eye = [0, 1.0, 6]
target = [0, 0.6, 0]
fov_y = 40
near = 0.1
far = 60

[sky]
radiance = 1.0

[[quad]]
origin = [-30, 0, 30]
edge_u = [60, 0, 0]
edge_v = [0, 0, -60]
albedo = 0.8

# Front face, z = 0, facing +z (the camera's side).
[[quad]]
origin = [-30, 0, 0]
edge_u = [60, 0, 0]
edge_v = [0, 10, 0]
albedo = 0.8

# Back face, facing -z.
[[quad]]
origin = [30, 0, -{thickness}]
edge_u = [-60, 0, 0]
edge_v = [0, 10, 0]
albedo = 0.8

[settings]
bounce = false
shadows = false
"#
    );
    Scene::from_toml_str(&text, std::path::Path::new("wall.toml")).unwrap()
}

/// The occluder test's crossing test: the points of a direction lie r_max / K apart, so
/// a wall thinner than that is stepped over, the point before it in front of the wall and
/// the one after behind its back face. A point behind the back face but less than one
/// step's depth change behind the front has crossed the wall, and occludes. The floor at
/// the foot of a 2 cm wall is then about as dark as at the foot of a 1-unit wall
/// (visibility 0.587 against 0.543 at full resolution, 0.678 against 0.604 at half;
/// without the crossing test 0.915 at full resolution: the thin wall hardly occluded),
/// and darker than the floor far from the wall. At both resolutions.
#[test]
fn a_wall_thinner_than_a_step_occludes_as_a_thick_one() {
    let device = device();
    let (w, h) = (320, 180);
    for half in ["off", "on"] {
        let visibility = |thickness: f32| {
            let scene = wall_scene(thickness);
            let half = format!("half_resolution={half}");
            let s = settings(&scene, &["blur=off", "output=do_ratio_raw", &half]);
            let mut r = rendered(&device, &scene, &s, w, h);
            let pos = world_positions(&mut r);
            let ratio = r.read_target(ImageName::DO_RATIO).unwrap();
            assert!(ratio.all_finite());
            let foot = region(&pos, |p| p.y < 0.01 && p.z > 0.05 && p.z < 0.6 && p.x.abs() < 1.5);
            let open = region(&pos, |p| p.y < 0.01 && p.z > 3.5 && p.z < 4.5 && p.x.abs() < 1.5);
            assert!(count(&foot) > 100 && count(&open) > 100, "{} {}", count(&foot), count(&open));
            (mean_over(&ratio, &foot, |t| t[3]), mean_over(&ratio, &open, |t| t[3]))
        };
        let (thin, thin_open) = visibility(0.02);
        let (thick, thick_open) = visibility(1.0);
        println!("half_resolution={half}: floor at the wall's foot {thin:.3} (2 cm) {thick:.3} (1 unit); open floor {thin_open:.3} {thick_open:.3}");
        assert!((thin - thick).abs() < 0.12, "the thin wall lets light through: {thin} against {thick}");
        assert!(thin < thin_open - 0.1, "the wall darkens its foot: {thin} against {thin_open}");
    }
    assert_clean(&device);
}

/// `specular=off` takes every surface's GGX lobe away (the spheres and the bunny of the
/// built-in scene have F0 0.04): L_specular is zero everywhere, the diffuse term is
/// unchanged. `ssdo eval` renders so, since the path tracer's references are Lambertian.
#[test]
fn specular_off_leaves_the_lambertian_terms_alone() {
    let device = device();
    let scene = Scene::builtin().unwrap();
    let read = |specular: &str, target: ImageName, output: &str| {
        let s = settings(&scene, &[&format!("specular={specular}"), &format!("output={output}")]);
        rendered(&device, &scene, &s, 160, 90).read_target(target).unwrap()
    };
    let (spec_on, spec_off) =
        (read("on", ImageName::LSPECULAR, "lspecular"), read("off", ImageName::LSPECULAR, "lspecular"));
    let peak = |t: &ssdo::TargetPixels| t.data.chunks(4).map(luminance).fold(0.0f32, f32::max);
    assert!(peak(&spec_on) > 0.01, "the built-in scene has specular highlights: {}", peak(&spec_on));
    assert_eq!(peak(&spec_off), 0.0, "specular=off leaves no GGX term");
    let (diffuse_on, diffuse_off) =
        (read("on", ImageName::LDIFFUSE, "ldiffuse"), read("off", ImageName::LDIFFUSE, "ldiffuse"));
    assert_eq!(diffuse_on.data, diffuse_off.data, "the diffuse term does not depend on the specular lobe");
    assert_clean(&device);
}
