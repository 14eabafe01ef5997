//! World-space sky visibility (the sky cameras) on lavapipe with validation and
//! synchronization validation on: a floor under a roof that no view of the camera
//! contains is occluded, an open plane stays open in every mode that reads the
//! cameras, a static point's visibility does not follow the camera, the cameras are
//! drawn once for a static scene and again after a turn of the main model (not after a
//! rebuild that keeps their image), and a black sky leaves them out.

mod common;

use common::*;
use glam::Vec3;
use ssdo::render::names::ImageName;
use ssdo::{Renderer, RendererOptions, Scene};

fn scene(text: &str) -> Scene {
    Scene::from_toml_str(text, std::path::Path::new("sky_visibility.toml")).unwrap()
}

/// A floor 40 across and a roof 3 above it over the middle 20 x 20 (facing down), a
/// constant sky. The camera stands under the roof looking down at 60 degrees: neither
/// its view nor the wide view (3 times wider, about the same axis) reaches above the
/// horizon, so the roof is in no view the camera has.
const UNDER_A_ROOF: &str = "[camera]\neye = [0, 1.5, 4]\ntarget = [0, 0, 3.134]\nfov_y = 45\n\
    [sky]\nradiance = 1\n\
    [[quad]]\norigin = [-20, 0, 20]\nedge_u = [40, 0, 0]\nedge_v = [0, 0, -40]\nalbedo = 0.5\n\
    [[quad]]\norigin = [-10, 3, -10]\nedge_u = [20, 0, 0]\nedge_v = [0, 0, 20]\nalbedo = 0.5\n";

/// A floor seen at 30 degrees from above, a constant sky, nothing else.
const FLOOR_ALONE: &str = "[camera]\neye = [0, 3, 5.2]\ntarget = [0, 0, 0]\n[sky]\nradiance = 1\n\
    [[quad]]\norigin = [-50, 0, 50]\nedge_u = [100, 0, 0]\nedge_v = [0, 0, -100]\nalbedo = 0.5\n";

/// The same floor with a wall far outside the view (40 units off), so that the sky
/// cameras exist (a floor alone leaves them out) and the middle of the floor is open.
const OPEN_FLOOR: &str = "[camera]\neye = [0, 3, 5.2]\ntarget = [0, 0, 0]\n[sky]\nradiance = 1\n\
    [[quad]]\norigin = [-50, 0, 50]\nedge_u = [100, 0, 0]\nedge_v = [0, 0, -100]\nalbedo = 0.5\n\
    [[quad]]\norigin = [-5, 0, -40]\nedge_u = [10, 0, 0]\nedge_v = [0, 2, 0]\nalbedo = 0.5\n";

/// DO's plain visibility (the ratio's alpha, full resolution, unblurred) averaged over
/// the pixels whose surface lies in `pred`.
fn visibility_where(r: &mut Renderer, pred: impl Fn(Vec3) -> bool) -> f32 {
    let positions = world_positions(r);
    let mask = region(&positions, pred);
    assert!(count(&mask) > 50, "too few pixels in the region: {}", count(&mask));
    let ratio = r.read_target(ImageName::DO_RATIO).unwrap();
    assert!(ratio.all_finite());
    mean_over(&ratio, &mask, |t| t[3])
}

/// The floor under the roof sees the sky only below the roof's edges, 7 to 13 units
/// away at a height of 3: below about 23 degrees of elevation, less than a fifth of the
/// cosine-weighted hemisphere. The screen-space test cannot know (the roof is in no
/// view): without the sky cameras the floor is open; with them it is closed but for
/// that ring.
#[test]
fn a_floor_under_a_roof_that_no_view_contains_is_occluded() {
    let device = device();
    let sc = scene(UNDER_A_ROOF);
    let under = |p: Vec3| p.y < 0.01 && p.x.abs() < 1.5 && (p.z - 3.1).abs() < 1.0;
    let mut values = Vec::new();
    for sky in ["off", "on"] {
        let s = settings(&sc, &["half_resolution=off", "samples=8x8", "bounce=off", &format!("sky_visibility={sky}")]);
        let mut r = rendered(&device, &sc, &s, 192, 108);
        let names = r.image_names();
        assert_eq!(names.contains(&ImageName::SKY_CAMERAS), sky == "on", "sky_visibility={sky}: {names:?}");
        let v = visibility_where(&mut r, under);
        println!("sky_visibility={sky}: the floor under the roof has visibility {v:.3}");
        values.push(v);
    }
    assert!(values[0] > 0.8, "without the sky cameras nothing in view occludes the floor ({})", values[0]);
    assert!(values[1] < 0.3, "the roof no view contains must occlude the floor ({})", values[1]);
    assert_clean(&device);
}

