//! The TOML scene file. See `assets/default.toml` for a commented example.

use std::collections::BTreeMap;
use std::path::Path;

use glam::{EulerRot, Mat4, Quat, Vec3};
use serde::Deserialize;
use toml::Spanned;

use super::gltf_file::{load_gltf, GltfOptions};
use super::obj::{load_obj, sanitise, MaterialOverride, ObjOptions};
use super::{shapes, Camera, Files, Material, Mesh, PointLight, Scene, Sky, SkyMap};
use crate::error::{Error, Result};
use crate::settings::Settings;

/// An RGB triple, or one number for grey.
#[derive(Clone, Copy, Debug, Deserialize)]
#[serde(untagged)]
enum Rgb {
    Grey(f32),
    Rgb([f32; 3]),
}

impl Rgb {
    fn vec(self) -> Vec3 {
        match self {
            Rgb::Grey(g) => Vec3::splat(g),
            Rgb::Rgb(c) => Vec3::from(c),
        }
    }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    camera: Spanned<CameraEntry>,
    sky: Option<Spanned<SkyEntry>>,
    #[serde(default)]
    light: Vec<Spanned<LightEntry>>,
    #[serde(default)]
    mesh: Vec<Spanned<MeshEntry>>,
    #[serde(default)]
    sphere: Vec<Spanned<SphereEntry>>,
    #[serde(default)]
    quad: Vec<Spanned<QuadEntry>>,
    #[serde(default)]
    settings: BTreeMap<String, Spanned<toml::Value>>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraEntry {
    eye: [f32; 3],
    target: [f32; 3],
    #[serde(default = "default_up")]
    up: [f32; 3],
    /// Vertical field of view in degrees.
    #[serde(default = "default_fov")]
    fov_y: f32,
    #[serde(default = "default_near")]
    near: f32,
    #[serde(default = "default_far")]
    far: f32,
}

fn default_up() -> [f32; 3] {
    [0.0, 1.0, 0.0]
}
fn default_fov() -> f32 {
    45.0
}
fn default_near() -> f32 {
    0.05
}
fn default_far() -> f32 {
    100.0
}
fn yes() -> bool {
    true
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SkyEntry {
    /// Constant radiance.
    radiance: Option<Rgb>,
    /// An equirectangular `.hdr` map.
    map: Option<String>,
    /// Multiplies the map.
    #[serde(default = "one")]
    scale: f32,
}

fn one() -> f32 {
    1.0
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct LightEntry {
    name: Option<String>,
    position: [f32; 3],
    /// Radiant intensity in W/sr.
    intensity: Rgb,
    #[serde(default = "yes")]
    shadows: bool,
}

/// Material values a shape or mesh entry may set (serde's `flatten` cannot be combined
/// with `deny_unknown_fields`, so each entry lists them itself).
fn material_override(
    albedo: Option<Rgb>,
    specular: Option<Rgb>,
    roughness: Option<f32>,
    bounce: Option<bool>,
) -> MaterialOverride {
    MaterialOverride { albedo: albedo.map(Rgb::vec), specular: specular.map(Rgb::vec), roughness, bounce }
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MaterialEntry {
    albedo: Option<Rgb>,
    specular: Option<Rgb>,
    roughness: Option<f32>,
    bounce: Option<bool>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct MeshEntry {
    /// An OBJ file; or `gltf`, a glTF 2.0 file (exactly one of the two).
    obj: Option<String>,
    gltf: Option<String>,
    /// A number or [x, y, z].
    scale: Option<Rgb>,
    /// Degrees about X, then Y, then Z.
    rotate: Option<[f32; 3]>,
    translate: Option<[f32; 3]>,
    #[serde(default)]
    exclude: Vec<String>,
    #[serde(default)]
    main: bool,
    #[serde(default)]
    recompute_normals: bool,
    albedo: Option<Rgb>,
    specular: Option<Rgb>,
    roughness: Option<f32>,
    bounce: Option<bool>,
    #[serde(default)]
    materials: BTreeMap<String, MaterialEntry>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct SphereEntry {
    center: [f32; 3],
    radius: f32,
    #[serde(default = "default_rings")]
    rings: u32,
    #[serde(default)]
    main: bool,
    albedo: Option<Rgb>,
    specular: Option<Rgb>,
    roughness: Option<f32>,
    bounce: Option<bool>,
}

fn default_rings() -> u32 {
    32
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
struct QuadEntry {
    origin: [f32; 3],
    edge_u: [f32; 3],
    edge_v: [f32; 3],
    #[serde(default = "default_divisions")]
    divisions: u32,
    albedo: Option<Rgb>,
    specular: Option<Rgb>,
    roughness: Option<f32>,
    bounce: Option<bool>,
}

fn default_divisions() -> u32 {
    1
}

/// 1-based line of a byte offset.
fn line_of(text: &str, offset: usize) -> usize {
    text.as_bytes()[..offset.min(text.len())].iter().filter(|b| **b == b'\n').count() + 1
}

/// Loads and parses a scene file.
pub fn load_scene(files: &Files, path: &Path) -> Result<Scene> {
    let bytes = files.read(path)?;
    let text =
        String::from_utf8(bytes).map_err(|_| Error::input(path, None, "not UTF-8 text: not a TOML scene file?"))?;
    parse_scene(files, &text, path)
}

/// Parses scene text; `path` names it in messages and anchors relative paths.
pub fn parse_scene(files: &Files, text: &str, path: &Path) -> Result<Scene> {
    let file: SceneFile = toml::from_str(text).map_err(|e| {
        let line = e.span().map(|s| line_of(text, s.start));
        Error::input(path, line, e.message().trim().to_string())
    })?;
    let at = |span: std::ops::Range<usize>| Some(line_of(text, span.start));

    let cam_span = file.camera.span();
    let c = file.camera.into_inner();
    let camera = Camera {
        eye: Vec3::from(c.eye),
        target: Vec3::from(c.target),
        up: Vec3::from(c.up),
        fov_y_deg: c.fov_y,
        near: c.near,
        far: c.far,
    };
    camera.check().map_err(|m| Error::input(path, at(cam_span), m))?;

    let sky = match file.sky {
        None => Sky::Constant(Vec3::ZERO),
        Some(s) => {
            let span = s.span();
            let s = s.into_inner();
            match (s.radiance, s.map) {
                (Some(_), Some(_)) => return Err(Error::input(path, at(span), "sky: give radiance or map, not both")),
                (Some(r), None) => {
                    let r = r.vec();
                    if !r.is_finite() || r.min_element() < 0.0 {
                        return Err(Error::input(
                            path,
                            at(span),
                            format!("sky radiance {r:?} must be finite and non-negative"),
                        ));
                    }
                    Sky::Constant(r)
                }
                (None, Some(m)) => {
                    if !(s.scale.is_finite() && s.scale >= 0.0) {
                        return Err(Error::input(path, at(span), "sky scale must be finite and non-negative"));
                    }
                    let map_path = files.resolve(path, &m);
                    let map = SkyMap::load(files, &map_path).map_err(|e| match e {
                        Error::Io { .. } => Error::input(path, at(span.clone()), format!("sky map: {e}")),
                        other => other,
                    })?;
                    Sky::Map { map, scale: s.scale }
                }
                (None, None) => Sky::Constant(Vec3::ZERO),
            }
        }
    };

    let mut lights: Vec<PointLight> = Vec::new();
    for (i, l) in file.light.into_iter().enumerate() {
        let span = l.span();
        let l = l.into_inner();
        // Refused rather than dropped: a light that silently does nothing is a bug report.
        if i == super::MAX_LIGHTS {
            return Err(Error::input(path, at(span), format!("at most {} lights per scene", super::MAX_LIGHTS)));
        }
        if l.shadows && lights.iter().filter(|l| l.casts_shadows).count() == super::MAX_SHADOWED_LIGHTS {
            return Err(Error::input(
                path,
                at(span),
                format!(
                    "at most {} lights can cast shadows (one shadow channel each); set shadows = false on this one",
                    super::MAX_SHADOWED_LIGHTS
                ),
            ));
        }
        let position = Vec3::from(l.position);
        let intensity = l.intensity.vec();
        if !position.is_finite() {
            return Err(Error::input(path, at(span), "light position must be finite"));
        }
        if !intensity.is_finite() || intensity.min_element() < 0.0 {
            return Err(Error::input(
                path,
                at(span),
                format!("light intensity {intensity:?} must be finite and non-negative"),
            ));
        }
        lights.push(PointLight {
            name: l.name.unwrap_or_else(|| format!("light {i}")),
            position,
            intensity,
            casts_shadows: l.shadows,
        });
    }

    let mut scene = Scene {
        source: path.to_path_buf(),
        meshes: Vec::new(),
        materials: Vec::new(),
        textures: Vec::new(),
        camera,
        lights,
        sky,
        settings: Settings::default(),
    };

    for entry in file.mesh {
        let span = entry.span();
        let m = entry.into_inner();
        let transform =
            placement(m.scale, m.rotate, m.translate).map_err(|msg| Error::input(path, at(span.clone()), msg))?;
        let all_materials = material_override(m.albedo, m.specular, m.roughness, m.bounce);
        let by_name: BTreeMap<String, MaterialOverride> = m
            .materials
            .iter()
            .map(|(k, v)| (k.clone(), material_override(v.albedo, v.specular, v.roughness, v.bounce)))
            .collect();
        let override_origin = format!("{}:{}", path.display(), line_of(text, span.start));
        // A missing file is reported at the line of the scene file that names it.
        let at_entry = |label: &str, e: Error| match e {
            Error::Io { .. } => Error::input(path, at(span.clone()), format!("{label}: {e}")),
            other => other,
        };
        let parts: Vec<super::ModelPart> = match (&m.obj, &m.gltf) {
            (Some(obj), None) => {
                let options = ObjOptions {
                    exclude: m.exclude.clone(),
                    all_materials,
                    by_name,
                    recompute_normals: m.recompute_normals,
                    override_origin,
                };
                let obj_path = files.resolve(path, obj);
                load_obj(files, &obj_path, &options, &mut scene.materials, &mut scene.textures)
                    .map_err(|e| at_entry("obj", e))?
            }
            (None, Some(gltf)) => {
                let options = GltfOptions {
                    exclude: m.exclude.clone(),
                    all_materials,
                    by_name,
                    recompute_normals: m.recompute_normals,
                    override_origin,
                };
                let gltf_path = files.resolve(path, gltf);
                // The scene file's camera and lights are the scene's; the glTF's own are
                // not used here (a bare glTF scene uses them).
                load_gltf(files, &gltf_path, &options, &mut scene.materials, &mut scene.textures)
                    .map_err(|e| at_entry("gltf", e))?
                    .parts
            }
            _ => {
                return Err(Error::input(
                    path,
                    at(span),
                    "[[mesh]] needs exactly one of obj = \"...\" or gltf = \"...\"",
                ))
            }
        };
        scene.meshes.extend(parts.into_iter().map(|p| p.into_mesh(transform, m.main)));
    }

    for entry in file.sphere {
        let span = entry.span();
        let s = entry.into_inner();
        let centre = Vec3::from(s.center);
        if !(centre.is_finite() && s.radius.is_finite() && s.radius > 0.0) {
            return Err(Error::input(path, at(span), "sphere needs a finite center and a positive radius"));
        }
        let (vertices, indices) = shapes::sphere(s.radius, s.rings);
        let over = material_override(s.albedo, s.specular, s.roughness, s.bounce);
        let name = format!("sphere {}", scene.meshes.len());
        let material =
            push_material(&mut scene, &over, name, format!("{}:{}", path.display(), line_of(text, span.start)));
        scene.meshes.push(Mesh {
            name: format!("sphere at {centre}"),
            vertices,
            indices,
            material,
            transform: Mat4::from_translation(centre),
            main: s.main,
        });
    }

    for entry in file.quad {
        let span = entry.span();
        let q = entry.into_inner();
        let (o, u, v) = (Vec3::from(q.origin), Vec3::from(q.edge_u), Vec3::from(q.edge_v));
        if !(o.is_finite() && u.is_finite() && v.is_finite()) || u.cross(v).length_squared() <= 0.0 {
            return Err(Error::input(path, at(span), "quad needs finite origin and two non-parallel edges"));
        }
        let (vertices, indices) = shapes::quad(o, u, v, q.divisions);
        let over = material_override(q.albedo, q.specular, q.roughness, q.bounce);
        let name = format!("quad {}", scene.meshes.len());
        let material =
            push_material(&mut scene, &over, name, format!("{}:{}", path.display(), line_of(text, span.start)));
        scene.meshes.push(Mesh {
            name: format!("quad at {o}"),
            vertices,
            indices,
            material,
            transform: Mat4::IDENTITY,
            main: false,
        });
    }

    if scene.meshes.is_empty() {
        return Err(Error::input(path, None, "the scene has no geometry: add a [[mesh]], [[sphere]] or [[quad]]"));
    }

    for (key, value) in &file.settings {
        let line = at(value.span());
        let text_value = match value.get_ref() {
            toml::Value::String(s) => s.clone(),
            toml::Value::Boolean(b) => if *b { "on" } else { "off" }.to_string(),
            toml::Value::Integer(i) => i.to_string(),
            toml::Value::Float(f) => f.to_string(),
            toml::Value::Array(items) => items
                .iter()
                .map(|v| match v {
                    toml::Value::String(s) => s.clone(),
                    other => other.to_string(),
                })
                .collect::<Vec<_>>()
                .join(","),
            other => other.to_string(),
        };
        scene.settings.set(key, &text_value).map_err(|m| Error::input(path, line, format!("[settings] {m}")))?;
        if key == "lights" {
            scene
                .settings
                .lights
                .check(scene.lights.len())
                .map_err(|m| Error::input(path, line, format!("[settings] {m}")))?;
        }
    }
    scene.validate()?;
    Ok(scene)
}

fn push_material(scene: &mut Scene, over: &MaterialOverride, name: String, origin: String) -> usize {
    let mut m = Material { name, ..Material::default() };
    over.apply(&mut m);
    scene.materials.push(sanitise(m, &origin));
    scene.materials.len() - 1
}

fn placement(scale: Option<Rgb>, rotate: Option<[f32; 3]>, translate: Option<[f32; 3]>) -> Result<Mat4, String> {
    let scale = scale.map(Rgb::vec).unwrap_or(Vec3::ONE);
    if !scale.is_finite() || scale.abs().min_element() <= 0.0 {
        return Err(format!("scale {scale:?} must be finite and non-zero"));
    }
    let r = Vec3::from(rotate.unwrap_or([0.0; 3]));
    let t = Vec3::from(translate.unwrap_or([0.0; 3]));
    if !r.is_finite() || !t.is_finite() {
        return Err("rotate and translate must be finite".into());
    }
    // Extrinsic X, then Y, then Z: R = Rz · Ry · Rx.
    let rotation = Quat::from_euler(EulerRot::ZYX, r.z.to_radians(), r.y.to_radians(), r.x.to_radians());
    Ok(Mat4::from_scale_rotation_translation(scale, rotation, t))
}

#[cfg(test)]
mod tests;
