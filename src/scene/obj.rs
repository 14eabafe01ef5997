//! OBJ and MTL loading with tobj, after a line-by-line check of our own so that a
//! broken file is reported with its line number (tobj's errors carry none).

use std::cell::RefCell;
use std::collections::BTreeMap;
use std::io::Cursor;
use std::path::{Path, PathBuf};

use glam::{Mat4, Vec3};

use super::{fill_missing_normals, roughness_from_shininess, Files, Material, ModelPart, Texture, Vertex};
use crate::error::{Error, Result};

/// Changes to a material's MTL values, from the scene file.
#[derive(Clone, Debug, Default)]
pub struct MaterialOverride {
    pub albedo: Option<Vec3>,
    pub specular: Option<Vec3>,
    pub roughness: Option<f32>,
    pub bounce: Option<bool>,
}

impl MaterialOverride {
    /// Whether it changes the albedo or F0 (the values [`sanitise`] may clamp).
    pub fn sets_values(&self) -> bool {
        self.albedo.is_some() || self.specular.is_some()
    }

    /// Applies the values that are set.
    pub fn apply(&self, m: &mut Material) {
        // A value set for the whole material replaces the file's per-texel one.
        if self.albedo.is_some() || self.specular.is_some() || self.roughness.is_some() {
            m.metallic_roughness = None;
        }
        if let Some(a) = self.albedo {
            m.albedo = a;
        }
        if let Some(s) = self.specular {
            m.specular = s;
        }
        if let Some(r) = self.roughness {
            m.roughness = r;
        }
        if let Some(b) = self.bounce {
            m.bounce = b;
        }
    }
}

/// How one OBJ file is turned into meshes.
#[derive(Clone, Debug, Default)]
pub struct ObjOptions {
    /// Objects (`o` / `g` names) to leave out.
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

/// What the line check learned: where each `mtllib` is.
struct Scan {
    mtllib_lines: Vec<(String, usize)>,
}

/// Checks every line of an OBJ: numbers parse and are finite, face indices are in
/// range. Errors name the line.
fn scan_obj(path: &Path, bytes: &[u8]) -> Result<Scan> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let line = bytes[..e.valid_up_to()].iter().filter(|b| **b == b'\n').count() + 1;
        Error::input(path, Some(line), "not UTF-8 text: not an OBJ file?")
    })?;
    let (mut nv, mut nt, mut nn) = (0i64, 0i64, 0i64);
    let mut scan = Scan { mtllib_lines: Vec::new() };
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let line = raw.split('#').next().unwrap_or("").trim();
        let mut words = line.split_whitespace();
        let Some(tag) = words.next() else { continue };
        let rest: Vec<&str> = words.collect();
        let err = |msg: String| Error::input(path, Some(line_no), msg);
        let numbers = |min: usize, what: &str| -> Result<()> {
            if rest.len() < min {
                return Err(err(format!("{what} needs {min} numbers, found {}", rest.len())));
            }
            for w in rest.iter().take(min.max(3).min(rest.len())) {
                let v: f32 = w.parse().map_err(|_| err(format!("{what}: \"{w}\" is not a number")))?;
                if !v.is_finite() {
                    return Err(err(format!("{what}: {w} is not finite (NaN or Inf)")));
                }
            }
            Ok(())
        };
        match tag {
            "v" => {
                numbers(3, "vertex position")?;
                nv += 1;
            }
            "vt" => {
                numbers(1, "texture coordinate")?;
                nt += 1;
            }
            "vn" => {
                numbers(3, "vertex normal")?;
                nn += 1;
            }
            "f" => {
                if rest.len() < 3 {
                    return Err(err(format!("a face needs at least 3 vertices, found {}", rest.len())));
                }
                for corner in &rest {
                    let mut parts = corner.split('/');
                    for (slot, (count, what)) in
                        [(nv, "vertex"), (nt, "texture coordinate"), (nn, "normal")].iter().enumerate()
                    {
                        let Some(p) = parts.next() else { break };
                        if p.is_empty() && slot > 0 {
                            continue;
                        }
                        let k: i64 =
                            p.parse().map_err(|_| err(format!("face corner \"{corner}\": \"{p}\" is not an index")))?;
                        let resolved = if k > 0 { k - 1 } else { count + k };
                        if k == 0 || resolved < 0 || resolved >= *count {
                            return Err(err(format!(
                                "face corner \"{corner}\": {what} index {k} is out of range (there are {count} so far)"
                            )));
                        }
                    }
                }
            }
            "mtllib" => {
                if rest.is_empty() {
                    return Err(err("mtllib names no file".into()));
                }
                scan.mtllib_lines.push((rest.join(" "), line_no));
            }
            _ => {}
        }
    }
    if nv == 0 {
        return Err(Error::input(path, None, "no vertex positions: not an OBJ file?"));
    }
    Ok(scan)
}

