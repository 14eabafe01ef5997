//! GTAO (`mode=gtao`) on lavapipe with validation and synchronization validation on:
//! nothing occludes an open plane and its bent normal is its normal, the crease at a
//! wall's foot approaches the analytic visibility 1/2, the sky is lit at the bent
//! normal, and the mode's buffers stay finite on stiff cases.

mod common;

use common::*;
use glam::Vec3;
use ssdo::render::names::ImageName;
use ssdo::Scene;

fn scene(text: &str) -> Scene {
    Scene::from_toml_str(text, std::path::Path::new("gtao.toml")).unwrap()
}

/// A floor seen at 30° from above, a constant sky, no lights.
const OPEN_FLOOR: &str = "[camera]\neye = [0, 3, 5.2]\ntarget = [0, 0, 0]\n[sky]\nradiance = 1\n\
    [[quad]]\norigin = [-50, 0, 50]\nedge_u = [100, 0, 0]\nedge_v = [0, 0, -100]\nalbedo = 0.5\n";

/// An open plane, seen at a slant: every slice's horizons lie on the plane, so the
/// visibility is 1. A slice alone can exceed 1 on a tilted plane (only the mean over the
/// slices' angles is 1): the blur over the tile averages them, and the raw mean over the
/// image is 1 too. The bent normal, averaged the same way, is the normal.
#[test]
fn an_open_plane_is_unoccluded_and_its_bent_normal_is_its_normal() {
    let device = device();
    let sc = scene(OPEN_FLOOR);
    for half in ["off", "on"] {
        let s = settings(&sc, &["mode=gtao", "radius=1", &format!("half_resolution={half}")]);
        let mut r = rendered(&device, &sc, &s, 192, 108);
        let blurred_name = if half == "on" { ImageName::GTAO_BLURRED_HALF } else { ImageName::GTAO_BLURRED };
        let raw_name = if half == "on" { ImageName::GTAO_RAW_HALF } else { ImageName::GTAO_RAW };
        let blurred = r.read_target(blurred_name).unwrap();
        let raw = r.read_target(raw_name).unwrap();
        assert!(blurred.all_finite() && raw.all_finite());
        // The floor's view-space normal: the camera looks down at 30°.
        let n_view = (r.camera().view().transform_vector3(Vec3::Y)).normalize();
        // Texels away from the image's border (whose taps leave the frame).
        let (w, h) = (blurred.width, blurred.height);
        let (mut v_min, mut v_sum, mut raw_sum, mut count, mut worst_dot) = (f32::MAX, 0.0f64, 0.0f64, 0, 1.0f32);
        for y in h / 8..h * 7 / 8 {
            for x in w / 8..w * 7 / 8 {
                let t = blurred.texel(x, y);
                v_min = v_min.min(t[3].min(1.0));
                v_sum += t[3].min(1.0) as f64;
                raw_sum += raw.texel(x, y)[3] as f64;
                count += 1;
                let b = Vec3::new(t[0], t[1], t[2]).normalize();
                worst_dot = worst_dot.min(b.dot(n_view));
            }
        }
        let (v_mean, raw_mean) = ((v_sum / count as f64) as f32, (raw_sum / count as f64) as f32);
        println!("half_resolution={half}: visibility mean {v_mean:.4}, min {v_min:.4}, raw mean {raw_mean:.4}, bent·n min {worst_dot:.4}");
        assert!(
            v_mean > 0.99 && v_min > 0.95,
            "half_resolution={half}: an open plane's visibility {v_mean} (min {v_min})"
        );
        assert!((raw_mean - 1.0).abs() < 0.03, "half_resolution={half}: the raw visibility's mean {raw_mean}");
        assert!(worst_dot > 0.98, "half_resolution={half}: the bent normal leaves the normal by acos({worst_dot})");
    }
    assert_clean(&device);
}

