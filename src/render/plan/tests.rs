//! Unit tests of `src/render/plan.rs`.

#![allow(clippy::field_reassign_with_default)]
use super::*;
use crate::render::graph::ImageSize;
use crate::render::names::ImageName;
use crate::render::passes::depth_pyramid;
use crate::settings::{BounceSource, Mode, Output};
use policy::SHADED_IN_ACCUMULATE;

fn names(plan: &FramePlan) -> Vec<&str> {
    plan.passes.iter().map(|p| p.name.as_str()).collect()
}

/// Asserts that `expected` runs in `plan`, in this order (other passes may run between).
fn assert_in_order(plan: &FramePlan, expected: &[&str]) {
    let names = names(plan);
    let mut at = names.iter();
    for e in expected {
        assert!(at.any(|n| n == e), "{e} is missing or out of order in {names:?}");
    }
}

/// The report's passes in its order (§2.1), as the default frame runs them at full size.
const REPORT_ORDER: [&str; 13] = [
    "gbuffer",
    "backface",
    "shadow_map",
    "shadow",
    "blur_shadow_h",
    "blur_shadow_v",
    "depth_pyramid",
    "ssdo",
    "bounce",
    "blur_do_bounce_h",
    "blur_do_bounce_v",
    "accumulate",
    "display",
];

#[test]
fn ssdo_frame_runs_the_report_passes_in_order() {
    let mut s = Settings::default();
    s.half_resolution = false;
    let plan = plan_frame(&s, 3).unwrap();
    assert_in_order(&plan, &REPORT_ORDER);
    // The sky cameras and the wide view are drawn before DO, which reads them.
    assert_in_order(&plan, &["sky_cameras", "wide_view", "ssdo"]);
    assert!(plan.left_out.iter().any(|l| l.name == "ssao"));
}

#[test]
fn at_half_resolution_the_blurs_run_on_half_sized_images_and_the_upsample_follows() {
    let plan = plan_frame(&Settings::default(), 3).unwrap();
    // The same passes as at full size: the accumulate pass upsamples what it sums.
    let full = plan_frame(&Settings { half_resolution: false, ..Settings::default() }, 3).unwrap();
    assert_eq!(names(&plan), names(&full));
    assert!(plan.left_out.iter().any(|l| l.name == "upsample" && l.reason.contains("accumulate pass upsamples")));
    let info = |n: ImageName| plan.images.iter().find(|i| i.name == n).unwrap_or_else(|| panic!("{n}")).info;
    for n in [ImageName::DO_RATIO_HALF, ImageName::LIND_HALF, ImageName::OCCLUDER_MASK, ImageName::SHADOW_RAW_HALF] {
        assert_eq!(info(n).size, ImageSize::HalfScreen, "{n}");
    }
    for n in [ImageName::DO_RATIO_BLURRED_HALF, ImageName::LIND_BLURRED_HALF] {
        assert_eq!(info(n).size, ImageSize::HalfScreen, "{n}");
    }
    // The depth pyramid starts at level 1 (half-sized): no tap reads level 0.
    let pyramid = info(ImageName::DEPTH_PYRAMID);
    assert_eq!((pyramid.size, pyramid.mips), (ImageSize::HalfScreen, depth_pyramid::MAX_LEVELS - 1));
    // Its layer 1 is the wide view's (the default); without one, a single layer.
    assert_eq!((pyramid.layers, pyramid.array, pyramid.layer_views), (2, true, true));
    let mut s = Settings::default();
    s.wide_view = 0.0;
    let plan_off = plan_frame(&s, 3).unwrap();
    let pyramid = plan_off.images.iter().find(|i| i.name == ImageName::DEPTH_PYRAMID).unwrap().info;
    assert_eq!(pyramid.layers, 1);
    assert!(!names(&plan_off).contains(&"wide_view"));
    assert!(plan_off.left_out.iter().any(|l| l.name == "wide_view" && l.reason == "wide_view=off"));
    for (half_resolution, far_field, size, mips) in [
        (false, true, ImageSize::Screen, depth_pyramid::MAX_LEVELS),
        (true, false, ImageSize::Screen, 1),
        (false, false, ImageSize::Screen, 1),
    ] {
        let mut s = Settings::default();
        (s.half_resolution, s.far_field) = (half_resolution, far_field);
        let plan = plan_frame(&s, 3).unwrap();
        let pyramid = plan.images.iter().find(|i| i.name == ImageName::DEPTH_PYRAMID).unwrap().info;
        assert_eq!((pyramid.size, pyramid.mips), (size, mips), "half {half_resolution} far {far_field}");
    }
    // The accumulate pass (shading, the lighting pass left out) upsamples the
    // half-sized shadow factors, the DO ratio and L_ind as it reads them.
    assert!(!plan.images.iter().any(|i| i.name == ImageName::SHADOW_BLURRED));
    assert_eq!(info(ImageName::SHADOW_BLURRED_HALF).size, ImageSize::HalfScreen);
    assert!(!plan.images.iter().any(|i| i.name == ImageName::DO_RATIO_BLURRED));
    // The raw DO ratio is not needed at full size: its view upsamples it on its own.
    assert!(!plan.images.iter().any(|i| i.name == ImageName::DO_RATIO));
    let mut s = Settings::default();
    s.output = Output::DoRatioRaw;
    let plan = plan_frame(&s, 3).unwrap();
    let view = plan.passes.iter().find(|p| p.name == "upsample_view").expect("the view's upsample");
    assert_eq!(view.io.writes, [ImageName::DO_RATIO]);
    // With temporal accumulation the history is half-sized too: the temporal pass
    // follows the bounce on the half-sized texels, the accumulate pass upsamples.
    let mut s = Settings::default();
    s.accumulate = 8;
    let plan = plan_frame(&s, 3).unwrap();
    let passes = names(&plan).join(" ");
    assert!(passes.contains("bounce temporal history_copy blur_do_bounce_h"), "{passes}");
    assert!(!passes.contains("upsample "), "{passes}");
    // A resting view keeps everything before DO but the frame's sample pattern; the
    // frames of a headless accumulation before its last stop after the history's copy.
    assert_eq!(plan.passes[plan.kept_at_rest].name, "sample_pattern", "{passes}");
    assert_eq!(plan.passes[plan.kept_at_rest + 1].name, "ssdo", "{passes}");
    assert_eq!(plan.passes[plan.history_passes - 1].name, "history_copy", "{passes}");
    let history = plan.images.iter().find(|i| i.name == ImageName("history_ratio")).expect("the history");
    assert_eq!(history.info.size, ImageSize::HalfScreen);
}

