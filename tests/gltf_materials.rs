//! glTF materials that real models use: alpha cut-outs (`alphaMode: MASK`) in the
//! G-buffer and the depth passes, normal textures (with the file's tangents or
//! MikkTSpace's), and metallic-roughness read per texel. On lavapipe with validation and
//! synchronization validation on; the tests write their glTF files
//! (tests/common/gltf_writer.rs).

mod common;

use std::path::PathBuf;

use common::gltf_writer::GltfWriter;
use common::*;
use glam::Vec3;
use serde_json::json;
use ssdo::render::names::ImageName;
use ssdo::Scene;

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ssdo-gltf-materials-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A quad o, o+u, o+u+v, o+v (facing u × v) as four corners.
fn quad(o: [f32; 3], u: [f32; 3], v: [f32; 3]) -> [[f32; 3]; 4] {
    let add = |a: [f32; 3], b: [f32; 3]| [a[0] + b[0], a[1] + b[1], a[2] + b[2]];
    [o, add(o, u), add(add(o, u), v), add(o, v)]
}

const UVS: [[f32; 2]; 4] = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
const TWO_TRIANGLES: [u16; 6] = [0, 1, 2, 0, 2, 3];

/// An 8×1 PNG whose left four texels are `left` and right four `right` (RGBA8).
fn halves_png(left: [u8; 4], right: [u8; 4]) -> Vec<u8> {
    let mut img = image::RgbaImage::new(8, 1);
    for (x, _, p) in img.enumerate_pixels_mut() {
        *p = image::Rgba(if x < 4 { left } else { right });
    }
    let mut bytes = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png).unwrap();
    bytes
}

/// A 1×1 PNG of one texel.
fn texel_png(rgba: [u8; 4]) -> Vec<u8> {
    let img = image::RgbaImage::from_pixel(1, 1, image::Rgba(rgba));
    let mut bytes = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png).unwrap();
    bytes
}

/// A camera at `eye` looking 45° down towards -z, and its node.
fn camera_looking_down(g: &mut GltfWriter, eye: [f32; 3]) {
    let cam = g.camera(50f32.to_radians(), 0.05, 30.0);
    let (s, c) = (22.5f32.to_radians().sin(), 22.5f32.to_radians().cos());
    g.node(json!({"name": "camera", "camera": cam, "translation": eye, "rotation": [-s, 0.0, 0.0, c]}), true);
}

/// A white floor 6 × 6 at y = 0 facing up.
fn floor(g: &mut GltfWriter) {
    let white = g.material("white", [0.8, 0.8, 0.8, 1.0], 0.0, 1.0, None);
    let corners = quad([-3.0, 0.0, 3.0], [6.0, 0.0, 0.0], [0.0, 0.0, -6.0]);
    let mesh = g.mesh("floor", &corners, Some(&[[0.0, 1.0, 0.0]; 4]), Some(&UVS), &TWO_TRIANGLES, white);
    g.node(json!({"name": "floor", "mesh": mesh}), true);
}

