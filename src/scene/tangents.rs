//! MikkTSpace tangents (the convention glTF's normal textures are baked in) for a
//! normal-mapped mesh whose file gives none, through `bevy_mikktspace`.

use super::Vertex;

/// The mesh as MikkTSpace's interface sees it: indexed triangles, one tangent written per
/// corner and kept per vertex (a vertex shared by corners whose tangents differ keeps the
/// last; glTF exporters split such vertices already, as they do for normals).
struct Corners<'a> {
    vertices: &'a mut [Vertex],
    indices: &'a [u32],
}

impl Corners<'_> {
    fn vertex(&self, face: usize, corner: usize) -> &Vertex {
        &self.vertices[self.indices[3 * face + corner] as usize]
    }
}

impl bevy_mikktspace::Geometry for Corners<'_> {
    fn num_faces(&self) -> usize {
        self.indices.len() / 3
    }

    fn num_vertices_of_face(&self, _face: usize) -> usize {
        3
    }

    fn position(&self, face: usize, corner: usize) -> [f32; 3] {
        self.vertex(face, corner).position
    }

    fn normal(&self, face: usize, corner: usize) -> [f32; 3] {
        self.vertex(face, corner).normal
    }

    fn tex_coord(&self, face: usize, corner: usize) -> [f32; 2] {
        self.vertex(face, corner).uv
    }

    fn set_tangent(&mut self, tangent: Option<bevy_mikktspace::TangentSpace>, face: usize, corner: usize) {
        let i = self.indices[3 * face + corner] as usize;
        // None where a degenerate face has no neighbour to lend one: a zero tangent, which
        // the G-buffer pass reads as "keep the vertex normal".
        let t = tangent.map(|t| t.tangent_encoded()).unwrap_or([0.0; 4]);
        self.vertices[i].tangent = if t.iter().all(|x| x.is_finite()) { t } else { [0.0; 4] };
    }
}

/// Writes every vertex's tangent (zero where none can be found: no uv, a degenerate
/// face).
pub fn generate(vertices: &mut [Vertex], indices: &[u32]) {
    let mut corners = Corners { vertices, indices };
    if bevy_mikktspace::generate_tangents(&mut corners).is_err() {
        log::warn!("tangents could not be generated; the normal texture is left out");
        for v in corners.vertices.iter_mut() {
            v.tangent = [0.0; 4];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_plane_mapped_along_x_gets_the_x_tangent() {
        // A unit quad in the xz plane facing +y, u along +x and v along +z.
        let mut v: Vec<Vertex> = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]
            .iter()
            .map(|&[x, z]| Vertex { position: [x, 0.0, z], normal: [0.0, 1.0, 0.0], uv: [x, z], tangent: [0.0; 4] })
            .collect();
        generate(&mut v, &[0, 2, 1, 0, 3, 2]);
        for t in v.iter().map(|v| v.tangent) {
            assert!((t[0] - 1.0).abs() < 1e-5 && t[1].abs() < 1e-5 && t[2].abs() < 1e-5, "{t:?}");
            // Bitangent = sign × (n × t) = sign × (0, 0, -1): v runs along +z, so sign -1.
            assert_eq!(t[3], -1.0);
        }
    }
}
