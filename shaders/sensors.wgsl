// Sensor readings: one invocation per (candidate, sensor). The closest point of the
// mesh by an ordered BVH traversal, the normal of its feature, and the sign: the
// feature's pseudonormal where the mesh is closed there, else the hierarchical
// winding number. Both traversals are flat loops within their budgets
// (shaders/shared/mesh.wgsl): running out or overflowing the stack is flagged, never
// silent.
// CPU twin: eval::cpu::sensors (mesh::Surface::signed_distance). Host: eval::gpu.

#import evaluator
#import geometry
#import bvh
#import mesh

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(5) var<storage, read> centres: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read_write> readings: array<SensorReading>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let id = gid.x + gid.y * params.row_stride;
    if id >= params.candidates * params.sensors {
        return;
    }
    let q = centres[id].xyz;
    var flags = 0u;

    // Closest point, as Surface::closest_point: nearest child first.
    var best = 3.4e38;
    var best_slot = 0u;
    var best_point = vec3<f32>(0.0);
    var best_feature = 0u;
    var stack: array<u32, STACK>;
    var dist: array<f32, STACK>;
    var top = 1u;
    stack[0] = stack_entry(0u);
    dist[0] = node_d2(q, 0u);
    // The triangles of the leaf being tested: slots slot..slot_end. A trip tests one
    // and takes at most one node beside it (see take_node).
    var slot = 0u;
    var slot_end = 0u;
    var trips = 0u;
    loop {
        if slot < slot_end {
            let t = corners[slot];
            let hit = closest_on_triangle(q, t.a.xyz, t.b.xyz, t.c.xyz);
            let d = hit.point - q;
            let d2 = dot(d, d);
            if d2 < best {
                best = d2;
                best_slot = slot;
                best_point = hit.point;
                best_feature = hit.feature;
            }
            slot += 1u;
        }
        let l = take_node(&stack, &dist, &top, &slot, &slot_end, best);
        if l == TRAVERSAL_DONE {
            break;
        }
        if l != NO_CHILDREN && !push_children(&stack, &dist, &top, l, node_d2(q, l), node_d2(q, l + 1u), best) {
            flags |= FLAG_STACK_OVERFLOW;
            break;
        }
        if out_of_trips(&trips, TRAVERSAL_TRIPS, slot < slot_end || top > 0u, &flags) {
            break;
        }
    }
    let normal = feature_normal(best_slot, best_feature).normal;
    let distance = sqrt(best);
    var sd = distance;
    if inside_near(q, best_point, best_slot, best_feature, &flags) {
        sd = -distance;
        flags |= FLAG_INSIDE;
    }
    readings[id] = SensorReading(vec4<f32>(best_point, sd), normal, flags);
}
