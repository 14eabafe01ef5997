//! The depth pyramid on lavapipe, validation on: each texel of a coarse level is one
//! texel of the block it stands for, and across a level those texels sit, on average,
//! at the blocks' centres (SAO's rotated grid), not all at one corner.

mod common;

use common::*;
use ssdo::render::names::ImageName;
use ssdo::Scene;

/// Level k's texels, matched to the level-0 pixel of their block whose depths they hold
/// (all four channels, bit for bit; blocks where several pixels hold the same values are
/// left out): every surface texel has its match, and
/// the matches' mean offset from the blocks' centres is under a sixteenth of the block
/// (a quarter of a pixel at least) in each axis at every level. A blit that keeps one corner of every block puts the mean
/// (2^k − 1)/2 pixels off: 1.5 at level 2, 3.5 at level 3, 7.5 at level 4.
#[test]
fn coarse_levels_keep_a_texel_of_their_block_centred_on_average() {
    let device = device();
    let mut scene = Scene::builtin().unwrap();
    // The camera rolled by 30 degrees: the floor's depth then changes along both axes of
    // the image, and few pixels of a block share their values.
    let forward = (scene.camera.target - scene.camera.eye).normalize();
    scene.camera.up = glam::Quat::from_axis_angle(forward, 30f32.to_radians()) * scene.camera.up;
    let s = settings(&scene, &["half_resolution=off", "far_field=on", "wide_view=off"]);
    let mut r = rendered(&device, &scene, &s, 640, 360);
    let fine = r.read_target_level(ImageName::DEPTH_PYRAMID, 0).unwrap();
    assert!(fine.all_finite());
    let mut levels = 0;
    for level in 1..6u32 {
        let Ok(coarse) = r.read_target_level(ImageName::DEPTH_PYRAMID, level) else { break };
        levels += 1;
        let block = 1u32 << level;
        let (mut sum, mut matched, mut surfaces) = ([0.0f64; 2], 0usize, 0usize);
        for y in 0..coarse.height {
            for x in 0..coarse.width {
                let t = coarse.texel(x, y);
                assert!(t.iter().all(|v| v.is_finite()), "level {level} ({x}, {y}): {t:?}");
                // The background (no surface) is the same far depth everywhere.
                if t[0] >= scene.camera.far * 0.999 {
                    continue;
                }
                surfaces += 1;
                let mut hits = Vec::new();
                for by in 0..block {
                    for bx in 0..block {
                        let (px, py) = (x * block + bx, y * block + by);
                        if px < fine.width && py < fine.height && fine.texel(px, py) == t {
                            hits.push((bx, by));
                        }
                    }
                }
                assert!(!hits.is_empty(), "level {level} texel ({x}, {y}) holds no depth of its block");
                if let [(bx, by)] = hits[..] {
                    let centre = (block as f64 - 1.0) / 2.0;
                    sum[0] += bx as f64 - centre;
                    sum[1] += by as f64 - centre;
                    matched += 1;
                }
            }
        }
        assert!(
            matched > surfaces / 4 && matched > 10,
            "level {level}: {matched} of {surfaces} texels matched one pixel"
        );
        let mean = [sum[0] / matched as f64, sum[1] / matched as f64];
        println!(
            "level {level}: {matched} of {surfaces} surface texels matched; mean offset ({:.3}, {:.3}) px",
            mean[0], mean[1]
        );
        let tolerance = (block as f64 / 16.0).max(0.25);
        assert!(
            mean[0].abs() < tolerance && mean[1].abs() < tolerance,
            "level {level}: the texels sit ({:.2}, {:.2}) px off their blocks' centres on average",
            mean[0],
            mean[1]
        );
    }
    assert!(levels >= 3, "the pyramid has {levels} coarse levels");
    assert_clean(&device);
}
