//! Analytic shapes, tessellated on load.

use glam::Vec3;

use super::Vertex;

/// A UV sphere of `radius` around the origin with `rings` latitude bands and twice as many
/// longitude segments. Counter-clockwise seen from outside; normals point out.
pub fn sphere(radius: f32, rings: u32) -> (Vec<Vertex>, Vec<u32>) {
    let rings = rings.clamp(3, 512);
    let segments = rings * 2;
    let mut vertices = Vec::with_capacity(((rings + 1) * (segments + 1)) as usize);
    for r in 0..=rings {
        let v = r as f32 / rings as f32;
        let theta = v * std::f32::consts::PI;
        for s in 0..=segments {
            let u = s as f32 / segments as f32;
            let phi = u * std::f32::consts::TAU;
            let n = Vec3::new(theta.sin() * phi.cos(), theta.cos(), -theta.sin() * phi.sin());
            vertices.push(Vertex {
                position: (n * radius).to_array(),
                normal: n.to_array(),
                uv: [u, v],
                tangent: [0.0; 4],
            });
        }
    }
    let mut indices = Vec::with_capacity((rings * segments * 6) as usize);
    let row = segments + 1;
    for r in 0..rings {
        for s in 0..segments {
            let a = r * row + s;
            let b = a + row;
            // The pole rows have coincident vertices; their zero-area triangles are skipped.
            if r != 0 {
                indices.extend_from_slice(&[a, b, a + 1]);
            }
            if r != rings - 1 {
                indices.extend_from_slice(&[a + 1, b, b + 1]);
            }
        }
    }
    (vertices, indices)
}

/// The parallelogram `origin + s·edge_u + t·edge_v`, s, t ∈ [0, 1], facing along
/// `edge_u × edge_v`, split into `divisions²` cells (so per-vertex effects have room).
pub fn quad(origin: Vec3, edge_u: Vec3, edge_v: Vec3, divisions: u32) -> (Vec<Vertex>, Vec<u32>) {
    let d = divisions.clamp(1, 256);
    let n = edge_u.cross(edge_v).normalize_or_zero();
    let mut vertices = Vec::new();
    for j in 0..=d {
        for i in 0..=d {
            let s = i as f32 / d as f32;
            let t = j as f32 / d as f32;
            vertices.push(Vertex {
                position: (origin + edge_u * s + edge_v * t).to_array(),
                normal: n.to_array(),
                uv: [s, t],
                tangent: [0.0; 4],
            });
        }
    }
    let mut indices = Vec::new();
    let row = d + 1;
    for j in 0..d {
        for i in 0..d {
            let a = j * row + i;
            indices.extend_from_slice(&[a, a + 1, a + row + 1, a, a + row + 1, a + row]);
        }
    }
    (vertices, indices)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn winding_normal(v: &[Vertex], tri: &[u32]) -> Vec3 {
        let p = |i: u32| Vec3::from(v[i as usize].position);
        (p(tri[1]) - p(tri[0])).cross(p(tri[2]) - p(tri[0]))
    }

    #[test]
    fn sphere_faces_outward_with_unit_normals() {
        let (v, idx) = sphere(2.0, 8);
        for tri in idx.chunks(3) {
            let face = winding_normal(&v, tri);
            assert!(face.length() > 0.0, "no degenerate triangles");
            let centre = tri.iter().map(|i| Vec3::from(v[*i as usize].position)).sum::<Vec3>() / 3.0;
            assert!(face.dot(centre) > 0.0, "counter-clockwise from outside");
        }
        for vert in &v {
            assert!((Vec3::from(vert.position).length() - 2.0).abs() < 1e-5);
        }
    }

    #[test]
    fn quad_faces_along_u_cross_v() {
        let (v, idx) = quad(Vec3::ZERO, Vec3::X, -Vec3::Z, 2);
        assert_eq!(idx.len(), 2 * 2 * 6);
        for tri in idx.chunks(3) {
            assert!(winding_normal(&v, tri).normalize().dot(Vec3::Y) > 0.999);
        }
    }
}
