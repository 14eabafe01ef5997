//! Numerical stability on stiff and extreme cases, headless on lavapipe with validation
//! on. For every case, every buffer of the frame is finite, visibility, occlusion and
//! shadow factors lie in [0, 1], and radiance is non-negative and below what the scene
//! can physically send.

mod common;

use std::path::Path;
use std::sync::Arc;

use common::*;
use glam::Vec3;
use ssdo::render::names::ImageName;
use ssdo::render::passes::temporal::{HISTORY_MOMENTS, RATIO_ACCUMULATED};
use ssdo::scene::{Mesh, Vertex};
use ssdo::vk::Device;
use ssdo::{Renderer, RendererOptions, Scene, Settings};

/// An upper bound on the radiance a Lambertian scene can send towards the eye: the sky's
/// brightest radiance, or albedo/π times the largest irradiance a surface can receive
/// (the whole sky plus every light at the nearest distance the shaders allow, 1e-4 of
/// the scene's size), tripled for the bounce (which adds at most twice the direct light
/// of the senders in view). Capped at the largest half float the buffers hold.
fn radiance_bound(scene: &Scene) -> f32 {
    let (lo, hi) = scene.bounds();
    let d_min = ((hi - lo).length() * 1e-4).max(1e-30);
    let sky = scene.sky.max_radiance();
    let lights: f32 = scene.lights.iter().map(|l| l.intensity.max_element() / (d_min * d_min)).sum();
    let albedo = scene.materials.iter().map(|m| m.albedo.max_element()).fold(0.0, f32::max);
    let specular = scene.materials.iter().map(|m| m.specular.max_element()).fold(0.0, f32::max);
    assert_eq!(specular, 0.0, "the bound holds for Lambertian scenes");
    (sky + 3.0 * albedo / std::f32::consts::PI * (std::f32::consts::PI * sky + lights)).min(65504.0)
}

/// Renders one frame and checks every buffer.
fn check(device: &Arc<Device>, label: &str, scene: &Scene, s: &Settings, w: u32, h: u32) {
    let mut r = Renderer::new(device.clone(), scene, s, w, h, RendererOptions::default())
        .unwrap_or_else(|e| panic!("{label}: {e}"));
    r.render().unwrap_or_else(|e| panic!("{label}: {e}"));
    check_buffers(label, scene, &mut r);
}

/// Checks every buffer of the frame `r` rendered last.
fn check_buffers(label: &str, scene: &Scene, r: &mut Renderer) {
    let bound = radiance_bound(scene);
    let mut checked = 0;
    for px in all_targets(r) {
        let name = px.target.name();
        assert!(px.all_finite(), "{label}: {name} has NaN or Inf");
        let (min, max) = px.data.iter().fold((f32::MAX, f32::MIN), |(a, b), v| (a.min(*v), b.max(*v)));
        match px.target {
            ImageName::LDIR_RAW => {
                assert!(px.data.chunks(4).all(|t| (0.0..=1.0).contains(&t[3])), "{label}: visibility outside [0, 1]");
                let top = px.data.chunks(4).map(|t| t[0].max(t[1]).max(t[2])).fold(0.0, f32::max);
                assert!(min >= 0.0 && top <= bound, "{label}: {name} in [{min}, {top}], bound {bound}");
            }
            ImageName::LIND_RAW
            | ImageName::LIND_BLURRED
            | ImageName::LDIFFUSE
            | ImageName::LSPECULAR
            | ImageName::LPBR
            | ImageName::FINAL => {
                assert!(min >= 0.0 && max <= bound.max(1.0), "{label}: {name} in [{min}, {max}], bound {bound}");
            }
            ImageName::SSAO_RAW
            | ImageName::SSAO_BLURRED
            | ImageName::SHADOW_RAW
            | ImageName::SHADOW_BLURRED
            | ImageName::DO_RATIO
            | ImageName::DO_RATIO_BLURRED => {
                assert!(min >= 0.0 && max <= 1.0, "{label}: {name} in [{min}, {max}], not in [0, 1]");
            }
            // GTAO: visibility in [0, pi/2] (a slice's arc before the blur averages the
            // slices), the bent normal a unit vector.
            ImageName::GTAO_RAW | ImageName::GTAO_RAW_HALF | ImageName::GTAO_BLURRED | ImageName::GTAO_BLURRED_HALF => {
                for t in px.data.chunks(4) {
                    assert!((0.0..=1.571).contains(&t[3]), "{label}: {name}'s visibility {}", t[3]);
                    let len = (t[0] * t[0] + t[1] * t[1] + t[2] * t[2]).sqrt();
                    assert!(len <= 1.01, "{label}: {name}'s bent normal of length {len}");
                }
            }
            // The accumulated DO ratio is a mean of ratios in [0, 1]; the moments' second
            // moment is a mean of squares of luminances in [0, 1], the variance -1
            // (unknown) or at least 0.
            RATIO_ACCUMULATED => {
                assert!(min >= 0.0 && max <= 1.0, "{label}: {name} in [{min}, {max}], not in [0, 1]");
            }
            HISTORY_MOMENTS => {
                for t in px.data.chunks(px.channels as usize) {
                    assert!((0.0..=1.0).contains(&t[0]), "{label}: {name}'s second moment {}", t[0]);
                    assert!(t[1] == -1.0 || t[1] >= 0.0, "{label}: {name}'s variance {}", t[1]);
                }
            }
            _ => {}
        }
        checked += 1;
    }
    assert!(checked >= 5, "{label}: only {checked} buffers");
}

