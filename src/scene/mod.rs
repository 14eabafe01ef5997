//! Scenes: meshes (OBJ/MTL and analytic shapes), materials, camera, point lights, sky.

mod assets;
mod bare;
mod camera;
mod file;
mod gltf_file;
mod gltf_read;
mod obj;
pub mod proxy;
mod shapes;
mod sky;
mod tangents;

use std::path::{Path, PathBuf};

use glam::{Mat4, Vec3};

pub use assets::{Files, BUILTIN_SCENE_NAME};
pub use camera::Camera;
pub use sky::{Sky, SkyMap, MAX_SKY_RADIANCE};

use crate::error::{Error, Result};
use crate::settings::Settings;

/// One vertex as the GPU reads it (48 bytes).
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub struct Vertex {
    pub position: [f32; 3],
    pub normal: [f32; 3],
    pub uv: [f32; 2],
    /// The tangent along +u and, in w, the sign of the bitangent (glTF's TANGENT): zero
    /// where the material has no normal texture.
    pub tangent: [f32; 4],
}

/// An RGBA8 texture: colour in sRGB (a base colour), or data read as it is (a normal or
/// a metallic-roughness texture).
#[derive(Clone, Debug)]
pub struct Texture {
    pub name: String,
    pub width: u32,
    pub height: u32,
    pub rgba: Vec<u8>,
    /// sRGB-encoded colour (decoded to linear when sampled), or linear data.
    pub srgb: bool,
}

/// A glTF metallic-roughness texture, read per texel by the G-buffer pass.
#[derive(Clone, Debug, PartialEq)]
pub struct MetallicRoughness {
    /// Index into [`Scene::textures`] (linear: green roughness, blue metalness).
    pub texture: usize,
    /// The base colour factor, linear RGB (the albedo texture multiplies it).
    pub base_colour: Vec3,
    /// Factors multiplying the texture's metalness and perceptual roughness.
    pub metallic: f32,
    pub roughness: f32,
}

/// A material: Lambertian albedo plus a GGX specular lobe.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: String,
    /// ρ, linear RGB in [0, 1] (MTL `Kd`).
    pub albedo: Vec3,
    /// F0 of the specular lobe, linear RGB (MTL `Ks`).
    pub specular: Vec3,
    /// GGX roughness α in [0.02, 1] (from MTL `Ns`).
    pub roughness: f32,
    /// Index into [`Scene::textures`] multiplying the albedo (MTL `map_Kd`).
    pub texture: Option<usize>,
    /// Texels of `texture` whose alpha is below this are holes, in the G-buffer and in
    /// every depth pass (glTF `alphaMode: MASK` and its `alphaCutoff`; OBJ textures cut at
    /// 0.5). None: the texture's alpha is ignored (glTF `OPAQUE`).
    pub alpha_cutoff: Option<f32>,
    /// A tangent-space normal texture (linear) and its scale (glTF `normalTexture`).
    pub normal_texture: Option<(usize, f32)>,
    /// Metalness and roughness per texel; None: `albedo`, `specular` and `roughness`
    /// hold for the whole material.
    pub metallic_roughness: Option<MetallicRoughness>,
    /// Whether surfaces of this material send indirect light (equation 3).
    pub bounce: bool,
}

impl Default for Material {
    fn default() -> Self {
        Material {
            name: "default".into(),
            albedo: Vec3::splat(0.8),
            specular: Vec3::ZERO,
            roughness: 0.5,
            texture: None,
            alpha_cutoff: Some(0.5),
            normal_texture: None,
            metallic_roughness: None,
            bounce: true,
        }
    }
}

/// Converts a Phong exponent (MTL `Ns`) to GGX roughness: α = sqrt(2 / (Ns + 2)).
pub fn roughness_from_shininess(ns: f32) -> f32 {
    // Ns below 0 is meaningless; the clamp keeps α within the range GGX handles
    // without a delta-like lobe (0.02) and without exceeding a fully rough lobe (1).
    (2.0 / (ns.max(0.0) + 2.0)).sqrt().clamp(0.02, 1.0)
}

