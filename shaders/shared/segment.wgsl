// Closest points between segments, and between a segment or a convex quadrilateral
// and a triangle. Twins: mesh::segment (the same branches).

#import geometry

// Squared distance and the closest point on each side.
struct Closest {
    d2: f32,
    on_a: vec3<f32>,
    on_b: vec3<f32>,
}

// As mesh::segment::segment_segment (Ericson 5.1.9).
fn segment_segment(p1: vec3<f32>, q1: vec3<f32>, p2: vec3<f32>, q2: vec3<f32>) -> Closest {
    let eps = 1e-12;
    let d1 = q1 - p1;
    let d2 = q2 - p2;
    let r = p1 - p2;
    let a = dot(d1, d1);
    let e = dot(d2, d2);
    let f = dot(d2, r);
    var s = 0.0;
    var t = 0.0;
    if a <= eps && e <= eps {
        let d = p1 - p2;
        return Closest(dot(d, d), p1, p2);
    }
    if a <= eps {
        s = 0.0;
        t = clamp(f / e, 0.0, 1.0);
    } else {
        let c = dot(d1, r);
        if e <= eps {
            t = 0.0;
            s = clamp(-c / a, 0.0, 1.0);
        } else {
            let b = dot(d1, d2);
            let denom = a * e - b * b;
            var s0 = 0.0;
            if denom > eps * a * e {
                s0 = clamp((b * f - c * e) / denom, 0.0, 1.0);
            }
            let t0 = (b * s0 + f) / e;
            if t0 < 0.0 {
                t = 0.0;
                s = clamp(-c / a, 0.0, 1.0);
            } else if t0 > 1.0 {
                t = 1.0;
                s = clamp((b - c) / a, 0.0, 1.0);
            } else {
                t = t0;
                s = s0;
            }
        }
    }
    let c1 = p1 + d1 * s;
    let c2 = p2 + d2 * t;
    let d = c1 - c2;
    return Closest(dot(d, d), c1, c2);
}

// Whether segment [p, q] crosses triangle (a, b, c), and where: as
// mesh::segment::segment_crosses_triangle.
struct Crossing {
    hit: bool,
    at: vec3<f32>,
}

