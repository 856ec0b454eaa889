//! Signed distance: the distance of the closest point, negative inside. "Inside" is
//! decided by the generalized winding number (Jacobson et al. 2013), so the sign is
//! meaningful on open meshes too (scans with holes), and computed hierarchically with
//! the far-field dipole approximation of Barill et al. 2018 ("Fast winding numbers").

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
    pub winding_number: f64,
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

    /// Distance to the surface, negative where the winding number says inside.
    pub fn signed_distance(&self, p: Vec3) -> SignedDistance {
        let closest = self.closest_point(p);
        let winding_number = self.winding_number(p);
        let inside = winding_number > INSIDE_THRESHOLD;
        SignedDistance {
            distance: if inside { -closest.distance } else { closest.distance },
            winding_number,
            closest,
        }
    }
}