/// One object of a model file (an OBJ object, a glTF primitive): its geometry, its
/// material (an index into the scene's) and its place in the file (identity for OBJ, the
/// node's world transform for glTF).
pub struct ModelPart {
    pub name: String,
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
    pub material: usize,
    pub transform: Mat4,
}

impl ModelPart {
    /// The part as a scene mesh, the file placed by `placement`.
    pub fn into_mesh(self, placement: Mat4, main: bool) -> Mesh {
        Mesh {
            name: self.name,
            vertices: self.vertices,
            indices: self.indices,
            material: self.material,
            transform: placement * self.transform,
            main,
        }
    }
}

/// A triangle mesh with one material, placed by `transform`.
#[derive(Clone, Debug)]
pub struct Mesh {
    pub name: String,
    pub vertices: Vec<Vertex>,
    pub indices: Vec<u32>,
    pub material: usize,
    pub transform: Mat4,
    /// The report's "main model", turned by the R key / `main_rotation`.
    pub main: bool,
}

/// The size of the renderer's light arrays (glsl/common/frame.glsl).
pub use crate::render::interface::{MAX_LIGHTS, MAX_SHADOWED_LIGHTS};

/// A point light emitting `intensity` W/sr in every direction.
#[derive(Clone, Debug, PartialEq)]
pub struct PointLight {
    pub name: String,
    pub position: Vec3,
    /// Radiant intensity, W/sr per RGB channel.
    pub intensity: Vec3,
    pub casts_shadows: bool,
}

/// A whole scene, ready to upload.
#[derive(Clone, Debug)]
pub struct Scene {
    /// Where it came from (a file, or the built-in scene's name).
    pub source: PathBuf,
    pub meshes: Vec<Mesh>,
    pub materials: Vec<Material>,
    pub textures: Vec<Texture>,
    pub camera: Camera,
    pub lights: Vec<PointLight>,
    pub sky: Sky,
    /// The scene file's `[settings]`, over the defaults.
    pub settings: Settings,
}

impl Scene {
    /// The built-in default scene: the report's room (a Cornell box with coloured walls),
    /// two coloured spheres, the Stanford bunny and three point lights.
    pub fn builtin() -> Result<Scene> {
        file::load_scene(&Files::Builtin, Path::new(BUILTIN_SCENE_NAME))
    }

    /// Loads a `.toml` scene file, a bare `.obj` (framed automatically, lit by a sky and
    /// one light), or a glTF 2.0 file (`.gltf`, `.glb`: its first camera and its point
    /// lights where it has them, else framed and lit as an OBJ).
    pub fn load(path: &Path) -> Result<Scene> {
        let is_obj = path.extension().and_then(|e| e.to_str()).map(|e| e.eq_ignore_ascii_case("obj")).unwrap_or(false);
        if is_obj {
            bare::load_bare_obj(&Files::Disk, path)
        } else if gltf_file::is_gltf(path) {
            bare::load_bare_gltf(&Files::Disk, path)
        } else {
            file::load_scene(&Files::Disk, path)
        }
    }

    /// Parses a scene from TOML text; relative paths resolve against `base_dir`.
    pub fn from_toml_str(text: &str, name: &Path) -> Result<Scene> {
        file::parse_scene(&Files::Disk, text, name)
    }

    /// Number of triangles over all meshes.
    pub fn triangle_count(&self) -> usize {
        self.meshes.iter().map(|m| m.indices.len() / 3).sum()
    }

