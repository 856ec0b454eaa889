//! Geometry of one triangle: its closest point to a query point (and which feature
//! holds it), its normal, whether it is degenerate; and the distance from a point to
//! an axis-aligned box.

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

/// The closest point to `p` on triangle `(a, b, c)` and its feature, after Ericson,
/// *Real-Time Collision Detection* §5.1.5 (Voronoi regions, no square roots).
///
/// ```
/// use glam::Vec3A;
/// use graspforge::mesh::{triangle::closest_on_triangle, Feature};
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

/// The unit normal of triangle `(a, b, c)` by the right-hand rule (counter-clockwise
/// corners seen from outside give an outward normal).
pub fn face_normal(a: Vec3, b: Vec3, c: Vec3) -> Vec3 {
    (b - a).cross(c - a).normalize_or_zero()
}

/// A triangle counts as degenerate when its doubled area is below this fraction of the
/// square of its longest edge (a sine of the largest angle below 1e-9): zero area to
/// the precision of f32 coordinates, and no usable normal.
pub const DEGENERATE_RELATIVE_AREA: f64 = 1e-9;

/// Whether a triangle has zero area to f32 precision (see [`DEGENERATE_RELATIVE_AREA`]).
pub fn is_degenerate(corners: [Vec3; 3]) -> bool {
    let [a, b, c] = corners.map(|p| p.as_dvec3());
    let longest = (b - a)
        .length_squared()
        .max((c - b).length_squared())
        .max((a - c).length_squared());
    let doubled_area = (b - a).cross(c - a).length();
    !(doubled_area > DEGENERATE_RELATIVE_AREA * longest)
}