/// An open plane: no sky camera may close a direction above it (no self-occlusion of
/// the plane seen at a slant, nor between the cameras' texels), in SSDO's visibility,
/// and in the world-space factor AO and GTAO multiply by.
#[test]
fn an_open_plane_stays_open_in_every_mode() {
    let device = device();
    let sc = scene(OPEN_FLOOR);
    let central = |p: Vec3| p.x.abs() < 3.0 && p.z.abs() < 3.0;
    let s = settings(&sc, &["half_resolution=off", "bounce=off"]);
    let mut r = rendered(&device, &sc, &s, 192, 108);
    let v = visibility_where(&mut r, central);
    println!("SSDO: the open plane's visibility {v:.4}");
    assert!(v > 0.995, "an open plane's DO visibility with the sky cameras: {v}");
    drop(r);
    for (mode, name, channel, open) in
        [("gtao", ImageName::GTAO_RAW, 3, 1.0f32), ("ao", ImageName::SSAO_RAW, 0, 0.0f32)]
    {
        let s = settings(&sc, &[&format!("mode={mode}"), "half_resolution=off", "radius=1"]);
        let mut r = rendered(&device, &sc, &s, 192, 108);
        assert!(r.image_names().contains(&ImageName::SKY_CAMERAS), "mode={mode} reads the sky cameras");
        let positions = world_positions(&mut r);
        let mask = region(&positions, central);
        let raw = r.read_target(name).unwrap();
        assert!(raw.all_finite());
        let m = mean_over(&raw, &mask, |t| t[channel]);
        println!("mode={mode}: {name:?} on the open plane {m:.4} (open: {open})");
        assert!((m - open).abs() < 0.03, "mode={mode}: the open plane reads {m}, open is {open}");
    }
    assert_clean(&device);
}

/// A static point's visibility does not follow the camera: the radius comes from the
/// scene, the far field from the sky cameras, so orbiting and zooming over the roof
/// scene leaves the floor under it as occluded as before, within the sampling noise.
#[test]
fn moving_the_camera_leaves_a_static_points_visibility() {
    let device = device();
    let mut sc = scene(UNDER_A_ROOF);
    let near_point = |p: Vec3| p.y < 0.01 && (p - Vec3::new(0.0, 0.0, 3.0)).length() < 0.6;
    let s = settings(&sc, &["half_resolution=off", "samples=8x8", "bounce=off"]);
    let mut values = Vec::new();
    // The scene's view, a turn of 90 degrees about the point, and a zoom to half the
    // distance (each still looking down steeply, the roof in no view).
    let views = [
        (Vec3::new(0.0, 1.5, 4.0), Vec3::new(0.0, 0.0, 3.134), 45.0),
        (Vec3::new(0.87, 1.5, 3.0), Vec3::new(0.0, 0.0, 3.0), 45.0),
        (Vec3::new(0.0, 0.75, 3.43), Vec3::new(0.0, 0.0, 3.0), 30.0),
    ];
    for (eye, target, fov) in views {
        sc.set_view(Some(eye), Some(target), Some(fov)).unwrap();
        let mut r = rendered(&device, &sc, &s, 192, 108);
        let v = visibility_where(&mut r, near_point);
        println!("eye {eye}: visibility around the point {v:.3}");
        values.push(v);
    }
    let spread = values.iter().fold(f32::MIN, |a, b| a.max(*b)) - values.iter().fold(f32::MAX, |a, b| a.min(*b));
    assert!(spread < 0.06, "the point's visibility moved with the camera: {values:?}");
    assert!(values.iter().all(|v| *v < 0.3), "the roof occludes the point from every view: {values:?}");
    assert_clean(&device);
}

