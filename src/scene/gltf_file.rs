//! glTF 2.0 loading (`.gltf` with external or `data:` buffers, and `.glb`) through the
//! `gltf` crate's document model. Buffer bytes, accessors and images are read here, with
//! every offset and length checked against what the file holds, so that a broken file
//! is an error naming it rather than a panic or a read past the end.
//!
//! What a glTF file becomes:
//! - every mesh primitive of the default scene (or the first), placed by its node's world
//!   transform; triangles, strips and fans (points and lines are left out with a warning);
//!   normals computed where the file has none, as for OBJ;
//! - metallic-roughness materials: albedo ρ = base colour × (1 − metallic), specular
//!   F0 = 0.04 mixed towards the base colour by metallic, GGX α = roughness² (glTF's
//!   roughness is perceptual); the base-colour texture multiplies the albedo; a
//!   metallic-roughness texture is read per texel by the G-buffer pass (its mean stands
//!   in where one value is needed: an override, the material's listing);
//! - `alphaMode`: OPAQUE ignores alpha, MASK cuts at `alphaCutoff` (the base colour
//!   factor's alpha times the texture's) in the G-buffer and in every depth pass, BLEND is
//!   drawn as a cut-out at one half with a warning (one surface per G-buffer pixel);
//! - normal textures (TEXCOORD_0) with the file's TANGENT attribute, or MikkTSpace
//!   tangents where it has none;
//! - KHR_lights_punctual point lights: candela is lm/sr, and a renderer whose light unit
//!   is W/sr takes the number as it is (intensity × colour), as Blender's exporter means
//!   it; spot and directional lights are refused by name;
//! - the first perspective camera met walking the scene (orthographic ones are skipped
//!   with a warning).

use std::collections::BTreeMap;
use std::path::Path;

use glam::{Mat4, Vec3};
use gltf::khr_lights_punctual::Kind;

use super::gltf_read::{load_buffers, Reader};
use super::obj::MaterialOverride;
use super::{Camera, Files, Material, ModelPart, PointLight, Texture, MAX_LIGHTS, MAX_SHADOWED_LIGHTS};
use crate::error::{Error, Result};

/// Extensions whose presence in `extensionsRequired` the loader honours.
pub const SUPPORTED_EXTENSIONS: &[&str] = &["KHR_lights_punctual"];

/// How one glTF file is turned into meshes (the options a scene file's `[[mesh]]` sets).
#[derive(Clone, Debug, Default)]
pub struct GltfOptions {
    /// Meshes or nodes (by name) to leave out.
    pub exclude: Vec<String>,
    /// Applied to every material of the file.
    pub all_materials: MaterialOverride,
    /// Applied to the material of that name, after `all_materials`.
    pub by_name: BTreeMap<String, MaterialOverride>,
    /// Recompute smooth normals even where the file has some.
    pub recompute_normals: bool,
    /// Where the overrides come from (the scene file and line), for warnings.
    pub override_origin: String,
}

/// A perspective camera of the file. `far` is None where the file gives an infinite one.
pub struct GltfCamera {
    pub eye: Vec3,
    pub forward: Vec3,
    pub up: Vec3,
    pub fov_y_deg: f32,
    pub near: f32,
    pub far: Option<f32>,
}

impl GltfCamera {
    /// The renderer's camera, with `far` (when the file gives none) covering `bounds`.
    pub fn to_camera(&self, bounds: (Vec3, Vec3)) -> Camera {
        let (lo, hi) = bounds;
        let centre = (lo + hi) * 0.5;
        // The target only fixes the direction (and the viewer's orbit centre): put it
        // where the view axis passes the scene's centre, at least a little ahead.
        let extent = (hi - lo).length().max(1e-3);
        let ahead = (centre - self.eye).dot(self.forward).max(extent * 0.01);
        let farthest = super::farthest_corner(bounds, self.eye);
        Camera {
            eye: self.eye,
            target: self.eye + self.forward * ahead,
            up: self.up,
            fov_y_deg: self.fov_y_deg,
            near: self.near,
            far: self.far.unwrap_or((farthest * 1.5).max(self.near * 10.0)),
        }
    }
}

/// Everything a glTF file holds that the renderer uses.
pub struct GltfContent {
    /// The primitives, each in its node's place.
    pub parts: Vec<ModelPart>,
    pub camera: Option<GltfCamera>,
    pub lights: Vec<PointLight>,
}