fn settings_with(pairs: &[(&str, &str)]) -> Settings {
    let mut s = Settings::default();
    for (k, v) in pairs {
        s.set(k, v).unwrap();
    }
    s
}

fn scene(text: &str) -> Scene {
    Scene::from_toml_str(text, Path::new("extreme.toml")).unwrap()
}

/// A floor, a sphere resting on it and a cube of quads, one shadow-casting light, a sky.
fn basic(camera: &str, light: &str) -> String {
    format!(
        "{camera}\n[sky]\nradiance = 0.4\n{light}\n\
         [[quad]]\norigin = [-5, 0, 5]\nedge_u = [10, 0, 0]\nedge_v = [0, 0, -10]\nalbedo = 0.7\n\
         [[sphere]]\ncenter = [0, 1, 0]\nradius = 1\nalbedo = 0.6\n\
         [[sphere]]\ncenter = [2, 0.5, -1]\nradius = 0.5\nalbedo = [0.8, 0.2, 0.2]\n"
    )
}

const CAMERA: &str = "[camera]\neye = [0, 2, 6]\ntarget = [0, 0.5, 0]\n";
/// The stiff cameras several tests share: a depth range of 10⁹, the eye inside the
/// sphere, a view grazing the floor.
const NEAR_FAR: &str = "[camera]\neye = [0, 2, 6]\ntarget = [0, 0.5, 0]\nnear = 1e-4\nfar = 1e5\n";
const INSIDE: &str = "[camera]\neye = [0, 1, 0]\ntarget = [1, 1, 0]\n";
const GRAZING: &str = "[camera]\neye = [0, 0.001, 4.9]\ntarget = [0, 0.0, -5]\nnear = 1e-4\n";
const LIGHT: &str = "[[light]]\nposition = [2, 4, 2]\nintensity = 20\n";

#[test]
fn depth_precision_and_degenerate_viewpoints() {
    let device = device();
    let s = Settings::default();
    let cases = [
        ("near 1e-4 far 1e5", NEAR_FAR),
        ("camera inside the sphere", INSIDE),
        ("camera on the floor", "[camera]\neye = [0, 0, 4]\ntarget = [0, 0, 0]\n"),
        ("grazing view of the floor", GRAZING),
    ];
    for (label, camera) in cases {
        let sc = scene(&basic(camera, LIGHT));
        check(&device, label, &sc, &s, 96, 54);
    }
    assert_clean(&device);
}

