//! The reading half of the glTF loader: buffers (files, `data:` URIs, the GLB chunk),
//! accessors with every range checked, primitives, materials and images.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use base64::Engine as _;
use glam::Vec3;
use gltf::accessor::{DataType, Dimensions};

use super::gltf_file::GltfOptions;
use super::obj::sanitise;
use super::{fill_missing_normals, Files, Material, MetallicRoughness, Texture, Vertex};
use crate::error::{Error, Result};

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
pub(super) fn load_buffers(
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
pub(super) struct Reader<'a> {
    pub(super) path: &'a Path,
    pub(super) files: &'a Files,
    pub(super) document: &'a gltf::Document,
    pub(super) buffers: Vec<Vec<u8>>,
    /// (glTF image index, decoded as sRGB colour) → index into the scene's textures.
    pub(super) textures: BTreeMap<(usize, bool), usize>,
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
    pub(super) fn primitive(
        &self,
        p: &gltf::Primitive,
        name: &str,
        recompute_normals: bool,
        want_tangents: bool,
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
        let tangents = match p.get(&Semantic::Tangents) {
            Some(a) if want_tangents && normals.is_some() && !recompute_normals => {
                Some(self.floats(&a, Dimensions::Vec4, "TANGENT")?)
            }
            _ => None,
        };
        for (what, len, per) in [
            ("NORMAL", normals.as_ref().map(Vec::len), 3),
            ("TEXCOORD_0", uvs.as_ref().map(Vec::len), 2),
            ("TANGENT", tangents.as_ref().map(Vec::len), 4),
        ] {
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
                // A non-finite tangent counts as missing (zero): the G-buffer pass then
                // keeps the vertex normal.
                tangent: tangents
                    .as_ref()
                    .map(|t| [t[4 * v], t[4 * v + 1], t[4 * v + 2], if t[4 * v + 3] < 0.0 { -1.0 } else { 1.0 }])
                    .filter(|t| t.iter().all(|x| x.is_finite()))
                    .unwrap_or([0.0; 4]),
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
        if want_tangents && tangents.is_none() {
            super::tangents::generate(&mut vertices, &indices);
        }
        Ok(Some((vertices, indices)))
    }

    /// The renderer's material for a glTF material (see the module header).
    pub(super) fn material(
        &mut self,
        m: &gltf::Material,
        options: &GltfOptions,
        textures: &mut Vec<Texture>,
    ) -> Result<Material> {
        let pbr = m.pbr_metallic_roughness();
        let name = m.name().map(str::to_string).unwrap_or_else(|| match m.index() {
            Some(i) => format!("material {i}"),
            None => "default".to_string(),
        });
        let [r, g, b, alpha] = pbr.base_color_factor();
        let base = Vec3::new(r, g, b);
        let (factor_metallic, factor_roughness) = (pbr.metallic_factor(), pbr.roughness_factor());
        let (mut metallic, mut roughness) = (factor_metallic, factor_roughness);
        let mut metallic_roughness = None;
        if let Some(info) = pbr.metallic_roughness_texture() {
            let t = self.texture(info.texture().source().index(), false, textures)?;
            // Green holds roughness and blue metalness, linear: read per texel by the
            // G-buffer pass; their means stand in for the texture where one value per
            // material is needed (the sanitised values below, the overrides).
            let texels = (textures[t].rgba.len() / 4).max(1) as f64;
            let mean =
                |c: usize| textures[t].rgba.iter().skip(c).step_by(4).map(|v| *v as f64).sum::<f64>() / texels / 255.0;
            roughness *= mean(1) as f32;
            metallic *= mean(2) as f32;
            metallic_roughness = Some(MetallicRoughness {
                texture: t,
                base_colour: base.clamp(Vec3::ZERO, Vec3::ONE),
                metallic: factor_metallic.clamp(0.0, 1.0),
                roughness: factor_roughness.clamp(0.0, 1.0),
            });
        }
        let normal_texture = match m.normal_texture() {
            Some(info) if info.tex_coord() == 0 => {
                // A non-finite or negative scale would flip or break every normal.
                let scale = if info.scale().is_finite() { info.scale().max(0.0) } else { 1.0 };
                Some((self.texture(info.texture().source().index(), false, textures)?, scale))
            }
            Some(info) => {
                log::warn!(
                    "{}: material \"{name}\" takes its normal texture from TEXCOORD_{}; ssdo reads TEXCOORD_0 only, so \
                     it is left out",
                    self.path.display(),
                    info.tex_coord()
                );
                None
            }
            None => None,
        };
        let alpha_cutoff = match m.alpha_mode() {
            gltf::material::AlphaMode::Opaque => None,
            gltf::material::AlphaMode::Mask => {
                Some(m.alpha_cutoff().filter(|c| c.is_finite()).unwrap_or(0.5).clamp(0.0, 1.0))
            }
            gltf::material::AlphaMode::Blend => {
                log::warn!(
                    "{}: material \"{name}\" blends (alphaMode BLEND); the deferred G-buffer has one surface per \
                     pixel, so it is drawn as a cut-out at alpha 0.5",
                    self.path.display()
                );
                Some(0.5)
            }
        };
        // The base colour factor's alpha multiplies the texture's: the shaders compare
        // texel alpha with cutoff / factor.
        let alpha_cutoff = alpha_cutoff.map(|c| if alpha > 0.0 { (c / alpha).min(2.0) } else { 2.0 });
        let texture = match pbr.base_color_texture() {
            Some(info) if info.tex_coord() == 0 => {
                Some(self.texture(info.texture().source().index(), true, textures)?)
            }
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
            alpha_cutoff,
            normal_texture,
            metallic_roughness,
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

    /// The scene texture of glTF image `image` as colour (sRGB) or as data, decoded once
    /// for each.
    pub(super) fn texture(&mut self, image: usize, srgb: bool, textures: &mut Vec<Texture>) -> Result<usize> {
        if let Some(t) = self.textures.get(&(image, srgb)) {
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
        textures.push(Texture { name: label, width: rgba.width(), height: rgba.height(), rgba: rgba.into_raw(), srgb });
        self.textures.insert((image, srgb), textures.len() - 1);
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
mod tests;