fn load(dir: &std::path::Path, g: &GltfWriter, name: &str) -> Scene {
    let path = dir.join(name);
    std::fs::write(&path, g.gltf_embedded()).unwrap();
    Scene::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// A card 2 × 2 at y = 1 over a floor, lit by a shadowed point light straight above it.
/// The card's texture is transparent on its left half (x < 0) and opaque on its right;
/// its material is MASK at 0.5. Only the right half is seen, and only the right half
/// casts a shadow: the floor below the left half (x from -1.5 to 0 once projected from
/// the light) is lit. Drawn as an opaque card (the cut-out left out of the shadow map),
/// the whole square from -1.5 to 1.5 would be in shadow.
#[test]
fn a_masked_card_is_seen_and_casts_its_shadow_only_where_it_is_opaque() {
    let dir = scratch("masked");
    let mut g = GltfWriter::new();
    floor(&mut g);
    let texture = g.texture_png(&halves_png([255, 255, 255, 0], [255, 255, 255, 255]));
    let card_material = g.material_json(json!({
        "name": "card",
        "alphaMode": "MASK",
        "alphaCutoff": 0.5,
        "pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.9, 0.9, 1.0], "baseColorTexture": {"index": texture},
                                  "metallicFactor": 0.0, "roughnessFactor": 1.0},
    }));
    let corners = quad([-1.0, 1.0, 1.0], [2.0, 0.0, 0.0], [0.0, 0.0, -2.0]);
    let card = g.mesh("card", &corners, Some(&[[0.0, 1.0, 0.0]; 4]), Some(&UVS), &TWO_TRIANGLES, card_material);
    g.node(json!({"name": "card", "mesh": card}), true);
    camera_looking_down(&mut g, [0.0, 4.5, 4.5]);
    let light = g.light("above", "point", [1.0, 1.0, 1.0], 6.0);
    g.node(json!({"name": "above", "translation": [0.0, 3.0, 0.0], "extensions": {"KHR_lights_punctual": {"light": light}}}), true);
    let scene = load(&dir, &g, "masked.gltf");
    assert!(scene.lights[0].casts_shadows, "the light casts shadows");
    let card_mat = &scene.materials[scene.meshes[1].material];
    assert_eq!(card_mat.alpha_cutoff, Some(0.5), "MASK and its cutoff are read");

    let device = device();
    let (w, h) = (192, 108);
    let mut r = rendered(&device, &scene, &settings(&scene, &["half_resolution=off", "blur=off"]), w, h);
    let positions = world_positions(&mut r);
    let shadow = r.read_target(ImageName::SHADOW_RAW).unwrap();

    // What the G-buffer shows of the card: its opaque half only.
    let on_card = region(&positions, |p| (p.y - 1.0).abs() < 0.02);
    let card_left = count(&region(&positions, |p| (p.y - 1.0).abs() < 0.02 && p.x < -0.1));
    println!("card pixels: {}, of them left of x = -0.1: {card_left}", count(&on_card));
    assert!(count(&on_card) > 200, "the card's opaque half is in view ({} px)", count(&on_card));
    assert!(card_left * 100 < count(&on_card), "the transparent half is not drawn ({card_left} px)");
    // And the floor shows through the transparent half: floor pixels whose view ray
    // crossed y = 1 inside the card's left half.
    let eye = r.camera().eye;
    let through = region(&positions, |p| {
        let t = (eye.y - 1.0) / (eye.y - p.y);
        let q = eye + (p - eye) * t;
        p.y.abs() < 0.02 && q.x > -0.9 && q.x < -0.1 && q.z.abs() < 0.9
    });
    println!("floor pixels seen through the cut-out: {}", count(&through));
    assert!(count(&through) > 200, "the floor is seen through the cut-out ({} px)", count(&through));

    // The shadow on the floor: factor 1 in shadow, 0 lit (shadow_raw, slot 0 in red).
    let lit_half = region(&positions, |p| p.y.abs() < 0.02 && p.x > -1.3 && p.x < -0.2 && p.z.abs() < 1.3);
    let dark_half = region(&positions, |p| p.y.abs() < 0.02 && p.x > 0.2 && p.x < 1.3 && p.z.abs() < 1.3);
    let under_transparent = mean_over(&shadow, &lit_half, |t| t[0]);
    let under_opaque = mean_over(&shadow, &dark_half, |t| t[0]);
    println!(
        "shadow factor below the transparent half {under_transparent:.3} ({} px), below the opaque half \
         {under_opaque:.3} ({} px)",
        count(&lit_half),
        count(&dark_half)
    );
    assert!(count(&lit_half) > 100 && count(&dark_half) > 50, "both halves of the shadow are in view");
    assert!(under_transparent < 0.05, "no shadow below the cut-out ({under_transparent})");
    assert!(under_opaque > 0.95, "shadow below the opaque half ({under_opaque})");
    drop(r);
    assert_clean(&device);
}

/// A floor with a normal texture of one texel, `m` in tangent space, with the file's
/// TANGENT (`tangent`) or none (MikkTSpace's).
fn normal_mapped_floor(m: Vec3, tangent: Option<[f32; 4]>) -> GltfWriter {
    let mut g = GltfWriter::new();
    let rgb = (m.normalize() * 0.5 + Vec3::splat(0.5)) * 255.0;
    let texture = g.texture_png(&texel_png([rgb.x.round() as u8, rgb.y.round() as u8, rgb.z.round() as u8, 255]));
    let material = g.material_json(json!({
        "name": "bumpy",
        "normalTexture": {"index": texture, "scale": 1.0},
        "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.8, 0.8, 1.0], "metallicFactor": 0.0, "roughnessFactor": 1.0},
    }));
    floor_with(&mut g, material, [0.0, 1.0, 0.0], tangent);
    g
}

