//! Shared test harness: a validated lavapipe device, renders, read-backs, regions.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::sync::{Arc, Once};

use glam::{Vec3, Vec4};
use ssdo::render::names::ImageName;
use ssdo::vk::{Device, DeviceOptions};
use ssdo::{Renderer, RendererOptions, Scene, Settings, TargetPixels};

static SETUP: Once = Once::new();

/// lavapipe prints errors unless XDG_RUNTIME_DIR is a private directory.
pub fn setup() {
    SETUP.call_once(|| {
        let dir = std::env::temp_dir().join(format!("ssdo-xdg-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("create XDG_RUNTIME_DIR");
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(&dir, std::fs::Permissions::from_mode(0o700)).expect("chmod 700");
        }
        std::env::set_var("XDG_RUNTIME_DIR", &dir);
        let _ = env_logger::builder().is_test(true).try_init();
    });
}

/// A device with Khronos validation and synchronization validation, always.
pub fn device() -> Arc<Device> {
    setup();
    let device = Device::new(&DeviceOptions { validation: true, ..Default::default() })
        .expect("a Vulkan device (lavapipe) with the validation layer");
    assert!(device.validation_enabled);
    device
}

/// Fails the test if validation reported anything.
pub fn assert_clean(device: &Device) {
    let errors = device.validation_errors();
    assert!(errors.is_empty(), "{} validation error(s):\n{}", errors.len(), errors.join("\n"));
}

/// The path of a test asset.
pub fn asset(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}

/// A renderer of `scene` that has rendered one frame.
pub fn rendered(device: &Arc<Device>, scene: &Scene, settings: &Settings, w: u32, h: u32) -> Renderer {
    let mut r = Renderer::new(device.clone(), scene, settings, w, h, RendererOptions::default()).expect("renderer");
    r.render().expect("render");
    r
}

pub fn settings(scene: &Scene, assignments: &[&str]) -> Settings {
    let mut s = scene.settings.clone();
    for a in assignments {
        s.apply(a).unwrap_or_else(|e| panic!("{a}: {e}"));
    }
    s
}

/// World-space position of each pixel with geometry (from `view_depth`), or None.
pub fn world_positions(r: &mut Renderer) -> Vec<Option<Vec3>> {
    let depth = r.read_target(ImageName::VIEW_DEPTH).expect("view depth");
    let cam = *r.camera();
    let (w, h) = (depth.width, depth.height);
    let aspect = w as f32 / h as f32;
    let inv_view = cam.view().inverse();
    let t = cam.tan_half_fov();
    let mut out = Vec::with_capacity((w * h) as usize);
    for y in 0..h {
        for x in 0..w {
            let d = depth.texel(x, y)[0];
            if d >= cam.far {
                out.push(None);
                continue;
            }
            let u = (x as f32 + 0.5) / w as f32 * 2.0 - 1.0;
            let v = (y as f32 + 0.5) / h as f32 * 2.0 - 1.0;
            let p = Vec4::new(u * t * aspect * d, -v * t * d, -d, 1.0);
            out.push(Some((inv_view * p).truncate()));
        }
    }
    out
}

/// Rec. 709 luminance of an RGB texel.
pub fn luminance(t: &[f32]) -> f32 {
    0.2126 * t[0] + 0.7152 * t[1] + 0.0722 * t[2]
}

/// Mean of `f` over the pixels selected by `mask`; panics if none are selected.
pub fn mean_over(px: &TargetPixels, mask: &[bool], f: impl Fn(&[f32]) -> f32) -> f32 {
    let mut sum = 0.0f64;
    let mut n = 0usize;
    for (i, m) in mask.iter().enumerate() {
        if *m {
            let x = (i as u32) % px.width;
            let y = (i as u32) / px.width;
            sum += f(px.texel(x, y)) as f64;
            n += 1;
        }
    }
    assert!(n > 0, "the region selects no pixel");
    (sum / n as f64) as f32
}

/// Pixels whose world position satisfies `pred`.
pub fn region(positions: &[Option<Vec3>], pred: impl Fn(Vec3) -> bool) -> Vec<bool> {
    positions.iter().map(|p| p.map(&pred).unwrap_or(false)).collect()
}

pub fn count(mask: &[bool]) -> usize {
    mask.iter().filter(|m| **m).count()
}

/// Every target of the current frame, read back.
pub fn all_targets(r: &mut Renderer) -> Vec<TargetPixels> {
    let present: Vec<ImageName> = r.image_names();
    present.into_iter().map(|t| r.read_target(t).expect("read back")).collect()
}

pub mod gltf_writer;