/// A floor meeting a tall wall, seen from in front: at the wall's foot the wall hides
/// every direction towards it, half of the cosine-weighted hemisphere (the analytic
/// visibility of a right-angled crease is 1/2); far from the wall (beyond the radius)
/// nothing is hidden. The bent normal at the foot leans away from the wall.
#[test]
fn the_crease_at_a_walls_foot_approaches_one_half() {
    let device = device();
    let text = "[camera]\neye = [0, 2.5, 6]\ntarget = [0, 0.5, 0]\n[sky]\nradiance = 1\n\
        [[quad]]\norigin = [-20, 0, 20]\nedge_u = [40, 0, 0]\nedge_v = [0, 0, -40]\nalbedo = 0.5\n\
        [[quad]]\norigin = [-20, 0, 0]\nedge_u = [40, 0, 0]\nedge_v = [0, 8, 0]\nalbedo = 0.5\n";
    let sc = scene(text);
    // GTAO's own estimate: the sky cameras' factor would count the wall beyond the
    // radius a second time (an engine's product of the two does).
    let s =
        settings(&sc, &["mode=gtao", "radius=1.5", "half_resolution=off", "gtao_quality=ultra", "sky_visibility=off"]);
    let mut r = rendered(&device, &sc, &s, 512, 288);
    let pos = world_positions(&mut r);
    // Unblurred: the blur would average the foot with rows farther from the wall.
    let gtao = r.read_target(ImageName::GTAO_RAW).unwrap();
    assert!(gtao.all_finite());
    let floor_at = |lo: f32, hi: f32| region(&pos, |p| p.y.abs() < 1e-3 && p.x.abs() < 1.5 && p.z > lo && p.z < hi);
    // Within a thirtieth of the radius from the wall (about one pixel row), where the
    // visibility of a wall within a hard radius r is 1/2 + (2/π)·x/r + O((x/r)²) < 0.52,
    // and beyond the radius. (Between the two GTAO sees less occlusion than a hard
    // radius would: its falloff weighs an occluder down over the last 0.615 of r.)
    let foot = floor_at(0.0, 0.05);
    let open = floor_at(1.8, 2.8);
    assert!(count(&foot) > 20 && count(&open) > 20, "the regions hold pixels: {} and {}", count(&foot), count(&open));
    let v_foot = mean_over(&gtao, &foot, |t| t[3]);
    // The raw visibility of one pixel's slices can exceed 1 on the open floor; its mean
    // over the region is what the blur makes of it.
    let v_open = mean_over(&gtao, &open, |t| t[3]);
    // The bent normal's view-space direction turned back to world space: it leans +z
    // (away from the wall at z = 0) at the foot.
    let inv = r.camera().view().inverse();
    let lean = mean_over(&gtao, &foot, |t| inv.transform_vector3(Vec3::new(t[0], t[1], t[2]).normalize()).z);
    println!("visibility at the foot {v_foot:.3}, beyond the radius {v_open:.3}; bent normal's lean {lean:.3}");
    assert!((v_foot - 0.5).abs() < 0.04, "the crease's visibility {v_foot}, analytic 0.5 to 0.52");
    assert!(v_open > 0.97, "beyond the radius the floor is open: {v_open}");
    assert!(lean > 0.2, "the bent normal leans away from the wall: {lean}");
    assert_clean(&device);
}

/// The sky is lit at the bent normal: under a sky map bright on one side only, the floor
/// at a wall's foot on the bright side sees only the bright half (the wall hides the
/// dark one). AO scales the irradiance at the normal, half bright and half dark, by the
/// visibility; GTAO looks it up at the bent normal, which leans towards the open, bright
/// half, so its floor is brighter, as the path tracer's is.
#[test]
fn the_sky_is_lit_at_the_bent_normal() {
    let device = device();
    let dir = std::env::temp_dir().join(format!("ssdo-gtao-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // 64 × 32 equirectangular map: bright (4) towards +z, dark (0.05) elsewhere.
    let (w, h) = (64u32, 32u32);
    let mut img = image::Rgb32FImage::new(w, h);
    for (x, _y, p) in img.enumerate_pixels_mut() {
        // u = 0.5 looks down -z; u = 0 and 1 look down +z (glsl/common/sky.glsl).
        let u = (x as f32 + 0.5) / w as f32;
        let bright = !(0.25..=0.75).contains(&u);
        *p = image::Rgb(if bright { [4.0; 3] } else { [0.05; 3] });
    }
    let map = dir.join("half_bright.hdr");
    image::DynamicImage::ImageRgb32F(img).save(&map).unwrap();
    let text = "[camera]\neye = [0, 2.5, 6]\ntarget = [0, 0.5, 0]\n[sky]\nmap = \"half_bright.hdr\"\n\
         [[quad]]\norigin = [-20, 0, 20]\nedge_u = [40, 0, 0]\nedge_v = [0, 0, -40]\nalbedo = 0.5\n\
         [[quad]]\norigin = [-20, 0, 0]\nedge_u = [40, 0, 0]\nedge_v = [0, 8, 0]\nalbedo = 0.5\n";
    std::fs::write(dir.join("scene.toml"), text).unwrap();
    let sc = Scene::load(&dir.join("scene.toml")).unwrap();
    let frame = |mode: &str| {
        let s = settings(&sc, &[&format!("mode={mode}"), "radius=1", "half_resolution=off"]);
        let mut r = rendered(&device, &sc, &s, 384, 216);
        let pos = world_positions(&mut r);
        let f = r.read_target(ImageName::FINAL).unwrap();
        assert!(f.all_finite() && f.data.iter().all(|v| *v >= 0.0), "{mode}: finite, non-negative radiance");
        let foot = region(&pos, |p| p.y.abs() < 1e-3 && p.x.abs() < 1.5 && p.z > 0.0 && p.z < 0.2);
        mean_over(&f, &foot, luminance)
    };
    let (gtao, ao) = (frame("gtao"), frame("ao"));
    println!("floor at the wall's foot: GTAO {gtao:.4}, AO {ao:.4}");
    assert!(gtao > 1.05 * ao, "the open half is the bright one: GTAO {gtao}, AO {ao}");
    let _ = std::fs::remove_dir_all(&dir);
    assert_clean(&device);
}