/// The floor 4 × 4 (u along +x, v along -z) with `material`, one normal, lit from the
/// side so that the normal's tilt shows in the shading, and the camera.
fn floor_with(g: &mut GltfWriter, material: usize, normal: [f32; 3], tangent: Option<[f32; 4]>) {
    let corners = quad([-2.0, 0.0, 2.0], [4.0, 0.0, 0.0], [0.0, 0.0, -4.0]);
    let mesh = g.mesh("floor", &corners, Some(&[normal; 4]), Some(&UVS), &TWO_TRIANGLES, material);
    if let Some(t) = tangent {
        let accessor = g.vec4(&[t; 4]);
        g.set_attribute(mesh, "TANGENT", accessor);
    }
    g.node(json!({"name": "floor", "mesh": mesh}), true);
    camera_looking_down(g, [0.0, 3.0, 3.0]);
    let light = g.light("side", "point", [1.0, 1.0, 1.0], 4.0);
    g.node(json!({"name": "side", "translation": [2.5, 1.5, 0.0], "extensions": {"KHR_lights_punctual": {"light": light}}}), true);
}

/// A plane whose normal texture holds one tilted normal shades as the same plane whose
/// vertex normals are tilted so (glTF: tangent t, bitangent w (n × t), normal n), with
/// the file's tangents and with MikkTSpace's; without the texture it shades flat.
#[test]
fn a_normal_mapped_plane_shades_as_the_equivalent_geometry() {
    let dir = scratch("normal");
    let m = Vec3::new(0.3, 0.4, 1.0).normalize();
    // u runs along +x and v along -z: t = +x, and n × t = (0, 0, -1) points along v.
    let expected = (Vec3::X * m.x + Vec3::NEG_Z * m.y + Vec3::Y * m.z).normalize();
    let generated = load(&dir, &normal_mapped_floor(m, None), "generated.gltf");
    let from_file = load(&dir, &normal_mapped_floor(m, Some([1.0, 0.0, 0.0, 1.0])), "from_file.gltf");
    let t = generated.meshes[0].vertices[0].tangent;
    assert!((Vec3::new(t[0], t[1], t[2]) - Vec3::X).length() < 1e-4 && t[3] == 1.0, "MikkTSpace tangent {t:?}");
    let mut g = GltfWriter::new();
    let plain = g.material("plain", [0.8, 0.8, 0.8, 1.0], 0.0, 1.0, None);
    floor_with(&mut g, plain, expected.to_array(), None);
    let geometry = load(&dir, &g, "geometry.gltf");
    let mut g = GltfWriter::new();
    let plain = g.material("plain", [0.8, 0.8, 0.8, 1.0], 0.0, 1.0, None);
    floor_with(&mut g, plain, [0.0, 1.0, 0.0], None);
    let flat = load(&dir, &g, "flat.gltf");

    let device = device();
    let (w, h) = (160, 90);
    let frame = |scene: &Scene| {
        let mut r = rendered(&device, scene, &settings(scene, &["half_resolution=off"]), w, h);
        let floor = region(&world_positions(&mut r), |p| p.y.abs() < 1e-3 && p.x.abs() < 1.9 && p.z.abs() < 1.9);
        (r.read_target(ImageName::NORMAL).unwrap(), r.read_target(ImageName::FINAL).unwrap(), floor)
    };
    let (n_geometry, f_geometry, floor) = frame(&geometry);
    assert!(count(&floor) > 2000, "the floor fills the view ({} px)", count(&floor));
    let worst = |a: &ssdo::render::readback::TargetPixels, b: &ssdo::render::readback::TargetPixels| {
        floor
            .iter()
            .enumerate()
            .filter(|(_, on)| **on)
            .map(|(i, _)| {
                let (x, y) = (i as u32 % w, i as u32 / w);
                let (p, q) = (a.texel(x, y), b.texel(x, y));
                (0..3).map(|c| (p[c] - q[c]).abs()).fold(0.0f32, f32::max)
            })
            .fold(0.0f32, f32::max)
    };
    let mean_rel = |a: &ssdo::render::readback::TargetPixels, b: &ssdo::render::readback::TargetPixels| {
        let ma = mean_over(a, &floor, |t| t[0] + t[1] + t[2]);
        let d = mean_over(a, &floor, |t| t[0] + t[1] + t[2]) - mean_over(b, &floor, |t| t[0] + t[1] + t[2]);
        d.abs() / ma.max(1e-6)
    };
    for (name, scene) in [("MikkTSpace tangents", &generated), ("the file's tangents", &from_file)] {
        let (n, f, _) = frame(scene);
        let normal_error = worst(&n, &n_geometry);
        let radiance_error = mean_rel(&f, &f_geometry);
        println!(
            "{name}: normals within {normal_error:.4} of the tilted geometry's, mean radiance within {:.2} %",
            100.0 * radiance_error
        );
        // One 8-bit texel of the normal texture: 1/255 per component, less once normalised.
        assert!(normal_error < 0.01, "{name}: normals as the geometry's ({normal_error})");
        assert!(radiance_error < 0.01, "{name}: shading as the geometry's ({radiance_error})");
    }
    let (n_flat, f_flat, _) = frame(&flat);
    let tilt = worst(&n_flat, &n_geometry);
    println!(
        "the flat plane's normals differ by {tilt:.3}; its radiance by {:.1} %",
        100.0 * mean_rel(&f_flat, &f_geometry)
    );
    assert!(tilt > 0.2, "the tilt is large enough to tell ({tilt})");
    assert_clean(&device);
}

