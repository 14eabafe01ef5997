//! Indirect bounce, shadow maps, the DO shadow correction and several lights (the
//! report's passes 7-11), on lavapipe with validation and synchronization validation on.

mod common;

use common::*;
use glam::Vec3;
use ssdo::render::names::ImageName;
use ssdo::{Renderer, Scene, TargetPixels};

fn on_floor(p: Vec3) -> bool {
    p.y < 0.01
}

fn redness(t: &[f32]) -> f32 {
    t[0] / (t[1] + t[2]).max(1e-6)
}

/// Colour bleeding: with the bounce, the floor and the white back wall next to the red
/// wall turn redder; a patch of floor far from any coloured surface changes little. At
/// r_max = 1.5 (a quarter of the room): the patch area follows r_max (π r_max² / N), so
/// at the scene's small default radius the bounce is faint (the far field).
#[test]
fn the_bounce_bleeds_colour_from_the_red_wall() {
    let device = device();
    let scene = Scene::builtin().unwrap();
    let (w, h) = (480, 270);
    // The screen-space senders alone: with the sky cameras the open floor also receives
    // the light of the room's far walls and ceiling, its unseen occluders.
    let mut on = rendered(&device, &scene, &settings(&scene, &["bounce=on", "radius=1.5", "sky_visibility=off"]), w, h);
    let pos = world_positions(&mut on);
    let with = on.read_target(ImageName::FINAL).unwrap();
    let mut off =
        rendered(&device, &scene, &settings(&scene, &["bounce=off", "radius=1.5", "sky_visibility=off"]), w, h);
    let without = off.read_target(ImageName::FINAL).unwrap();

    // The red wall is the plane x = 5.52 (scaled from the Cornell box's millimetres).
    let floor_by_red = region(&pos, |p| on_floor(p) && p.x > 5.1);
    let back_wall_by_red = region(&pos, |p| p.z > 5.5 && p.x > 5.1 && p.y > 0.3 && p.y < 4.0);
    let open_floor = region(&pos, |p| on_floor(p) && p.x > 2.4 && p.x < 3.4 && p.z > 0.3 && p.z < 1.0);
    for (name, m) in [("floor by the red wall", &floor_by_red), ("back wall by the red wall", &back_wall_by_red)] {
        assert!(count(m) > 30, "{name}: {} pixels", count(m));
        let r_on = mean_over(&with, m, redness);
        let r_off = mean_over(&without, m, redness);
        println!("{name}: R/(G+B) {r_off:.4} -> {r_on:.4}");
        assert!(r_on > r_off * 1.01, "{name}: R/(G+B) should rise with the bounce: {r_off} -> {r_on}");
    }
    let l_on = mean_over(&with, &open_floor, luminance);
    let l_off = mean_over(&without, &open_floor, luminance);
    println!("open floor luminance {l_off:.4} -> {l_on:.4}");
    assert!((l_on / l_off - 1.0).abs() < 0.02, "open floor changes by {:.1} %", (l_on / l_off - 1.0) * 100.0);
    drop((on, off));
    assert_clean(&device);
}

/// Whether the segment from `p` to `light` passes within `r` of `c`.
fn segment_hits_sphere(p: Vec3, light: Vec3, c: Vec3, r: f32) -> bool {
    let d = light - p;
    let t = ((c - p).dot(d) / d.length_squared()).clamp(0.0, 1.0);
    (p + d * t - c).length() < r
}

/// Whether the segment from `p` to `light` meets the box `lo..hi`.
fn segment_hits_box(p: Vec3, light: Vec3, lo: Vec3, hi: Vec3) -> bool {
    let d = light - p;
    let (mut t0, mut t1) = (0.0f32, 1.0f32);
    for a in 0..3 {
        if d[a].abs() < 1e-9 {
            if p[a] < lo[a] || p[a] > hi[a] {
                return false;
            }
            continue;
        }
        let (mut ta, mut tb) = ((lo[a] - p[a]) / d[a], (hi[a] - p[a]) / d[a]);
        if ta > tb {
            std::mem::swap(&mut ta, &mut tb);
        }
        t0 = t0.max(ta);
        t1 = t1.min(tb);
    }
    t0 <= t1
}

