//! Error against path-traced references, on lavapipe with validation on. The references
//! in tests/references/ come from tools/reference/make_references.sh (Mitsuba 3, 2048
//! spp), and each was made from the files its sidecar names, as they are now.

mod common;

use common::*;
use ssdo::bench::SweepAxis;
use ssdo::eval::{evaluate, EvalRow, EvalRuns, LinearImage};
use ssdo::render::names::ImageName;
use ssdo::Scene;

fn run(scene: &str, reference: &str, base: &[&str], sweeps: &[&str]) -> Vec<EvalRow> {
    run_seeds(scene, reference, base, sweeps, 1)
}

/// `run` with each configuration's FLIP and RMSE the mean over `seeds` sample patterns:
/// one seed is one draw of a random pattern, and the guards below hold over two.
fn run_seeds(scene: &str, reference: &str, base: &[&str], sweeps: &[&str], seeds: u32) -> Vec<EvalRow> {
    let device = device();
    let scene = if scene == "builtin" { Scene::builtin().unwrap() } else { Scene::load(&asset(scene)).unwrap() };
    let reference = LinearImage::load_exr(&asset(reference)).unwrap();
    let axes: Vec<SweepAxis> = sweeps.iter().map(|s| SweepAxis::parse(s).unwrap()).collect();
    let s = settings(&scene, base);
    let runs = EvalRuns { frames: 1, warmup: 0, seeds };
    let rows = evaluate(&device, &scene, &s, &reference, &axes, runs, &mut |_| {}, &mut |_, _| Ok(())).unwrap();
    for r in &rows {
        println!("{:?}: RMSE {:.5} PSNR {:.2} dB FLIP {:.4}", r.point, r.rmse, r.psnr_db, r.flip);
    }
    assert_clean(&device);
    rows
}

/// 64-bit FNV-1a of `bytes`, as tools/reference/render_reference.py hashes a reference's
/// inputs.
fn fnv1a64(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, b| (h ^ u64::from(*b)).wrapping_mul(0x0000_0100_0000_01b3))
}

/// A reference is only as right as the script and the scene it was rendered from: each
/// sidecar names every file it was made from (the script, the scene, its maps and
/// meshes) with its hash, and none may have changed since. A changed one means the
/// reference must be checked again (tools/reference/check_references.py, which renders
/// it at a low sample count and updates the hashes where it still holds) or rendered
/// again (make_references.sh). A reference of a sky map rendered with one-sided surfaces
/// after the script had become two-sided differed from the script's image by 28 % of its
/// mean, and every table of its scene with it.
#[test]
fn every_reference_was_made_from_its_files_as_they_are() {
    assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c, "FNV-1a 64 of \"a\"");
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = root.join("tests/references");
    let mut sidecars: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    sidecars.sort();
    assert!(sidecars.len() >= 20, "{} sidecars", sidecars.len());
    let mut problems = Vec::new();
    for path in &sidecars {
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        let sidecar: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
        assert!(path.with_extension("exr").is_file(), "{name}: no EXR beside it");
        let Some(inputs) = sidecar["inputs"].as_object().filter(|i| !i.is_empty()) else {
            problems.push(format!("{name}: names no inputs"));
            continue;
        };
        let scene = sidecar["scene"].as_str().unwrap().trim_start_matches("../../").trim_start_matches("../");
        if !inputs.contains_key("tools/reference/render_reference.py") {
            problems.push(format!("{name}: does not name tools/reference/render_reference.py"));
        }
        if !inputs.keys().any(|k| k.ends_with(scene)) {
            problems.push(format!("{name}: does not name its scene {scene}"));
        }
        for (file, hash) in inputs {
            let now = match std::fs::read(root.join(file)) {
                Ok(bytes) => format!("{:016x}", fnv1a64(&bytes)),
                Err(e) => format!("unreadable ({e})"),
            };
            if hash.as_str() != Some(now.as_str()) {
                problems.push(format!(
                    "{name}: {file} has changed since (hash {}, now {now})",
                    hash.as_str().unwrap_or("?")
                ));
            }
        }
    }
    assert!(
        problems.is_empty(),
        "references made from other files than today's (run tools/reference/check_references.py, \
         then render the stale ones again with tools/reference/make_references.sh):\n{}",
        problems.join("\n")
    );
}

