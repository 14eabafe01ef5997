//! Writes small glTF 2.0 files for the tests (as .gltf with a .bin or a data: URI, or
//! as .glb), so that no large asset is committed.
#![allow(dead_code)]

use base64::Engine as _;
use serde_json::{json, Value};

/// A glTF document being built: one binary buffer and the JSON arrays that index it.
#[derive(Default)]
pub struct GltfWriter {
    bin: Vec<u8>,
    views: Vec<Value>,
    accessors: Vec<Value>,
    meshes: Vec<Value>,
    materials: Vec<Value>,
    images: Vec<Value>,
    textures: Vec<Value>,
    nodes: Vec<Value>,
    cameras: Vec<Value>,
    lights: Vec<Value>,
    roots: Vec<usize>,
    /// Extra top-level members (e.g. extensionsRequired), written last.
    pub extra: serde_json::Map<String, Value>,
}

impl GltfWriter {
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends `bytes` (4-byte aligned) as a buffer view; returns its index.
    pub fn view(&mut self, bytes: &[u8]) -> usize {
        while !self.bin.len().is_multiple_of(4) {
            self.bin.push(0);
        }
        self.views.push(json!({"buffer": 0, "byteOffset": self.bin.len(), "byteLength": bytes.len()}));
        self.bin.extend_from_slice(bytes);
        self.views.len() - 1
    }

    fn accessor(&mut self, value: Value) -> usize {
        self.accessors.push(value);
        self.accessors.len() - 1
    }

    pub fn positions(&mut self, data: &[[f32; 3]]) -> usize {
        let bytes: Vec<u8> = data.iter().flatten().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.view(&bytes);
        let (mut lo, mut hi) = ([f32::MAX; 3], [f32::MIN; 3]);
        for p in data {
            for c in 0..3 {
                lo[c] = lo[c].min(p[c]);
                hi[c] = hi[c].max(p[c]);
            }
        }
        self.accessor(json!({"bufferView": view, "componentType": 5126, "count": data.len(), "type": "VEC3",
                             "min": lo, "max": hi}))
    }

    pub fn vec3(&mut self, data: &[[f32; 3]]) -> usize {
        let bytes: Vec<u8> = data.iter().flatten().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.view(&bytes);
        self.accessor(json!({"bufferView": view, "componentType": 5126, "count": data.len(), "type": "VEC3"}))
    }

    pub fn vec2(&mut self, data: &[[f32; 2]]) -> usize {
        let bytes: Vec<u8> = data.iter().flatten().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.view(&bytes);
        self.accessor(json!({"bufferView": view, "componentType": 5126, "count": data.len(), "type": "VEC2"}))
    }

    pub fn indices(&mut self, data: &[u16]) -> usize {
        let bytes: Vec<u8> = data.iter().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.view(&bytes);
        self.accessor(json!({"bufferView": view, "componentType": 5123, "count": data.len(), "type": "SCALAR"}))
    }

    /// A PNG embedded through a buffer view; returns the texture index.
    pub fn texture_png(&mut self, png: &[u8]) -> usize {
        let view = self.view(png);
        self.images.push(json!({"bufferView": view, "mimeType": "image/png"}));
        self.textures.push(json!({"source": self.images.len() - 1}));
        self.textures.len() - 1
    }

    pub fn material(
        &mut self,
        name: &str,
        base: [f32; 4],
        metallic: f32,
        roughness: f32,
        texture: Option<usize>,
    ) -> usize {
        let mut pbr = json!({"baseColorFactor": base, "metallicFactor": metallic, "roughnessFactor": roughness});
        if let Some(t) = texture {
            pbr["baseColorTexture"] = json!({"index": t});
        }
        self.materials.push(json!({"name": name, "pbrMetallicRoughness": pbr}));
        self.materials.len() - 1
    }

    /// A material given as its glTF JSON (alpha modes, normal and metallic-roughness
    /// textures); returns its index.
    pub fn material_json(&mut self, value: Value) -> usize {
        self.materials.push(value);
        self.materials.len() - 1
    }

    /// A VEC4 float accessor (TANGENT).
    pub fn vec4(&mut self, data: &[[f32; 4]]) -> usize {
        let bytes: Vec<u8> = data.iter().flatten().flat_map(|v| v.to_le_bytes()).collect();
        let view = self.view(&bytes);
        self.accessor(json!({"bufferView": view, "componentType": 5126, "count": data.len(), "type": "VEC4"}))
    }

    /// Adds an attribute (e.g. TANGENT: an accessor index) to the first primitive of
    /// mesh `mesh`.
    pub fn set_attribute(&mut self, mesh: usize, name: &str, accessor: usize) {
        self.meshes[mesh]["primitives"][0]["attributes"][name] = json!(accessor);
    }

