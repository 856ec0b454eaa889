//! The closest point of a mesh to a query point, through the BVH, and by brute force.

use glam::{Vec3, Vec3A};

use super::Surface;
use super::bvh::STACK_SIZE;
use super::triangle::{Feature, box_distance_squared, closest_on_triangle};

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
    /// The closest point of the mesh to `p`, found through the BVH.
    pub fn closest_point(&self, p: Vec3) -> ClosestPoint {
        let q = Vec3A::from(p);
        let nodes = &self.bvh.nodes;
        let mut best = (f32::INFINITY, 0usize, Vec3A::ZERO, Feature::Face);
        let mut stack = [0u32; STACK_SIZE];
        let mut top = 1usize;
        let node_d2 = |i: usize| {
            let n = &nodes[i];
            box_distance_squared(q, Vec3A::from_array(n.min), Vec3A::from_array(n.max))
        };
        let mut dist = [node_d2(0); STACK_SIZE];
        while top > 0 {
            top -= 1;
            if dist[top] >= best.0 {
                continue;
            }
            let node = &nodes[stack[top] as usize];
            if node.is_leaf() {
                let first = node.left_first as usize;
                for slot in first..first + node.count as usize {
                    let [a, b, c] = self.slot_corners[slot].map(Vec3A::from);
                    let (x, f) = closest_on_triangle(q, a, b, c);
                    let d2 = (x - q).length_squared();
                    if d2 < best.0 {
                        best = (d2, slot, x, f);
                    }
                }
            } else {
                let l = node.left_first as usize;
                let (dl, dr) = (node_d2(l), node_d2(l + 1));
                // Push the farther child first so the nearer one is visited next.
                let (near, dn, far, df) = if dl <= dr {
                    (l, dl, l + 1, dr)
                } else {
                    (l + 1, dr, l, dl)
                };
                if df < best.0 {
                    stack[top] = far as u32;
                    dist[top] = df;
                    top += 1;
                }
                if dn < best.0 {
                    stack[top] = near as u32;
                    dist[top] = dn;
                    top += 1;
                }
            }
        }
        self.finish(best.1, best.0, best.2, best.3)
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