fn row<'a>(rows: &'a [EvalRow], point: &[(&str, &str)]) -> &'a EvalRow {
    rows.iter()
        .find(|r| point.iter().all(|(k, v)| r.point.iter().any(|(rk, rv)| rk == k && rv == v)))
        .unwrap_or_else(|| panic!("no row {point:?}"))
}

/// Nothing occludes anything in the calibration scene: PBR mode must agree with the
/// path tracer's direct light. Measured here: RMSE 0.0032, FLIP 0.0027 (edges and the
/// reference's noise); the tolerances are about three times that. (FLIP was 0.027 while
/// eval took the display pass's sRGB image: the driver's encoding, not the renderer.)
#[test]
fn pbr_matches_the_path_tracer_when_nothing_occludes() {
    let rows = run("tests/scenes/calibration.toml", "tests/references/calibration_d2.exr", &[], &["mode=pbr"]);
    let r = &rows[0];
    assert!(r.rmse < 0.01, "RMSE {} against the depth-2 reference", r.rmse);
    assert!(r.flip < 0.008, "FLIP {} against the depth-2 reference", r.flip);
}

/// An exposure sweep compares like with like: the reference is encoded at each
/// configuration's exposure, as the rendered image is, so PBR in the calibration scene
/// stays as close to the path tracer at exposure 4 as at 1. (Encoded at the base
/// exposure alone, the reference at 1 against the image at 4 differs by FLIP > 0.2.)
#[test]
fn an_exposure_sweep_encodes_the_reference_at_each_exposure() {
    let rows =
        run("tests/scenes/calibration.toml", "tests/references/calibration_d2.exr", &["mode=pbr"], &["exposure=1,4"]);
    let (one, four) = (row(&rows, &[("exposure", "1")]), row(&rows, &[("exposure", "4")]));
    assert!(one.flip < 0.008 && four.flip < 0.02, "FLIP at exposure 1: {}, at 4: {}", one.flip, four.flip);
    assert_eq!(one.rmse, four.rmse, "RMSE is on linear radiance: exposure does not move it");
}

/// One pixel: the frame's radiance, the reference's, and whether it shows the background.
type PixelPair = ([f32; 3], [f32; 3], bool);

/// Each pixel of the frame of `scene` rendered at the reference's size, against the
/// reference's.
fn frame_against_reference(scene: &str, reference: &str, set: &[&str]) -> Vec<PixelPair> {
    let device = device();
    let sc = Scene::load(&asset(scene)).unwrap();
    let reference = LinearImage::load_exr(&asset(reference)).unwrap();
    let s = settings(&sc, set);
    let mut r = rendered(&device, &sc, &s, reference.width, reference.height);
    let pos = world_positions(&mut r);
    let shown = ssdo::render::outputs::find("final").unwrap();
    let frame = r.read_target(ssdo::render::outputs::target_in(shown, s.mode)).unwrap();
    assert_clean(&device);
    (0..reference.rgb.len())
        .map(|i| {
            let t = frame.texel(i as u32 % reference.width, i as u32 / reference.width);
            ([t[0], t[1], t[2]], reference.rgb[i], pos[i].is_none())
        })
        .collect()
}

