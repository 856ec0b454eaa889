// Geometry shared by the kernels. Twins: src/mesh/closest_point.rs and src/gpu/structs.rs.

// One triangle's corners; w is unused. Twin: GpuTriangle.
struct Triangle {
    a: vec4<f32>,
    b: vec4<f32>,
    c: vec4<f32>,
}

// Features, as in mesh::Feature: 0 face, 1..3 edges 0..2, 4..6 vertices 0..2.
const FEATURE_FACE: u32 = 0u;
const FEATURE_EDGE: u32 = 1u;
const FEATURE_VERTEX: u32 = 4u;

struct TrianglePoint {
    point: vec3<f32>,
    feature: u32,
}

// Ericson, Real-Time Collision Detection 5.1.5; the same branches as closest_on_triangle.
fn closest_on_triangle(p: vec3<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> TrianglePoint {
    let ab = b - a;
    let ac = c - a;
    let ap = p - a;
    let d1 = dot(ab, ap);
    let d2 = dot(ac, ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return TrianglePoint(a, FEATURE_VERTEX);
    }
    let bp = p - b;
    let d3 = dot(ab, bp);
    let d4 = dot(ac, bp);
    if d3 >= 0.0 && d4 <= d3 {
        return TrianglePoint(b, FEATURE_VERTEX + 1u);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return TrianglePoint(a + v * ab, FEATURE_EDGE);
    }
    let cp = p - c;
    let d5 = dot(ab, cp);
    let d6 = dot(ac, cp);
    if d6 >= 0.0 && d5 <= d6 {
        return TrianglePoint(c, FEATURE_VERTEX + 2u);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return TrianglePoint(a + w * ac, FEATURE_EDGE + 2u);
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return TrianglePoint(b + w * (c - b), FEATURE_EDGE + 1u);
    }
    let denom = 1.0 / (va + vb + vc);
    let v = vb * denom;
    let w = vc * denom;
    return TrianglePoint(a + ab * v + ac * w, FEATURE_FACE);
}