/// The sky cameras of a static scene are drawn in the first frame only (S² views, the
/// default 16 x 16), and again, once, after the main model turns: the frame of the turn
/// redraws a sixteenth of them (a model that keeps turning redraws that many every
/// frame), the first frame at rest the rest.
#[test]
fn the_sky_cameras_are_drawn_once_and_again_after_a_turn() {
    let device = device();
    let sc = Scene::builtin().unwrap();
    let s = settings(&sc, &[]);
    let views = (s.sky_cameras * s.sky_cameras) as u64;
    let mut r = Renderer::new(device.clone(), &sc, &s, 96, 54, RendererOptions::default()).unwrap();
    for _ in 0..100 {
        r.render().unwrap();
    }
    assert_eq!(r.views_drawn().1, views, "100 frames of a static scene draw the sky cameras once");
    r.set_main_rotation(90.0);
    for _ in 0..3 {
        r.render().unwrap();
    }
    assert_eq!(r.views_drawn().1, 2 * views, "a turn of the main model draws them once more");
    for k in 1..=4 {
        r.set_main_rotation(90.0 + 10.0 * k as f32);
        r.render().unwrap();
        assert_eq!(r.views_drawn().1, 2 * views + 16 * k, "a turning model redraws 16 views a frame");
    }
    r.render().unwrap();
    assert_eq!(r.views_drawn().1, 3 * views + 48, "at rest the rest are redrawn at once");
    drop(r);
    assert_clean(&device);
}

/// A rebuild of the frame that keeps the sky cameras' image (a change of mode, of the
/// bounce) keeps their views and draws none: DO under the roof reads the same
/// visibility as before, which it could not if the kept image were taken for new (a new
/// one is cleared to the far end: every direction open). A new image (another size)
/// is drawn whole.
#[test]
fn a_rebuild_that_keeps_the_sky_cameras_draws_none_of_them() {
    let device = device();
    let sc = scene(UNDER_A_ROOF);
    let s = settings(&sc, &["half_resolution=off", "blur=off"]);
    let views = (s.sky_cameras * s.sky_cameras) as u64;
    let mut r = Renderer::new(device.clone(), &sc, &s, 160, 90, RendererOptions::default()).unwrap();
    r.render().unwrap();
    let under = |p: Vec3| p.y.abs() < 0.01 && p.x.abs() < 3.0 && p.z.abs() < 3.0;
    let first = visibility_where(&mut r, under);
    assert!(first < 0.3, "the roof occludes the floor: {first}");
    for change in [["mode=ao"], ["mode=ssdo"], ["bounce=off"], ["bounce=on"]] {
        r.set_settings(&settings(&sc, &[&["half_resolution=off", "blur=off"][..], &change[..]].concat())).unwrap();
        r.render().unwrap();
    }
    assert_eq!(r.views_drawn().1, views, "four rebuilds that keep the image draw no view");
    let again = visibility_where(&mut r, under);
    assert_eq!(again, first, "the kept views give the visibility the first frame had");
    r.set_settings(&settings(&sc, &["half_resolution=off", "blur=off", "sky_camera_size=128"])).unwrap();
    r.render().unwrap();
    assert_eq!(r.views_drawn().1, 2 * views, "a new size is a new image, drawn whole");
    let smaller = visibility_where(&mut r, under);
    assert!(smaller < 0.3, "128 texels a side see the roof too: {smaller}");
    drop(r);
    assert_clean(&device);
}