/// The reference tool turns a sky map as the renderer does: a lone sphere under a map
/// with a coloured lobe towards each axis (red +X, green +Y, blue +Z), where PBR mode is
/// exact, lights the same side with the same colour (FLIP 0.017 measured; a quarter turn
/// off gave RMSE 0.9 here), and the map seen behind it is the same map: the background
/// pixels, the red lobe among them, agree to a few per cent of its peak.
#[test]
fn the_reference_turns_a_sky_map_as_the_renderer_does() {
    let (scene, reference) = ("tests/scenes/orientation.toml", "tests/references/orientation_d2.exr");
    let rows = run(scene, reference, &[], &["mode=pbr"]);
    assert!(rows[0].flip <= 0.03, "PBR against the path tracer under a sky map: FLIP {}", rows[0].flip);
    let pixels = frame_against_reference(scene, reference, &["mode=pbr"]);
    let background: Vec<_> = pixels.iter().filter(|p| p.2).collect();
    let red = background.iter().filter(|p| p.1[0] > 1.0).count();
    assert!(red > 1000, "the red lobe is behind the sphere in the reference: {red} pixels");
    let mean_diff =
        background.iter().map(|(a, b, _)| (0..3).map(|c| (a[c] - b[c]).abs()).sum::<f32>() / 3.0).sum::<f32>()
            / background.len() as f32;
    assert!(mean_diff < 0.05, "the background differs by {mean_diff} on average (the lobe's peak is 3)");
}

/// A mesh wound inwards is lit in the reference as in the renderer: both shade both
/// sides of a face. One-sided, the path tracer's sphere was black. Measured: the
/// sphere's mean radiance in the reference 0.475 (SSDO's frame 0.500), SSDO's FLIP 0.059.
#[test]
fn an_inward_wound_mesh_is_lit_in_the_reference() {
    let (scene, reference) = ("tests/scenes/inward.toml", "tests/references/inward_d2.exr");
    let pixels = frame_against_reference(scene, reference, &[]);
    // The sphere's pixels: those the frame shows brighter than the floor's 0.5 * sky.
    let sphere: Vec<_> = pixels.iter().filter(|p| !p.2 && luminance(&p.0) > 0.42).collect();
    assert!(sphere.len() > 2000, "the sphere covers {} pixels", sphere.len());
    let mean = |f: &dyn Fn(&PixelPair) -> f32| sphere.iter().map(|p| f(p)).sum::<f32>() / sphere.len() as f32;
    let (ours, theirs) = (mean(&|p| luminance(&p.0)), mean(&|p| luminance(&p.1)));
    println!("the inward-wound sphere: ssdo {ours:.3}, reference {theirs:.3}");
    assert!(theirs > 0.8 * ours, "the reference lights the inward-wound sphere: {theirs} against ssdo's {ours}");
    let rows = run(scene, reference, &[], &["mode=ssdo"]);
    assert!(rows[0].flip < 0.08, "SSDO against the reference: FLIP {}", rows[0].flip);
}

/// Whether an eval row ran at the derived radius.
fn at_derived_radius(row: &EvalRow) -> bool {
    row.point.iter().any(|(k, v)| k == "radius" && v == "auto")
}