#[test]
fn switches_leave_passes_and_images_out() {
    let mut s = Settings::default();
    s.blur = false;
    s.backface = false;
    s.half_resolution = false;
    let plan = plan_frame(&s, 3).unwrap();
    // The defaults' passes less the back-face pass and every blur.
    let full = plan_frame(&Settings { half_resolution: false, ..Settings::default() }, 3).unwrap();
    let kept: Vec<&str> = names(&full).into_iter().filter(|n| *n != "backface" && !n.starts_with("blur_")).collect();
    assert_eq!(names(&plan), kept);
    let has = |plan: &FramePlan, n: ImageName| plan.images.iter().any(|i| i.name == n);
    assert!(!has(&plan, ImageName::BACKFACE_DEPTH));
    assert!(!has(&plan, ImageName::DO_RATIO_BLURRED));
    assert!(plan.left_out.iter().any(|l| l.name == "backface" && l.reason.contains("backface=off")));

    s.bounce = false;
    let without_lights = plan_frame(&s, 0).unwrap();
    // Less the shadows and the bounce too.
    let kept: Vec<&str> = kept.into_iter().filter(|n| !n.starts_with("shadow") && *n != "bounce").collect();
    assert_eq!(names(&without_lights), kept);
    let plan = without_lights;
    for t in [ImageName::SHADOW_MAP, ImageName::SHADOW_RAW, ImageName::OCCLUDER_MASK, ImageName::LIND_RAW] {
        assert!(!has(&plan, t), "{t}");
    }
    assert!(plan.left_out.iter().any(|l| l.name == "shadow_map" && l.reason.contains("no shadow-casting light")));
    assert!(plan.left_out.iter().any(|l| l.name == "bounce" && l.reason == "bounce=off"));
}

#[test]
fn a_shadow_blur_of_no_width_is_left_out_alone() {
    let mut s = Settings::default();
    s.shadow_blur_radius = 0;
    let plan = plan_frame(&s, 3).unwrap();
    let passes = names(&plan).join(" ");
    assert!(!passes.contains("blur_shadow"), "{passes}");
    assert!(
        passes.contains("shadow sky_cameras depth_pyramid"),
        "the raw shadow factors are read as they are: {passes}"
    );
    assert!(passes.contains("blur_do_bounce_h blur_do_bounce_v"), "the DO blur stays: {passes}");
    assert!(!plan.images.iter().any(|i| i.name == ImageName::SHADOW_BLURRED_HALF));
    assert!(plan.left_out.iter().any(|l| l.name == "blur_shadow" && l.reason == "shadow_blur_radius=0"));
    s.shadow_blur_radius = 2;
    let passes = names(&plan_frame(&s, 3).unwrap()).join(" ");
    assert!(passes.contains("shadow blur_shadow_h blur_shadow_v sky_cameras depth_pyramid"), "{passes}");
}

