//! The closest point of a mesh to a query point, through the BVH, and by brute force.

use glam::{Vec3, Vec3A};

use super::Surface;
use super::triangle::{Feature, closest_on_triangle};

/// The closest point of a mesh to a query point.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ClosestPoint {
    /// Index of the triangle in [`Mesh::triangles`](crate::mesh::Mesh::triangles).
    pub triangle: u32,
    pub point: Vec3,
    /// Euclidean distance from the query point, metres.
    pub distance: f32,
    /// Unit normal of the closest feature: the face normal, or the angle-weighted
    /// pseudonormal of the edge or vertex (Bærentzen & Aanæs 2005).
    pub normal: Vec3,
    pub feature: Feature,
}

impl Surface {
    /// The closest point of the mesh to `p`, found through the four-wide BVH: nearest
    /// child first, every node and triangle farther than the best so far passed over.
    pub fn closest_point(&self, p: Vec3) -> ClosestPoint {
        // Only a query that is not a number finds nothing: it is infinitely far.
        self.closest_point_within(p, f32::INFINITY)
            .unwrap_or_else(|| self.finish(0, f32::INFINITY, Vec3A::ZERO, Feature::Face))
    }

    /// The closest point of the mesh to `p` if it is nearer than `reach` (metres):
    /// the same answer as [`Surface::closest_point`], found by a traversal that passes
    /// over everything farther from the start, so that a far point costs little.
    pub fn closest_point_within(&self, p: Vec3, reach: f32) -> Option<ClosestPoint> {
        let q = Vec3A::from(p);
        let qa = p.to_array();
        let mut found = None;
        let best = self.bvh4.nearest(
            reach * reach,
            |node| node.distances_squared(qa),
            |first, count, mut best| {
                for slot in first as usize..(first + count) as usize {
                    let [a, b, c] = self.slot_corners[slot].map(Vec3A::from);
                    // The triangle's plane is no nearer than the triangle (with a margin
                    // for rounding, so that near ties are still decided by the exact
                    // test).
                    let h = self.slot_normals[slot].dot(q - a);
                    if h * h > best * 1.0001 {
                        continue;
                    }
                    let (x, f) = closest_on_triangle(q, a, b, c);
                    let d2 = (x - q).length_squared();
                    if d2 < best {
                        best = d2;
                        found = Some((slot, x, f));
                    }
                }
                best
            },
        );
        found.map(|(slot, x, f)| self.finish(slot, best, x, f))
    }

    /// The same answer by testing every triangle: the reference for tests and benchmarks.
    pub fn closest_point_brute_force(&self, p: Vec3) -> ClosestPoint {
        let q = Vec3A::from(p);
        let mut best = (f32::INFINITY, 0usize, Vec3A::ZERO, Feature::Face);
        for (slot, corners) in self.slot_corners.iter().enumerate() {
            let [a, b, c] = corners.map(Vec3A::from);
            let (x, f) = closest_on_triangle(q, a, b, c);
            let d2 = (x - q).length_squared();
            if d2 < best.0 {
                best = (d2, slot, x, f);
            }
        }
        self.finish(best.1, best.0, best.2, best.3)
    }

    fn finish(&self, slot: usize, d2: f32, point: Vec3A, feature: Feature) -> ClosestPoint {
        let t = self.bvh.triangles[slot] as usize;
        let normal = match feature {
            Feature::Face => self.face_normals[t],
            Feature::Edge(k) => self.edge_normals[t][k as usize],
            Feature::Vertex(k) => self.vertex_normals[self.mesh.triangles[t][k as usize] as usize],
        };
        ClosestPoint {
            triangle: t as u32,
            point: point.into(),
            distance: d2.sqrt(),
            normal,
            feature,
        }
    }
}

/// CPU twin of `shaders/point_triangle_distance.wgsl`: `out[q * triangles.len() + t]`
/// is the distance from `queries[q]` to `triangles[t]`.
pub fn point_triangle_distance(queries: &[Vec3], triangles: &[[Vec3; 3]]) -> Vec<f32> {
    let mut out = Vec::with_capacity(queries.len() * triangles.len());
    for &q in queries {
        let q = Vec3A::from(q);
        for &[a, b, c] in triangles {
            let (x, _) = closest_on_triangle(q, a.into(), b.into(), c.into());
            out.push(x.distance(q));
        }
    }
    out
}