/// The Cornell box, sky and one light (bounce off, depth-2 reference): SSDO at its
/// defaults has a lower error than the unoccluded PBR mode and than the baselines, SSAO
/// (equation 1), AO (the same kernel on the sky term, lights through the same shadow
/// maps) and GTAO (both with the same sky cameras), at every sample count or preset
/// tried at the derived radius. At a local radius (0.5) AO comes as close as SSDO (the
/// sky cameras take the far field for both; docs/design/algorithm.md): SSDO stays within
/// 0.004 of it. And it does not regress: measured (seeds 1 and 2) SSDO 0.0267; AO at
/// the derived radius 0.050, at 0.5 0.0261, GTAO 0.035 (seed 1); the guard fails at a
/// rise of 0.004.
#[test]
fn ssdo_at_its_defaults_beats_pbr_ssao_ao_and_gtao_in_the_cornell_box() {
    let cornell = ("tests/scenes/cornell.toml", "tests/references/cornell_d2.exr");
    let ssdo = &run_seeds(cornell.0, cornell.1, &["bounce=off"], &["mode=ssdo"], 2)[0];
    println!("SSDO at its defaults, seeds 1-2: FLIP {:.4}", ssdo.flip);
    assert!(ssdo.flip < 0.0267 + 0.004, "SSDO's FLIP {} regressed (measured 0.0267)", ssdo.flip);
    let rows = run(cornell.0, cornell.1, &["bounce=off"], &["mode=pbr,ssao,ao", "samples=2x4,8x8", "radius=auto,0.5"]);
    let gtao = run(cornell.0, cornell.1, &["bounce=off", "mode=gtao"], &["gtao_quality=high,ultra", "radius=auto,0.5"]);
    for other in rows.iter().chain(&gtao) {
        println!("{:?}: FLIP {:.4}", other.point, other.flip);
        if at_derived_radius(other) {
            assert!(ssdo.flip < other.flip - 0.005, "SSDO FLIP {} vs {:?} {}", ssdo.flip, other.point, other.flip);
        } else {
            assert!(ssdo.flip < other.flip + 0.004, "SSDO FLIP {} vs {:?} {}", ssdo.flip, other.point, other.flip);
        }
    }
}

/// The bunny under a constant sky: SSDO at its defaults is below PBR, SSAO, AO and GTAO
/// at every sample count and preset tried at the derived radius; at a local radius
/// (0.35) GTAO with the same sky cameras comes below it (docs/design/algorithm.md), by
/// less than 0.004. It does not regress (measured, seeds 1 and 2: SSDO 0.0272; GTAO at
/// the derived radius 0.0506, at 0.35 0.0247, seed 1; the guard fails at a rise of
/// 0.004).
#[test]
fn ssdo_at_its_defaults_beats_the_baselines_under_the_sky() {
    let bunny = ("tests/scenes/bunny_sky.toml", "tests/references/bunny_sky_d2.exr");
    let ssdo = &run_seeds(bunny.0, bunny.1, &[], &["mode=ssdo"], 2)[0];
    println!("SSDO at its defaults, seeds 1-2: FLIP {:.4}", ssdo.flip);
    assert!(ssdo.flip < 0.0272 + 0.004, "SSDO's FLIP {} regressed (measured 0.0272)", ssdo.flip);
    let rows = run(bunny.0, bunny.1, &[], &["mode=pbr,ssao,ao", "samples=2x4,8x8", "radius=auto,0.35"]);
    let gtao = run(bunny.0, bunny.1, &["mode=gtao"], &["gtao_quality=high,ultra", "radius=auto,0.35"]);
    for other in rows.iter().chain(&gtao) {
        println!("{:?}: FLIP {:.4}", other.point, other.flip);
        if at_derived_radius(other) {
            assert!(ssdo.flip < other.flip - 0.003, "SSDO FLIP {} vs {:?} {}", ssdo.flip, other.point, other.flip);
        } else {
            assert!(ssdo.flip < other.flip + 0.004, "SSDO FLIP {} vs {:?} {}", ssdo.flip, other.point, other.flip);
        }
    }
}

/// Lit by the sky alone, the default scene's room is dark but for its open side. With
/// the far field (a radius from the scene, points over the whole radius, the depth
/// pyramid, the guard band, the wide view, the sky cameras) SSDO's FLIP at its defaults is at most 0.6x
/// the report's local sampling's (radius 0.6, one point per direction, measured here
/// in the same run without the sky cameras, 0.346), and does not regress (measured, seeds 1
/// and 2: 0.0408 with the sky cameras; the guard fails at a rise of 0.006).
#[test]
fn the_far_field_darkens_the_sky_lit_room() {
    let base = ["bounce=off", "lights=none", "exposure=4"];
    let reference = "tests/references/default_sky_d2.exr";
    let ssdo = &run_seeds("builtin", reference, &base, &["mode=ssdo"], 2)[0];
    let local = &run(
        "builtin",
        reference,
        &[&base[..], &["radius=0.6", "direction_steps=1", "sky_visibility=off"]].concat(),
        &["mode=ssdo"],
    )[0];
    println!("sky-lit FLIP {:.4} at the defaults, {:.4} with the report's local sampling", ssdo.flip, local.flip);
    assert!(ssdo.flip <= 0.6 * local.flip, "sky-lit FLIP {} against {} locally", ssdo.flip, local.flip);
    assert!(ssdo.flip < 0.0408 + 0.006, "sky-lit FLIP {} regressed (measured 0.0408)", ssdo.flip);
}

