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
//!   metallic-roughness texture contributes its mean (the renderer keeps one F0 and one
//!   roughness per material);
//! - KHR_lights_punctual point lights: candela is lm/sr, and a renderer whose light unit
//!   is W/sr takes the number as it is (intensity × colour), as Blender's exporter means
//!   it; spot and directional lights are refused by name;
//! - the first perspective camera met walking the scene (orthographic ones are skipped
//!   with a warning).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use base64::Engine as _;
use glam::{Mat4, Vec3};
use gltf::accessor::{DataType, Dimensions};
use gltf::khr_lights_punctual::Kind;

use super::obj::{sanitise, MaterialOverride};
use super::{
    fill_missing_normals, Camera, Files, Material, PointLight, Texture, Vertex, MAX_LIGHTS, MAX_SHADOWED_LIGHTS,
};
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

/// One primitive of the file, in its node's place.
pub struct GltfPart {
    pub name: String,
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
    pub material: usize,
    /// The node's world transform.
    pub transform: Mat4,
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
        let farthest = (0..8)
            .map(|i| {
                let c = Vec3::new(
                    if i & 1 == 0 { lo.x } else { hi.x },
                    if i & 2 == 0 { lo.y } else { hi.y },
                    if i & 4 == 0 { lo.z } else { hi.z },
                );
                (c - self.eye).length()
            })
            .fold(0.0f32, f32::max);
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
    pub parts: Vec<GltfPart>,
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
                let Some((vertices, indices)) = reader.primitive(&primitive, &name, options.recompute_normals)? else {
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
                parts.push(GltfPart { name, vertices, indices, material, transform: world });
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

/// The bytes of a `data:` URI (base64 only, as glTF allows), or None for another URI.
fn data_uri(uri: &str) -> Option<std::result::Result<Vec<u8>, String>> {
    let rest = uri.strip_prefix("data:")?;
    let Some((header, payload)) = rest.split_once(',') else {
        return Some(Err("a data: URI without a comma".into()));
    };
    if !header.ends_with(";base64") {
        return Some(Err(format!("a data: URI that is not base64 ({header})")));
    }
    Some(
        base64::engine::general_purpose::STANDARD
            .decode(payload)
            .map_err(|e| format!("bad base64 in a data: URI: {e}")),
    )
}

/// A relative URI as a file path: percent-escapes decoded (glTF URIs are RFC 3986).
fn uri_path(uri: &str) -> std::result::Result<String, String> {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = bytes.get(i + 1..i + 3).and_then(|h| std::str::from_utf8(h).ok());
            match hex.and_then(|h| u8::from_str_radix(h, 16).ok()) {
                Some(b) => {
                    out.push(b);
                    i += 3;
                    continue;
                }
                None => return Err(format!("URI \"{uri}\" has a bad percent-escape")),
            }
        }
        out.push(bytes[i]);
        i += 1;
    }
    String::from_utf8(out).map_err(|_| format!("URI \"{uri}\" is not UTF-8 once decoded"))
}

/// Reads a URI's bytes: a data: URI, or a file next to `base`.
fn read_uri(files: &Files, base: &Path, uri: &str) -> std::result::Result<(Vec<u8>, Option<PathBuf>), String> {
    if let Some(data) = data_uri(uri) {
        return data.map(|d| (d, None));
    }
    if uri.contains("://") {
        return Err(format!("URI \"{uri}\" is not a relative file path (ssdo reads no network)"));
    }
    let file = files.resolve(base, &uri_path(uri)?);
    files.read(&file).map(|d| (d, Some(file.clone()))).map_err(|e| e.to_string())
}