struct Occluders {
    spheres: Vec<(Vec3, f32)>,
    main_lo: Vec3,
    main_hi: Vec3,
}

/// The default scene's spheres (exact) and the bunny's bounding box (conservative).
fn occluders(scene: &Scene) -> Occluders {
    let mut spheres = Vec::new();
    let (mut lo, mut hi) = (Vec3::splat(f32::MAX), Vec3::splat(f32::MIN));
    for m in &scene.meshes {
        if m.name.starts_with("sphere") {
            let c = m.transform.transform_point3(Vec3::ZERO);
            let r = Vec3::from(m.vertices[0].position).length();
            spheres.push((c, r));
        } else if m.main {
            for v in &m.vertices {
                let p = m.transform.transform_point3(Vec3::from(v.position));
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
    }
    Occluders { spheres, main_lo: lo, main_hi: hi }
}

/// Floor pixels that light `l` certainly shadows (behind a sphere with a margin), and
/// that it certainly lights (no sphere or bunny box near the segment).
fn expected_regions(pos: &[Option<Vec3>], o: &Occluders, l: Vec3) -> (Vec<bool>, Vec<bool>) {
    let margin = 0.08;
    let shadowed =
        region(pos, |p| on_floor(p) && o.spheres.iter().any(|(c, r)| segment_hits_sphere(p, l, *c, r - margin)));
    let lit = region(pos, |p| {
        on_floor(p)
            && !o.spheres.iter().any(|(c, r)| segment_hits_sphere(p, l, *c, r + margin))
            && !segment_hits_box(p, l, o.main_lo - Vec3::splat(margin), o.main_hi + Vec3::splat(margin))
    });
    (shadowed, lit)
}

/// Each shadow-casting light alone shadows the floor behind the spheres, where the
/// geometry says, and removes (almost) all of its own light there: the shadowed patch
/// falls to what the other light sources give. The bounce is off: the light's own
/// bounce off the walls reaches its shadow (a fifth of its light there at the default,
/// room-scale radius), as it should.
#[test]
fn each_light_casts_a_hard_shadow_where_expected() {
    let device = device();
    let scene = Scene::builtin().unwrap();
    let o = occluders(&scene);
    let (w, h) = (480, 270);
    // Without a shadow map a light is occluded by DO's lobe instead (§2.2.4): the
    // unshadowed comparison has DO off, against a dark frame with DO off too.
    // The shadow result per pixel, at full resolution (half_resolution runs the same test
    // on the half-sized texels; the frame at the defaults is tested below and in eval.rs).
    let frame =
        |cfg: &[&str]| rendered(&device, &scene, &settings(&scene, &[cfg, &["half_resolution=off"]].concat()), w, h);
    let dark = frame(&["lights=none", "blur=off", "bounce=off"]).read_target(ImageName::FINAL).unwrap();
    let dark_open = frame(&["lights=none", "blur=off", "bounce=off", "directional_occlusion=off"])
        .read_target(ImageName::FINAL)
        .unwrap();
    for j in 0..scene.lights.len() {
        let lights = format!("lights={j}");
        let mut on = frame(&[&lights, "blur=off", "bounce=off"]);
        let pos = world_positions(&mut on);
        let factors = on.read_target(ImageName::SHADOW_RAW).unwrap();
        let shadowed_img = on.read_target(ImageName::FINAL).unwrap();
        let mut off = frame(&[&lights, "blur=off", "shadows=off", "bounce=off", "directional_occlusion=off"]);
        let open_img = off.read_target(ImageName::FINAL).unwrap();
        let (shadow, lit) = expected_regions(&pos, &o, scene.lights[j].position);
        assert!(count(&shadow) >= 30 && count(&lit) >= 200, "light {j}: {} / {} pixels", count(&shadow), count(&lit));
        let in_shadow = mean_over(&factors, &shadow, |t| t[0]);
        let in_light = mean_over(&factors, &lit, |t| t[0]);
        // The light's own contribution, without and with its shadow.
        let own = |img: &TargetPixels, base: &TargetPixels, m: &[bool]| {
            mean_over(img, m, luminance) - mean_over(base, m, luminance)
        };
        let kept_in_shadow = own(&shadowed_img, &dark, &shadow) / own(&open_img, &dark_open, &shadow);
        let kept_in_light = own(&shadowed_img, &dark, &lit) / own(&open_img, &dark_open, &lit);
        println!(
            "light {j}: shadow factor {in_shadow:.3} in its shadow ({} px), {in_light:.3} in its light ({} px); \
             light kept {kept_in_shadow:.3} / {kept_in_light:.3}",
            count(&shadow),
            count(&lit)
        );
        assert!(in_shadow > 0.95, "light {j}: the expected shadow is only {in_shadow} shadowed");
        assert!(in_light < 0.02, "light {j}: {in_light} of the lit floor is shadowed");
        assert!(kept_in_shadow < 0.1, "light {j}: {kept_in_shadow} of the light remains in its shadow");
        assert!((kept_in_light - 1.0).abs() < 0.02, "light {j}: lit floor keeps {kept_in_light} of its light");
    }
    assert_clean(&device);
}

/// Three lights at once: three shadows, each in its own channel and place, and no pixel
/// darker than the limit where every light is shadowed (the lights off).
#[test]
fn three_lights_give_three_shadows_and_nothing_darker_than_all_shadowed() {
    let device = device();
    let scene = Scene::builtin().unwrap();
    let o = occluders(&scene);
    let (w, h) = (480, 270);
    for blur in ["off", "on"] {
        let blur_setting = format!("blur={blur}");
        // The shadow result per pixel, at full resolution.
        let cfg = [blur_setting.as_str(), "half_resolution=off"];
        let mut all = rendered(&device, &scene, &settings(&scene, &cfg), w, h);
        let pos = world_positions(&mut all);
        let factors = all.read_target(ImageName::SHADOW_RAW).unwrap();
        for j in 0..3 {
            let (shadow, lit) = expected_regions(&pos, &o, scene.lights[j].position);
            let in_shadow = mean_over(&factors, &shadow, |t| t[j]);
            let in_light = mean_over(&factors, &lit, |t| t[j]);
            println!("blur={blur} light {j}: channel {j} is {in_shadow:.3} in its shadow, {in_light:.3} in its light");
            assert!(in_shadow > 0.95 && in_light < 0.02, "light {j}'s shadow is not where expected");
        }
        // Nothing darker than every light shadowed: at full resolution, and at the
        // defaults' half resolution.
        for half in ["off", "on"] {
            let half_setting = format!("half_resolution={half}");
            let frame = |lights: &str| {
                let cfg = [lights, blur_setting.as_str(), half_setting.as_str()];
                rendered(&device, &scene, &settings(&scene, &cfg), w, h).read_target(ImageName::FINAL).unwrap()
            };
            let (image, limit) = (frame("lights=all"), frame("lights=none"));
            let mut darker = 0;
            // Half-float storage rounds to 1/1024 relative. With the blur on, the blurred DO
            // ratio also mixes in neighbours' ratios, which with the lights on weight the
            // lights' lobes: under a sphere's contact, where every light is shadowed, that
            // moves a pixel by up to 0.6 % (seen with the normal-offset shadow test, whose
            // shadow edges differ from the slope bias's by a texel). 1 % bounds it.
            let tolerance = if blur == "on" { 1e-2 } else { 2e-3 };
            for (a, b) in image.data.chunks(4).zip(limit.data.chunks(4)) {
                if luminance(a) < luminance(b) * (1.0 - tolerance) - 1e-4 {
                    darker += 1;
                }
            }
            assert_eq!(darker, 0, "blur={blur} {half_setting}: {darker} pixels darker than with every light shadowed");
        }
    }
    assert_clean(&device);
}

/// Peter Panning (report §1.2.4): a ball on a plane under a grazing light, with a large
/// bias. Fractions of shadowed pixels in fixed regions of the plane:
/// - bias only: the contact region at the ball's base is lit (the gap);
/// - with the DO correction: that region is in shadow again, and the lit plane stays lit;
/// - no bias at all: acne over the lit plane.
#[test]
fn the_do_correction_closes_the_peter_panning_gap() {
    let device = device();
    let scene = Scene::load(&asset("tests/scenes/peter_panning.toml")).unwrap();
    let (w, h) = (320, 180);
    // The shadow result per pixel, at full resolution.
    let measure = |cfg: &[&str]| {
        let cfg = [cfg, &["half_resolution=off"]].concat();
        let mut r = rendered(&device, &scene, &settings(&scene, &cfg), w, h);
        let pos = world_positions(&mut r);
        let s = r.read_target(ImageName::SHADOW_RAW).unwrap();
        let plane = |p: Vec3| p.y.abs() < 0.005;
        // Right behind the contact point, on the side away from the light (+x).
        let contact = region(&pos, |p| plane(p) && p.x < 0.0 && p.x > -0.12 && p.z.abs() < 0.15);
        // Further along the shadow, where bias alone still shadows.
        let shadow_body = region(&pos, |p| plane(p) && p.x < -0.4 && p.x > -1.5 && p.z.abs() < 0.15);
        // Plainly lit plane: beside the ball or towards the light.
        let lit = region(&pos, |p| plane(p) && (p.z.abs() > 0.8 || p.x > 0.7) && p.x > -2.0);
        let f = |m: &[bool]| mean_over(&s, m, |t| t[0]);
        (f(&contact), f(&shadow_body), f(&lit), count(&contact))
    };
    // The report's bias alone (no normal offset, which narrows the gap too: the lifted
    // lookup point's ray meets the ball higher up).
    let (gap, body, lit, n) = measure(&["shadow_correction=off", "shadow_normal_offset=0"]);
    println!("bias only: contact {gap:.3} ({n} px), shadow body {body:.3}, lit plane {lit:.3}");
    assert!(n >= 10);
    assert!(gap < 0.2, "bias alone should leave the contact region lit, shadowed fraction {gap}");
    assert!(body > 0.95 && lit < 0.01);
    let (narrowed, _, _, _) = measure(&["shadow_correction=off"]);
    println!("bias and normal offset: contact {narrowed:.3}");
    assert!(narrowed >= gap, "the normal offset must not widen the gap ({gap} -> {narrowed})");
    let (fixed, body, lit, _) = measure(&["shadow_correction=on"]);
    println!("DO correction: contact {fixed:.3}, shadow body {body:.3}, lit plane {lit:.3}");
    assert!(fixed > 0.95, "the DO correction should shadow the contact region, fraction {fixed}");
    assert!(body > 0.95 && lit < 0.01, "the correction must not shadow the lit plane ({lit})");
    let (_, _, acne, _) =
        measure(&["shadow_correction=off", "shadow_bias_min=0", "shadow_slope_bias=0", "shadow_normal_offset=0"]);
    println!("no bias: lit plane {acne:.3} shadowed (acne)");
    assert!(acne > 0.2, "without any bias the lit plane should show acne, fraction {acne}");
    assert_clean(&device);
}

/// Shadow acne at grazing light: a wall and a floor lit at grazing angles by
/// a light beside them, and a ball on the floor. With the default normal offset no
/// pixel that the light sees is shadowed, while the ball's shadow (its contact
/// included) stays; the report's slope bias alone (normal offset 0) shows the acne, so
/// the scene does test what it is for.
#[test]
fn grazing_light_on_a_wall_shows_no_acne_and_keeps_the_contact_shadow() {
    let device = device();
    let scene = Scene::load(&asset("tests/scenes/grazing_wall.toml")).unwrap();
    let light = scene.lights[0].position;
    let (centre, radius) = (Vec3::new(4.0, 0.8, 3.0), 0.8);
    let (w, h) = (640, 360);
    // The shadow result per pixel, at full resolution (at half resolution the bilateral
    // upsample of the raw factors blends neighbouring texels).
    let measure = |cfg: &[&str]| {
        let cfg = [cfg, &["half_resolution=off"]].concat();
        let mut r = rendered(&device, &scene, &settings(&scene, &cfg), w, h);
        let pos = world_positions(&mut r);
        let s = r.read_target(ImageName::SHADOW_RAW).unwrap();
        let wall = |p: Vec3| p.z.abs() < 0.01 && p.y > 0.05;
        let floor = |p: Vec3| p.y.abs() < 0.01 && p.z > 0.05;
        // The shadow's edge is uncertain by a shadow-map texel at the ball (2 · 13 / 512
        // = 0.05 units) plus the normal offset's shift of the lookup ray (1.5 texels at
        // the receiver): lit pixels are those whose segment to the light clears the ball
        // by 0.15, shadowed ones those whose segment passes 0.05 inside it.
        let margin = 0.05;
        let seen = |p: Vec3| !segment_hits_sphere(p, light, centre, radius + 0.15);
        let lit_wall = region(&pos, |p| wall(p) && p.x > light.x + 0.5 && seen(p));
        let lit_floor = region(&pos, |p| floor(p) && seen(p) && (p - centre).length() > radius + 0.3);
        let shadow = region(&pos, |p| floor(p) && segment_hits_sphere(p, light, centre, radius - margin));
        // Within 0.4 of the point where the ball touches the floor, on the side away from
        // the light, where the segment to the light passes well inside the ball.
        let contact = region(&pos, |p| {
            let from_contact = (p - centre.with_y(0.0)).length();
            floor(p)
                && segment_hits_sphere(p, light, centre, radius - 0.02)
                && from_contact < 0.4
                && from_contact > 0.03
        });
        let shadowed = |m: &[bool]| {
            let n = count(m).max(1);
            m.iter().enumerate().filter(|(i, on)| **on && s.data[i * 4] > 0.5).count() as f32 / n as f32
        };
        for (name, m, least) in
            [("lit wall", &lit_wall, 2000), ("lit floor", &lit_floor, 2000), ("shadow", &shadow, 100)]
        {
            assert!(count(m) >= least, "{name}: only {} pixels", count(m));
        }
        assert!(count(&contact) >= 10, "contact: {} pixels", count(&contact));
        (shadowed(&lit_wall), shadowed(&lit_floor), shadowed(&shadow), shadowed(&contact))
    };
    let (wall, floor, shadow, contact) = measure(&[]);
    println!("defaults: shadowed fraction of lit wall {wall:.4}, lit floor {floor:.4}; shadow {shadow:.3}, contact {contact:.3}");
    assert_eq!(wall, 0.0, "{wall} of the lit wall is marked in shadow (acne)");
    assert_eq!(floor, 0.0, "{floor} of the lit floor is marked in shadow (acne)");
    assert!(shadow > 0.97, "the ball's shadow is only {shadow} shadowed");
    assert!(contact > 0.95, "the contact shadow is only {contact} shadowed");
    let (wall, floor, _, _) = measure(&["shadow_normal_offset=0"]);
    println!("slope bias alone: shadowed fraction of lit wall {wall:.4}, lit floor {floor:.4}");
    assert!(wall > 0.1, "without the normal offset the grazing wall should show acne ({wall})");
    assert_clean(&device);
}

/// The full pipeline: every buffer finite, and the first frame equals the tenth (no
/// warm-up state: the report's floor stayed black until the camera moved).
#[test]
fn full_pipeline_is_finite_and_right_from_the_first_frame() {
    let device = device();
    let scene = Scene::builtin().unwrap();
    let s = settings(&scene, &[]);
    let mut r = Renderer::new(device.clone(), &scene, &s, 200, 120, ssdo::RendererOptions::default()).unwrap();
    r.render().unwrap();
    let names: Vec<&str> = r.plan().passes.iter().map(|p| p.name.as_str()).collect();
    for pass in ["shadow_map", "shadow", "ssdo", "bounce", "blur_do_bounce_v", "accumulate"] {
        assert!(names.contains(&pass), "{pass} should run: {names:?}");
    }
    let first = r.read_target(ImageName::FINAL).unwrap();
    for px in all_targets(&mut r) {
        assert!(px.all_finite(), "{} has NaN or Inf", px.target.name());
    }
    let floor = region(&world_positions(&mut r), on_floor);
    assert!(mean_over(&first, &floor, luminance) > 0.02, "the floor is lit in the first frame");
    for _ in 0..9 {
        r.render().unwrap();
    }
    let tenth = r.read_target(ImageName::FINAL).unwrap();
    assert!(first.data.iter().zip(&tenth.data).all(|(a, b)| a.to_bits() == b.to_bits()), "frame 1 != frame 10");
    drop(r);
    assert_clean(&device);
}

/// A point light with a shadow map gets its visibility from the map alone: DO does not
/// occlude it a second time. Lit by that light only (no sky), the frame with
/// DO equals the frame without it; the same light without a shadow map is occluded by DO.
#[test]
fn a_shadow_mapped_light_is_not_darkened_by_do() {
    let device = device();
    let mut scene = Scene::load(&asset("tests/scenes/cornell.toml")).unwrap();
    scene.sky = ssdo::scene::Sky::Constant(Vec3::ZERO);
    let (w, h) = (240, 135);
    let frame =
        |cfg: &[&str]| rendered(&device, &scene, &settings(&scene, cfg), w, h).read_target(ImageName::FINAL).unwrap();
    // With the blur and at half resolution too: where the shadow leaves no light, the
    // ratio is the one with the shadow lifted (1 for a mapped light), so that the blur and
    // the upsample carry no darkening onto lit pixels at shadow edges.
    for extra in [&["blur=off", "half_resolution=off"][..], &["blur=off"], &[]] {
        let cfg = |more: &[&'static str]| [&["radius=2", "bounce=off"][..], extra, more].concat();
        let with_do = frame(&cfg(&[]));
        let without = frame(&cfg(&["directional_occlusion=off"]));
        let worst = with_do
            .data
            .chunks(4)
            .zip(without.data.chunks(4))
            .map(|(a, b)| (luminance(a) - luminance(b)).abs() / luminance(b).max(1e-3))
            .fold(0.0f32, f32::max);
        println!("mapped light, {extra:?}: largest relative change from DO {worst:.5}");
        assert!(worst < 2e-3, "{extra:?}: DO changed a shadow-mapped light's frame by {worst}");
    }
    // Without its shadow map, DO is the light's only visibility: it darkens the frame.
    let unmapped = frame(&["radius=2", "bounce=off", "blur=off", "shadows=off"]);
    let open = frame(&["radius=2", "bounce=off", "blur=off", "shadows=off", "directional_occlusion=off"]);
    let (sum_do, sum_open): (f32, f32) = unmapped
        .data
        .chunks(4)
        .zip(open.data.chunks(4))
        .fold((0.0, 0.0), |(a, b), (x, y)| (a + luminance(x), b + luminance(y)));
    println!("unmapped light: DO keeps {:.3} of the light", sum_do / sum_open);
    assert!(sum_do < 0.97 * sum_open, "DO should occlude a light without a shadow map ({sum_do} of {sum_open})");
    assert_clean(&device);
}

/// The bounce's patch area follows r_max (A_s = π r_max² / N): on the Cornell box, with
/// the screen-space senders alone (sky_visibility=off), the mean L_ind rises with the
/// radius towards the path tracer's one-bounce light (depth-3 minus depth-2 references,
/// read from their EXRs: mean luminance 0.0665), reaching half of it at room scale
/// (measured: 3, 15, 46, 85 % at r_max 0.6, 2, 4, 6); with the report's fixed A_s it
/// stays near zero. With the sky cameras (the default) the directions the screen-space
/// test leaves open but the cameras close send their occluders' light: the bounce no
/// longer depends on the radius so, and stays between 60 % and 120 % of the path
/// tracer's at every radius.
#[test]
fn the_bounce_grows_with_the_radius_towards_the_path_tracers() {
    let device = device();
    let scene = Scene::load(&asset("tests/scenes/cornell.toml")).unwrap();
    // The path tracer's one-bounce light: its depth-3 image minus its depth-2 image.
    let load = |name: &str| ssdo::eval::LinearImage::load_exr(&asset(&format!("tests/references/{name}.exr"))).unwrap();
    let (d3, d2) = (load("cornell_d3"), load("cornell_d2"));
    let reference = d3
        .rgb
        .iter()
        .zip(&d2.rgb)
        .map(|(a, b)| luminance(&[a[0] - b[0], a[1] - b[1], a[2] - b[2]]) as f64)
        .sum::<f64>()
        / d3.rgb.len() as f64;
    let reference = reference as f32;
    println!("the path tracer's one-bounce light: mean luminance {reference:.4}");
    assert!((0.05..0.09).contains(&reference), "the references' one-bounce light {reference}");
    let (w, h) = (240, 135);
    // The lind_raw view: at half resolution, the raw L_ind upsampled.
    let mean_lind = |cfg: &[&str]| {
        let cfg = [cfg, &["output=lind_raw"]].concat();
        let px = rendered(&device, &scene, &settings(&scene, &cfg), w, h).read_target(ImageName::LIND_RAW).unwrap();
        px.data.chunks(4).map(luminance).sum::<f32>() / (w * h) as f32
    };
    let mut last = 0.0;
    for r in ["0.6", "2", "4", "6"] {
        let radius = format!("radius={r}");
        let m = mean_lind(&[&radius, "sky_visibility=off"]);
        let fixed = mean_lind(&[&radius, "bounce_patch=fixed", "sky_visibility=off"]);
        println!(
            "r_max {r}: mean L_ind {m:.5} ({:.0} % of the path tracer's); fixed A_s {fixed:.5}",
            100.0 * m / reference
        );
        assert!(m > last, "mean L_ind should rise with r_max: {last} -> {m}");
        // At r_max 6 (a room of 5.5) the estimate nears the path tracer's (85 % here):
        // the bound allows for the reference's noise and the estimate's, not for a
        // bounce that grows without limit.
        assert!(m < 1.2 * reference, "the bounce should not exceed the path tracer's one-bounce light ({m})");
        last = m;
    }
    assert!(last > 0.5 * reference, "at room scale the bounce reaches half the path tracer's ({last})");
    for r in ["0.6", "2", "auto", "6"] {
        let m = mean_lind(&[&format!("radius={r}")]);
        println!("with the sky cameras, r_max {r}: mean L_ind {m:.5} ({:.0} %)", 100.0 * m / reference);
        assert!(
            m > 0.6 * reference && m < 1.2 * reference,
            "r_max {r}: with the sky cameras the bounce {m} should be near the path tracer's {reference}"
        );
    }
    assert_clean(&device);
}

/// The kept shadow maps (shadow_cache, on by default) are drawn again when the main
/// model turns: a renderer that turns it after its first frame shows what one built at
/// the new rotation without the cache shows, to the bit; and the turn does move the
/// shadows (the frames before and after differ).
#[test]
fn kept_shadow_maps_follow_a_turn_of_the_main_model() {
    let device = device();
    let scene = Scene::builtin().unwrap();
    let (w, h) = (160, 90);
    let mut turned = rendered(&device, &scene, &settings(&scene, &[]), w, h);
    let before = turned.read_target(ImageName::FINAL).unwrap();
    turned.set_main_rotation(90.0);
    turned.render().unwrap();
    turned.render().unwrap();
    let after = turned.read_target(ImageName::FINAL).unwrap();
    let uncached = settings(&scene, &["main_rotation=90", "shadow_cache=off"]);
    let fresh = rendered(&device, &scene, &uncached, w, h).read_target(ImageName::FINAL).unwrap();
    let largest = |a: &TargetPixels, b: &TargetPixels| {
        a.data.iter().zip(&b.data).map(|(x, y)| (x - y).abs()).fold(0.0f32, f32::max)
    };
    println!("turned vs built turned: {}; before vs after: {}", largest(&after, &fresh), largest(&before, &after));
    assert_eq!(largest(&after, &fresh), 0.0, "the kept maps were not drawn again after the turn");
    assert!(largest(&before, &after) > 0.05, "the turn should move the bunny and its shadows");
    drop(turned);
    assert_clean(&device);
}

/// The lights are points and their shadows hard: the shadow factors' blur
/// (`shadow_blur_radius`, 2 pixels: one half-sized texel each side) smooths the texels'
/// steps and spreads no penumbra. Measured on the half-sized factors of the defaults,
/// light 0 alone: texels the blur leaves between 5 % and 95 % shadowed, per texel on
/// either side of the raw result's edges (the wider the blur, the more of them per edge
/// texel; where the edge runs along a row or column the depth and normal weights and
/// the half-weighted end taps keep some texels past 95 %). Measured: 0.76 at the
/// default, 1.24 at the old 4 pixels (the DO blur's); the test allows 1.0 and asks the
/// old width to exceed it, so that it tells the two apart.
#[test]
fn the_shadow_blur_keeps_a_point_lights_shadow_hard() {
    let device = device();
    let scene = Scene::builtin().unwrap();
    let (w, h) = (480, 270);
    let band_per_edge = |extra: &[&str]| -> f64 {
        let cfg = [&["lights=0", "bounce=off"], extra].concat();
        let mut r = rendered(&device, &scene, &settings(&scene, &cfg), w, h);
        let raw = r.read_target(ImageName::SHADOW_RAW_HALF).unwrap();
        let blurred = r.read_target(ImageName::SHADOW_BLURRED_HALF).unwrap();
        let (tw, th, c) = (raw.width as i64, raw.height as i64, raw.channels as usize);
        let at = |img: &TargetPixels, x: i64, y: i64| img.data[(y * tw + x) as usize * c];
        let mut edges = 0usize;
        let mut between = 0usize;
        for y in 1..th - 1 {
            for x in 1..tw - 1 {
                let inside = at(&raw, x, y) >= 0.5;
                let neighbours = [(1, 0), (-1, 0), (0, 1), (0, -1)];
                if neighbours.iter().any(|(dx, dy)| (at(&raw, x + dx, y + dy) >= 0.5) != inside) {
                    edges += 1;
                }
                let b = at(&blurred, x, y);
                assert!(b.is_finite() && (0.0..=1.0).contains(&b), "a blurred factor {b}");
                if b > 0.05 && b < 0.95 {
                    between += 1;
                }
            }
        }
        assert!(edges > 100, "light 0's shadows have edges: {edges} texels");
        between as f64 / edges as f64
    };
    let default = band_per_edge(&[]);
    let old = band_per_edge(&["shadow_blur_radius=4"]);
    println!("blurred texels between lit and shadowed per edge texel: {default:.2} at 2 px, {old:.2} at 4 px");
    assert!(default < 1.0, "the shadow blur spreads a penumbra: {default:.2} texels per edge texel");
    assert!(old > 1.0, "the old width should spread more: {old:.2}");
    assert_clean(&device);
}