/// Checks an MTL file's colours, exponents and texture lines; returns the line of each
/// `map_Kd` by material.
fn scan_mtl(path: &Path, bytes: &[u8]) -> Result<BTreeMap<String, usize>> {
    let text = std::str::from_utf8(bytes).map_err(|_| Error::input(path, None, "not UTF-8 text: not an MTL file?"))?;
    let mut map_lines = BTreeMap::new();
    let mut current = String::new();
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let line = raw.split('#').next().unwrap_or("").trim();
        let mut words = line.split_whitespace();
        let Some(tag) = words.next() else { continue };
        let rest: Vec<&str> = words.collect();
        let err = |msg: String| Error::input(path, Some(line_no), msg);
        match tag {
            "newmtl" => current = rest.join(" "),
            "Kd" | "Ks" | "Ka" | "Ke" | "Tf" => {
                if !(rest.len() == 1 || rest.len() >= 3) {
                    return Err(err(format!("{tag} needs 3 numbers, found {}", rest.len())));
                }
                for w in &rest {
                    let v: f32 = w.parse().map_err(|_| err(format!("{tag}: \"{w}\" is not a number")))?;
                    if !v.is_finite() {
                        return Err(err(format!("{tag}: {w} is not finite")));
                    }
                }
            }
            "Ns" | "Ni" | "d" | "Tr" => {
                let w = rest.first().ok_or_else(|| err(format!("{tag} needs a number")))?;
                let v: f32 = w.parse().map_err(|_| err(format!("{tag}: \"{w}\" is not a number")))?;
                if !v.is_finite() {
                    return Err(err(format!("{tag}: {w} is not finite")));
                }
            }
            "map_Kd" => {
                if rest.is_empty() {
                    return Err(err("map_Kd names no file".into()));
                }
                map_lines.insert(current.clone(), line_no);
            }
            _ => {}
        }
    }
    Ok(map_lines)
}

/// The MTL text as tobj is given it: a colour line with one number (`Kd 0.5`, which the
/// MTL format reads as a grey, g and b equal to r) spelled out with three, as tobj 4.0
/// unwraps three numbers there and panicked on one (found by `tests/fuzz.rs`). Every
/// other line as it is; `scan_mtl` has checked the numbers (UTF-8, so this is text).
fn mtl_for_tobj(bytes: &[u8]) -> Vec<u8> {
    let text = String::from_utf8_lossy(bytes);
    let mut out = String::with_capacity(text.len() + 16);
    for raw in text.split_inclusive('\n') {
        let line = raw.split('#').next().unwrap_or("");
        let words: Vec<&str> = line.split_whitespace().collect();
        if let [tag @ ("Ka" | "Kd" | "Ks" | "Ke"), v] = words.as_slice() {
            out.push_str(&format!("{tag} {v} {v} {v}\n"));
        } else {
            out.push_str(raw);
        }
    }
    out.into_bytes()
}

/// Loads a texture, rejecting non-images and empty ones.
fn load_texture(files: &Files, path: &Path, cited_at: &Path, line: Option<usize>) -> Result<Texture> {
    let bytes =
        files.read(path).map_err(|e| Error::input(cited_at, line, format!("texture {}: {e}", path.display())))?;
    let img = image::load_from_memory(&bytes).map_err(|e| {
        Error::input(cited_at, line, format!("texture {} is not a readable image: {e}", path.display()))
    })?;
    if img.width() == 0 || img.height() == 0 {
        return Err(Error::input(cited_at, line, format!("texture {} is empty (0x0)", path.display())));
    }
    let rgba = img.to_rgba8();
    Ok(Texture {
        name: path.display().to_string(),
        width: rgba.width(),
        height: rgba.height(),
        rgba: rgba.into_raw(),
        srgb: true,
    })
}

