//! Bare model files (an OBJ, a glTF) as scenes: framed by a camera looking at their
//! bounds and lit by a sky and one light where the file brings neither.

use std::path::Path;

use glam::{Mat4, Vec3};

use super::gltf_file::{load_gltf, GltfOptions};
use super::obj::{load_obj, ObjOptions};
use super::{Camera, Files, Material, Mesh, PointLight, Scene, Sky};
use crate::error::{Error, Result};
use crate::settings::Settings;

/// A bare OBJ: framed by a camera looking at its bounds, lit by a sky and one light.
pub fn load_bare_obj(files: &Files, path: &Path) -> Result<Scene> {
    let mut materials = Vec::new();
    let mut textures = Vec::new();
    let parts = load_obj(files, path, &ObjOptions::default(), &mut materials, &mut textures)?;
    let meshes: Vec<Mesh> = parts.into_iter().map(|p| p.into_mesh(Mat4::IDENTITY, true)).collect();
    let mut scene = bare_scene(path, meshes, materials, textures);
    scene.camera = framing_camera(scene.bounds());
    scene.lights.push(key_light(scene.bounds()));
    scene.validate()?;
    Ok(scene)
}

/// A bare glTF file: its meshes in their nodes' places, its first perspective camera and
/// its point lights; without a camera it is framed, without lights lit, as a bare OBJ.
pub fn load_bare_gltf(files: &Files, path: &Path) -> Result<Scene> {
    let mut materials = Vec::new();
    let mut textures = Vec::new();
    let content = load_gltf(files, path, &GltfOptions::default(), &mut materials, &mut textures)?;
    let meshes: Vec<Mesh> = content.parts.into_iter().map(|p| p.into_mesh(Mat4::IDENTITY, true)).collect();
    let mut scene = bare_scene(path, meshes, materials, textures);
    let bounds = scene.bounds();
    scene.camera = match &content.camera {
        Some(c) => {
            let camera = c.to_camera(bounds);
            camera.check().map_err(|m| Error::input(path, None, format!("the file's camera: {m}")))?;
            camera
        }
        None => framing_camera(bounds),
    };
    scene.lights = content.lights;
    if scene.lights.is_empty() {
        scene.lights.push(key_light(bounds));
    }
    scene.validate()?;
    Ok(scene)
}

/// The scene of a bare model file: a grey sky and the default settings (r_max derived
/// from the model's bounds and the framing camera).
fn bare_scene(path: &Path, meshes: Vec<Mesh>, materials: Vec<Material>, textures: Vec<super::Texture>) -> Scene {
    Scene {
        source: path.to_path_buf(),
        meshes,
        materials,
        textures,
        camera: Camera { eye: Vec3::Z, target: Vec3::ZERO, up: Vec3::Y, fov_y_deg: 40.0, near: 0.01, far: 10.0 },
        lights: Vec::new(),
        sky: Sky::Constant(Vec3::splat(0.6)),
        settings: Settings::default(),
    }
}

/// Half the diagonal of `bounds`, never zero, so a single point or a flat mesh still frames.
fn bounding_radius((lo, hi): (Vec3, Vec3)) -> f32 {
    ((hi - lo).length() * 0.5).max(1e-6)
}

/// A camera looking at `bounds` from above and in front, the whole box in view.
fn framing_camera(bounds: (Vec3, Vec3)) -> Camera {
    let centre = (bounds.0 + bounds.1) * 0.5;
    let radius = bounding_radius(bounds);
    let fov = 40.0f32;
    let distance = radius / (fov.to_radians() * 0.5).sin() * 1.1;
    let dir = Vec3::new(0.35, 0.3, 1.0).normalize();
    Camera {
        eye: centre + dir * distance,
        target: centre,
        up: Vec3::Y,
        fov_y_deg: fov,
        near: (distance - radius * 1.5).max(distance * 1e-3),
        far: (distance + radius) * 4.0,
    }
}

/// One shadow-casting light above and beside `bounds`.
fn key_light(bounds: (Vec3, Vec3)) -> PointLight {
    let centre = (bounds.0 + bounds.1) * 0.5;
    let radius = bounding_radius(bounds);
    let light_pos = centre + Vec3::new(radius * 1.5, radius * 3.0, radius * 2.0);
    let d2 = (light_pos - centre).length_squared();
    // Irradiance at the centre of about 2 W/m² (a bright but not burnt-out surface).
    PointLight { name: "key".into(), position: light_pos, intensity: Vec3::splat(2.0 * d2), casts_shadows: true }
}