/// Geometry 70,000 units away and 1 unit away in one frame: beyond 65,504 a half float
/// is Inf, and the normal target keeps a half-precision copy of the depth for the blurs
/// and the upsample. Every buffer stays finite, and the far wall, lit by the sky, is not
/// turned black (an Inf depth made the blur divide Inf by Inf there).
#[test]
fn geometry_beyond_the_half_float_range_stays_lit() {
    let device = device();
    let text = "[camera]\neye = [0, 0, 0]\ntarget = [0, 0, -1]\nnear = 0.05\nfar = 2e5\n[sky]\nradiance = 0.4\n\
        [[quad]]\norigin = [-1e5, -1e5, -7e4]\nedge_u = [2e5, 0, 0]\nedge_v = [0, 2e5, 0]\nalbedo = 0.5\n\
        [[sphere]]\ncenter = [0, 0, -1.5]\nradius = 0.5\nalbedo = 0.6\n";
    let sc = scene(text);
    for half in ["on", "off"] {
        let label = format!("geometry at 70,000 and at 1 unit, half_resolution={half}");
        let s = settings_with(&[("half_resolution", half)]);
        let mut r = Renderer::new(device.clone(), &sc, &s, 96, 54, RendererOptions::default()).unwrap();
        r.render().unwrap();
        check_buffers(&label, &sc, &mut r);
        let frame = r.read_target(ImageName::FINAL).unwrap();
        for (x, y) in [(2, 2), (93, 2), (2, 51), (93, 51)] {
            let t = frame.texel(x, y);
            let lum = (t[0] + t[1] + t[2]) / 3.0;
            assert!(lum > 0.02, "{label}: the far wall at ({x}, {y}) has radiance {lum}");
        }
    }
    assert_clean(&device);
}

/// Depth precision: two quads 1 mm apart facing the camera at 1,000 units, with near
/// at 0.001 and far at 2,000 (a ratio of 2·10⁶). With standard depth a 32-bit float
/// cannot tell them apart (the farther one, drawn last, showed through on every pixel
/// here); with reversed depth the nearer one covers every pixel.
#[test]
fn surfaces_a_millimetre_apart_at_a_thousand_units_are_resolved() {
    let device = device();
    let text = "[camera]\neye = [0, 0, 0]\ntarget = [0, 0, -1]\nnear = 0.001\nfar = 2000\n[sky]\nradiance = 1\n\
        [[quad]]\norigin = [-2000, -2000, -1000]\nedge_u = [4000, 0, 0]\nedge_v = [0, 4000, 0]\nalbedo = [0.8, 0.1, 0.1]\n\
        [[quad]]\norigin = [-2000, -2000, -1000.001]\nedge_u = [4000, 0, 0]\nedge_v = [0, 4000, 0]\nalbedo = [0.1, 0.8, 0.1]\n";
    let sc = scene(text);
    for mode in ["ssdo", "pbr"] {
        let mut r =
            Renderer::new(device.clone(), &sc, &settings_with(&[("mode", mode)]), 160, 90, RendererOptions::default())
                .unwrap();
        r.render().unwrap();
        let albedo = r.read_target(ImageName::ALBEDO).unwrap();
        let far_shows = albedo.data.chunks(4).filter(|t| t[1] > t[0]).count();
        assert_eq!(far_shows, 0, "mode={mode}: the farther quad shows through on {far_shows} of {} pixels", 160 * 90);
    }
    assert_clean(&device);
}

/// A labelled case: the camera's table, settings on top of `mode=gtao`, the size.
type StiffCase<'a> = (&'a str, &'a str, &'a [(&'a str, &'a str)], (u32, u32));