#[test]
fn the_accumulate_pass_shades_unless_the_lighting_is_kept_or_shown() {
    let shaded = |s: &Settings| {
        let plan = plan_frame(s, 3).unwrap();
        let ran = plan.passes.iter().any(|p| p.name == "lighting" || p.name == "pbr");
        let images = [ImageName::LDIFFUSE, ImageName::LSPECULAR, ImageName::LPBR];
        let made = plan.images.iter().any(|i| images.contains(&i.name));
        assert_eq!(ran, made, "{s}: the lighting pass and its images go together");
        if !ran {
            assert!(plan.left_out.iter().any(|l| l.reason == SHADED_IN_ACCUMULATE), "{s}");
        }
        !ran
    };
    let with = |edit: &dyn Fn(&mut Settings)| {
        let mut s = Settings::default();
        edit(&mut s);
        s
    };
    for mode in [Mode::Ssdo, Mode::Ao, Mode::Ssao] {
        assert!(shaded(&with(&|s| s.mode = mode)), "{mode:?} at the defaults");
        // Its images shown: the lighting pass writes them.
        let output = if mode == Mode::Ssao { Output::Lpbr } else { Output::Lspecular };
        assert!(!shaded(&with(&|s| (s.mode, s.output) = (mode, output))), "{mode:?} showing {output:?}");
    }
    // A bounce from blurred senders reads its diffuse term.
    assert!(!shaded(&with(&|s| s.bounce_source = BounceSource::Blurred)));
    // Under accumulation a headless render runs the accumulate pass in its last
    // frame alone, which shades; the viewer's resting view runs it every frame and
    // keeps the lighting pass (it depends on the view alone).
    assert!(shaded(&with(&|s| s.accumulate = 8)));
    let viewer = GraphOptions { present: true, ..GraphOptions::default() };
    let plan = build_graph(&with(&|s| s.accumulate = 8), 3, &viewer).unwrap().plan();
    let lighting = plan.passes.iter().position(|p| p.name == "lighting").unwrap();
    assert!(lighting < plan.kept_at_rest, "a resting view keeps the lighting pass");
    let plan = build_graph(&Settings::default(), 3, &viewer).unwrap().plan();
    assert!(!plan.passes.iter().any(|p| p.name == "lighting"), "without accumulation nothing keeps it");
}

#[test]
fn pbr_mode_needs_only_the_gbuffer_and_pbr() {
    let mut s = Settings::default();
    s.mode = Mode::Pbr;
    let plan = plan_frame(&s, 3).unwrap();
    assert_eq!(names(&plan), ["gbuffer", "pbr", "display"]);
    assert!(!plan.images.iter().any(|i| i.name == ImageName::SAMPLE_DIRECTIONS));
}

#[test]
fn ssao_mode_has_no_backface_pass() {
    let mut s = Settings::default();
    s.mode = Mode::Ssao;
    let plan = plan_frame(&s, 3).unwrap();
    assert_eq!(names(&plan), ["gbuffer", "ssao", "blur_ssao_h", "blur_ssao_v", "accumulate", "display"]);
}

/// GTAO mode: the shadow path of AO mode, its own pass and blur, no sample array, no
/// back-face pass; the blur left out with blur=off; `do_scalar` changes no pass of
/// SSDO's frame.
#[test]
fn gtao_mode_runs_its_pass_with_the_shadow_maps() {
    let mut s = Settings::default();
    s.mode = Mode::Gtao;
    let plan = plan_frame(&s, 3).unwrap();
    assert_eq!(
        names(&plan),
        [
            "gbuffer",
            "shadow_map",
            "shadow",
            "blur_shadow_h",
            "blur_shadow_v",
            "sky_cameras",
            "gtao",
            "blur_gtao_h",
            "blur_gtao_v",
            "accumulate",
            "display"
        ]
    );
    assert!(!plan.images.iter().any(|i| i.name == ImageName::SAMPLE_DIRECTIONS));
    // No blur, and no shadow-casting light on (what shadows=off makes of the scene's).
    s.blur = false;
    assert_eq!(names(&plan_frame(&s, 0).unwrap()), ["gbuffer", "sky_cameras", "gtao", "accumulate", "display"]);
    let ssdo = Settings::default();
    let scalar = Settings { do_scalar: true, ..Settings::default() };
    assert_eq!(names(&plan_frame(&ssdo, 3).unwrap()), names(&plan_frame(&scalar, 3).unwrap()));
}

#[test]
fn the_blurs_share_one_scratch_image_and_blurred_images_keep_their_source_format() {
    let mut s = Settings::default();
    s.half_resolution = false;
    let plan = plan_frame(&s, 3).unwrap();
    let count = |n: ImageName| plan.images.iter().filter(|i| i.name == n).count();
    assert_eq!(count(ImageName::BLUR_SCRATCH), 1);
    let format = |n: ImageName| plan.images.iter().find(|i| i.name == n).unwrap().info.format;
    assert_eq!(format(ImageName::SHADOW_BLURRED), format(ImageName::SHADOW_RAW));
    assert_eq!(format(ImageName::DO_RATIO_BLURRED), format(ImageName::DO_RATIO));
}

