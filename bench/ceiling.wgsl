// The GPU's best case, for bench/ceiling.rs: one invocation per query point, the
// least squared distance to the triangles of its list, one triangle a trip, every list
// the same length. No traversal, no stack, neighbouring queries reading neighbouring
// triangles. `BRANCHLESS` picks the distance: the evaluator's exact routine
// (closest_on_triangle, Ericson's seven regions) or the plane and the three edges
// computed for every triangle, as SIMD hardware prefers.

#import geometry

struct Params {
    queries: u32,
    list_len: u32,
    branchless: u32,
    _pad: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> queries: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> triangles: array<Triangle>;
@group(0) @binding(3) var<storage, read> lists: array<u32>;
@group(0) @binding(4) var<storage, read_write> out: array<f32>;

// Squared distance from p to the segment a..a + ab.
fn segment_d2(p: vec3<f32>, a: vec3<f32>, ab: vec3<f32>) -> f32 {
    let t = clamp(dot(p - a, ab) / max(dot(ab, ab), 1e-30), 0.0, 1.0);
    let d = a + t * ab - p;
    return dot(d, d);
}

// Squared distance from p to the triangle: to its plane where p projects inside it,
// else to the nearest edge. Twin: branchless_d2 in bench/ceiling.rs.
fn branchless_d2(p: vec3<f32>, a: vec3<f32>, b: vec3<f32>, c: vec3<f32>) -> f32 {
    let n = cross(b - a, c - a);
    let inside = dot(cross(b - a, p - a), n) >= 0.0 && dot(cross(c - b, p - b), n) >= 0.0
        && dot(cross(a - c, p - c), n) >= 0.0;
    let h = dot(p - a, n);
    let plane = h * h / max(dot(n, n), 1e-30);
    let edges = min(segment_d2(p, a, b - a), min(segment_d2(p, b, c - b), segment_d2(p, c, a - c)));
    return select(edges, plane, inside);
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if i >= params.queries {
        return;
    }
    let q = queries[i].xyz;
    let first = i * params.list_len;
    var best = 3.4e38;
    for (var k = 0u; k < params.list_len; k++) {
        let t = triangles[lists[first + k]];
        if params.branchless != 0u {
            best = min(best, branchless_d2(q, t.a.xyz, t.b.xyz, t.c.xyz));
        } else {
            let hit = closest_on_triangle(q, t.a.xyz, t.b.xyz, t.c.xyz);
            let d = hit.point - q;
            best = min(best, dot(d, d));
        }
    }
    out[i] = best;
}
