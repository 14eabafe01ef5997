//! glTF 2.0 scenes, on lavapipe with validation and synchronization validation on. The
//! tests write their glTF files (tests/common/gltf_writer.rs).

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::gltf_writer::GltfWriter;
use common::*;
use glam::Vec3;
use serde_json::json;
use ssdo::render::names::ImageName;
use ssdo::Scene;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ssdo-gltf-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A quad o, o+u, o+u+v, o+v (facing u × v) as four corners.
fn quad(o: [f32; 3], u: [f32; 3], v: [f32; 3]) -> [[f32; 3]; 4] {
    let add = |a: [f32; 3], b: [f32; 3]| [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
    [o, add(o, u), add(add(o, u), v), add(o, v)]
}

/// One object of the room: name, material, quads.
type RoomObject = (&'static str, &'static str, Vec<[[f32; 3]; 4]>);

/// The room: a Cornell-like box open towards +z, with a block.
fn room() -> Vec<RoomObject> {
    let s = 5.5;
    let (x0, x1, y1, z0, z1) = (3.5, 5.0, 1.5, -3.5, -2.0);
    let (w, h, d) = (x1 - x0, y1, z1 - z0);
    vec![
        ("floor", "white", vec![quad([0.0, 0.0, 0.0], [s, 0.0, 0.0], [0.0, 0.0, -s])]),
        ("ceiling", "white", vec![quad([0.0, s, 0.0], [0.0, 0.0, -s], [s, 0.0, 0.0])]),
        ("back_wall", "white", vec![quad([0.0, 0.0, -s], [s, 0.0, 0.0], [0.0, s, 0.0])]),
        ("red_wall", "red", vec![quad([0.0, 0.0, 0.0], [0.0, 0.0, -s], [0.0, s, 0.0])]),
        ("green_wall", "green", vec![quad([s, 0.0, 0.0], [0.0, s, 0.0], [0.0, 0.0, -s])]),
        (
            "block",
            "white",
            vec![
                quad([x0, y1, z1], [w, 0.0, 0.0], [0.0, 0.0, -d]),
                quad([x0, 0.0, z1], [w, 0.0, 0.0], [0.0, h, 0.0]),
                quad([x1, 0.0, z0], [-w, 0.0, 0.0], [0.0, h, 0.0]),
                quad([x0, 0.0, z0], [0.0, 0.0, d], [0.0, h, 0.0]),
                quad([x1, 0.0, z1], [0.0, 0.0, -d], [0.0, h, 0.0]),
            ],
        ),
    ]
}

const ALBEDO: [(&str, [f32; 3]); 3] =
    [("white", [0.73, 0.73, 0.73]), ("red", [0.63, 0.065, 0.05]), ("green", [0.14, 0.45, 0.091])];
/// glTF roughness 0.8 is GGX α = 0.64; MTL Ns = 2/α² − 2 gives the same α.
const ROUGHNESS: f32 = 0.8;
const NS: f32 = 2.882_812_5;
const EYE: [f32; 3] = [2.75, 2.75, 7.0];
const LIGHT: [f32; 3] = [2.75, 5.0, -2.75];

/// Writes the room as room.gltf + room.bin, as room.obj + room.mtl, and two scene
/// files with the same camera, light and sky: one naming the OBJ, one the glTF.
fn write_room(dir: &Path) {
    let mut g = GltfWriter::new();
    let materials: Vec<usize> =
        ALBEDO.iter().map(|(name, a)| g.material(name, [a[0], a[1], a[2], 1.0], 0.0, ROUGHNESS, None)).collect();
    let mut obj = String::from("mtllib room.mtl\n");
    for (name, material, quads) in room() {
        let positions: Vec<[f32; 3]> = quads.iter().flatten().copied().collect();
        let indices: Vec<u16> = (0..quads.len() as u16).flat_map(|q| [0, 1, 2, 0, 2, 3].map(|i| q * 4 + i)).collect();
        let m = materials[ALBEDO.iter().position(|(n, _)| *n == material).unwrap()];
        let mesh = g.mesh(name, &positions, None, None, &indices, m);
        g.node(json!({"name": name, "mesh": mesh}), true);
        obj.push_str(&format!("o {name}\nusemtl {material}\n"));
        for q in &quads {
            for p in q {
                obj.push_str(&format!("v {} {} {}\n", p[0], p[1], p[2]));
            }
            obj.push_str("f -4 -3 -2 -1\n");
        }
    }
    let cam = g.camera(40f32.to_radians(), 0.05, 40.0);
    g.node(json!({"name": "camera", "camera": cam, "translation": EYE}), true);
    let light = g.light("lamp", "point", [1.0, 1.0, 1.0], 15.0);
    g.node(
        json!({"name": "lamp", "translation": LIGHT, "extensions": {"KHR_lights_punctual": {"light": light}}}),
        true,
    );
    std::fs::write(dir.join("room.gltf"), g.gltf_json("room.bin")).unwrap();
    std::fs::write(dir.join("room.bin"), g.bin()).unwrap();
    std::fs::write(dir.join("room.glb"), g.glb()).unwrap();
    std::fs::write(dir.join("room.obj"), obj).unwrap();
    let mtl: String = ALBEDO
        .iter()
        .map(|(n, a)| format!("newmtl {n}\nKd {} {} {}\nKs 0.04 0.04 0.04\nNs {NS}\n", a[0], a[1], a[2]))
        .collect();
    std::fs::write(dir.join("room.mtl"), mtl).unwrap();
    let scene = |mesh: &str| {
        format!(
            "[camera]\neye = {EYE:?}\ntarget = [2.75, 2.75, 0.0]\nfov_y = 40\nnear = 0.05\nfar = 40\n\
             [sky]\nradiance = 0.6\n[[light]]\nposition = {LIGHT:?}\nintensity = 15\n[[mesh]]\n{mesh}\n"
        )
    };
    std::fs::write(dir.join("room_obj.toml"), scene("obj = \"room.obj\"")).unwrap();
    std::fs::write(dir.join("room_gltf.toml"), scene("gltf = \"room.gltf\"")).unwrap();
}

/// A Cornell-like room as glTF renders the same image as the equivalent TOML scene of
/// OBJ meshes (within 1/255), whether the glTF is loaded bare (its camera and light),
/// as a .glb, or named by a scene file's [[mesh]].
#[test]
fn a_gltf_room_renders_as_the_equivalent_toml_scene() {
    let dir = scratch("room");
    write_room(&dir);
    let device = device();
    let reference = Scene::load(&dir.join("room_obj.toml")).unwrap();
    let (w, h) = (240, 135);
    let picture = |scene: &Scene| {
        // Without the sky cameras: their test of each direction is binary, and the
        // formats' last-bit differences in the bounds they frame flip single samples.
        let mut r = rendered(&device, scene, &settings(scene, &["radius=0.6", "sky_visibility=off"]), w, h);
        r.read_display().unwrap()
    };
    let expected = picture(&reference);
    for file in ["room.gltf", "room.glb", "room_gltf.toml"] {
        let scene = Scene::load(&dir.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert_eq!(scene.meshes.len(), 6, "{file}");
        assert_eq!(scene.lights.len(), 1, "{file}");
        assert!((scene.lights[0].position - Vec3::from(LIGHT)).length() < 1e-6, "{file}: light position");
        assert_eq!(scene.lights[0].intensity, Vec3::splat(15.0), "{file}: candela taken as W/sr");
        assert!((scene.camera.eye - Vec3::from(EYE)).length() < 1e-6, "{file}: camera eye");
        let forward = (scene.camera.target - scene.camera.eye).normalize();
        assert!(forward.dot(-Vec3::Z) > 0.999_999, "{file}: the camera looks down -z: {forward}");
        assert!((scene.camera.fov_y_deg - 40.0).abs() < 1e-3 && scene.camera.far == 40.0, "{file}");
        let white = scene.materials.iter().find(|m| m.name == "white").expect("the white material");
        assert!((white.albedo - Vec3::splat(0.73)).length() < 1e-6 && white.specular == Vec3::splat(0.04));
        assert!((white.roughness - 0.64).abs() < 1e-6, "α = roughness²: {}", white.roughness);
        let got = picture(&scene);
        let worst =
            got.as_raw().iter().zip(expected.as_raw()).map(|(a, b)| (*a as i32 - *b as i32).abs()).max().unwrap();
        let differing = got.as_raw().iter().zip(expected.as_raw()).filter(|(a, b)| a != b).count();
        println!("{file}: largest difference {worst}/255 ({differing} channel values differ)");
        assert!(worst <= 1, "{file}: differs from the OBJ scene by {worst}/255");
    }
    assert_clean(&device);
}

/// A 2×2 checker PNG: red, blue / blue, red.
fn checker_png() -> Vec<u8> {
    let mut img = image::RgbaImage::new(2, 2);
    for (x, y, p) in img.enumerate_pixels_mut() {
        *p = if (x + y) % 2 == 0 { image::Rgba([230, 20, 20, 255]) } else { image::Rgba([20, 20, 230, 255]) };
    }
    let mut bytes = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png).unwrap();
    bytes
}

/// A floor with a base-colour texture, a coloured point light and a camera looking down
/// at 45°: each is used.
fn textured_floor() -> GltfWriter {
    let mut g = GltfWriter::new();
    let texture = g.texture_png(&checker_png());
    let material = g.material("checker", [1.0, 1.0, 1.0, 1.0], 0.0, 0.5, Some(texture));
    let corners = quad([-2.0, 0.0, 2.0], [4.0, 0.0, 0.0], [0.0, 0.0, -4.0]);
    let normals = [[0.0, 1.0, 0.0]; 4];
    let uvs = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let mesh = g.mesh("floor", &corners, Some(&normals), Some(&uvs), &[0, 1, 2, 0, 2, 3], material);
    g.node(json!({"name": "floor", "mesh": mesh}), true);
    let cam = g.camera(50f32.to_radians(), 0.05, 30.0);
    let s = (22.5f32).to_radians().sin();
    let c = (22.5f32).to_radians().cos();
    // The camera sits in a parent node that moves it; the child turns it 45° down.
    let child = g.node(json!({"name": "camera", "camera": cam, "rotation": [-s, 0.0, 0.0, c]}), false);
    g.node(json!({"name": "rig", "translation": [0.0, 3.0, 3.0], "children": [child]}), true);
    let light = g.light("warm", "point", [1.0, 0.5, 0.25], 8.0);
    g.node(json!({"name": "warm", "translation": [1.0, 2.0, 0.0], "extensions": {"KHR_lights_punctual": {"light": light}}}), true);
    g
}

#[test]
fn a_gltf_texture_light_and_camera_are_used() {
    let dir = scratch("textured");
    let g = textured_floor();
    std::fs::write(dir.join("floor.gltf"), g.gltf_embedded()).unwrap();
    let scene = Scene::load(&dir.join("floor.gltf")).unwrap();
    assert!((scene.camera.eye - Vec3::new(0.0, 3.0, 3.0)).length() < 1e-5, "eye {}", scene.camera.eye);
    let forward = (scene.camera.target - scene.camera.eye).normalize();
    assert!(forward.dot(Vec3::new(0.0, -1.0, -1.0).normalize()) > 0.9999, "forward {forward}");
    assert!((scene.camera.fov_y_deg - 50.0).abs() < 1e-3);
    assert_eq!(scene.lights.len(), 1);
    assert_eq!(scene.lights[0].intensity, Vec3::new(8.0, 4.0, 2.0), "colour × intensity");
    assert!((scene.lights[0].position - Vec3::new(1.0, 2.0, 0.0)).length() < 1e-6);
    assert_eq!(scene.textures.len(), 1);
    assert_eq!(scene.materials[scene.meshes[0].material].texture, Some(0));

    let device = device();
    let (w, h) = (160, 90);
    let mut lit = rendered(&device, &scene, &settings(&scene, &[]), w, h);
    let albedo = lit.read_target(ImageName::ALBEDO).unwrap();
    let final_lit = lit.read_target(ImageName::FINAL).unwrap();
    let floor = region(&world_positions(&mut lit), |p| p.y.abs() < 1e-3);
    assert!(count(&floor) > (w * h / 3) as usize, "the floor fills much of the view: {} px", count(&floor));
    let share = |pred: &dyn Fn(&[f32]) -> bool| {
        floor.iter().enumerate().filter(|(i, on)| **on && pred(albedo.texel(*i as u32 % w, *i as u32 / w))).count()
            as f32
            / count(&floor) as f32
    };
    let red = share(&|t| t[0] > 2.0 * t[2]);
    let blue = share(&|t| t[2] > 2.0 * t[0]);
    println!("albedo: {red:.2} of the floor red, {blue:.2} blue");
    assert!(red > 0.1 && blue > 0.1, "the checker texture shows: red {red}, blue {blue}");
    // glTF textures repeat: at the quad's front edge (v = 0) the filter blends the first
    // row with the last (red with blue), where clamping would keep the first row's red.
    let positions = world_positions(&mut lit);
    let edge = Vec3::new(-1.0, 0.0, 1.97);
    let (nearest, d) = positions
        .iter()
        .enumerate()
        .filter_map(|(i, p)| p.map(|p| (i, (p - edge).length())))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap();
    let t = albedo.texel(nearest as u32 % w, nearest as u32 / w);
    println!("albedo at the front edge ({d:.3} from it): {t:?}");
    assert!(d < 0.1, "the front edge is in view ({d})");
    assert!(t[2] > 0.4 * t[0], "wrapped in v: red and blue blend at the edge ({t:?})");
    let mut dark = rendered(&device, &scene, &settings(&scene, &["lights=none"]), w, h);
    let final_dark = dark.read_target(ImageName::FINAL).unwrap();
    let gain = mean_over(&final_lit, &floor, |t| t[0]) - mean_over(&final_dark, &floor, |t| t[0]);
    let gain_blue = mean_over(&final_lit, &floor, |t| t[2]) - mean_over(&final_dark, &floor, |t| t[2]);
    println!("the light adds {gain:.4} red and {gain_blue:.4} blue radiance");
    assert!(gain > 0.01, "the light lights the floor ({gain})");

    // The same document as .glb: the same scene and picture.
    std::fs::write(dir.join("floor.glb"), g.glb()).unwrap();
    let glb = Scene::load(&dir.join("floor.glb")).unwrap();
    assert_eq!(glb.meshes[0].vertices, scene.meshes[0].vertices);
    assert_eq!(glb.meshes[0].indices, scene.meshes[0].indices);
    assert_eq!(glb.textures[0].rgba, scene.textures[0].rgba);
    let mut r = rendered(&device, &glb, &settings(&glb, &[]), w, h);
    assert_eq!(r.read_display().unwrap(), lit.read_display().unwrap(), ".glb and .gltf render alike");
    drop((lit, dark, r));
    assert_clean(&device);
}

/// `ssdo passes` and `ssdo render` take a glTF file like any scene.
#[test]
fn the_command_line_takes_gltf_files() {
    common::setup();
    let dir = scratch("cli");
    std::fs::write(dir.join("floor.gltf"), textured_floor().gltf_embedded()).unwrap();
    let gltf = dir.join("floor.gltf");
    let o = Command::new(env!("CARGO_BIN_EXE_ssdo")).args(["passes", gltf.to_str().unwrap()]).output().unwrap();
    let text = String::from_utf8_lossy(&o.stdout).to_string() + &String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{text}");
    for pass in ["gbuffer", "shadow_map", "ssdo", "accumulate"] {
        assert!(text.lines().any(|l| l.contains(&format!(". {pass}"))), "{pass} missing:\n{text}");
    }
    let png = dir.join("floor.png");
    let o = Command::new(env!("CARGO_BIN_EXE_ssdo"))
        .args(["render", gltf.to_str().unwrap(), "-o", png.to_str().unwrap(), "--size", "64x36"])
        .env("SSDO_VALIDATION", "1")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(image::open(&png).unwrap().to_rgba8().dimensions(), (64, 36));
}

/// Without a camera or lights a glTF is framed and lit as a bare OBJ; a point light
/// beyond the fourth casts no shadow; sparse, out-of-range and unsupported data fail
/// with messages naming the file (more cases in tests/bad_input/).
#[test]
fn gltf_without_camera_is_framed_and_broken_files_are_refused() {
    let dir = scratch("framed");
    let mut g = GltfWriter::new();
    let m = g.material("grey", [0.5, 0.5, 0.5, 1.0], 1.0, 1.0, None);
    let mesh = g.mesh("tri", &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], None, None, &[0, 1, 2], m);
    g.node(json!({"mesh": mesh, "scale": [2.0, 2.0, 2.0]}), true);
    std::fs::write(dir.join("tri.gltf"), g.gltf_embedded()).unwrap();
    let scene = Scene::load(&dir.join("tri.gltf")).unwrap();
    assert_eq!(scene.lights.len(), 1, "the key light of a bare model");
    assert!(scene.camera.check().is_ok());
    let metal = &scene.materials[scene.meshes[0].material];
    assert_eq!(metal.albedo, Vec3::ZERO, "a metal has no diffuse albedo");
    assert_eq!(metal.specular, Vec3::splat(0.5), "a metal's F0 is its base colour");
    let (lo, hi) = scene.bounds();
    assert_eq!((lo, hi), (Vec3::ZERO, Vec3::new(2.0, 2.0, 0.0)), "the node's scale places the mesh");

    for k in 0..5 {
        let l = g.light(&format!("l{k}"), "point", [1.0; 3], 1.0);
        g.node(json!({"translation": [k as f32, 3.0, 1.0], "extensions": {"KHR_lights_punctual": {"light": l}}}), true);
    }
    std::fs::write(dir.join("lights.gltf"), g.gltf_embedded()).unwrap();
    let scene = Scene::load(&dir.join("lights.gltf")).unwrap();
    let casting: Vec<bool> = scene.lights.iter().map(|l| l.casts_shadows).collect();
    assert_eq!(casting, [true, true, true, true, false]);

    let mut bad = GltfWriter::new();
    let m = bad.material("grey", [0.5; 4], 0.0, 1.0, None);
    let mesh = bad.mesh("tri", &[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], None, None, &[0, 1, 2], m);
    bad.node(json!({"mesh": mesh}), true);
    bad.extra.insert("extensionsRequired".into(), json!(["KHR_draco_mesh_compression"]));
    bad.extra.insert("extensionsUsed".into(), json!(["KHR_draco_mesh_compression"]));
    std::fs::write(dir.join("draco.gltf"), bad.gltf_embedded()).unwrap();
    let e = Scene::load(&dir.join("draco.gltf")).expect_err("refused").to_string();
    assert!(e.contains("draco.gltf") && e.contains("requires the extension KHR_draco_mesh_compression"), "{e}");
}
