//! Closest points between segments, and between a segment or a convex quadrilateral
//! and a triangle: the narrow phase of the hand's collision queries
//! ([`crate::mesh::proximity`]). Every function returns the squared distance and the
//! two closest points, and is exact up to f32 rounding.

use glam::Vec3A;

use super::triangle::closest_on_triangle;

/// The closest points of segments `[p1, q1]` and `[p2, q2]`: `(d2, on_1, on_2)`. After
/// Ericson, *Real-Time Collision Detection* §5.1.9; degenerate segments (points) are
/// handled.
///
/// ```
/// use glam::Vec3A;
/// use graspforge::mesh::segment::segment_segment;
/// let (d2, a, b) = segment_segment(Vec3A::ZERO, Vec3A::X, Vec3A::new(0.5, 1.0, -1.0), Vec3A::new(0.5, 1.0, 1.0));
/// assert!((d2 - 1.0).abs() < 1e-6);
/// assert_eq!((a, b), (Vec3A::new(0.5, 0.0, 0.0), Vec3A::new(0.5, 1.0, 0.0)));
/// ```
#[inline]
pub fn segment_segment(p1: Vec3A, q1: Vec3A, p2: Vec3A, q2: Vec3A) -> (f32, Vec3A, Vec3A) {
    const EPS: f32 = 1e-12;
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = d1.dot(d1);
    let e = d2.dot(d2);
    let f = d2.dot(r);
    let (s, t);
    if a <= EPS && e <= EPS {
        return ((p1 - p2).length_squared(), p1, p2);
    }
    if a <= EPS {
        s = 0.0;
        t = (f / e).clamp(0.0, 1.0);
    } else {
        let c = d1.dot(r);
        if e <= EPS {
            t = 0.0;
            s = (-c / a).clamp(0.0, 1.0);
        } else {
            let b = d1.dot(d2);
            let denom = a * e - b * b;
            let s0 = if denom > EPS * a * e {
                ((b * f - c * e) / denom).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t = 0.0;
                s = (-c / a).clamp(0.0, 1.0);
            } else if t0 > 1.0 {
                t = 1.0;
                s = ((b - c) / a).clamp(0.0, 1.0);
            } else {
                t = t0;
                s = s0;
            }
        }
    }
    let c1 = p1 + d1 * s;
    let c2 = p2 + d2 * t;
    ((c1 - c2).length_squared(), c1, c2)
}

/// The distance from `p` to segment `[a, b]`.
#[inline]
pub fn point_segment_distance(p: Vec3A, a: Vec3A, b: Vec3A) -> f32 {
    let ab = b - a;
    let l2 = ab.dot(ab);
    let t = if l2 > 0.0 {
        ((p - a).dot(ab) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + t * ab)).length()
}

/// Where segment `[p, q]` crosses triangle `(a, b, c)`, if it does.
#[inline]
fn segment_crosses_triangle(p: Vec3A, q: Vec3A, a: Vec3A, b: Vec3A, c: Vec3A) -> Option<Vec3A> {
    let n = (b - a).cross(c - a);
    let dp = n.dot(p - a);
    let dq = n.dot(q - a);
    if (dp > 0.0 && dq > 0.0) || (dp < 0.0 && dq < 0.0) || dp == dq {
        return None;
    }
    let x = p + (q - p) * (dp / (dp - dq));
    // Inside when x is on the inner side of all three edges (either winding).
    let s0 = (b - a).cross(x - a).dot(n);
    let s1 = (c - b).cross(x - b).dot(n);
    let s2 = (a - c).cross(x - c).dot(n);
    ((s0 >= 0.0 && s1 >= 0.0 && s2 >= 0.0) || (s0 <= 0.0 && s1 <= 0.0 && s2 <= 0.0)).then_some(x)
}

