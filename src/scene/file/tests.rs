//! Unit tests of `src/scene/file.rs`.

use super::*;

fn parse(text: &str) -> Result<Scene> {
    parse_scene(&Files::Disk, text, Path::new("t.toml"))
}

const CAMERA: &str = "[camera]\neye = [0, 1, 5]\ntarget = [0, 0, 0]\n";

#[test]
fn a_minimal_scene_parses() {
    let s = parse(&format!(
        "{CAMERA}[[sphere]]\ncenter = [0, 0, 0]\nradius = 1\nalbedo = [0.5, 0.2, 0.1]\n[[light]]\nposition = [0, 3, 0]\nintensity = 10\n[settings]\nsamples = \"8x4\"\nblur = false\nlights = [0]\n"
    ))
    .unwrap();
    assert_eq!(s.meshes.len(), 1);
    assert_eq!(s.lights[0].intensity, Vec3::splat(10.0));
    assert_eq!((s.settings.samples.phi, s.settings.samples.theta), (8, 4));
    assert!(!s.settings.blur);
    assert_eq!(s.materials[s.meshes[0].material].albedo, Vec3::new(0.5, 0.2, 0.1));
}

#[test]
fn unknown_keys_and_wrong_types_name_the_line() {
    let e = parse(&format!("{CAMERA}[[sphere]]\ncenter = [0, 0, 0]\nradius = 1\ncolour = 3\n")).unwrap_err();
    let msg = e.to_string();
    assert!(msg.starts_with("t.toml:7:"), "{msg}");
    assert!(msg.contains("colour"), "{msg}");
    let e = parse(&format!("{CAMERA}[[sphere]]\ncenter = [0, 0, 0]\nradius = \"big\"\n")).unwrap_err();
    assert!(e.to_string().starts_with("t.toml:6:"), "{e}");
    let e = parse(&format!("{CAMERA}[[sphere]]\ncenter = [0, 0, 0]\nradius = 1\n[settings]\nfoo = 1\n")).unwrap_err();
    assert!(e.to_string().starts_with("t.toml:8:") && e.to_string().contains("known settings"), "{e}");
}

#[test]
fn degenerate_cameras_name_the_camera_table() {
    let e = parse("[camera]\neye = [1, 1, 1]\ntarget = [1, 1, 1]\n[[sphere]]\ncenter = [0, 0, 0]\nradius = 1\n")
        .unwrap_err();
    assert!(e.to_string().contains("equals target"), "{e}");
    assert!(e.to_string().starts_with("t.toml:"), "{e}");
}

#[test]
fn a_missing_obj_names_the_scene_line() {
    let e = parse(&format!("{CAMERA}\n[[mesh]]\nobj = \"nope/missing.obj\"\n")).unwrap_err();
    let msg = e.to_string();
    assert!(msg.starts_with("t.toml:5:") && msg.contains("missing.obj"), "{msg}");
}