/// Every buffer's bytes, each at least as long as the file declares.
fn load_buffers(
    files: &Files,
    path: &Path,
    document: &gltf::Document,
    mut blob: Option<Vec<u8>>,
) -> Result<Vec<Vec<u8>>> {
    let mut out = Vec::new();
    for buffer in document.buffers() {
        let i = buffer.index();
        let (data, what) = match buffer.source() {
            gltf::buffer::Source::Bin => match blob.take() {
                Some(b) => (b, "the GLB's BIN chunk".to_string()),
                None => {
                    return Err(Error::input(
                        path,
                        None,
                        format!("buffer {i} refers to a GLB BIN chunk the file lacks"),
                    ))
                }
            },
            gltf::buffer::Source::Uri(uri) => {
                let (data, file) =
                    read_uri(files, path, uri).map_err(|e| Error::input(path, None, format!("buffer {i}: {e}")))?;
                (data, file.map(|f| f.display().to_string()).unwrap_or_else(|| "its data: URI".into()))
            }
        };
        if data.len() < buffer.length() {
            return Err(Error::input(
                path,
                None,
                format!("buffer {i} declares {} bytes but {what} holds {}", buffer.length(), data.len()),
            ));
        }
        out.push(data);
    }
    Ok(out)
}

/// Reads accessors, primitives, materials and images of one file.
struct Reader<'a> {
    path: &'a Path,
    files: &'a Files,
    document: &'a gltf::Document,
    buffers: Vec<Vec<u8>>,
    /// glTF image index → index into the scene's textures.
    textures: BTreeMap<usize, usize>,
}

