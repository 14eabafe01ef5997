//! Error against path-traced references (issue: error against run time), on lavapipe
//! with validation on. The references in tests/references/ come from
//! tools/reference/make_references.sh (Mitsuba 3, 2048 spp).

mod common;

use common::*;
use ssdo::bench::SweepAxis;
use ssdo::eval::{evaluate, EvalRow, LinearImage};
use ssdo::Scene;

fn run(scene: &str, reference: &str, base: &[&str], sweeps: &[&str]) -> Vec<EvalRow> {
    let device = device();
    let scene = if scene == "builtin" { Scene::builtin().unwrap() } else { Scene::load(&asset(scene)).unwrap() };
    let reference = LinearImage::load_exr(&asset(reference)).unwrap();
    let axes: Vec<SweepAxis> = sweeps.iter().map(|s| SweepAxis::parse(s).unwrap()).collect();
    let s = settings(&scene, base);
    let rows = evaluate(&device, &scene, &s, &reference, &axes, 1, 0, &mut |_| {}, &mut |_, _| Ok(())).unwrap();
    for r in &rows {
        println!("{:?}: RMSE {:.5} PSNR {:.2} dB FLIP {:.4}", r.point, r.rmse, r.psnr_db, r.flip);
    }
    assert_clean(&device);
    rows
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

/// The Cornell box, sky and one light: SSDO's error is below the unoccluded PBR mode's
/// and below SSAO's at every sample count tried. SSAO's error does not fall with more
/// samples (0.2179 at 2x4 and 0.2180 at 8x8, which costs 0.9x SSDO at 2x4 on lavapipe),
/// so no SSAO budget reaches SSDO's error (README, error against run time).
#[test]
fn ssdo_beats_pbr_and_ssao_in_the_cornell_box() {
    let rows = run(
        "tests/scenes/cornell.toml",
        "tests/references/cornell_d2.exr",
        &["bounce=off"],
        &["mode=pbr,ssdo,ssao", "samples=2x4,8x8"],
    );
    let ssdo = row(&rows, &[("mode", "ssdo"), ("samples", "2x4")]);
    let pbr = row(&rows, &[("mode", "pbr")]);
    for ssao in rows.iter().filter(|r| r.mode == "ssao") {
        assert!(ssdo.flip < ssao.flip - 0.002, "SSDO FLIP {} vs SSAO {:?} {}", ssdo.flip, ssao.point, ssao.flip);
        assert!(ssdo.rmse < ssao.rmse, "SSDO RMSE {} vs SSAO {:?} {}", ssdo.rmse, ssao.point, ssao.rmse);
    }
    assert!(
        ssdo.flip < pbr.flip - 0.005 && ssdo.rmse < pbr.rmse,
        "SSDO {} / {} vs PBR {} / {}",
        ssdo.flip,
        ssdo.rmse,
        pbr.flip,
        pbr.rmse
    );
}

/// The bunny under a constant sky: SSDO's error is below PBR's. Against SSAO, SSDO wins
/// only with long-range sampling (radius 2.8, four points per direction), which costs
/// about twice the SSAO frame: at equal time SSAO's stronger darkening is closer to the
/// depth-2 reference, in which the ground beyond r_max blocks half of the lower sky
/// (the README gives the numbers).
#[test]
fn ssdo_beats_pbr_under_the_sky_and_ssao_with_long_range_sampling() {
    let rows = run(
        "tests/scenes/bunny_sky.toml",
        "tests/references/bunny_sky_d2.exr",
        &[],
        &["mode=pbr,ssao,ssdo", "radius=0.35,1.4,2.8", "direction_steps=1,4"],
    );
    let pbr = row(&rows, &[("mode", "pbr"), ("radius", "0.35"), ("direction_steps", "1")]);
    let plain = row(&rows, &[("mode", "ssdo"), ("radius", "0.35"), ("direction_steps", "1")]);
    assert!(plain.flip < pbr.flip - 0.003 && plain.rmse < pbr.rmse, "SSDO {} vs PBR {}", plain.flip, pbr.flip);
    let long = row(&rows, &[("mode", "ssdo"), ("radius", "2.8"), ("direction_steps", "4")]);
    let best_ssao = rows.iter().filter(|r| r.mode == "ssao").map(|r| r.flip).fold(f32::MAX, f32::min);
    assert!(long.flip < best_ssao - 0.003, "long-range SSDO {} vs the best SSAO {}", long.flip, best_ssao);
}

/// The default scene against the one-bounce reference: the bounce lowers the error, the
/// more as r_max grows (its patch area is π r_max² / N: at the scene's small default
/// radius it is faint).
#[test]
fn the_bounce_lowers_the_error_against_one_bounce_of_path_tracing() {
    let rows = run("builtin", "tests/references/default_d3.exr", &[], &["bounce=off,on", "radius=0.6,1.5"]);
    for (radius, gain) in [("0.6", 0.0), ("1.5", 0.001)] {
        let off = row(&rows, &[("bounce", "off"), ("radius", radius)]);
        let on = row(&rows, &[("bounce", "on"), ("radius", radius)]);
        println!("r_max {radius}: FLIP {:.4} -> {:.4}, RMSE {:.5} -> {:.5}", off.flip, on.flip, off.rmse, on.rmse);
        assert!(on.rmse <= off.rmse, "r_max {radius}: RMSE {} with the bounce, {} without", on.rmse, off.rmse);
        assert!(on.flip < off.flip - gain, "r_max {radius}: FLIP {} with the bounce, {} without", on.flip, off.flip);
    }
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
        .args(["--csv", csv.to_str().unwrap(), "--plot", plot.to_str().unwrap(), "--heatmap", heat.to_str().unwrap()])
        .env("SSDO_VALIDATION", "1")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1 + 6, "{text}");
    assert!(lines[0].contains("frame_ms,rmse,psnr_db,flip,pareto"));
    assert!(lines.iter().skip(1).any(|l| l.ends_with(",true")), "a Pareto front: {text}");
    let img = image::open(&plot).unwrap().to_rgb8();
    assert!(img.pixels().filter(|p| p.0 != [255, 255, 255]).count() > 5000, "the plot has content");
    assert_eq!(std::fs::read_dir(&heat).unwrap().count(), 6, "a heat map per configuration");
}
