//! Signed distance: the distance of the closest point, negative inside.
//!
//! Where the closest feature (face, edge or vertex) lies on a closed part of the mesh,
//! the sign is that of `(p - closest) . pseudonormal`, exact on closed manifold meshes
//! (Bærentzen & Aanæs 2005) and free once the closest point is known. Where the closest
//! feature touches a hole's border or a non-manifold edge, "inside" is decided by the
//! generalized winding number (Jacobson et al. 2013), meaningful on open meshes too
//! (scans with holes), computed hierarchically with the far-field expansion of Barill
//! et al. 2018 ("Fast winding numbers").

use std::f64::consts::PI;

use glam::{DVec3, Vec3};

use super::bvh::STACK_SIZE;
use super::{ClosestPoint, Surface};

/// A node's triangles are replaced by their second-order far-field expansion once the
/// query point is farther than `FAR_FIELD_BETA` x the node's radius from its centre
/// (Barill et al. use 2). tests/meshes.rs bounds the error against the exact sum.
pub const FAR_FIELD_BETA: f64 = 3.0;

/// Winding numbers above this count as inside.
pub const INSIDE_THRESHOLD: f64 = 0.5;

#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct SignedDistance {
    /// Metres; negative inside the object.
    pub distance: f32,
    /// The winding number where it decided the sign (the closest feature is open).
    pub winding_number: Option<f64>,
    pub closest: ClosestPoint,
}

/// Solid angle of triangle `(a, b, c)` seen from `p`, signed: positive when `p` is on
/// the triangle's back (inner) side (Van Oosterom & Strackee 1983).
#[inline]
pub fn solid_angle(p: DVec3, a: DVec3, b: DVec3, c: DVec3) -> f64 {
    let (a, b, c) = (a - p, b - p, c - p);
    let (la, lb, lc) = (a.length(), b.length(), c.length());
    let num = a.dot(b.cross(c));
    let den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
    2.0 * num.atan2(den)
}

impl Surface {
    /// The generalized winding number at `p`: about 1 inside, 0 outside, fractional
    /// near holes; hierarchical (see [`FAR_FIELD_BETA`]).
    pub fn winding_number(&self, p: Vec3) -> f64 {
        self.winding_number_with_beta(p, FAR_FIELD_BETA)
    }

    /// [`Surface::winding_number`] with another far-field distance (larger: slower and
    /// more accurate; infinite: exact).
    pub fn winding_number_with_beta(&self, p: Vec3, beta: f64) -> f64 {
        let q = p.as_dvec3();
        let mut sum = 0.0;
        let mut stack = [0u32; STACK_SIZE];
        let mut top = 1usize;
        while top > 0 {
            top -= 1;
            let i = stack[top] as usize;
            let w = &self.winding[i];
            let r = w.center - q;
            let d = r.length();
            if d > beta * w.radius {
                // Taylor expansion of the dipole field r/|r|^3 about the centre, to second order.
                let (d3, m) = (d * d * d, &w.quadrupole);
                let trace = m.x_axis.x + m.y_axis.y + m.z_axis.z;
                sum += r.dot(w.dipole) / d3 + trace / d3 - 3.0 * r.dot(*m * r) / (d3 * d * d);
                continue;
            }
            let node = &self.bvh.nodes[i];
            if node.is_leaf() {
                let first = node.left_first as usize;
                for slot in first..first + node.count as usize {
                    let [a, b, c] = self.slot_corners[slot].map(|v| v.as_dvec3());
                    sum += solid_angle(q, a, b, c);
                }
            } else {
                stack[top] = node.left_first;
                stack[top + 1] = node.left_first + 1;
                top += 2;
            }
        }
        sum / (4.0 * PI)
    }

    /// The winding number summed exactly over every triangle: the reference.
    pub fn winding_number_exact(&self, p: Vec3) -> f64 {
        let q = p.as_dvec3();
        self.slot_corners
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| v.as_dvec3());
                solid_angle(q, a, b, c)
            })
            .sum::<f64>()
            / (4.0 * PI)
    }

    /// Distance to the surface, negative inside (see the module's notes on the sign).
    /// A point exactly on the surface is outside.
    pub fn signed_distance(&self, p: Vec3) -> SignedDistance {
        self.signed_distance_of(p, self.closest_point(p))
    }

    /// [`Surface::signed_distance`] if the mesh is nearer `p` than `reach` (metres),
    /// found by a bounded search ([`Surface::closest_point_within`]).
    pub fn signed_distance_within(&self, p: Vec3, reach: f32) -> Option<SignedDistance> {
        self.closest_point_within(p, reach)
            .map(|closest| self.signed_distance_of(p, closest))
    }

    /// The signed distance of `p`, given its closest point.
    fn signed_distance_of(&self, p: Vec3, closest: ClosestPoint) -> SignedDistance {
        let (inside, winding_number) = if self.is_closed_at(&closest) {
            ((p - closest.point).dot(closest.normal) < 0.0, None)
        } else {
            let w = self.winding_number(p);
            (w > INSIDE_THRESHOLD, Some(w))
        };
        SignedDistance {
            distance: if inside { -closest.distance } else { closest.distance },
            winding_number,
            closest,
        }
    }

    /// Whether `p` is inside, given that its closest point on the mesh lies on
    /// `triangle` (a mesh index): the sign rule of [`Surface::signed_distance`] without
    /// the search.
    pub fn is_inside_near(&self, p: Vec3, triangle: u32) -> bool {
        let t = triangle as usize;
        let [a, b, c] = self.mesh.corners(t).map(glam::Vec3A::from);
        let (point, feature) = crate::mesh::triangle::closest_on_triangle(p.into(), a, b, c);
        let normal = match feature {
            crate::mesh::Feature::Face => self.face_normals[t],
            crate::mesh::Feature::Edge(k) => self.edge_normals[t][k as usize],
            crate::mesh::Feature::Vertex(k) => self.vertex_normals[self.mesh.triangles[t][k as usize] as usize],
        };
        let closest = ClosestPoint {
            triangle,
            point: point.into(),
            distance: (Vec3::from(point) - p).length(),
            normal,
            feature,
        };
        if self.is_closed_at(&closest) {
            (p - closest.point).dot(closest.normal) < 0.0
        } else {
            self.winding_number(p) > INSIDE_THRESHOLD
        }
    }

    /// Whether the closest point's feature lies on a closed part of the mesh.
    #[inline]
    pub fn is_closed_at(&self, c: &ClosestPoint) -> bool {
        let bits = self.open_features[c.triangle as usize];
        match c.feature {
            crate::mesh::Feature::Face => true,
            crate::mesh::Feature::Edge(k) => bits & (1 << k) == 0,
            crate::mesh::Feature::Vertex(k) => bits & (1 << (3 + k)) == 0,
        }
    }
}