/// Where the sky is black there is no sky light to occlude, and over a floor alone no
/// direction of it is hidden: the plan leaves the cameras out and says why; a lit sky
/// over a floor and a wall keeps them, and sky_visibility=off leaves them out too.
#[test]
fn a_black_sky_leaves_the_sky_cameras_out() {
    let lit = scene(OPEN_FLOOR);
    let black = scene(&OPEN_FLOOR.replace("radiance = 1", "radiance = 0"));
    for mode in ["ssdo", "ao", "gtao"] {
        let s = settings(&lit, &[&format!("mode={mode}")]);
        let plan = ssdo::plan_for_scene(&lit, &s).unwrap();
        assert!(plan.passes.iter().any(|p| p.name == "sky_cameras"), "mode={mode}: a lit sky keeps the cameras");
        let plan = ssdo::plan_for_scene(&black, &s).unwrap();
        assert!(!plan.passes.iter().any(|p| p.name == "sky_cameras"), "mode={mode}: a black sky leaves them out");
        assert!(
            plan.left_out.iter().any(|l| l.name == "sky_cameras" && l.reason.contains("black")),
            "mode={mode}: {:?}",
            plan.left_out
        );
        // A floor alone: nothing rises above it, no direction of the sky is hidden.
        let alone = scene(FLOOR_ALONE);
        let plan = ssdo::plan_for_scene(&alone, &settings(&alone, &[&format!("mode={mode}")])).unwrap();
        assert!(
            plan.left_out.iter().any(|l| l.name == "sky_cameras" && l.reason.contains("nothing in the scene rises")),
            "mode={mode}: {:?}",
            plan.left_out
        );
        let off = settings(&lit, &[&format!("mode={mode}"), "sky_visibility=off"]);
        let plan = ssdo::plan_for_scene(&lit, &off).unwrap();
        assert!(plan.left_out.iter().any(|l| l.name == "sky_cameras" && l.reason == "sky_visibility=off"));
    }
    // Four quads of 256 x 256 cells, 524,288 triangles: times 256 cameras they exceed
    // what the cameras may draw (2^26); times 16 they do not.
    let quad = "[[quad]]\norigin = [-5, 0, 5]\nedge_u = [10, 0, 0]\nedge_v = [0, 0, -10]\ndivisions = 256\n";
    let dense =
        scene(&format!("{OPEN_FLOOR}{quad}{quad}").replace("albedo = 0.5\n", "albedo = 0.5\ndivisions = 256\n"));
    assert_eq!(dense.triangle_count(), 4 * 2 * 256 * 256);
    let plan = ssdo::plan_for_scene(&dense, &settings(&dense, &[])).unwrap();
    assert!(
        plan.left_out.iter().any(|l| l.name == "sky_cameras" && l.reason.contains("exceed")),
        "{:?}",
        plan.left_out
    );
    let plan = ssdo::plan_for_scene(&dense, &settings(&dense, &["sky_cameras=4"])).unwrap();
    assert!(plan.passes.iter().any(|p| p.name == "sky_cameras"));
}

/// A direction that leaves a closed room through an opening (the window, the skylight)
/// reaches points behind its walls, which the screen-space test would call occluded (a
/// wall without a back face has no thickness it knows). With the sky cameras such a hit
/// is theirs to judge: the room's walls and floor, lit only through the openings, keep their
/// visibility when r_max grows from 0.3 (where few directions reach past an opening) to
/// 3 (most of the room). Judged by the screen test, it lost 30 % of it.
#[test]
fn directions_through_an_opening_are_not_closed_by_the_walls_behind_it() {
    let device = device();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/scenes/interior_room.toml");
    let sc = Scene::load(&path).unwrap();
    // Every surface of the room but its ceiling (whose visibility is all but zero).
    let inside = |p: Vec3| p.y < 2.9;
    let mut values = Vec::new();
    for radius in ["0.3", "3"] {
        let s = settings(&sc, &["half_resolution=off", "samples=8x8", "bounce=off", &format!("radius={radius}")]);
        let mut r = rendered(&device, &sc, &s, 192, 108);
        let v = visibility_where(&mut r, inside);
        println!("r_max {radius}: the room's visibility {v:.4}");
        values.push(v);
    }
    assert!(values[0] > 0.01, "the room sees the sky through the openings ({})", values[0]);
    let kept = values[1] / values[0];
    assert!(kept > 0.88, "a longer radius closed directions through the openings: {:.2} of the visibility kept", kept);
    assert_clean(&device);
}
