//! Triangle orders and the coarse proxy of a mesh that only its depth is drawn from.
//!
//! The back-face pass (report fig. 5) keeps the nearest back face's depth to bound an
//! object's thickness; on lavapipe its cost is the triangles (the 69k-triangle bunny
//! costs the same at 640×360 and 1280×720). A proxy whose surface stays within a small
//! distance of the mesh's moves each back-face depth by at most that distance, which the
//! thickness test cannot tell from the exact surface: its samples lie a step of r_max / 8
//! apart. The simplifier is meshoptimizer's (Garland–Heckbert quadrics, edge collapses
//! that keep the topology), through the `meshopt` crate.

use crate::scene::Vertex;

/// The proxy's largest distance from the mesh, as a share of the mesh's extent (its
/// largest bounding-box side): 0.1 % (1.5 mm on a 1.5-unit bunny, a quarter of a pixel's
/// footprint at 1280×720 five units away). Scale-free, so a mesh in millimetres and
/// one in metres simplify alike.
pub const PROXY_RELATIVE_ERROR: f32 = 1e-3;

/// Meshes with more triangles are drawn as loaded, in their file's order and without a
/// proxy: the simplifier runs at about 0.6 M triangles/s on two cores (ten million took
/// 17.5 s, the cache order 2.8 s more), and a load should not wait longer than a couple
/// of seconds for what saves a few milliseconds a frame.
pub const MAX_OPTIMIZED_TRIANGLES: usize = 1_000_000;

/// A mesh's triangles reordered for the vertex cache (Forsyth-style, meshoptimizer's
/// `optimizeVertexCache`): the same triangles, each vertex shaded fewer times.
/// Triangle winding is kept.
pub fn cache_order(indices: &[u32], vertex_count: usize) -> Vec<u32> {
    if indices.len() < 3 || vertex_count == 0 || indices.len() / 3 > MAX_OPTIMIZED_TRIANGLES {
        return indices.to_vec();
    }
    meshopt::optimize_vertex_cache(indices, vertex_count)
}