#[test]
fn outputs_that_the_frame_does_not_produce_are_refused() {
    let mut s = Settings::default();
    s.output = Output::SsaoRaw;
    let e = plan_frame(&s, 3).unwrap_err().to_string();
    assert!(e.contains("mode=ssao"), "{e}");
    // A name no output has is the parser's to refuse, with the list.
    let e = s.set("output", "nope").unwrap_err();
    assert!(e.contains("unknown output") && e.contains("view_depth"), "{e}");
}

#[test]
fn every_pass_reads_only_what_an_earlier_pass_wrote() {
    for (mode, blur, half, accumulate) in every_configuration() {
        {
            let mut s = Settings::default();
            s.mode = mode;
            s.blur = blur;
            s.half_resolution = half;
            s.accumulate = accumulate;
            let plan = plan_frame(&s, 3).unwrap();
            // Uploaded images and the history (kept from the frame before) hold data
            // before the first pass.
            let mut written: Vec<ImageName> = plan
                .images
                .iter()
                .filter(|i| matches!(i.lifetime, "uploaded" | "persistent"))
                .map(|i| i.name)
                .collect();
            for p in &plan.passes {
                for r in &p.io.reads {
                    assert!(
                        written.contains(r),
                        "{mode:?} blur={blur} half={half} accumulate={accumulate}: {} reads {} before it is written",
                        p.name,
                        r.name()
                    );
                }
                written.extend(&p.io.writes);
            }
        }
    }
}

/// Every mode with the blur, half resolution and temporal accumulation on and off.
fn every_configuration() -> Vec<(Mode, bool, bool, u32)> {
    let mut all = Vec::new();
    for mode in [Mode::Ssdo, Mode::Ssao, Mode::Ao, Mode::Pbr] {
        for blur in [false, true] {
            for half in [false, true] {
                for accumulate in [1, 8] {
                    all.push((mode, blur, half, accumulate));
                }
            }
        }
    }
    all
}

/// Every name a plan leaves out is a pass some plan runs, the family of a separable
/// pass's halves (`blur_do` for `blur_do_h` and `blur_do_v`), or the upsample of such a
/// blur that another pass does: a reason given for a name no pass has would tell
/// `ssdo passes` readers of a pass that does not exist.
#[test]
fn what_a_plan_leaves_out_is_a_pass_some_plan_runs() {
    let mut configurations = Vec::new();
    for mode in [Mode::Ssdo, Mode::Ssao, Mode::Ao, Mode::Gtao, Mode::Pbr] {
        for (blur, half, accumulate, bounce, shadows) in [
            (true, true, 1, true, true),
            (false, false, 8, false, false),
            (true, false, 8, true, false),
            (false, true, 1, false, true),
        ] {
            let mut s =
                Settings { mode, blur, half_resolution: half, accumulate, bounce, shadows, ..Settings::default() };
            s.shadow_correction = shadows;
            configurations.push(s.clone());
            s.bounce_source = BounceSource::Blurred;
            s.directional_occlusion = !blur;
            configurations.push(s);
        }
    }
    let mut run = std::collections::BTreeSet::new();
    let mut left = Vec::new();
    let viewer = GraphOptions { present: true, ..GraphOptions::default() };
    for s in &configurations {
        // Every buffer shown that the configuration makes, and a shaded frame under
        // accumulation in the viewer (where the lighting pass may be kept).
        for output in Output::ALL {
            let shown = Settings { output, ..s.clone() };
            for (lights, options) in [(3, &GraphOptions::default()), (0, &viewer)] {
                let Ok(graph) = build_graph(&shown, lights, options) else { continue };
                let plan = graph.plan();
                run.extend(plan.passes.iter().map(|p| p.name.clone()));
                left.extend(plan.left_out.iter().map(|l| (l.name.clone(), s.mode)));
            }
        }
    }
    let family = |name: &str| run.contains(&format!("{name}_h")) && run.contains(&format!("{name}_v"));
    // `upsample_X` says which pass upsamples the half-sized blurred X instead of a pass
    // of its own (the lighting pass, accumulate): X must be a blur some plan runs.
    let folded = |name: &str| name.strip_prefix("upsample_").is_some_and(|x| family(&format!("blur_{x}")));
    let is_run = |name: &str| run.contains(name) || family(name) || folded(name);
    let unknown: std::collections::BTreeSet<String> =
        left.iter().filter(|(n, _)| !is_run(n)).map(|(n, m)| format!("{n} ({m:?})")).collect();
    assert!(unknown.is_empty(), "left out, but no plan runs a pass of that name: {unknown:?}; run: {run:?}");
}