/// Loads `path`, appending its materials and textures to the scene's.
pub fn load_obj(
    files: &Files,
    path: &Path,
    options: &ObjOptions,
    materials: &mut Vec<Material>,
    textures: &mut Vec<Texture>,
) -> Result<Vec<ModelPart>> {
    let bytes = files.read(path)?;
    let scan = scan_obj(path, &bytes)?;

    // The MTL loader tobj calls back; failures are kept with the mtllib line.
    let mtl_failure: RefCell<Option<Error>> = RefCell::new(None);
    let mtl_paths: RefCell<Vec<PathBuf>> = RefCell::new(Vec::new());
    let load_options =
        tobj::LoadOptions { single_index: true, triangulate: true, ignore_points: true, ignore_lines: true };
    let result = tobj::load_obj_buf(&mut Cursor::new(&bytes), &load_options, |mtl_name| {
        let name = mtl_name.to_string_lossy().to_string();
        let line = scan.mtllib_lines.iter().find(|(n, _)| *n == name).map(|(_, l)| *l);
        let mtl_path = files.resolve(path, &name);
        let fail = |e: Error| {
            mtl_failure.borrow_mut().get_or_insert(e);
            Err(tobj::LoadError::OpenFileFailed)
        };
        let mtl_bytes = match files.read(&mtl_path) {
            Ok(b) => b,
            Err(e) => return fail(Error::input(path, line, format!("mtllib {name}: {e}"))),
        };
        if let Err(e) = scan_mtl(&mtl_path, &mtl_bytes) {
            return fail(e);
        }
        mtl_paths.borrow_mut().push(mtl_path.clone());
        match tobj::load_mtl_buf(&mut Cursor::new(mtl_for_tobj(&mtl_bytes))) {
            Ok(m) => Ok(m),
            Err(e) => fail(Error::input(&mtl_path, None, format!("cannot parse: {e}"))),
        }
    });
    if let Some(e) = mtl_failure.into_inner() {
        return Err(e);
    }
    let (models, mtl_result) = result.map_err(|e| Error::input(path, None, format!("cannot parse: {e}")))?;
    let obj_materials = match mtl_result {
        Ok(m) => m,
        // No mtllib at all is fine: every object gets the default material.
        Err(tobj::LoadError::GenericFailure) if scan.mtllib_lines.is_empty() => Vec::new(),
        Err(e) if scan.mtllib_lines.is_empty() => return Err(Error::input(path, None, format!("materials: {e}"))),
        Err(_) => Vec::new(),
    };

    // Scene materials for this file: the MTL ones (in order), then one default.
    let mtl_path = mtl_paths.into_inner().into_iter().next();
    let map_lines = match &mtl_path {
        Some(p) => scan_mtl(p, &files.read(p)?)?,
        None => BTreeMap::new(),
    };
    let base = materials.len();
    let override_origin =
        if options.override_origin.is_empty() { path.display().to_string() } else { options.override_origin.clone() };
    for m in &obj_materials {
        let mut mat = Material {
            name: m.name.clone(),
            albedo: m.diffuse.map(Vec3::from).unwrap_or(Vec3::splat(0.8)),
            specular: m.specular.map(Vec3::from).unwrap_or(Vec3::ZERO),
            roughness: m.shininess.map(roughness_from_shininess).unwrap_or(0.5),
            texture: None,
            // MTL has no alpha mode: a texture's alpha cuts at one half (cut-out leaves).
            alpha_cutoff: Some(0.5),
            normal_texture: None,
            metallic_roughness: None,
            bounce: true,
        };
        if let (Some(tex), Some(mtl)) = (&m.diffuse_texture, &mtl_path) {
            // The file name is the last word; the ones before are map options (-bm 1 ...).
            let file = tex.split_whitespace().last().unwrap_or(tex);
            let tex_path = files.resolve(mtl, file);
            let texture = load_texture(files, &tex_path, mtl, map_lines.get(&m.name).copied())?;
            textures.push(texture);
            mat.texture = Some(textures.len() - 1);
        }
        options.all_materials.apply(&mut mat);
        let by_name = options.by_name.get(&m.name);
        if let Some(o) = by_name {
            o.apply(&mut mat);
        }
        // A clamped value is reported where it was set: the scene file's override, or
        // the MTL file.
        let overridden = by_name.is_some_and(|o| o.sets_values()) || options.all_materials.sets_values();
        let origin = match &mtl_path {
            Some(mtl) if !overridden => mtl.display().to_string(),
            _ => override_origin.clone(),
        };
        materials.push(sanitise(mat, &origin));
    }
    let mut default = Material::default();
    options.all_materials.apply(&mut default);
    materials.push(sanitise(default, &override_origin));
    let default_index = materials.len() - 1;

    let mut parts = Vec::new();
    for model in models {
        if options.exclude.contains(&model.name) {
            continue;
        }
        let mesh = model.mesh;
        if mesh.indices.is_empty() {
            continue;
        }
        let count = mesh.positions.len() / 3;
        let has_normals = mesh.normals.len() == count * 3;
        let has_uv = mesh.texcoords.len() == count * 2;
        let mut vertices: Vec<Vertex> = (0..count)
            .map(|i| Vertex {
                position: [mesh.positions[3 * i], mesh.positions[3 * i + 1], mesh.positions[3 * i + 2]],
                normal: if has_normals {
                    [mesh.normals[3 * i], mesh.normals[3 * i + 1], mesh.normals[3 * i + 2]]
                } else {
                    [0.0; 3]
                },
                // OBJ's v grows upwards; image rows grow downwards.
                uv: if has_uv { [mesh.texcoords[2 * i], 1.0 - mesh.texcoords[2 * i + 1]] } else { [0.0; 2] },
                tangent: [0.0; 4],
            })
            .collect();
        if let Some(bad) = mesh.indices.iter().find(|i| **i as usize >= count) {
            return Err(Error::input(path, None, format!("object {}: index {bad} out of range", model.name)));
        }
        fill_missing_normals(&mut vertices, &mesh.indices, !options.recompute_normals);
        let material =
            mesh.material_id.filter(|id| *id < obj_materials.len()).map(|id| base + id).unwrap_or(default_index);
        parts.push(ModelPart {
            name: if model.name.is_empty() { path.display().to_string() } else { model.name },
            vertices,
            indices: mesh.indices,
            material,
            transform: Mat4::IDENTITY,
        });
    }
    if parts.is_empty() {
        return Err(Error::input(path, None, "no triangles left to draw (all faces excluded or none present)"));
    }
    if !parts.iter().any(|p| has_area(&p.vertices, &p.indices)) {
        let triangles: usize = parts.iter().map(|p| p.indices.len() / 3).sum();
        return Err(Error::input(
            path,
            None,
            format!("all {triangles} triangle(s) are degenerate (zero area): nothing would be drawn"),
        ));
    }
    Ok(parts)
}

