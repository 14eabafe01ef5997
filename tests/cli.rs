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
        "accumulate",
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
        (&["--mode", "fast"], "ssdo, ssao, ao, gtao or pbr"),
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

/// A box of side 2 around the origin whose faces point inwards: a room, modelled to be
/// seen from inside.
fn write_room_obj(path: &Path) {
    let mut text = String::from("# a closed room, faces wound to face inwards\n");
    for z in [-1, 1] {
        for y in [-1, 1] {
            for x in [-1, 1] {
                text.push_str(&format!("v {x} {y} {z}\n"));
            }
        }
    }
    // Vertex k has x = bit 0, y = bit 1, z = bit 2 (1-based in the file). Each quad is
    // counter-clockwise seen from inside the box.
    for f in ["1 2 4 3", "5 7 8 6", "1 5 6 2", "3 4 8 7", "1 3 7 5", "2 6 8 4"] {
        text.push_str(&format!("f {f}\n"));
    }
    std::fs::write(path, text).unwrap();
}

/// The camera flags put the eye inside a bare OBJ of a room (framed from outside by
/// default): every pixel then sees a wall, at a depth no larger than the room's
/// diagonal; the two-channel view depth writes as an EXR without a panic.
#[test]
fn camera_flags_look_inside_a_bare_obj_and_view_depth_writes_as_exr() {
    let dir = scratch("camera");
    let obj = dir.join("room.obj");
    write_room_obj(&obj);
    let png = dir.join("inside.png");
    let exr = dir.join("depth.exr");
    let o = ssdo(&[
        "render",
        obj.to_str().unwrap(),
        "-o",
        png.to_str().unwrap(),
        "--size",
        "96x54",
        "--eye",
        "0,0,0.5",
        "--target",
        "0,0,-1",
        "--fov",
        "70",
        "--output",
        "view_depth",
        "--exr",
        exr.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(!text(&o).contains("panicked"));
    let depth = image::open(&exr).expect("an EXR").to_rgba32f();
    assert_eq!(depth.dimensions(), (96, 54));
    let diagonal = 2.0 * 3f32.sqrt();
    for p in depth.pixels() {
        let [d, change, b, a] = p.0;
        assert!(d > 0.0 && d <= diagonal, "every pixel sees a wall of the room: depth {d}");
        assert!(change.is_finite() && b == 0.0 && a == 1.0, "R = depth, G = its change: {:?}", p.0);
    }
    // The wall straight ahead is 1.5 away along the view axis.
    let centre = depth.get_pixel(48, 27).0[0];
    assert!((centre - 1.5).abs() < 0.02, "depth at the centre {centre}");
}

/// An albedo above 1 would create energy: it renders, clamped, with a warning that
/// names the material, the value and the scene line.
#[test]
fn an_albedo_above_one_is_clamped_with_a_warning() {
    let dir = scratch("albedo");
    let scene = dir.join("bright.toml");
    std::fs::write(
        &scene,
        "[camera]\neye = [0, 1, 5]\ntarget = [0, 0, 0]\n[[sphere]]\ncenter = [0, 0, 0]\nradius = 1\nalbedo = 2.0\n\
         [[light]]\nposition = [0, 3, 3]\nintensity = 10\n",
    )
    .unwrap();
    let png = dir.join("bright.png");
    let o = ssdo(&["render", scene.to_str().unwrap(), "-o", png.to_str().unwrap(), "--size", "64x36"]);
    assert!(o.status.success(), "{}", text(&o));
    let t = text(&o);
    let warning = t
        .lines()
        .find(|l| l.contains("material") && l.contains("albedo"))
        .unwrap_or_else(|| panic!("no warning:\n{t}"));
    assert!(warning.contains("WARN"), "{warning}");
    assert!(warning.contains("bright.toml:4") && warning.contains("sphere 0"), "names line and material: {warning}");
    assert!(warning.contains("[2, 2, 2]") && warning.contains("[1, 1, 1]"), "value and clamp: {warning}");
}

/// `eval` takes a reference of linear radiance: an 8-bit sRGB PNG is refused by name
/// before anything renders or is written.
#[test]
fn eval_refuses_an_srgb_png_as_reference() {
    let dir = scratch("eval-png");
    let reference = dir.join("reference.png");
    image::RgbImage::from_pixel(64, 36, image::Rgb([128, 128, 128])).save(&reference).unwrap();
    let csv = dir.join("eval.csv");
    let plot = dir.join("eval.png");
    let o = ssdo(&[
        "eval",
        "--reference",
        reference.to_str().unwrap(),
        "--csv",
        csv.to_str().unwrap(),
        "--plot",
        plot.to_str().unwrap(),
        "--frames",
        "1",
        "--warmup",
        "0",
    ]);
    assert!(!o.status.success(), "{}", text(&o));
    assert_eq!(o.status.code(), Some(1));
    let t = text(&o);
    assert!(t.contains("reference.png") && t.contains("floating-point") && t.contains("Png"), "{t}");
    assert!(!t.contains("panicked"), "{t}");
    assert_eq!(leftovers(&dir), vec!["reference.png".to_string()], "nothing else written");
}

/// `ssdo bench --against`: two settings' frames alternated in one process, both timed
/// and each pair's ratio summed up (the numbers' order and finiteness, never their size:
/// timings are the benchmark's, not a test's); bad settings and a sweep beside it fail.
#[test]
fn bench_against_alternates_two_frames_and_states_their_ratio() {
    let o = ssdo(&[
        "bench",
        "--size",
        "96x54",
        "--frames",
        "4",
        "--warmup",
        "1",
        "--set",
        "bounce=off",
        "--against",
        "mode=ao",
    ]);
    let out = text(&o);
    assert!(o.status.success(), "{out}");
    let numbers = |prefix: &str| -> Vec<f64> {
        let line = out.lines().find(|l| l.starts_with(prefix)).unwrap_or_else(|| panic!("no {prefix} line:\n{out}"));
        line.split(|c: char| c.is_whitespace() || c == '(' || c == ')' || c == ',' || c == ':')
            .flat_map(|w| w.split('-'))
            .filter_map(|w| w.parse::<f64>().ok())
            .collect()
    };
    for (prefix, label) in [("this ", "bounce=off"), ("against ", "mode=ao")] {
        let v = numbers(prefix);
        assert!(v.len() >= 3 && v[..3].iter().all(|x| x.is_finite() && *x > 0.0), "{prefix}: {v:?}");
        assert!(v[1] <= v[0] && v[0] <= v[2], "{prefix}: the median within min and max: {v:?}");
        assert!(out.lines().any(|l| l.starts_with(prefix) && l.ends_with(label)), "{prefix} names {label}:\n{out}");
    }
    // "ratio this / against over 4 alternated pairs: median m (middle half q1-q3, all lo-hi)"
    let v = numbers("ratio ");
    let (pairs, m, q1, q3, lo, hi) = (v[0], v[1], v[2], v[3], v[4], v[5]);
    assert_eq!(pairs, 4.0, "{out}");
    assert!(lo > 0.0 && lo <= q1 && q1 <= m && m <= q3 && q3 <= hi && hi.is_finite(), "{v:?}");
    for (args, expect) in [
        (&["--against", "radiuss=1"][..], "--against radiuss=1"),
        (&["--against", "mode=ao", "--sweep", "samples=2x2,2x4"][..], "one at a time"),
        (&["--against", "mode=ao", "--json", "x.json"][..], "writes no JSON"),
    ] {
        let mut full = vec!["bench", "--size", "64x36", "--frames", "1"];
        full.extend_from_slice(args);
        let o = ssdo(&full);
        assert!(!o.status.success(), "{args:?} should fail");
        assert!(text(&o).contains(expect), "{args:?}: should mention \"{expect}\":\n{}", text(&o));
        assert!(!text(&o).contains("panicked"), "{args:?} panicked");
    }
}

/// `ssdo bench --against-binary`: this build's frames alternated with another build's,
/// served by it in a process of its own (here the same binary); both timed and the pairs'
/// ratio summed up (the numbers' order and finiteness, never their size). A path that
/// is no program, a program that serves no frames and a second comparison beside it
/// fail clearly.
#[test]
fn bench_against_binary_alternates_with_another_build() {
    let me = env!("CARGO_BIN_EXE_ssdo");
    let o = ssdo(&[
        "bench",
        "--size",
        "96x54",
        "--frames",
        "3",
        "--warmup",
        "1",
        "--samples",
        "2x2",
        "--against-binary",
        me,
    ]);
    let out = text(&o);
    assert!(o.status.success(), "{out}");
    assert!(out.contains("against another build"), "{out}");
    let against = out.lines().find(|l| l.starts_with("against ")).unwrap_or_else(|| panic!("no against line:\n{out}"));
    assert!(against.ends_with(&format!("the build at {me}")), "{against}");
    let ms: Vec<f64> = against.split_whitespace().skip(1).take(3).filter_map(|w| w.parse().ok()).collect();
    assert!(
        ms.len() == 3 && ms.iter().all(|x| x.is_finite() && *x > 0.0) && ms[1] <= ms[0] && ms[0] <= ms[2],
        "{against}"
    );
    let ratio = out.lines().find(|l| l.starts_with("ratio ")).unwrap_or_else(|| panic!("no ratio line:\n{out}"));
    assert!(ratio.starts_with("ratio this / against over 3 alternated pairs: median "), "{ratio}");
    let dir = scratch("against-binary");
    let missing = dir.join("no-such-ssdo");
    let missing = missing.to_str().unwrap();
    for (args, expect) in [
        (vec!["--against-binary", missing], "cannot run it"),
        (vec!["--against-binary", "/bin/false"], "before replying"),
        (vec!["--against-binary", me, "--against", "mode=ao"], "one at a time"),
        (vec!["--against-binary", me, "--json", "x.json"], "writes no JSON"),
    ] {
        let mut full = vec!["bench", "--size", "64x36", "--frames", "1", "--warmup", "0"];
        full.extend_from_slice(&args);
        let o = ssdo(&full);
        assert!(!o.status.success(), "{args:?} should fail");
        assert!(text(&o).contains(expect), "{args:?}: should mention \"{expect}\":\n{}", text(&o));
        assert!(!text(&o).contains("panicked"), "{args:?} panicked");
    }
    assert!(leftovers(&dir).is_empty(), "nothing written");
}

/// A reader that stops early (`ssdo passes | head -3`) closes the pipe: the command
/// stops writing and exits quietly, with no panic and no error, as Unix tools do. The
/// read end is closed before the command writes its first line, so every write fails.
#[test]
fn a_closed_pipe_ends_a_command_quietly() {
    common::setup();
    for args in [&["passes"][..], &["settings"], &["render", "--list-outputs"]] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_ssdo"))
            .args(args)
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .expect("run ssdo");
        drop(child.stdout.take());
        let o = child.wait_with_output().expect("wait for ssdo");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(o.status.success(), "ssdo {args:?} on a closed pipe: {:?}\n{err}", o.status);
        assert!(
            !err.contains("panicked") && !err.contains("Broken pipe") && err.trim().is_empty(),
            "ssdo {args:?}: {err}"
        );
    }
}

/// `ssdo settings` lists every setting with its default, and `--markdown` is the
/// reference the docs hold.
#[test]
fn settings_lists_every_setting_with_its_default() {
    let o = ssdo(&["settings"]);
    assert!(o.status.success(), "{}", text(&o));
    let listing = String::from_utf8_lossy(&o.stdout);
    let defaults = ssdo::Settings::default();
    for d in ssdo::settings::KNOWN {
        let line = format!("= {}  ({})", defaults.get(d.key).unwrap(), d.values);
        assert!(
            listing.lines().any(|l| l.starts_with(d.key) && l.ends_with(&line)),
            "{} missing from:\n{listing}",
            d.key
        );
    }
    let md = ssdo(&["settings", "--markdown"]);
    assert!(md.status.success(), "{}", text(&md));
    assert_eq!(String::from_utf8_lossy(&md.stdout), ssdo::settings::reference_markdown());
}