/// The bounce lowers the error against one bounce of path tracing, at the defaults, in
/// the default scene, the Cornell box and the arcade, each by at least a tenth of the
/// Cornell box's bounce-off error. Measured: default scene 0.146 -> 0.081
/// (every surface sending; 0.113 with the report's coloured senders alone), Cornell box
/// 0.180 -> 0.106, arcade 0.135 -> 0.111 (with the wide view: without it the roof and
/// the floor in front, off screen, do not occlude, and the bounce raised the error,
/// 0.119 -> 0.127).
#[test]
fn the_bounce_lowers_the_error_against_one_bounce_of_path_tracing() {
    let cornell = run("tests/scenes/cornell.toml", "tests/references/cornell_d3.exr", &[], &["bounce=off,on"]);
    let default = run("builtin", "tests/references/default_d3.exr", &[], &["bounce=off,on"]);
    let arcade = run("tests/scenes/arcade.toml", "tests/references/arcade_d3.exr", &[], &["bounce=off,on"]);
    let gap = row(&cornell, &[("bounce", "off")]).flip;
    for (name, rows) in [("Cornell box", &cornell), ("default scene", &default), ("arcade", &arcade)] {
        let off = row(rows, &[("bounce", "off")]);
        let on = row(rows, &[("bounce", "on")]);
        println!("{name}: FLIP {:.4} -> {:.4}, RMSE {:.5} -> {:.5}", off.flip, on.flip, off.rmse, on.rmse);
        assert!(on.flip < off.flip - 0.1 * gap, "{name}: FLIP {} with the bounce, {} without", on.flip, off.flip);
    }
}

/// Prefiltered senders (bounce_prefilter): in the Cornell box, whose ceiling holds a hot
/// spot under its light that a few samples per pixel hit or miss (blotches of noise the
/// blur leaves), reading each sender's L_dir averaged over its sample's footprint keeps
/// the bounce's energy (a mean, not a gain: mean L_ind within 10 %) and lowers the
/// error against one bounce of path tracing (RMSE at most 0.98x, FLIP lower).
/// Measured with cosine-distributed directions: mean L_ind 0.0597 -> 0.0538
/// (320x180), RMSE 0.0964 -> 0.0929, FLIP 0.1069 -> 0.1041 (640x360, seed 1); with
/// the report's uniform directions the prefilter took more (RMSE 0.1164 -> 0.1023).
#[test]
fn prefiltered_senders_keep_the_bounce_and_lower_its_error() {
    let device = device();
    let scene = Scene::load(&asset("tests/scenes/cornell.toml")).unwrap();
    let lind = |prefilter: &str| {
        // The screen-space senders alone: without the prefiltered chain the unseen
        // occluders send nothing (glsl/bounce.frag), so the two would differ by them.
        let s = settings(&scene, &[&format!("bounce_prefilter={prefilter}"), "sky_visibility=off", "radius=5.713"]);
        rendered(&device, &scene, &s, 320, 180).read_target(ImageName::LIND_HALF).unwrap()
    };
    let (off, on) = (lind("off"), lind("on"));
    assert!(on.data.iter().all(|v| v.is_finite()), "L_ind holds a NaN or an infinity");
    let mean =
        |t: &ssdo::TargetPixels| t.data.chunks(4).map(|c| luminance(c) as f64).sum::<f64>() / (t.data.len() / 4) as f64;
    let (mean_off, mean_on) = (mean(&off), mean(&on));
    println!("mean L_ind {mean_off:.5} -> {mean_on:.5}");
    assert!(mean_off > 0.01, "the Cornell box has no bounce: mean L_ind {mean_off}");
    assert!((mean_on / mean_off - 1.0).abs() < 0.1, "mean L_ind {mean_off} -> {mean_on}");
    assert_clean(&device);
    drop(device);
    let rows = run(
        "tests/scenes/cornell.toml",
        "tests/references/cornell_d3.exr",
        // At the radius the effect was measured at (the Cornell box's view height, 5.713:
        // at its mean free path, 3.6, the senders are nearer and the hot spot matters
        // less, RMSE 0.0563 against 0.0562).
        &["sky_visibility=off", "radius=5.713"],
        &["bounce_prefilter=off,on"],
    );
    let (off, on) = (row(&rows, &[("bounce_prefilter", "off")]), row(&rows, &[("bounce_prefilter", "on")]));
    assert!(on.rmse < 0.98 * off.rmse, "RMSE {} with prefiltered senders, {} without", on.rmse, off.rmse);
    assert!(on.flip < off.flip, "FLIP {} with prefiltered senders, {} without", on.flip, off.flip);
}