/// Keeps material values physically meaningful: albedo and F0 in [0, 1] (an albedo
/// above 1 would reflect more light than arrives, creating energy), roughness in the
/// range GGX handles. A value that had to change is reported as a warning naming
/// `origin` (the file, and line where known, that set it), the material and the value.
pub fn sanitise(mut m: Material, origin: &str) -> Material {
    let unit = |v: Vec3| Vec3::new(clamp01(v.x), clamp01(v.y), clamp01(v.z));
    let albedo = unit(m.albedo);
    if albedo != m.albedo {
        log::warn!(
            "{origin}: material \"{}\": albedo {} lies outside [0, 1] (above 1 would create energy); clamped to {}",
            m.name,
            m.albedo,
            albedo
        );
    }
    let specular = unit(m.specular);
    if specular != m.specular {
        log::warn!(
            "{origin}: material \"{}\": specular F0 {} lies outside [0, 1]; clamped to {}",
            m.name,
            m.specular,
            specular
        );
    }
    m.albedo = albedo;
    m.specular = specular;
    m.roughness = if m.roughness.is_finite() { m.roughness.clamp(0.02, 1.0) } else { 1.0 };
    m
}

/// Whether any triangle of the mesh has a non-zero, finite area.
fn has_area(vertices: &[Vertex], indices: &[u32]) -> bool {
    let p = |i: u32| vertices.get(i as usize).map(|v| Vec3::from(v.position));
    indices.chunks_exact(3).any(|t| match (p(t[0]), p(t[1]), p(t[2])) {
        (Some(a), Some(b), Some(c)) => {
            let area2 = (b - a).cross(c - a).length();
            area2.is_finite() && area2 > 0.0
        }
        _ => false,
    })
}

fn clamp01(x: f32) -> f32 {
    if x.is_finite() {
        x.clamp(0.0, 1.0)
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scan(text: &str) -> Result<Scan> {
        scan_obj(Path::new("t.obj"), text.as_bytes())
    }

    #[test]
    fn the_line_of_a_bad_index_is_reported() {
        let err = scan("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n").err().expect("an error");
        let msg = err.to_string();
        assert!(msg.starts_with("t.obj:4:"), "{msg}");
        assert!(msg.contains("out of range"), "{msg}");
    }

    #[test]
    fn nan_vertices_and_bad_numbers_are_rejected() {
        assert!(scan("v 0 nan 0\n").err().unwrap().to_string().contains("t.obj:1:"));
        assert!(scan("v 0 0 0\nv inf 0 0\n").err().unwrap().to_string().contains("t.obj:2:"));
        assert!(scan("v 0 zero 0\n").is_err());
    }

    #[test]
    fn a_colour_of_one_number_is_a_grey() {
        let text = "newmtl a\nKd 0.5\nKs 0.04 0.04 0.04\nKa\t0.2 # ambient\nNs 50";
        let fixed = String::from_utf8(mtl_for_tobj(text.as_bytes())).unwrap();
        assert_eq!(fixed, "newmtl a\nKd 0.5 0.5 0.5\nKs 0.04 0.04 0.04\nKa 0.2 0.2 0.2\nNs 50");
        let (materials, _) = tobj::load_mtl_buf(&mut Cursor::new(fixed.as_bytes())).unwrap();
        assert_eq!(materials[0].diffuse, Some([0.5, 0.5, 0.5]));
    }

    #[test]
    fn negative_indices_and_slashes_are_accepted() {
        assert!(scan("v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nf -3//1 -2//1 -1//1\n").is_ok());
    }
}
