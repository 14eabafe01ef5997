//! Property-based fuzzing of the scene-file, OBJ/MTL and glTF loading paths:
//! random and mutated inputs must load or fail with an error naming the file, never
//! panic. Bounded: a fixed number of cases per property (PROPTEST_CASES overrides).

mod common;

use std::path::Path;

use common::gltf_writer::GltfWriter;
use proptest::prelude::*;
use serde_json::{json, Value};
use ssdo::Scene;

const SCENE: &str = include_str!("../tests/scenes/thin_plate.toml");
const OBJ: &str = "mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\nusemtl a\nf 1/1/1 2/2/1 3/3/1\nf 2 4 3\n";
const MTL: &str = "newmtl a\nKd 0.5 0.2 0.1\nKs 0.04 0.04 0.04\nNs 50\n";

fn cases() -> u32 {
    std::env::var("PROPTEST_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(400)
}

/// Replaces, inserts or deletes bytes of `text` at the given places.
fn mutate(text: &str, edits: &[(usize, u8, u8)]) -> Vec<u8> {
    let mut bytes = text.as_bytes().to_vec();
    for (pos, op, value) in edits {
        if bytes.is_empty() {
            bytes.push(*value);
            continue;
        }
        let i = pos % bytes.len();
        match op % 3 {
            0 => bytes[i] = *value,
            1 => bytes.insert(i, *value),
            _ => {
                bytes.remove(i);
            }
        }
    }
    bytes
}

fn scratch() -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("ssdo-fuzz-{}-{:?}", std::process::id(), std::thread::current().id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// Loads an OBJ (with its MTL) written to disk through a scene file that names it.
fn load_obj_scene(obj: &[u8], mtl: &[u8]) -> ssdo::Result<Scene> {
    let dir = scratch();
    std::fs::write(dir.join("f.obj"), obj).unwrap();
    std::fs::write(dir.join("m.mtl"), mtl).unwrap();
    let scene = "[camera]\neye = [0, 0, 3]\ntarget = [0, 0, 0]\n[[mesh]]\nobj = \"f.obj\"\n";
    Scene::from_toml_str(scene, &dir.join("s.toml"))
}

fn valid(scene: &Scene) {
    scene.validate().expect("a loaded scene is valid");
    for m in &scene.meshes {
        for v in &m.vertices {
            assert!(v.position.iter().chain(&v.normal).all(|x| x.is_finite()));
        }
        assert!(m.indices.iter().all(|i| (*i as usize) < m.vertices.len()));
    }
}

/// A small valid glTF: a textured quad in a node with a light and a camera.
fn gltf_doc() -> GltfWriter {
    let mut g = GltfWriter::new();
    let mut png = Vec::new();
    image::RgbaImage::from_pixel(2, 2, image::Rgba([200, 100, 50, 255]))
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .unwrap();
    let t = g.texture_png(&png);
    let m = g.material("m", [0.8, 0.7, 0.6, 1.0], 0.2, 0.5, Some(t));
    let p = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
    let n = [[0.0, 0.0, 1.0]; 4];
    let uv = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let mesh = g.mesh("quad", &p, Some(&n), Some(&uv), &[0, 1, 2, 0, 2, 3], m);
    let cam = g.camera(0.8, 0.05, 20.0);
    let light = g.light("l", "point", [1.0, 1.0, 1.0], 5.0);
    let child = g.node(json!({"camera": cam, "translation": [0.5, 0.5, 3.0]}), false);
    g.node(json!({"mesh": mesh, "children": [child], "rotation": [0.0, 0.0, 0.0, 1.0]}), true);
    g.node(json!({"translation": [0.0, 2.0, 2.0], "extensions": {"KHR_lights_punctual": {"light": light}}}), true);
    g
}

/// Loads glTF `json` (with `bin` as f.bin) written to disk as a bare scene.
fn load_gltf_scene(json: &[u8], bin: &[u8], ext: &str) -> ssdo::Result<Scene> {
    let dir = scratch();
    std::fs::write(dir.join("f.bin"), bin).unwrap();
    let path = dir.join(format!("f.{ext}"));
    std::fs::write(&path, json).unwrap();
    Scene::load(&path)
}

/// The numbers a structured glTF edit may put in: small, boundary and huge.
fn number() -> impl Strategy<Value = Value> {
    prop_oneof![
        (0u64..64).prop_map(|v| json!(v)),
        Just(json!(u32::MAX)),
        Just(json!(u64::MAX)),
        Just(json!(-1)),
        Just(json!(1e30)),
        Just(json!(f64::MIN_POSITIVE)),
        prop_oneof![Just(5120), Just(5121), Just(5122), Just(5123), Just(5125), Just(5126), Just(7)]
            .prop_map(|v| json!(v)),
        prop_oneof![Just("SCALAR"), Just("VEC2"), Just("VEC3"), Just("MAT4"), Just("X")].prop_map(|v| json!(v)),
    ]
}

/// Sets member `key` of the `index`-th object found under `array` (if there is one).
fn edit(doc: &mut Value, array: &str, index: usize, key: &str, value: Value) {
    if let Some(items) = doc.get_mut(array).and_then(Value::as_array_mut) {
        if items.is_empty() {
            return;
        }
        let n = items.len();
        if let Some(obj) = items[index % n].as_object_mut() {
            obj.insert(key.to_string(), value);
        }
    }
}

fn gltf_error_names_the_file(e: &ssdo::Error) -> bool {
    let msg = e.to_string();
    msg.contains("f.gltf") || msg.contains("f.glb") || msg.contains("f.bin")
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_scene_files_never_panic(edits in prop::collection::vec((any::<usize>(), any::<u8>(), any::<u8>()), 1..8)) {
        let bytes = mutate(SCENE, &edits);
        if let Ok(text) = String::from_utf8(bytes) {
            match Scene::from_toml_str(&text, Path::new("fuzz.toml")) {
                Ok(s) => valid(&s),
                Err(e) => prop_assert!(e.to_string().starts_with("fuzz.toml"), "{e}"),
            }
        }
    }

    #[test]
    fn random_scene_text_never_panics(text in "[\\[\\]a-z_=\"0-9., \\n-]{0,200}") {
        let _ = Scene::from_toml_str(&text, Path::new("random.toml"));
    }

    #[test]
    fn mutated_obj_and_mtl_never_panic(
        obj_edits in prop::collection::vec((any::<usize>(), any::<u8>(), any::<u8>()), 0..10),
        mtl_edits in prop::collection::vec((any::<usize>(), any::<u8>(), any::<u8>()), 0..4),
    ) {
        match load_obj_scene(&mutate(OBJ, &obj_edits), &mutate(MTL, &mtl_edits)) {
            Ok(s) => valid(&s),
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(msg.contains("f.obj") || msg.contains("m.mtl") || msg.contains("s.toml"), "{msg}");
            }
        }
    }

    #[test]
    fn random_obj_lines_never_panic(lines in prop::collection::vec(
        prop_oneof![
            "v( -?[0-9]{1,3}(\\.[0-9]{1,3})?| nan| inf| x){0,4}",
            "vn( -?[0-9](\\.[0-9])?){0,4}",
            "vt( -?[0-9](\\.[0-9])?){0,3}",
            "f( -?[0-9]{1,2}(/-?[0-9]{0,2}){0,2}){0,5}",
            "(o|g|usemtl|mtllib) [a-z.]{0,6}",
            "[ -~]{0,20}",
        ], 0..30)) {
        let obj = lines.join("\n");
        match load_obj_scene(obj.as_bytes(), MTL.as_bytes()) {
            Ok(s) => valid(&s),
            Err(e) => {
                let msg = e.to_string();
                prop_assert!(msg.contains("f.obj") || msg.contains(".mtl") || msg.contains("s.toml"), "{msg}");
            }
        }
    }

    #[test]
    fn mutated_gltf_json_never_panics(edits in prop::collection::vec((any::<usize>(), any::<u8>(), any::<u8>()), 1..8)) {
        let g = gltf_doc();
        let text = g.gltf_json("f.bin");
        match load_gltf_scene(&mutate(&text, &edits), &g.bin(), "gltf") {
            Ok(s) => valid(&s),
            Err(e) => prop_assert!(gltf_error_names_the_file(&e), "{e}"),
        }
    }

    #[test]
    fn gltf_with_wrong_offsets_counts_and_types_never_panics(
        edits in prop::collection::vec((0usize..8, any::<usize>(), number()), 1..5),
        bin_cut in 0usize..400,
    ) {
        let g = gltf_doc();
        let mut doc: Value = serde_json::from_str(&g.gltf_json("f.bin")).unwrap();
        for (field, index, value) in edits {
            let (array, key) = [
                ("accessors", "count"),
                ("accessors", "byteOffset"),
                ("accessors", "componentType"),
                ("accessors", "type"),
                ("bufferViews", "byteOffset"),
                ("bufferViews", "byteLength"),
                ("bufferViews", "byteStride"),
                ("buffers", "byteLength"),
            ][field];
            edit(&mut doc, array, index, key, value);
        }
        let mut bin = g.bin();
        bin.truncate(bin.len().saturating_sub(bin_cut % (bin.len() + 1)));
        match load_gltf_scene(doc.to_string().as_bytes(), &bin, "gltf") {
            Ok(s) => valid(&s),
            Err(e) => prop_assert!(gltf_error_names_the_file(&e), "{e}"),
        }
    }

    #[test]
    fn mutated_glb_never_panics(edits in prop::collection::vec((any::<usize>(), any::<u8>(), any::<u8>()), 1..6)) {
        let glb = gltf_doc().glb();
        let mut bytes = glb.clone();
        for (pos, op, value) in edits {
            // Half of the edits hit the 20-byte header and chunk lengths.
            let i = if op % 2 == 0 { pos % 20 } else { pos % bytes.len() };
            bytes[i] = value;
        }
        match load_gltf_scene(&bytes, &[], "glb") {
            Ok(s) => valid(&s),
            Err(e) => prop_assert!(gltf_error_names_the_file(&e), "{e}"),
        }
    }
}

/// The documents the glTF properties mutate load as they are (so the mutations start
/// from a file that exercises every reader: texture, normals, uvs, camera, light).
#[test]
fn the_fuzzed_gltf_documents_load_unchanged() {
    let g = gltf_doc();
    for (bytes, bin, ext) in [(g.gltf_json("f.bin").into_bytes(), g.bin(), "gltf"), (g.glb(), Vec::new(), "glb")] {
        let s = load_gltf_scene(&bytes, &bin, ext).unwrap_or_else(|e| panic!("{ext}: {e}"));
        valid(&s);
        assert_eq!((s.meshes.len(), s.textures.len(), s.lights.len()), (1, 1, 1), "{ext}");
        assert!((s.camera.eye - glam::Vec3::new(0.5, 0.5, 3.0)).length() < 1e-6, "{ext}: the child node's camera");
    }
}

/// The fuzzer's find (in CI): one byte of the MTL's `Kd 0.5 0.2 0.1` turned into
/// a line break leaves `Kd 0`, a black in the MTL format's one-number grey, on which tobj
/// 4.0 panicked (it unwraps three numbers). It loads now, as that grey.
#[test]
fn a_colour_line_cut_to_one_number_loads_as_a_grey() {
    let mtl = mutate(MTL, &[(197567024781776797, 114, 10)]);
    assert_eq!(String::from_utf8_lossy(&mtl), "newmtl a\nKd 0\n5 0.2 0.1\nKs 0.04 0.04 0.04\nNs 50\n");
    let scene = load_obj_scene(OBJ.as_bytes(), &mtl).expect("a grey Kd loads");
    valid(&scene);
    let a = scene.materials.iter().find(|m| m.name == "a").expect("material a");
    assert_eq!(a.albedo, glam::Vec3::ZERO);
    // And a grey of one number other than 0.
    let scene = load_obj_scene(OBJ.as_bytes(), b"newmtl a\nKd 0.5\n").expect("a grey Kd loads");
    let a = scene.materials.iter().find(|m| m.name == "a").expect("material a");
    assert_eq!(a.albedo, glam::Vec3::splat(0.5));
}