    /// The world-space bounding box of all meshes, as (min, max).
    pub fn bounds(&self) -> (Vec3, Vec3) {
        let mut lo = Vec3::splat(f32::MAX);
        let mut hi = Vec3::splat(f32::MIN);
        for m in &self.meshes {
            for v in &m.vertices {
                let p = m.transform.transform_point3(Vec3::from(v.position));
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
        if lo.x > hi.x {
            (Vec3::ZERO, Vec3::ZERO)
        } else {
            (lo, hi)
        }
    }

    /// Whether nothing in the scene rises above any of its points: every vertex at one
    /// height (within a millionth of the bounds' diagonal), a ground and nothing on it.
    /// No sky direction is then hidden from any surface, whatever turn the main model
    /// takes (it turns about the vertical axis).
    pub fn nothing_above(&self) -> bool {
        let (lo, hi) = self.bounds();
        self.triangle_count() > 0 && hi.y - lo.y <= 1e-6 * (hi - lo).length()
    }

    /// The sampling radius r_max a scene gets when its settings do not name one: its
    /// mean free path 4V/S, the mean distance a ray travels between two of its surfaces
    /// (V the volume of its bounds, S the area of its triangles; Sabine's mean free path
    /// of a room, Cauchy's mean chord of a convex body). It depends on the scene alone,
    /// never on the view: zooming or orbiting changes no occlusion, no occluder
    /// tolerance (1 % of r_max) and no bounce area (∝ r_max²).
    ///
    /// With the sky cameras (`sky_visibility`) the far field is tested in world space,
    /// so the screen-space radius is the near field's reach: the distance over which a
    /// surface's neighbours typically hide its sky and send it light, what 4V/S is.
    /// Clamped to the bounds' diagonal (no ray inside them travels farther) and to 1 %
    /// of it (a flat scene has no volume, and still a relief to resolve); a scene of
    /// one point gets 1.
    pub fn auto_radius(&self) -> f32 {
        let (lo, hi) = self.bounds();
        let size = hi - lo;
        let diagonal = size.length();
        if !(diagonal > 1e-6 && diagonal.is_finite()) {
            return 1.0;
        }
        let volume = size.x as f64 * size.y as f64 * size.z as f64;
        let area: f64 = self
            .meshes
            .iter()
            .map(|m| {
                let p = |i: u32| m.transform.transform_point3(Vec3::from(m.vertices[i as usize].position));
                m.indices
                    .chunks_exact(3)
                    .map(|t| 0.5 * (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0])).length() as f64)
                    .sum::<f64>()
            })
            .sum();
        let mean_free_path = if area > 0.0 { (4.0 * volume / area) as f32 } else { diagonal };
        mean_free_path.clamp(0.01 * diagonal, diagonal)
    }

    /// Moves the camera to `eye` and/or `target` and sets its field of view, as the
    /// command line's `--eye`, `--target` and `--fov` do. Where the new eye would leave
    /// part of the scene outside the depth range (an eye moved inside a building framed
    /// from outside), near and far widen to cover every corner of the scene's bounds;
    /// they never narrow. Fails, leaving the camera as it was, where the result defines
    /// no view.
    pub fn set_view(&mut self, eye: Option<Vec3>, target: Option<Vec3>, fov_y_deg: Option<f32>) -> Result<(), String> {
        let mut c = self.camera;
        c.eye = eye.unwrap_or(c.eye);
        c.target = target.unwrap_or(c.target);
        c.fov_y_deg = fov_y_deg.unwrap_or(c.fov_y_deg);
        if eye.is_some() || target.is_some() {
            let (lo, hi) = self.bounds();
            let farthest = farthest_corner((lo, hi), c.eye);
            if farthest.is_finite() && farthest > 0.0 {
                c.far = c.far.max(farthest * 1.01);
                // The nearest surface may be as close as the box allows; 1e-4 of far
                // keeps the depth buffer's precision (and the eye inside the box gets
                // that floor).
                let to_box = (c.eye.clamp(lo, hi) - c.eye).length();
                c.near = c.near.min((to_box * 0.5).max(c.far * 1e-4));
            }
        }
        c.check()?;
        self.camera = c;
        Ok(())
    }