/// The triangles of a coarse proxy of the mesh, indexing the same vertices: the mesh's
/// vertices welded by position (normals and uv seams do not matter to a depth-only pass),
/// then simplified while the surface stays within `relative_error` of the mesh's extent.
/// Returns the proxy's triangles and the error the simplifier reports, relative to the
/// extent; `None` where the mesh is its own proxy: simplifying would not remove a tenth
/// of its triangles (a box, a quad: nothing to gain and a second index range to keep),
/// or it has more than [`MAX_OPTIMIZED_TRIANGLES`].
pub fn depth_proxy(vertices: &[Vertex], indices: &[u32], relative_error: f32) -> Option<(Vec<u32>, f32)> {
    let too_many = indices.len() / 3 > MAX_OPTIMIZED_TRIANGLES;
    if indices.len() < 3 * 16 || vertices.is_empty() || relative_error <= 0.0 || too_many {
        return None;
    }
    let bytes: &[u8] = bytemuck::cast_slice(vertices);
    let stride = std::mem::size_of::<Vertex>();
    // Cannot fail for a slice of `Vertex` (its length is a whole number of strides,
    // position at offset 0); the mesh itself is always a valid proxy.
    let adapter = meshopt::VertexDataAdapter::new(bytes, stride, 0).ok()?;
    let welded = meshopt::generate_shadow_indices(indices, &adapter);
    let mut error = 0.0f32;
    let simplified =
        meshopt::simplify(&welded, &adapter, 0, relative_error, meshopt::SimplifyOptions::None, Some(&mut error));
    if simplified.len() * 10 > indices.len() * 9 || simplified.is_empty() {
        return None;
    }
    Some((cache_order(&simplified, vertices.len()), error))
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    /// A finely tessellated unit sphere (radius 1), and its vertices.
    fn sphere(rings: u32) -> (Vec<Vertex>, Vec<u32>) {
        crate::scene::shapes::sphere(1.0, rings)
    }

    /// Distance from `p` to the unit sphere's surface.
    fn off_sphere(p: [f32; 3]) -> f32 {
        (Vec3::from(p).length() - 1.0).abs()
    }

    #[test]
    fn a_fine_sphere_becomes_a_coarse_one_within_the_error() {
        let (v, i) = sphere(96);
        let (proxy, error) = depth_proxy(&v, &i, PROXY_RELATIVE_ERROR).expect("a fine sphere simplifies");
        assert!(proxy.len() * 3 < i.len(), "{} of {} indices kept", proxy.len(), i.len());
        assert!(proxy.len() % 3 == 0 && proxy.iter().all(|k| (*k as usize) < v.len()));
        // The extent is the diameter 2: no kept vertex moved, and every proxy triangle's
        // centre lies within the stated error (and a chord's sagitta) of the sphere.
        assert!(error <= PROXY_RELATIVE_ERROR * 1.01, "error {error}");
        let worst = proxy
            .chunks_exact(3)
            .map(|t| {
                let c = (Vec3::from(v[t[0] as usize].position)
                    + Vec3::from(v[t[1] as usize].position)
                    + Vec3::from(v[t[2] as usize].position))
                    / 3.0;
                off_sphere(c.to_array())
            })
            .fold(0.0f32, f32::max);
        assert!(worst < 4.0 * PROXY_RELATIVE_ERROR * 2.0, "a proxy triangle {worst} off the surface");
    }

    #[test]
    fn a_proxy_keeps_every_triangle_facing_the_way_it_faced() {
        // Outward winding in, outward winding out: a back-face pass culls the same side.
        let (v, i) = sphere(64);
        let (proxy, _) = depth_proxy(&v, &i, PROXY_RELATIVE_ERROR).expect("a fine sphere simplifies");
        let outward = |t: &[u32]| {
            let p = |k: u32| Vec3::from(v[k as usize].position);
            let n = (p(t[1]) - p(t[0])).cross(p(t[2]) - p(t[0]));
            n.dot(p(t[0]) + p(t[1]) + p(t[2])) > 0.0
        };
        let mesh_out = i.chunks_exact(3).filter(|t| outward(t)).count() * 2 > i.len() / 3;
        assert!(proxy.chunks_exact(3).all(|t| outward(t) == mesh_out));
    }

    #[test]
    fn a_mesh_with_nothing_to_remove_is_its_own_proxy() {
        let (v, i) = crate::scene::shapes::quad(Vec3::ZERO, Vec3::X, Vec3::Z, 1);
        assert_eq!(depth_proxy(&v, &i, PROXY_RELATIVE_ERROR), None);
        // A flat grid simplifies to its corners, but under 16 triangles is left alone.
        let (v, i) = crate::scene::shapes::quad(Vec3::ZERO, Vec3::X, Vec3::Z, 2);
        assert_eq!(depth_proxy(&v, &i, PROXY_RELATIVE_ERROR), None);
        assert_eq!(depth_proxy(&v, &[], PROXY_RELATIVE_ERROR), None);
        let (v, i) = sphere(32);
        assert_eq!(depth_proxy(&v, &i, 0.0), None, "no error allowed: the mesh itself");
    }

    #[test]
    fn a_mesh_over_the_limit_is_drawn_as_loaded() {
        let n = MAX_OPTIMIZED_TRIANGLES as u32 + 1;
        let v: Vec<Vertex> = (0..n + 2)
            .map(|k| Vertex {
                position: [k as f32, (k % 2) as f32, 0.0],
                normal: [0.0, 0.0, 1.0],
                uv: [0.0; 2],
                tangent: [0.0; 4],
            })
            .collect();
        let i: Vec<u32> = (0..n).flat_map(|k| [k, k + 1, k + 2]).collect();
        assert_eq!(cache_order(&i, v.len()), i);
        assert_eq!(depth_proxy(&v, &i, PROXY_RELATIVE_ERROR), None);
    }

    #[test]
    fn the_cache_order_keeps_the_same_triangles() {
        let (v, i) = sphere(24);
        let o = cache_order(&i, v.len());
        let key = |t: &[u32]| {
            // A triangle up to rotation of its corners (winding kept).
            let m = (0..3).min_by_key(|k| t[*k]).unwrap();
            [t[m], t[(m + 1) % 3], t[(m + 2) % 3]]
        };
        let mut a: Vec<_> = i.chunks_exact(3).map(key).collect();
        let mut b: Vec<_> = o.chunks_exact(3).map(key).collect();
        a.sort();
        b.sort();
        assert_eq!(a, b);
    }
}
