//! The `ssdo` command line: outputs, timings, and clear failures on bad input.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn ssdo(args: &[&str]) -> Output {
    common::setup();
    Command::new(env!("CARGO_BIN_EXE_ssdo")).args(args).env("SSDO_VALIDATION", "1").output().expect("run ssdo")
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("ssdo-cli-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn leftovers(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().to_string()).collect()
}

#[test]
fn list_outputs_names_every_output() {
    let o = ssdo(&["render", "--list-outputs"]);
    assert!(o.status.success(), "{}", text(&o));
    let listing = String::from_utf8_lossy(&o.stdout);
    for out in ssdo::render::outputs::OUTPUTS {
        assert!(listing.lines().any(|l| l.starts_with(out.name)), "{} missing from:\n{listing}", out.name);
    }
}

#[test]
fn render_writes_a_png_and_an_exr_and_times_every_pass() {
    let dir = scratch("render");
    let png = dir.join("frame.png");
    let exr = dir.join("frame.exr");
    let o = ssdo(&[
        "render",
        "-o",
        png.to_str().unwrap(),
        "--size",
        "160x90",
        "--exr",
        exr.to_str().unwrap(),
        "--warmup",
        "0",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let img = image::open(&png).expect("a PNG").to_rgba8();
    assert_eq!(img.dimensions(), (160, 90));
    let hdr = image::open(&exr).expect("an EXR").to_rgba32f();
    assert_eq!(hdr.dimensions(), (160, 90));
    assert!(hdr.pixels().all(|p| p.0.iter().all(|v| v.is_finite() && *v >= 0.0)));
    // Linear EXR and sRGB PNG agree: encode the EXR and compare with the PNG.
    let max_diff = hdr
        .pixels()
        .zip(img.pixels())
        .map(|(h, p)| (ssdo::render::linear_to_srgb8(h.0[1]) as i32 - p.0[1] as i32).abs())
        .max()
        .unwrap();
    assert!(max_diff <= 1, "PNG is the sRGB encoding of the EXR (max difference {max_diff})");
    let out = String::from_utf8_lossy(&o.stdout);
    for pass in [
        "gbuffer",
        "backface",
        "shadow_map",
        "shadow",
        "ssdo",
        "bounce",
        "blur_do_bounce_h",
        "lighting",
        "display",
        "frame",
    ] {
        assert!(out.lines().any(|l| l.starts_with(pass)), "no GPU time for {pass}:\n{out}");
    }
    assert_eq!(leftovers(&dir).len(), 2, "only the two outputs remain: {:?}", leftovers(&dir));
}

#[test]
fn every_mode_renders_from_the_command_line() {
    let dir = scratch("modes");
    for mode in ["ssdo", "ssao", "pbr"] {
        let png = dir.join(format!("{mode}.png"));
        let o = ssdo(&[
            "render",
            "-o",
            png.to_str().unwrap(),
            "--size",
            "96x54",
            "--mode",
            mode,
            "--samples",
            "2x4",
            "--radius",
            "0.4",
        ]);
        assert!(o.status.success(), "{mode}: {}", text(&o));
        assert!(text(&o).contains(&format!("mode {mode}")));
    }
}

/// Bad flags fail with a clear message, a non-zero exit, and no output file.
#[test]
fn bad_flags_are_rejected_without_writing_anything() {
    let dir = scratch("bad");
    let png = dir.join("never.png");
    let p = png.to_str().unwrap();
    let cases: &[(&[&str], &str)] = &[
        (&["--size", "0x0"], "at least 1"),
        (&["--size", "100000x100000"], "100000x100000"),
        (&["--size", "wide"], "WxH"),
        (&["--samples", "0x0"], "at least 1"),
        (&["--mode", "fast"], "ssdo, ssao or pbr"),
        (&["--set", "radiuss=1"], "known settings"),
        (&["--set", "blur"], "key=value"),
        (&["--output", "nothing"], "unknown output"),
        (&["--output", "ssao_raw"], "needs mode=ssao"),
        (&["--radius", "-3"], "radius"),
    ];
    for (args, expect) in cases {
        let mut full = vec!["render", "-o", p];
        if !args.contains(&"--size") {
            full.extend_from_slice(&["--size", "64x36"]);
        }
        full.extend_from_slice(args);
        let o = ssdo(&full);
        assert!(!o.status.success(), "{args:?} should fail");
        assert!(text(&o).contains(expect), "{args:?}: message should mention \"{expect}\":\n{}", text(&o));
        assert!(!text(&o).contains("panicked"), "{args:?} panicked");
        assert!(leftovers(&dir).is_empty(), "{args:?} left {:?}", leftovers(&dir));
    }
}

#[test]
fn unwritable_output_and_missing_scene_fail_clearly() {
    let o = ssdo(&["render", "-o", "/nonexistent-dir/x.png", "--size", "32x32"]);
    assert!(!o.status.success());
    assert!(text(&o).contains("/nonexistent-dir/x.png"), "{}", text(&o));
    let o = ssdo(&["render", "no-such-scene.toml", "-o", "/tmp/x.png"]);
    assert!(!o.status.success());
    assert!(text(&o).contains("no-such-scene.toml"), "{}", text(&o));
}