/// GTAO on the stiff cases: depth range, the camera in and on geometry, a grazing view,
/// radii from 1e-5 to 1e3, every quality preset, one pixel and a thin frame, both
/// resolutions.
#[test]
fn gtao_stays_finite_on_stiff_cases() {
    let device = device();
    let cases: [StiffCase; 8] = [
        ("gtao, near 1e-4 far 1e5", NEAR_FAR, &[], (96, 54)),
        ("gtao, camera inside the sphere", INSIDE, &[], (96, 54)),
        ("gtao, grazing view", GRAZING, &[("half_resolution", "off")], (96, 54)),
        ("gtao, radius 1e-5", CAMERA, &[("radius", "1e-5")], (96, 54)),
        ("gtao, radius 1e3", CAMERA, &[("radius", "1e3"), ("gtao_quality", "ultra")], (96, 54)),
        (
            "gtao, low, thick, multibounce",
            CAMERA,
            &[("gtao_quality", "low"), ("gtao_thickness", "4"), ("gtao_multibounce", "on")],
            (96, 54),
        ),
        ("gtao, one pixel", CAMERA, &[], (1, 1)),
        ("gtao, a thin frame", CAMERA, &[("blur", "off")], (257, 3)),
    ];
    for (label, camera, extra, (w, h)) in cases {
        let sc = scene(&basic(camera, LIGHT));
        let mut pairs = vec![("mode", "gtao")];
        pairs.extend_from_slice(extra);
        check(&device, label, &sc, &settings_with(&pairs), w, h);
    }
    assert_clean(&device);
}

#[test]
fn radius_and_sample_count_extremes() {
    let device = device();
    let sc = scene(&basic(CAMERA, LIGHT));
    let max_layers = device.max_array_layers().min(ssdo::settings::MAX_SAMPLES);
    // The largest PHIxTHETA within the layer limit.
    let theta = 64.min(max_layers);
    let phi = max_layers / theta;
    let big = format!("samples={phi}x{theta}");
    for (label, sets) in [
        ("radius 1e-5", vec!["radius=1e-5"]),
        ("radius 1e3", vec!["radius=1e3"]),
        ("samples 1x1", vec!["samples=1x1"]),
        ("samples at the layer limit", vec![big.as_str(), "shadows=off"]),
        ("ssao radius 1e-5", vec!["mode=ssao", "radius=1e-5"]),
        ("ssao radius 1e3", vec!["mode=ssao", "radius=1e3"]),
    ] {
        let s = settings(&sc, &sets);
        check(&device, label, &sc, &s, 64, 36);
    }
    assert_clean(&device);
}

#[test]
fn window_sizes_from_one_pixel_to_4096() {
    let device = device();
    let sc = scene(&basic(CAMERA, LIGHT));
    let s = settings(&sc, &["samples=2x2", "shadow_map_size=64"]);
    check(&device, "1x1", &sc, &s, 1, 1);
    check(&device, "3x1", &sc, &s, 3, 1);
    // The longest side the device allows (4096 on lavapipe) along each axis in turn: a
    // frame one pixel thin reaches every per-axis limit (image extents, the pyramid's
    // levels, the guard band, the tile) that a square frame of that side would, at a
    // 4096th of its cost.
    let side = 4096.min(device.max_image_dimension_2d());
    for (w, h) in [(side, 1), (1, side), (side, 8)] {
        let mut r = Renderer::new(device.clone(), &sc, &s, w, h, RendererOptions::default()).unwrap();
        r.render().unwrap();
        // The DO pass's L_dir (half-sized at the defaults) and the frame.
        for t in [ImageName::LDIR_HALF, ImageName::FINAL] {
            let px = r.read_target(t).unwrap();
            assert!(px.all_finite(), "{w}x{h}: {} has NaN or Inf", t.name());
        }
    }
    assert_clean(&device);
}