fn segment_crosses_triangle(p: vec3<f32>, q: vec3<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> Crossing {
    let n = cross(b - a, c - a);
    let dp = dot(n, p - a);
    let dq = dot(n, q - a);
    if (dp > 0.0 && dq > 0.0) || (dp < 0.0 && dq < 0.0) || dp == dq {
        return Crossing(false, p);
    }
    let x = p + (q - p) * (dp / (dp - dq));
    let s0 = dot(cross(b - a, x - a), n);
    let s1 = dot(cross(c - b, x - b), n);
    let s2 = dot(cross(a - c, x - c), n);
    return Crossing((s0 >= 0.0 && s1 >= 0.0 && s2 >= 0.0) || (s0 <= 0.0 && s1 <= 0.0 && s2 <= 0.0), x);
}

// As mesh::segment::point_segment_distance.
fn point_segment_distance(p: vec3<f32>, a: vec3<f32>, b: vec3<f32>) -> f32 {
    let ab = b - a;
    let l2 = dot(ab, ab);
    var t = 0.0;
    if l2 > 0.0 {
        t = clamp(dot(p - a, ab) / l2, 0.0, 1.0);
    }
    return length(p - (a + t * ab));
}

// As mesh::segment::segment_triangle: (d2, on the segment, on the triangle).
fn segment_triangle(p: vec3<f32>, q: vec3<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> Closest {
    let x = segment_crosses_triangle(p, q, a, b, c);
    if x.hit {
        return Closest(0.0, x.at, x.at);
    }
    let xp = closest_on_triangle(p, a, b, c).point;
    var best = Closest(dot(xp - p, xp - p), p, xp);
    let xq = closest_on_triangle(q, a, b, c).point;
    let dq2 = dot(xq - q, xq - q);
    if dq2 < best.d2 {
        best = Closest(dq2, q, xq);
    }
    let e0 = segment_segment(p, q, a, b);
    if e0.d2 < best.d2 {
        best = e0;
    }
    let e1 = segment_segment(p, q, b, c);
    if e1.d2 < best.d2 {
        best = e1;
    }
    let e2 = segment_segment(p, q, c, a);
    if e2.d2 < best.d2 {
        best = e2;
    }
    return best;
}

// As mesh::segment::point_quad: (d2, the closest point on the quadrilateral).
fn point_quad(p: vec3<f32>, q0: vec3<f32>, q1: vec3<f32>, q2: vec3<f32>, q3: vec3<f32>) -> Closest {
    let x0 = closest_on_triangle(p, q0, q1, q2).point;
    let x1 = closest_on_triangle(p, q0, q2, q3).point;
    let d0 = dot(x0 - p, x0 - p);
    let d1 = dot(x1 - p, x1 - p);
    if d0 <= d1 {
        return Closest(d0, x0, p);
    }
    return Closest(d1, x1, p);
}

// One T edge against the quadrilateral's two halves.
fn crosses_quad(p: vec3<f32>, q: vec3<f32>, q0: vec3<f32>, q1: vec3<f32>, q2: vec3<f32>, q3: vec3<f32>) -> Crossing {
    let h0 = segment_crosses_triangle(p, q, q0, q1, q2);
    if h0.hit {
        return h0;
    }
    return segment_crosses_triangle(p, q, q0, q2, q3);
}

fn keep(best: Closest, x: Closest) -> Closest {
    if x.d2 < best.d2 {
        return x;
    }
    return best;
}

fn vertex_triangle(v: vec3<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> Closest {
    let x = closest_on_triangle(v, a, b, c).point;
    return Closest(dot(x - v, x - v), v, x);
}

fn vertex_quad(v: vec3<f32>, q0: vec3<f32>, q1: vec3<f32>, q2: vec3<f32>, q3: vec3<f32>) -> Closest {
    let x = point_quad(v, q0, q1, q2, q3);
    return Closest(x.d2, x.on_a, v);
}

// As mesh::segment::quad_triangle: (d2, on the quadrilateral, on the triangle). Written
// out without loops: the same tests in the same order.
fn quad_triangle(q0: vec3<f32>, q1: vec3<f32>, q2: vec3<f32>, q3: vec3<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> Closest {
    // An edge of the triangle through the quadrilateral.
    var x = crosses_quad(a, b, q0, q1, q2, q3);
    if x.hit {
        return Closest(0.0, x.at, x.at);
    }
    x = crosses_quad(b, c, q0, q1, q2, q3);
    if x.hit {
        return Closest(0.0, x.at, x.at);
    }
    x = crosses_quad(c, a, q0, q1, q2, q3);
    if x.hit {
        return Closest(0.0, x.at, x.at);
    }
    // An edge of the quadrilateral through the triangle.
    x = segment_crosses_triangle(q0, q1, a, b, c);
    if x.hit {
        return Closest(0.0, x.at, x.at);
    }
    x = segment_crosses_triangle(q1, q2, a, b, c);
    if x.hit {
        return Closest(0.0, x.at, x.at);
    }
    x = segment_crosses_triangle(q2, q3, a, b, c);
    if x.hit {
        return Closest(0.0, x.at, x.at);
    }
    x = segment_crosses_triangle(q3, q0, a, b, c);
    if x.hit {
        return Closest(0.0, x.at, x.at);
    }
    // Vertices against the other polygon, then edge against edge.
    var best = Closest(3.4e38, q0, a);
    best = keep(best, vertex_quad(a, q0, q1, q2, q3));
    best = keep(best, vertex_quad(b, q0, q1, q2, q3));
    best = keep(best, vertex_quad(c, q0, q1, q2, q3));
    best = keep(best, vertex_triangle(q0, a, b, c));
    best = keep(best, vertex_triangle(q1, a, b, c));
    best = keep(best, vertex_triangle(q2, a, b, c));
    best = keep(best, vertex_triangle(q3, a, b, c));
    best = keep(best, segment_segment(q0, q1, a, b));
    best = keep(best, segment_segment(q0, q1, b, c));
    best = keep(best, segment_segment(q0, q1, c, a));
    best = keep(best, segment_segment(q1, q2, a, b));
    best = keep(best, segment_segment(q1, q2, b, c));
    best = keep(best, segment_segment(q1, q2, c, a));
    best = keep(best, segment_segment(q2, q3, a, b));
    best = keep(best, segment_segment(q2, q3, b, c));
    best = keep(best, segment_segment(q2, q3, c, a));
    best = keep(best, segment_segment(q3, q0, a, b));
    best = keep(best, segment_segment(q3, q0, b, c));
    best = keep(best, segment_segment(q3, q0, c, a));
    return best;
}