impl Reader<'_> {
    fn fail(&self, message: String) -> Error {
        Error::input(self.path, None, message)
    }

    /// The bytes of buffer view `view`, checked against its buffer.
    fn view_bytes(&self, view: &gltf::buffer::View) -> Result<&[u8]> {
        let buffer = &self.buffers[view.buffer().index()];
        let end = view.offset().checked_add(view.length());
        match end {
            Some(end) if end <= buffer.len() => Ok(&buffer[view.offset()..end]),
            _ => Err(self.fail(format!(
                "buffer view {}: {} bytes at offset {} overrun buffer {} ({} bytes)",
                view.index(),
                view.length(),
                view.offset(),
                view.buffer().index(),
                buffer.len()
            ))),
        }
    }

    /// Accessor `a` as `count` rows of `dims` floats (normalised integers mapped to
    /// [0, 1] or [−1, 1] as the glTF specification says; plain integers as their value).
    fn floats(&self, a: &gltf::Accessor, dims: Dimensions, what: &str) -> Result<Vec<f32>> {
        if a.dimensions() != dims {
            return Err(self.fail(format!(
                "accessor {} ({what}) is {:?}, expected {dims:?}",
                a.index(),
                a.dimensions()
            )));
        }
        self.components(a, what, |bytes, ty, normalized| {
            let v = match ty {
                DataType::F32 => f32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]),
                DataType::U8 if normalized => bytes[0] as f32 / 255.0,
                DataType::I8 if normalized => (bytes[0] as i8 as f32 / 127.0).max(-1.0),
                DataType::U16 if normalized => u16::from_le_bytes([bytes[0], bytes[1]]) as f32 / 65535.0,
                DataType::I16 if normalized => (i16::from_le_bytes([bytes[0], bytes[1]]) as f32 / 32767.0).max(-1.0),
                DataType::U8 => bytes[0] as f32,
                DataType::I8 => bytes[0] as i8 as f32,
                DataType::U16 => u16::from_le_bytes([bytes[0], bytes[1]]) as f32,
                DataType::I16 => i16::from_le_bytes([bytes[0], bytes[1]]) as f32,
                DataType::U32 => u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]]) as f32,
            };
            Ok(v)
        })
    }

    /// Accessor `a` as unsigned integer indices.
    fn indices(&self, a: &gltf::Accessor) -> Result<Vec<u32>> {
        if a.dimensions() != Dimensions::Scalar {
            return Err(self.fail(format!("accessor {} (indices) is {:?}, not scalar", a.index(), a.dimensions())));
        }
        self.components(a, "indices", |bytes, ty, _| match ty {
            DataType::U8 => Ok(bytes[0] as u32),
            DataType::U16 => Ok(u16::from_le_bytes([bytes[0], bytes[1]]) as u32),
            DataType::U32 => Ok(u32::from_le_bytes([bytes[0], bytes[1], bytes[2], bytes[3]])),
            other => Err(format!("indices of type {other:?} (glTF allows unsigned 8, 16 or 32 bits)")),
        })
    }

    /// Every component of accessor `a`, converted by `convert` from its little-endian
    /// bytes, with the accessor's extent checked against its buffer view.
    fn components<T: Copy + Default>(
        &self,
        a: &gltf::Accessor,
        what: &str,
        convert: impl Fn(&[u8], DataType, bool) -> std::result::Result<T, String>,
    ) -> Result<Vec<T>> {
        let i = a.index();
        if a.sparse().is_some() {
            return Err(self.fail(format!("accessor {i} ({what}) is sparse, which ssdo does not read")));
        }
        let ty = a.data_type();
        let comp = ty.size();
        let dims = a.dimensions().multiplicity();
        let count = a.count();
        let total =
            count.checked_mul(dims).ok_or_else(|| self.fail(format!("accessor {i}: count {count} overflows")))?;
        let Some(view) = a.view() else {
            // glTF: an accessor without a buffer view is all zeros.
            return Ok(vec![T::default(); total]);
        };
        let bytes = self.view_bytes(&view)?;
        let element = comp * dims;
        let stride = view.stride().unwrap_or(element);
        if stride < element {
            return Err(
                self.fail(format!("accessor {i} ({what}): stride {stride} is below its element size {element}"))
            );
        }
        let needed = match count {
            0 => Some(0),
            n => {
                (n - 1).checked_mul(stride).and_then(|x| x.checked_add(element)).and_then(|x| x.checked_add(a.offset()))
            }
        };
        if !matches!(needed, Some(n) if n <= bytes.len()) {
            return Err(self.fail(format!(
                "accessor {i} ({what}): {count} elements of {element} bytes (stride {stride}) from offset {} \
                 overrun buffer view {} ({} bytes)",
                a.offset(),
                view.index(),
                bytes.len()
            )));
        }
        let normalized = a.normalized();
        let mut out = Vec::with_capacity(total);
        for e in 0..count {
            let start = a.offset() + e * stride;
            for c in 0..dims {
                let at = start + c * comp;
                let v = convert(&bytes[at..at + comp], ty, normalized)
                    .map_err(|m| self.fail(format!("accessor {i} ({what}): {m}")))?;
                out.push(v);
            }
        }
        Ok(out)
    }

    /// The vertices and triangle indices of a primitive, or None for points and lines.
    fn primitive(
        &self,
        p: &gltf::Primitive,
        name: &str,
        recompute_normals: bool,
    ) -> Result<Option<(Vec<Vertex>, Vec<u32>)>> {
        use gltf::mesh::{Mode, Semantic};
        let mode = p.mode();
        if !matches!(mode, Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan) {
            return Ok(None);
        }
        let positions_accessor =
            p.get(&Semantic::Positions).ok_or_else(|| self.fail(format!("{name} has no POSITION attribute")))?;
        let positions = self.floats(&positions_accessor, Dimensions::Vec3, "POSITION")?;
        let count = positions.len() / 3;
        if let Some(k) = positions.iter().position(|v| !v.is_finite()) {
            return Err(self.fail(format!("{name}: vertex {} position is not finite", k / 3)));
        }
        let normals = match p.get(&Semantic::Normals) {
            Some(a) => Some(self.floats(&a, Dimensions::Vec3, "NORMAL")?),
            None => None,
        };
        let uvs = match p.get(&Semantic::TexCoords(0)) {
            Some(a) => Some(self.floats(&a, Dimensions::Vec2, "TEXCOORD_0")?),
            None => None,
        };
        for (what, len, per) in
            [("NORMAL", normals.as_ref().map(Vec::len), 3), ("TEXCOORD_0", uvs.as_ref().map(Vec::len), 2)]
        {
            if len.is_some_and(|l| l != count * per) {
                return Err(
                    self.fail(format!("{name}: {what} has {} elements, POSITION {count}", len.unwrap_or(0) / per))
                );
            }
        }
        let mut vertices: Vec<Vertex> = (0..count)
            .map(|v| Vertex {
                position: [positions[3 * v], positions[3 * v + 1], positions[3 * v + 2]],
                // A non-finite normal counts as missing: fill_missing_normals replaces it.
                normal: normals.as_ref().map(|n| [n[3 * v], n[3 * v + 1], n[3 * v + 2]]).unwrap_or([0.0; 3]),
                // glTF's texture origin is the top-left corner, as the image rows are.
                uv: uvs
                    .as_ref()
                    .map(|t| [t[2 * v], t[2 * v + 1]])
                    .filter(|t| t.iter().all(|x| x.is_finite()))
                    .unwrap_or([0.0; 2]),
            })
            .collect();
        let list = match p.indices() {
            Some(a) => self.indices(&a)?,
            None => (0..count as u32).collect(),
        };
        if let Some(bad) = list.iter().find(|i| **i as usize >= count) {
            return Err(self.fail(format!("{name}: index {bad} out of range (vertices: {count})")));
        }
        let indices: Vec<u32> = match mode {
            Mode::TriangleStrip => (2..list.len())
                .flat_map(|k| {
                    // Every other triangle of a strip is reversed to keep the winding.
                    if k % 2 == 0 {
                        [list[k - 2], list[k - 1], list[k]]
                    } else {
                        [list[k - 1], list[k - 2], list[k]]
                    }
                })
                .collect(),
            Mode::TriangleFan => (2..list.len()).flat_map(|k| [list[0], list[k - 1], list[k]]).collect(),
            _ => list.chunks_exact(3).flatten().copied().collect(),
        };
        if indices.is_empty() {
            return Err(self.fail(format!("{name} has no whole triangle")));
        }
        fill_missing_normals(&mut vertices, &indices, !recompute_normals);
        Ok(Some((vertices, indices)))
    }

    /// The renderer's material for a glTF material (see the module header).
    fn material(&mut self, m: &gltf::Material, options: &GltfOptions, textures: &mut Vec<Texture>) -> Result<Material> {
        let pbr = m.pbr_metallic_roughness();
        let name = m.name().map(str::to_string).unwrap_or_else(|| match m.index() {
            Some(i) => format!("material {i}"),
            None => "default".to_string(),
        });
        let [r, g, b, _alpha] = pbr.base_color_factor();
        let base = Vec3::new(r, g, b);
        let (mut metallic, mut roughness) = (pbr.metallic_factor(), pbr.roughness_factor());
        if let Some(info) = pbr.metallic_roughness_texture() {
            let t = self.texture(info.texture().source().index(), textures)?;
            // Green holds roughness and blue metalness, linear; their means stand in
            // for the texture (one value per material here).
            let texels = (textures[t].rgba.len() / 4).max(1) as f64;
            let mean =
                |c: usize| textures[t].rgba.iter().skip(c).step_by(4).map(|v| *v as f64).sum::<f64>() / texels / 255.0;
            roughness *= mean(1) as f32;
            metallic *= mean(2) as f32;
        }
        let texture = match pbr.base_color_texture() {
            Some(info) if info.tex_coord() == 0 => Some(self.texture(info.texture().source().index(), textures)?),
            Some(info) => {
                log::warn!(
                    "{}: material \"{name}\" takes its base colour from TEXCOORD_{}; ssdo reads TEXCOORD_0 only, so the \
                     texture is left out",
                    self.path.display(),
                    info.tex_coord()
                );
                None
            }
            None => None,
        };
        // Metals: F0 from the base colour (tinted by the texture's mean where there is
        // one), no diffuse; dielectrics: F0 = 0.04.
        let tint = match texture {
            Some(t) => mean_srgb_colour(&textures[t]),
            None => Vec3::ONE,
        };
        let metallic = metallic.clamp(0.0, 1.0);
        let mut material = Material {
            name: name.clone(),
            albedo: base * (1.0 - metallic),
            specular: Vec3::splat(0.04).lerp(base * tint, metallic),
            roughness: roughness * roughness,
            texture,
            bounce: true,
        };
        options.all_materials.apply(&mut material);
        let by_name = options.by_name.get(&name);
        if let Some(o) = by_name {
            o.apply(&mut material);
        }
        let overridden = by_name.is_some_and(|o| o.sets_values()) || options.all_materials.sets_values();
        let origin = if overridden && !options.override_origin.is_empty() {
            options.override_origin.clone()
        } else {
            self.path.display().to_string()
        };
        Ok(sanitise(material, &origin))
    }

    /// The scene texture of glTF image `image`, decoded once.
    fn texture(&mut self, image: usize, textures: &mut Vec<Texture>) -> Result<usize> {
        if let Some(t) = self.textures.get(&image) {
            return Ok(*t);
        }
        // The JSON, not gltf's `Image::source`, which unwraps a missing mimeType or uri
        // (validation does not require them). The image format is sniffed from the bytes.
        let img = self.document.as_json().images.get(image).ok_or_else(|| self.fail(format!("no image {image}")))?;
        let (bytes, label) = match (&img.buffer_view, &img.uri) {
            (Some(view), _) => {
                let view = self
                    .document
                    .views()
                    .nth(view.value())
                    .ok_or_else(|| self.fail(format!("image {image}: no buffer view {}", view.value())))?;
                (self.view_bytes(&view)?.to_vec(), format!("image {image}"))
            }
            (None, Some(uri)) => {
                let (data, file) =
                    read_uri(self.files, self.path, uri).map_err(|e| self.fail(format!("image {image}: {e}")))?;
                (data, file.map(|f| f.display().to_string()).unwrap_or_else(|| format!("image {image}")))
            }
            (None, None) => return Err(self.fail(format!("image {image} has neither a uri nor a bufferView"))),
        };
        let decoded =
            image::load_from_memory(&bytes).map_err(|e| self.fail(format!("{label} is not a readable image: {e}")))?;
        if decoded.width() == 0 || decoded.height() == 0 {
            return Err(self.fail(format!("{label} is empty (0x0)")));
        }
        let rgba = decoded.to_rgba8();
        textures.push(Texture { name: label, width: rgba.width(), height: rgba.height(), rgba: rgba.into_raw() });
        self.textures.insert(image, textures.len() - 1);
        Ok(textures.len() - 1)
    }
}

/// The mean linear colour of an sRGB texture.
fn mean_srgb_colour(t: &Texture) -> Vec3 {
    let n = (t.rgba.len() / 4).max(1) as f32;
    let sum = t.rgba.chunks_exact(4).fold(Vec3::ZERO, |acc, c| {
        acc + Vec3::new(
            crate::render::srgb8_to_linear(c[0]),
            crate::render::srgb8_to_linear(c[1]),
            crate::render::srgb8_to_linear(c[2]),
        )
    });
    sum / n
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn data_uris_and_percent_escapes_decode() {
        assert_eq!(data_uri("data:application/octet-stream;base64,AAEC").unwrap().unwrap(), vec![0, 1, 2]);
        assert!(data_uri("data:text/plain,abc").unwrap().is_err());
        assert!(data_uri("buffer.bin").is_none());
        assert_eq!(uri_path("my%20buffer.bin").unwrap(), "my buffer.bin");
        assert!(uri_path("bad%2").is_err());
    }
}
