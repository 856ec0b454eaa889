//! The closest point on a triangle to a query point, and which feature holds it.

use glam::{Vec3, Vec3A};

/// Where on a triangle the closest point lies. Edge `k` joins corners `k` and `k+1`
/// (mod 3); vertex `k` is corner `k`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Feature {
    Face,
    Edge(u8),
    Vertex(u8),
}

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

/// The closest point to `p` on triangle `(a, b, c)` and its feature, after Ericson,
/// *Real-Time Collision Detection* §5.1.5 (Voronoi regions, no square roots).
///
/// ```
/// use glam::Vec3A;
/// use graspforge::mesh::{closest_point::closest_on_triangle, Feature};
/// let (a, b, c) = (Vec3A::ZERO, Vec3A::X, Vec3A::Y);
/// let (q, f) = closest_on_triangle(Vec3A::new(0.25, 0.25, 2.0), a, b, c);
/// assert_eq!((q, f), (Vec3A::new(0.25, 0.25, 0.0), Feature::Face));
/// let (q, f) = closest_on_triangle(Vec3A::new(-1.0, -1.0, 0.0), a, b, c);
/// assert_eq!((q, f), (a, Feature::Vertex(0)));
/// ```
#[inline]
pub fn closest_on_triangle(p: Vec3A, a: Vec3A, b: Vec3A, c: Vec3A) -> (Vec3A, Feature) {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = ab.dot(ap);
    let d2 = ac.dot(ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, Feature::Vertex(0));
    }
    let bp = p - b;
    let d3 = ab.dot(bp);
    let d4 = ac.dot(bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (b, Feature::Vertex(1));
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (a + v * ab, Feature::Edge(0));
    }
    let cp = p - c;
    let d5 = ab.dot(cp);
    let d6 = ac.dot(cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (c, Feature::Vertex(2));
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (a + w * ac, Feature::Edge(2));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return (b + w * (c - b), Feature::Edge(1));
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    (a + ab * v + ac * w, Feature::Face)
}

/// Squared distance from `p` to the box `[lo, hi]` (0 inside).
#[inline]
pub fn box_distance_squared(p: Vec3A, lo: Vec3A, hi: Vec3A) -> f32 {
    let d = (lo - p).max(p - hi).max(Vec3A::ZERO);
    d.length_squared()
}

/// The unit normal of triangle `(a, b, c)` by the right-hand rule (counter-clockwise
/// corners seen from outside give an outward normal).
pub fn face_normal(a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
    (b - a).cross(c - a).normalize_or_zero()
}

use super::Surface;
use super::bvh::STACK_SIZE;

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