    /// A mesh of one triangle primitive; returns the mesh index.
    pub fn mesh(
        &mut self,
        name: &str,
        positions: &[[f32; 3]],
        normals: Option<&[[f32; 3]]>,
        uvs: Option<&[[f32; 2]]>,
        indices: &[u16],
        material: usize,
    ) -> usize {
        let mut attributes = json!({"POSITION": self.positions(positions)});
        if let Some(n) = normals {
            attributes["NORMAL"] = json!(self.vec3(n));
        }
        if let Some(t) = uvs {
            attributes["TEXCOORD_0"] = json!(self.vec2(t));
        }
        let idx = self.indices(indices);
        self.meshes.push(json!({"name": name, "primitives": [{"attributes": attributes, "indices": idx,
                                                              "material": material}]}));
        self.meshes.len() - 1
    }

    /// Adds a node (any JSON members: mesh, camera, translation, rotation, children...).
    pub fn node(&mut self, value: Value, root: bool) -> usize {
        self.nodes.push(value);
        if root {
            self.roots.push(self.nodes.len() - 1);
        }
        self.nodes.len() - 1
    }

    pub fn camera(&mut self, yfov_rad: f32, znear: f32, zfar: f32) -> usize {
        self.cameras
            .push(json!({"type": "perspective", "perspective": {"yfov": yfov_rad, "znear": znear, "zfar": zfar}}));
        self.cameras.len() - 1
    }

    /// A KHR_lights_punctual light of `kind` ("point", "spot", "directional").
    pub fn light(&mut self, name: &str, kind: &str, color: [f32; 3], intensity: f32) -> usize {
        let mut l = json!({"name": name, "type": kind, "color": color, "intensity": intensity});
        if kind == "spot" {
            l["spot"] = json!({});
        }
        self.lights.push(l);
        self.lights.len() - 1
    }

    fn root(&self, buffer: Value) -> Value {
        let mut doc = json!({
            "asset": {"version": "2.0", "generator": "ssdo tests"},
            "scene": 0,
            "scenes": [{"nodes": self.roots}],
            "nodes": self.nodes,
            "meshes": self.meshes,
            "accessors": self.accessors,
            "bufferViews": self.views,
            "buffers": [buffer],
        });
        let obj = doc.as_object_mut().unwrap();
        for (key, list) in [
            ("materials", &self.materials),
            ("images", &self.images),
            ("textures", &self.textures),
            ("cameras", &self.cameras),
        ] {
            if !list.is_empty() {
                obj.insert(key.into(), json!(list));
            }
        }
        if !self.lights.is_empty() {
            obj.insert("extensionsUsed".into(), json!(["KHR_lights_punctual"]));
            obj.insert("extensions".into(), json!({"KHR_lights_punctual": {"lights": self.lights}}));
        }
        for (k, v) in &self.extra {
            obj.insert(k.clone(), v.clone());
        }
        doc
    }

    fn padded_bin(&self) -> Vec<u8> {
        let mut b = self.bin.clone();
        while !b.len().is_multiple_of(4) {
            b.push(0);
        }
        b
    }

    /// The JSON of a `.gltf` whose buffer is the file `bin_uri` (write [`Self::bin`] there).
    pub fn gltf_json(&self, bin_uri: &str) -> String {
        serde_json::to_string_pretty(&self.root(json!({"uri": bin_uri, "byteLength": self.padded_bin().len()})))
            .unwrap()
    }

    /// A self-contained `.gltf`: the buffer as a base64 data: URI.
    pub fn gltf_embedded(&self) -> String {
        let b = self.padded_bin();
        let uri =
            format!("data:application/octet-stream;base64,{}", base64::engine::general_purpose::STANDARD.encode(&b));
        serde_json::to_string_pretty(&self.root(json!({"uri": uri, "byteLength": b.len()}))).unwrap()
    }

    /// The buffer's bytes.
    pub fn bin(&self) -> Vec<u8> {
        self.padded_bin()
    }

    /// A binary `.glb`: header, JSON chunk, BIN chunk.
    pub fn glb(&self) -> Vec<u8> {
        let b = self.padded_bin();
        let mut json = serde_json::to_vec(&self.root(json!({"byteLength": b.len()}))).unwrap();
        while !json.len().is_multiple_of(4) {
            json.push(b' ');
        }
        let total = 12 + 8 + json.len() + 8 + b.len();
        let mut out = Vec::with_capacity(total);
        out.extend_from_slice(b"glTF");
        out.extend_from_slice(&2u32.to_le_bytes());
        out.extend_from_slice(&(total as u32).to_le_bytes());
        out.extend_from_slice(&(json.len() as u32).to_le_bytes());
        out.extend_from_slice(b"JSON");
        out.extend_from_slice(&json);
        out.extend_from_slice(&(b.len() as u32).to_le_bytes());
        out.extend_from_slice(b"BIN\0");
        out.extend_from_slice(&b);
        out
    }
}