/// A floor whose metallic-roughness texture is metal and rough on its left half and a
/// smooth dielectric on its right: the G-buffer's albedo and F0 follow the texture per
/// texel (metal: no albedo, F0 the base colour; dielectric: the base colour as albedo,
/// F0 0.04, α = (64/255)²), where one value per material would give both halves the
/// texture's mean.
#[test]
fn metallic_roughness_is_read_per_texel() {
    let dir = scratch("metallic_roughness");
    let mut g = GltfWriter::new();
    let texture = g.texture_png(&halves_png([0, 255, 255, 255], [0, 64, 0, 255]));
    let base = Vec3::new(0.8, 0.5, 0.2);
    let material = g.material_json(json!({
        "name": "half_metal",
        "pbrMetallicRoughness": {"baseColorFactor": [base.x, base.y, base.z, 1.0], "metallicFactor": 1.0,
                                  "roughnessFactor": 1.0, "metallicRoughnessTexture": {"index": texture}},
    }));
    floor_with(&mut g, material, [0.0, 1.0, 0.0], None);
    let scene = load(&dir, &g, "half_metal.gltf");
    assert!(scene.materials[scene.meshes[0].material].metallic_roughness.is_some());

    let device = device();
    let (w, h) = (160, 90);
    let mut r = rendered(&device, &scene, &settings(&scene, &["half_resolution=off"]), w, h);
    let positions = world_positions(&mut r);
    // u = (x + 2) / 4: the halves' interiors, away from the filter's blend at u = 0.5 and
    // the wrap at u = 0 and 1.
    let metal = region(&positions, |p| p.y.abs() < 1e-3 && p.x > -1.6 && p.x < -0.4 && p.z.abs() < 1.9);
    let dielectric = region(&positions, |p| p.y.abs() < 1e-3 && p.x > 0.4 && p.x < 1.6 && p.z.abs() < 1.9);
    assert!(count(&metal) > 300 && count(&dielectric) > 300, "both halves in view");
    let albedo = r.read_target(ImageName::ALBEDO).unwrap();
    let material = r.read_target(ImageName::MATERIAL).unwrap();
    for (name, mask, albedo_want, f0_want, alpha_want) in [
        ("metal", &metal, Vec3::ZERO, base, 1.0f32),
        ("dielectric", &dielectric, base, Vec3::splat(0.04), (64.0f32 / 255.0).powi(2)),
    ] {
        let a = Vec3::new(
            mean_over(&albedo, mask, |t| t[0]),
            mean_over(&albedo, mask, |t| t[1]),
            mean_over(&albedo, mask, |t| t[2]),
        );
        let f0 = Vec3::new(
            mean_over(&material, mask, |t| t[0]),
            mean_over(&material, mask, |t| t[1]),
            mean_over(&material, mask, |t| t[2]),
        );
        let alpha = mean_over(&material, mask, |t| t[3]);
        println!("{name}: albedo {a:.3}, F0 {f0:.3}, alpha {alpha:.3}");
        assert!((a - albedo_want).abs().max_element() < 0.02, "{name}: albedo {a} (want {albedo_want})");
        assert!((f0 - f0_want).abs().max_element() < 0.02, "{name}: F0 {f0} (want {f0_want})");
        assert!((alpha - alpha_want).abs() < 0.02, "{name}: alpha {alpha} (want {alpha_want})");
    }
    drop(r);
    assert_clean(&device);
}