/// Temporal accumulation on the stiff cases: 8 frames at rest (the guided blur with
/// variances known), then one frame of a moved camera (reprojection, clamp, the moments
/// moved with the mean), each checked as one frame is, and the accumulated ratio and
/// the moments in their ranges.
#[test]
fn accumulation_stays_finite_on_stiff_cases() {
    let device = device();
    let bright = "[[light]]\nposition = [2, 4, 2]\nintensity = 1e6\n";
    for (label, camera, light, sets) in [
        ("accumulated, near 1e-4 far 1e5", NEAR_FAR, LIGHT, vec![]),
        ("accumulated, grazing view of the floor", GRAZING, LIGHT, vec![]),
        ("accumulated, radius 1e-5", CAMERA, LIGHT, vec!["radius=1e-5"]),
        ("accumulated, radius 1e3, samples 1x1", CAMERA, LIGHT, vec!["radius=1e3", "samples=1x1"]),
        ("accumulated, light intensity 1e6", CAMERA, bright, vec![]),
    ] {
        let sc = scene(&basic(camera, light));
        let mut sets = sets;
        sets.push("accumulate=8");
        let s = settings(&sc, &sets);
        let mut r = Renderer::new(device.clone(), &sc, &s, 64, 36, RendererOptions::default())
            .unwrap_or_else(|e| panic!("{label}: {e}"));
        r.restart_history();
        for _ in 0..8 {
            r.render().unwrap_or_else(|e| panic!("{label}: {e}"));
        }
        check_buffers(&format!("{label}, at rest"), &sc, &mut r);
        let mut camera = *r.camera();
        camera.eye += Vec3::new(0.05, 0.02, 0.0);
        r.set_camera(camera);
        r.render().unwrap_or_else(|e| panic!("{label}: {e}"));
        check_buffers(&format!("{label}, moved"), &sc, &mut r);
    }
    assert_clean(&device);
}

#[test]
fn lights_on_surfaces_and_extreme_intensities() {
    let device = device();
    let s = Settings::default();
    for (label, light) in [
        ("light on the floor", "[[light]]\nposition = [1.5, 0, 1.5]\nintensity = 20\n"),
        ("light on the sphere", "[[light]]\nposition = [0, 2, 0]\nintensity = 20\n"),
        ("light intensity 0", "[[light]]\nposition = [2, 4, 2]\nintensity = 0\n"),
        ("light intensity 1e6", "[[light]]\nposition = [2, 4, 2]\nintensity = 1e6\n"),
    ] {
        let sc = scene(&basic(CAMERA, light));
        check(&device, label, &sc, &s, 96, 54);
    }
    assert_clean(&device);
}

