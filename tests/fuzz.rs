//! Property-based fuzzing of the scene-file and OBJ/MTL loading path (issue: robustness):
//! random and mutated inputs must load or fail with an error naming the file, never
//! panic. Bounded: a fixed number of cases per property (PROPTEST_CASES overrides).

use std::path::Path;

use proptest::prelude::*;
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
}