/// Whether `path` names a glTF file (`.gltf` or `.glb`).
pub fn is_gltf(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("gltf") || e.eq_ignore_ascii_case("glb"))
}

/// Loads `path`, appending its materials and textures to the scene's.
pub fn load_gltf(
    files: &Files,
    path: &Path,
    options: &GltfOptions,
    materials: &mut Vec<Material>,
    textures: &mut Vec<Texture>,
) -> Result<GltfContent> {
    let bytes = files.read(path)?;
    let fail = |message: String| Error::input(path, None, message);
    let parsed = gltf::Gltf::from_slice_without_validation(&bytes).map_err(|e| match e {
        gltf::Error::Deserialize(json) => {
            Error::input(path, Some(json.line()).filter(|l| *l > 0), format!("not valid glTF JSON: {json}"))
        }
        other => fail(format!("not a glTF 2.0 file: {other}")),
    })?;
    let gltf::Gltf { document, blob } = parsed;
    for ext in document.extensions_required() {
        if !SUPPORTED_EXTENSIONS.contains(&ext) {
            return Err(fail(format!(
                "requires the extension {ext}, which ssdo does not support (supported: {})",
                SUPPORTED_EXTENSIONS.join(", ")
            )));
        }
    }
    for ext in document.extensions_used() {
        if !SUPPORTED_EXTENSIONS.contains(&ext) {
            log::warn!("{}: uses the extension {ext}, which ssdo ignores (it is not required)", path.display());
        }
    }
    let json = document.into_json();
    // gltf-json 1.4's validation indexes the POSITION accessor without a bounds check
    // (mesh.rs, primitive_validate_hook) and panics on a missing one: check first.
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (k, primitive) in mesh.primitives.iter().enumerate() {
            for (semantic, index) in &primitive.attributes {
                if index.value() >= json.accessors.len() {
                    let name = match semantic {
                        gltf::json::validation::Checked::Valid(s) => s.to_string(),
                        gltf::json::validation::Checked::Invalid => "(unknown)".to_string(),
                    };
                    return Err(fail(format!(
                        "mesh {m} primitive {k}: attribute {name} names accessor {}, but the file has {}",
                        index.value(),
                        json.accessors.len()
                    )));
                }
            }
        }
    }
    let document = gltf::Document::from_json(json).map_err(|e| fail(describe_invalid(&e)))?;
    let buffers = load_buffers(files, path, &document, blob)?;
    let mut reader = Reader { path, files, document: &document, buffers, textures: BTreeMap::new() };

    let mut parts = Vec::new();
    let mut camera = None;
    let mut lights = Vec::new();
    let mut material_of: BTreeMap<Option<usize>, usize> = BTreeMap::new();
    let mut skipped_modes = 0usize;

    let roots: Vec<gltf::Node> = match document.default_scene().or_else(|| document.scenes().next()) {
        Some(scene) => scene.nodes().collect(),
        None => {
            // No scene: every node that is no other node's child is a root.
            let children: std::collections::BTreeSet<usize> =
                document.nodes().flat_map(|n| n.children().map(|c| c.index()).collect::<Vec<_>>()).collect();
            document.nodes().filter(|n| !children.contains(&n.index())).collect()
        }
    };
    // Depth-first, parents before children; `on_path` rejects a node hierarchy with a
    // cycle (which JSON can express and validation does not catch).
    let mut stack: Vec<(gltf::Node, Mat4, Vec<usize>)> =
        roots.into_iter().rev().map(|n| (n, Mat4::IDENTITY, Vec::new())).collect();
    while let Some((node, parent, mut on_path)) = stack.pop() {
        if on_path.contains(&node.index()) {
            return Err(fail(format!("node {} is its own ancestor: the node hierarchy has a cycle", node.index())));
        }
        on_path.push(node.index());
        let local = Mat4::from_cols_array_2d(&node.transform().matrix());
        let world = parent * local;
        if !world.is_finite() {
            return Err(fail(format!("node {}: its transform is not finite", node_name(&node))));
        }
        let excluded = |name: Option<&str>| name.is_some_and(|n| options.exclude.iter().any(|e| e == n));
        if let Some(mesh) = node.mesh().filter(|m| !excluded(node.name()) && !excluded(m.name())) {
            for (k, primitive) in mesh.primitives().enumerate() {
                let mesh_name = mesh.name().map(str::to_string).unwrap_or_else(|| format!("mesh {}", mesh.index()));
                let name = format!("{mesh_name} primitive {k}");
                let Some((vertices, indices)) = reader.primitive(
                    &primitive,
                    &name,
                    options.recompute_normals,
                    primitive.material().normal_texture().is_some_and(|t| t.tex_coord() == 0),
                )?
                else {
                    skipped_modes += 1;
                    continue;
                };
                let key = primitive.material().index();
                let material = match material_of.get(&key) {
                    Some(m) => *m,
                    None => {
                        let m = reader.material(&primitive.material(), options, textures)?;
                        materials.push(m);
                        material_of.insert(key, materials.len() - 1);
                        materials.len() - 1
                    }
                };
                parts.push(ModelPart { name, vertices, indices, material, transform: world });
            }
        }
        if let (None, Some(cam)) = (&camera, node.camera()) {
            match cam.projection() {
                gltf::camera::Projection::Perspective(p) => {
                    let eye = world.transform_point3(Vec3::ZERO);
                    let forward = world.transform_vector3(-Vec3::Z).normalize_or_zero();
                    let up = world.transform_vector3(Vec3::Y).normalize_or_zero();
                    camera = Some(GltfCamera {
                        eye,
                        forward,
                        up,
                        fov_y_deg: p.yfov().to_degrees(),
                        near: p.znear(),
                        far: p.zfar(),
                    });
                }
                gltf::camera::Projection::Orthographic(_) => log::warn!(
                    "{}: camera {} is orthographic, which ssdo does not render; it is skipped",
                    path.display(),
                    cam.name().map(str::to_string).unwrap_or_else(|| cam.index().to_string())
                ),
            }
        }
        if let Some(light) = node.light() {
            let name = light.name().map(str::to_string).unwrap_or_else(|| format!("light {}", light.index()));
            let kind = match light.kind() {
                Kind::Point => None,
                Kind::Directional => Some("directional"),
                Kind::Spot { .. } => Some("spot"),
            };
            if let Some(kind) = kind {
                return Err(fail(format!(
                    "light \"{name}\" (node {}) is a {kind} light; ssdo renders point lights only \
                     (KHR_lights_punctual type \"point\")",
                    node.index()
                )));
            }
            if lights.len() == MAX_LIGHTS {
                return Err(fail(format!("at most {MAX_LIGHTS} lights per scene; light \"{name}\" is one more")));
            }
            let intensity = Vec3::from(light.color()) * light.intensity();
            let position = world.transform_point3(Vec3::ZERO);
            if !(intensity.is_finite() && intensity.min_element() >= 0.0 && position.is_finite()) {
                return Err(fail(format!("light \"{name}\": intensity and position must be finite, intensity >= 0")));
            }
            let casts_shadows = lights.len() < MAX_SHADOWED_LIGHTS;
            if !casts_shadows {
                log::warn!(
                    "{}: light \"{name}\" casts no shadow: at most {MAX_SHADOWED_LIGHTS} lights cast shadows",
                    path.display()
                );
            }
            lights.push(PointLight { name, position, intensity, casts_shadows });
        }
        for child in node.children().collect::<Vec<_>>().into_iter().rev() {
            stack.push((child, world, on_path.clone()));
        }
    }
    if skipped_modes > 0 {
        log::warn!(
            "{}: {skipped_modes} primitive(s) of points or lines left out (ssdo draws triangles)",
            path.display()
        );
    }
    if parts.is_empty() {
        return Err(fail("no triangles to draw: the scene has no mesh primitive of triangles".into()));
    }
    Ok(GltfContent { parts, camera, lights })
}

/// The node's name, or its index.
fn node_name(node: &gltf::Node) -> String {
    node.name().map(|n| format!("\"{n}\"")).unwrap_or_else(|| node.index().to_string())
}

/// The validation errors of the file, at most five of them, with their JSON paths.
fn describe_invalid(e: &gltf::Error) -> String {
    match e {
        gltf::Error::Validation(errors) => {
            let shown: Vec<String> = errors.iter().take(5).map(|(p, err)| format!("{p}: {err}")).collect();
            let more = if errors.len() > 5 { format!(" (and {} more)", errors.len() - 5) } else { String::new() };
            format!("invalid glTF: {}{more}", shown.join("; "))
        }
        other => format!("invalid glTF: {other}"),
    }
}