    /// Checks what the loaders cannot see alone: every index in range, every number finite.
    pub fn validate(&self) -> Result<()> {
        for m in &self.meshes {
            let n = m.vertices.len() as u32;
            if let Some(bad) = m.indices.iter().find(|i| **i >= n) {
                return Err(Error::input(
                    &self.source,
                    None,
                    format!("mesh {}: index {bad} out of range (vertices: {n})", m.name),
                ));
            }
            if m.vertices.iter().any(|v| v.position.iter().chain(&v.normal).chain(&v.uv).any(|x| !x.is_finite())) {
                return Err(Error::input(&self.source, None, format!("mesh {}: a vertex is NaN or infinite", m.name)));
            }
            if m.material >= self.materials.len() {
                return Err(Error::input(&self.source, None, format!("mesh {}: no material {}", m.name, m.material)));
            }
        }
        Ok(())
    }
}

/// The distance from `p` to the farthest corner of the box `(lo, hi)`.
pub fn farthest_corner(bounds: (Vec3, Vec3), p: Vec3) -> f32 {
    let (lo, hi) = bounds;
    (0..8)
        .map(|i| {
            let corner = Vec3::new(
                if i & 1 == 0 { lo.x } else { hi.x },
                if i & 2 == 0 { lo.y } else { hi.y },
                if i & 4 == 0 { lo.z } else { hi.z },
            );
            (corner - p).length()
        })
        .fold(0.0f32, f32::max)
}