/// `ssdo eval` writes a CSV row per configuration and a plot.
#[test]
fn the_eval_command_writes_a_csv_and_a_plot() {
    setup();
    let dir = std::env::temp_dir().join(format!("ssdo-eval-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (csv, plot, heat) = (dir.join("e.csv"), dir.join("e.png"), dir.join("heat"));
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_ssdo"))
        .args(["eval", "--reference", asset("tests/references/default_d2.exr").to_str().unwrap()])
        .args(["--sweep", "mode=ssdo,ssao,pbr", "--sweep", "samples=2x2,2x4", "--frames", "1", "--warmup", "0"])
        .args(["--seeds", "2"])
        .args(["--csv", csv.to_str().unwrap(), "--plot", plot.to_str().unwrap(), "--heatmap", heat.to_str().unwrap()])
        .env("SSDO_VALIDATION", "1")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1 + 6, "{text}");
    assert!(lines[0].contains("frame_ms,rmse,psnr_db,flip,pareto,seeds,flip_min,flip_max"), "{text}");
    let header: Vec<&str> = lines[0].split(',').collect();
    let column = |line: &str, name: &str| -> String {
        let i = header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no column {name}"));
        line.split(',').nth(i).unwrap().to_string()
    };
    let value = |line: &str, name: &str| -> f64 { column(line, name).parse().unwrap() };
    assert!(lines.iter().skip(1).any(|l| column(l, "pareto") == "true"), "a Pareto front: {text}");
    // Two pattern seeds per configuration: the mean lies within the two seeds' FLIP; the
    // random pattern's modes draw two different images, PBR (no pattern) the same one.
    for l in lines.iter().skip(1) {
        assert_eq!(column(l, "seeds"), "2", "{l}");
        let (lo, mean, hi) = (value(l, "flip_min"), value(l, "flip"), value(l, "flip_max"));
        assert!(lo <= mean + 1e-5 && mean <= hi + 1e-5, "{l}");
        match column(l, "run_mode").as_str() {
            "pbr" => assert_eq!(lo, hi, "PBR does not depend on the seed: {l}"),
            _ => assert!(hi > lo, "another seed, another pattern and image: {l}"),
        }
    }
    let img = image::open(&plot).unwrap().to_rgb8();
    assert!(img.pixels().filter(|p| p.0 != [255, 255, 255]).count() > 5000, "the plot has content");
    assert_eq!(std::fs::read_dir(&heat).unwrap().count(), 6, "a heat map per configuration");
}
