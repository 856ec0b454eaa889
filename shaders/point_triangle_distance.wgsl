// Brute force: the distance from every query point to every triangle, one invocation
// per (query, triangle) pair, so that each invocation's work is constant.
// CPU twin: mesh::closest_point::point_triangle_distance. Host: gpu::point_triangle_distance.

#import geometry

// Twin: PointTriangleParams.
struct Params {
    queries: u32,
    triangles: u32,
    // Invocations per row of the 2-D dispatch (workgroups in x times 64).
    row_stride: u32,
    _pad: u32,
}

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> queries: array<vec4<f32>>;
@group(0) @binding(2) var<storage, read> triangles: array<Triangle>;
@group(0) @binding(3) var<storage, read_write> distances: array<f32>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let pair = gid.x + gid.y * params.row_stride;
    if pair >= params.queries * params.triangles {
        return;
    }
    let q = queries[pair / params.triangles].xyz;
    let t = triangles[pair % params.triangles];
    let hit = closest_on_triangle(q, t.a.xyz, t.b.xyz, t.c.xyz);
    distances[pair] = distance(hit.point, q);
}