/// Computes smooth, area-weighted vertex normals for the vertices whose normal is
/// missing or zero. A vertex that only touches zero-area triangles gets the normal of
/// its mesh's first non-degenerate triangle, or +Y: never NaN.
pub fn fill_missing_normals(vertices: &mut [Vertex], indices: &[u32], only_missing: bool) {
    let needs: Vec<bool> = vertices
        .iter()
        .map(|v| {
            let n = Vec3::from(v.normal);
            !only_missing || !n.is_finite() || n.length_squared() < 1e-12
        })
        .collect();
    if !needs.iter().any(|b| *b) {
        return;
    }
    let mut acc = vec![Vec3::ZERO; vertices.len()];
    let mut fallback = None;
    for tri in indices.chunks_exact(3) {
        let [a, b, c] = [tri[0] as usize, tri[1] as usize, tri[2] as usize];
        if a >= vertices.len() || b >= vertices.len() || c >= vertices.len() {
            continue;
        }
        let pa = Vec3::from(vertices[a].position);
        let pb = Vec3::from(vertices[b].position);
        let pc = Vec3::from(vertices[c].position);
        // The cross product's length is twice the area: summing it weights by area.
        let n = (pb - pa).cross(pc - pa);
        if !n.is_finite() {
            continue;
        }
        if fallback.is_none() && n.length_squared() > 0.0 {
            fallback = Some(n.normalize());
        }
        for i in [a, b, c] {
            acc[i] += n;
        }
    }
    let fallback = fallback.unwrap_or(Vec3::Y);
    for (i, v) in vertices.iter_mut().enumerate() {
        if needs[i] {
            let n = acc[i];
            v.normal = if n.length_squared() > 1e-30 { n.normalize() } else { fallback }.to_array();
        } else {
            v.normal = Vec3::from(v.normal).normalize().to_array();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normals_of_a_quad_point_up_and_degenerate_triangles_do_not_make_nan() {
        let p = |x: f32, z: f32| Vertex { position: [x, 0.0, z], ..Default::default() };
        let mut v = vec![p(0.0, 0.0), p(0.0, 1.0), p(1.0, 1.0), p(1.0, 0.0), p(5.0, 5.0)];
        // Two CCW triangles seen from +Y, plus a zero-area one using vertex 4 three times.
        let idx = [0, 1, 2, 0, 2, 3, 4, 4, 4];
        fill_missing_normals(&mut v, &idx, true);
        for vert in &v[..4] {
            assert!((Vec3::from(vert.normal) - Vec3::Y).length() < 1e-6, "{:?}", vert.normal);
        }
        assert!(Vec3::from(v[4].normal).is_finite());
        assert!((Vec3::from(v[4].normal).length() - 1.0).abs() < 1e-6);
    }

    #[test]
    fn builtin_scene_loads() {
        let s = Scene::builtin().expect("the built-in scene loads");
        assert_eq!(s.lights.len(), 3);
        assert!(s.triangle_count() > 69_000, "{}", s.triangle_count());
        assert!(s.meshes.iter().any(|m| m.main));
        s.validate().unwrap();
        for m in &s.meshes {
            for v in &m.vertices {
                let n = Vec3::from(v.normal);
                assert!((n.length() - 1.0).abs() < 1e-3, "{}: {:?}", m.name, n);
            }
        }
    }

    /// A scene file of quads, at `path`.
    fn quads(quads: &[([f32; 3], [f32; 3], [f32; 3])]) -> Scene {
        let mut text = String::from("[camera]\neye = [0, 1, 9]\ntarget = [0, 1, 0]\n");
        for (o, u, v) in quads {
            text += &format!("[[quad]]\norigin = {o:?}\nedge_u = {u:?}\nedge_v = {v:?}\n");
        }
        Scene::from_toml_str(&text, Path::new("quads.toml")).expect("the quads load")
    }

    #[test]
    fn the_derived_radius_is_the_mean_free_path_of_the_scene_whatever_the_view() {
        // A closed cube of side 2: 4V/S = 4 * 8 / 24.
        let cube = [
            ([-1.0, -1.0, -1.0], [2.0, 0.0, 0.0], [0.0, 0.0, 2.0]),
            ([-1.0, 1.0, -1.0], [0.0, 0.0, 2.0], [2.0, 0.0, 0.0]),
            ([-1.0, -1.0, -1.0], [0.0, 2.0, 0.0], [2.0, 0.0, 0.0]),
            ([-1.0, -1.0, 1.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]),
            ([-1.0, -1.0, -1.0], [0.0, 0.0, 2.0], [0.0, 2.0, 0.0]),
            ([1.0, -1.0, -1.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]),
        ];
        let mut s = quads(&cube);
        assert!((s.auto_radius() - 4.0 / 3.0).abs() < 1e-4, "{}", s.auto_radius());
        // The camera has no say.
        s.set_view(Some(Vec3::new(0.3, 0.2, 0.5)), Some(Vec3::new(0.0, -0.5, 0.0)), Some(20.0)).unwrap();
        assert!((s.auto_radius() - 4.0 / 3.0).abs() < 1e-4);
        // A flat floor has no volume: 1 % of its diagonal.
        let floor = quads(&[([-5.0, 0.0, 5.0], [10.0, 0.0, 0.0], [0.0, 0.0, -10.0])]);
        let diagonal = 200f32.sqrt();
        assert!((floor.auto_radius() - 0.01 * diagonal).abs() < 1e-4, "{}", floor.auto_radius());
        // Two far-apart parallel plates: the mean free path, capped at the diagonal.
        let plates = quads(&[
            ([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
            ([0.0, 50.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]),
        ]);
        assert!((plates.auto_radius() - (2.0f32 + 2500.0).sqrt()).abs() < 1e-2, "{}", plates.auto_radius());
    }

    #[test]
    fn roughness_mapping() {
        assert!((roughness_from_shininess(0.0) - 1.0).abs() < 1e-6);
        assert!(roughness_from_shininess(1e9) >= 0.02);
        // NaN.max(0) is 0 in Rust: a NaN exponent becomes a fully rough lobe, not a NaN.
        assert_eq!(roughness_from_shininess(f32::NAN), 1.0);
    }
}