/// The closest points of segment `[p, q]` and triangle `(a, b, c)`:
/// `(d2, on_segment, on_triangle)`; 0 where they cross.
///
/// ```
/// use glam::Vec3A;
/// use graspforge::mesh::segment::segment_triangle;
/// let (a, b, c) = (Vec3A::ZERO, Vec3A::X, Vec3A::Y);
/// // Above the face, parallel to it.
/// let (d2, _, t) = segment_triangle(Vec3A::new(0.1, 0.1, 0.5), Vec3A::new(0.3, 0.1, 0.5), a, b, c);
/// assert!((d2 - 0.25).abs() < 1e-6 && t.z == 0.0);
/// // Through it.
/// assert_eq!(segment_triangle(Vec3A::new(0.2, 0.2, -1.0), Vec3A::new(0.2, 0.2, 1.0), a, b, c).0, 0.0);
/// ```
#[inline]
pub fn segment_triangle(p: Vec3A, q: Vec3A, a: Vec3A, b: Vec3A, c: Vec3A) -> (f32, Vec3A, Vec3A) {
    if let Some(x) = segment_crosses_triangle(p, q, a, b, c) {
        return (0.0, x, x);
    }
    let (xp, _) = closest_on_triangle(p, a, b, c);
    let mut best = ((xp - p).length_squared(), p, xp);
    let (xq, _) = closest_on_triangle(q, a, b, c);
    let dq = (xq - q).length_squared();
    if dq < best.0 {
        best = (dq, q, xq);
    }
    for (e0, e1) in [(a, b), (b, c), (c, a)] {
        let (d2, s, t) = segment_segment(p, q, e0, e1);
        if d2 < best.0 {
            best = (d2, s, t);
        }
    }
    best
}

/// The closest points of a planar convex quadrilateral `quad` (corners in order) and
/// triangle `(a, b, c)`: `(d2, on_quad, on_triangle)`; 0 where they cross. Two convex
/// polygons cross where an edge of one crosses the other; otherwise they are closest
/// at a vertex of one against the other, or edge against edge. The tests run in that
/// order, each keeping a strictly better answer.
#[inline]
pub fn quad_triangle(quad: &[Vec3A; 4], a: Vec3A, b: Vec3A, c: Vec3A) -> (f32, Vec3A, Vec3A) {
    let tri = [a, b, c];
    for k in 0..3 {
        let (p, q) = (tri[k], tri[(k + 1) % 3]);
        for (h1, h2) in [(quad[1], quad[2]), (quad[2], quad[3])] {
            if let Some(x) = segment_crosses_triangle(p, q, quad[0], h1, h2) {
                return (0.0, x, x);
            }
        }
    }
    for k in 0..4 {
        if let Some(x) = segment_crosses_triangle(quad[k], quad[(k + 1) % 4], a, b, c) {
            return (0.0, x, x);
        }
    }
    let mut best = (f32::INFINITY, quad[0], a);
    for &v in &tri {
        let (d2, x) = point_quad(v, quad);
        if d2 < best.0 {
            best = (d2, x, v);
        }
    }
    for &v in quad {
        let (x, _) = closest_on_triangle(v, a, b, c);
        let d2 = (x - v).length_squared();
        if d2 < best.0 {
            best = (d2, v, x);
        }
    }
    for k in 0..4 {
        for j in 0..3 {
            let (d2, s, t) = segment_segment(quad[k], quad[(k + 1) % 4], tri[j], tri[(j + 1) % 3]);
            if d2 < best.0 {
                best = (d2, s, t);
            }
        }
    }
    best
}

/// The closest point of a planar convex quadrilateral to `p`: `(d2, point)`.
#[inline]
pub fn point_quad(p: Vec3A, quad: &[Vec3A; 4]) -> (f32, Vec3A) {
    let (x0, _) = closest_on_triangle(p, quad[0], quad[1], quad[2]);
    let (x1, _) = closest_on_triangle(p, quad[0], quad[2], quad[3]);
    let (d0, d1) = ((x0 - p).length_squared(), (x1 - p).length_squared());
    if d0 <= d1 { (d0, x0) } else { (d1, x1) }
}