#[test]
fn degenerate_geometry_renders_finite() {
    let device = device();
    let dir = std::env::temp_dir().join(format!("ssdo-degenerate-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // Zero-area triangles, duplicate vertices, a zero-length and a missing normal.
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 1 0\nv 2 2 2\nv 2 2 2\nv 2 2 2\n\
               vn 0 0 0\nvn 0 0 1\n\
               f 1//1 2//1 3//1\nf 3//2 4//2 1//2\nf 5 6 7\nf 1 1 1\nf 2 3 4\n";
    std::fs::write(dir.join("degenerate.obj"), obj).unwrap();
    let text = format!(
        "{CAMERA}[sky]\nradiance = 0.5\n{LIGHT}[[mesh]]\nobj = \"degenerate.obj\"\n\
         [[quad]]\norigin = [-5, 0, 5]\nedge_u = [10, 0, 0]\nedge_v = [0, 0, -10]\nalbedo = 0.7\n"
    );
    let sc = Scene::from_toml_str(&text, &dir.join("scene.toml")).unwrap();
    for m in &sc.meshes {
        for v in &m.vertices {
            let n = Vec3::from(v.normal);
            assert!(n.is_finite() && (n.length() - 1.0).abs() < 1e-3, "{}: normal {n:?}", m.name);
        }
    }
    check(&device, "degenerate triangles", &sc, &Settings::default(), 96, 54);
    assert_clean(&device);
}

/// Ten million triangles, made here: either it renders, or it fails with a clear
/// out-of-memory message (never a crash).
#[test]
fn ten_million_triangles_render_or_fail_cleanly() {
    let device = device();
    let mut sc = scene(&basic(CAMERA, LIGHT));
    let side = 2237u32; // 2 * 2236^2 = 10.0 million triangles
    let mut vertices = Vec::with_capacity((side * side) as usize);
    for j in 0..side {
        for i in 0..side {
            let (x, z) = (i as f32 / (side - 1) as f32 * 4.0 - 2.0, j as f32 / (side - 1) as f32 * 4.0 - 2.0);
            let y = 0.05 * (x * 7.0).sin() * (z * 5.0).cos() + 0.06;
            vertices.push(Vertex { position: [x, y, z], normal: [0.0, 1.0, 0.0], uv: [0.0, 0.0], tangent: [0.0; 4] });
        }
    }
    let mut indices = Vec::with_capacity(((side - 1) * (side - 1) * 6) as usize);
    for j in 0..side - 1 {
        for i in 0..side - 1 {
            let a = j * side + i;
            indices.extend_from_slice(&[a, a + side, a + 1, a + 1, a + side, a + side + 1]);
        }
    }
    ssdo::scene::fill_missing_normals(&mut vertices, &indices, false);
    let material = sc.meshes[0].material;
    sc.meshes.push(Mesh {
        name: "ten million".into(),
        vertices,
        indices,
        material,
        transform: glam::Mat4::IDENTITY,
        main: false,
    });
    assert!(sc.triangle_count() >= 10_000_000, "{}", sc.triangle_count());
    let s = settings(&sc, &["shadows=off", "samples=2x2"]);
    match Renderer::new(device.clone(), &sc, &s, 64, 36, RendererOptions::default()) {
        Ok(mut r) => {
            r.render().unwrap();
            assert!(r.read_target(ImageName::FINAL).unwrap().all_finite());
            eprintln!("{} triangles: rendered", sc.triangle_count());
        }
        Err(e) => {
            let msg = e.to_string();
            eprintln!("{} triangles: refused: {msg}", sc.triangle_count());
            assert!(msg.contains("GPU memory") || msg.contains("memory"), "a clear message: {msg}");
        }
    }
    assert_clean(&device);
}

#[test]
fn huge_sky_texels_are_clamped_with_a_message() {
    setup();
    let dir = std::env::temp_dir().join(format!("ssdo-hdr-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // A 4x2 Radiance file in flat RGBE; one texel with exponent 255 (about 1.7e38, far
    // beyond a half float) and the rest a plain grey.
    let mut hdr = b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 2 +X 4\n".to_vec();
    for i in 0..8 {
        hdr.extend_from_slice(if i == 5 { &[255, 255, 255, 255] } else { &[128, 128, 128, 129] });
    }
    std::fs::write(dir.join("sky.hdr"), &hdr).unwrap();
    let text = format!("{CAMERA}[sky]\nmap = \"sky.hdr\"\n[[sphere]]\ncenter = [0, 1, 0]\nradius = 1\n");
    std::fs::write(dir.join("scene.toml"), text).unwrap();
    let out = dir.join("out.png");
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_ssdo"))
        .args(["render", dir.join("scene.toml").to_str().unwrap(), "-o", out.to_str().unwrap(), "--size", "64x36"])
        .env("SSDO_VALIDATION", "1")
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{text}");
    assert!(text.contains("sky.hdr") && text.contains("clamped"), "a message names the file: {text}");
    // The map itself is clamped: every texel finite and at most the half-float maximum.
    let sc = Scene::load(&dir.join("scene.toml")).unwrap();
    assert!(sc.sky.max_radiance() <= ssdo::scene::MAX_SKY_RADIANCE);
    let device = device();
    check(&device, "clamped sky map", &sc, &Settings::default(), 64, 36);
    assert_clean(&device);
}

/// At exit, the validation layer reports no object left undestroyed.
#[test]
fn nothing_leaks_at_exit() {
    let device = device();
    let log = device.validation_log();
    let sc = scene(&basic(CAMERA, LIGHT));
    for mode in ["ssdo", "ssao", "pbr"] {
        let mut r = Renderer::new(
            device.clone(),
            &sc,
            &settings(&sc, &[&format!("mode={mode}")]),
            64,
            36,
            RendererOptions::default(),
        )
        .unwrap();
        r.render().unwrap();
        r.set_settings(&settings(&sc, &["blur=off", "bounce=off"])).unwrap();
        r.render().unwrap();
        r.resize(50, 20).unwrap();
        r.render().unwrap();
        let _ = r.read_target(ImageName::FINAL).unwrap();
    }
    assert_eq!(Arc::strong_count(&device), 1, "every object has given its device back");
    drop(device);
    let errors = log.errors();
    assert!(errors.is_empty(), "validation at device and instance destruction:\n{}", errors.join("\n"));
}
