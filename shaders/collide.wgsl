// Collision readings: one invocation per (candidate, collision primitive): a finger
// segment's capsule (primitives 0..14, joint order) or the palm's rounded slab (15).
// A candidate whose sensor part (score_sensors.wgsl) already reaches its bound (the
// last float of its candidate record; 3e38 or more: none) gets no queries: readings
// that add nothing.
// A bounded proximity query of the primitive's core (segment or quadrilateral): the
// closest point of the mesh if it comes within the bound (radius + margin), pruning
// every BVH node farther; its side by the closest feature's
// pseudonormal or the winding number; when nothing is that close, the side of the
// anchor sensor. The traversal and the winding number are flat loops within their
// budgets (shaders/shared/mesh.wgsl); running out or overflowing the stack is flagged.
// CPU twin: eval::cpu::collide (mesh::Surface::proximity). Host: eval::gpu.

#import evaluator
#import geometry
#import bvh
#import mesh
#import segment

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(5) var<storage, read> centres: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read> readings: array<SensorReading>;
@group(0) @binding(7) var<storage, read> hand: Hand;
// Per (candidate, primitive): the core's points (xyz): a segment's two ends, or the
// quadrilateral's four corners.
@group(0) @binding(8) var<storage, read> cores: array<vec4<f32>>;
@group(0) @binding(9) var<storage, read> candidates: array<f32>;
@group(0) @binding(10) var<storage, read> records: array<Record>;
@group(0) @binding(11) var<storage, read_write> collisions: array<CollisionReading>;

var<private> core: array<vec3<f32>, 4>;
var<private> is_quad: bool;
var<private> core_lo: vec3<f32>;
var<private> core_hi: vec3<f32>;
var<private> plane: vec4<f32>;
// The quadrilateral's edges: outward unit normals in its plane (xyz) and offsets (w).
var<private> edges: array<vec4<f32>, 4>;

// As Prepared::node_bounds, for one box: a lower bound of the squared distance from the
// core to anything in it.
fn box_bound(lo: vec3<f32>, hi: vec3<f32>) -> f32 {
    let gap = max(max(lo - core_hi, core_lo - hi), vec3<f32>(0.0));
    var d = length(gap);
    let centre = 0.5 * (lo + hi);
    let half = 0.5 * (hi - lo);
    if is_quad {
        // Written out: no loop trips per node.
        d = max(d, abs(dot(plane.xyz, centre) - plane.w) - dot(abs(plane.xyz), half));
        d = max(d, dot(edges[0].xyz, centre) - dot(abs(edges[0].xyz), half) - edges[0].w);
        d = max(d, dot(edges[1].xyz, centre) - dot(abs(edges[1].xyz), half) - edges[1].w);
        d = max(d, dot(edges[2].xyz, centre) - dot(abs(edges[2].xyz), half) - edges[2].w);
        d = max(d, dot(edges[3].xyz, centre) - dot(abs(edges[3].xyz), half) - edges[3].w);
    } else {
        d = max(d, point_segment_distance(centre, core[0], core[1]) - length(half));
    }
    d = max(d, 0.0);
    return d * d;
}

fn node_bound(i: u32) -> f32 {
    let n = nodes[i];
    return box_bound(n.min, n.max);
}

// As Prepared::triangle: a core wholly on one side of the triangle's plane, farther
// than the best so far, or (a quadrilateral) a triangle wholly on one side of the
// core's plane, farther, cannot beat it (d2 stays above `best`).
fn triangle_test(t: Triangle, n: vec3<f32>, best: f32) -> Closest {
    let r = sqrt(best);
    let miss = Closest(3.4e38, core[0], t.a.xyz);
    let d0 = dot(n, core[0] - t.a.xyz);
    let d1 = dot(n, core[1] - t.a.xyz);
    if is_quad {
        let d2 = dot(n, core[2] - t.a.xyz);
        let d3 = dot(n, core[3] - t.a.xyz);
        if (d0 > r && d1 > r && d2 > r && d3 > r) || (d0 < -r && d1 < -r && d2 < -r && d3 < -r) {
            return miss;
        }
        let da = dot(plane.xyz, t.a.xyz) - plane.w;
        let db = dot(plane.xyz, t.b.xyz) - plane.w;
        let dc = dot(plane.xyz, t.c.xyz) - plane.w;
        if (da > r && db > r && dc > r) || (da < -r && db < -r && dc < -r) {
            return miss;
        }
        return quad_triangle(core[0], core[1], core[2], core[3], t.a.xyz, t.b.xyz, t.c.xyz);
    }
    if (d0 > r && d1 > r) || (d0 < -r && d1 < -r) {
        return miss;
    }
    return segment_triangle(core[0], core[1], t.a.xyz, t.b.xyz, t.c.xyz);
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let id = gid.x + gid.y * params.row_stride;
    if id >= params.candidates * params.primitives {
        return;
    }
    let cand = id / params.primitives;
    let k = id % params.primitives;
    is_quad = k == params.primitives - 1u;
    let n_points = select(2u, 4u, is_quad);
    core_lo = vec3<f32>(3.4e38);
    core_hi = vec3<f32>(-3.4e38);
    for (var i = 0u; i < 4u; i++) {
        core[i] = cores[4u * id + i].xyz;
        if i < n_points {
            core_lo = min(core_lo, core[i]);
            core_hi = max(core_hi, core[i]);
        }
    }
    if !is_quad {
        core[2] = core[1];
        core[3] = core[0];
    }
    if is_quad {
        let nrm = normalize(cross(core[2] - core[0], core[3] - core[1]));
        plane = vec4<f32>(nrm, dot(nrm, core[0]));
        for (var k = 0u; k < 4u; k++) {
            let m = normalize(cross(core[(k + 1u) % 4u] - core[k], nrm));
            edges[k] = vec4<f32>(m, dot(m, core[k]));
        }
    }

    let radius = hand.primitive_radius[k / 4u][k % 4u];
    let anchor = hand.primitive_anchor[k / 4u][k % 4u];
    let a = readings[cand * params.sensors + anchor];
    let a_centre = centres[cand * params.sensors + anchor].xyz;
    let bound = radius + params.penetration_margin_m;
    let must_beat = candidates[(cand + 1u) * params.stride - 1u];
    if must_beat < 3.0e38 && records[cand].total >= must_beat {
        collisions[id] = CollisionReading(vec3<f32>(0.0), bound, vec3<f32>(0.0), 0u);
        return;
    }
    // The anchor inside: the primitive is deep in the object, with the anchor's
    // signed distance. Far outside: the core cannot be within the bound.
    if a.closest.w < 0.0 {
        collisions[id] = CollisionReading(vec3<f32>(0.0), a.closest.w, vec3<f32>(0.0), 0u);
        return;
    }
    var reach = 0.0;
    for (var i = 0u; i < n_points; i++) {
        reach = max(reach, distance(core[i], a_centre));
    }
    if a.closest.w - reach >= bound {
        collisions[id] = CollisionReading(vec3<f32>(0.0), bound, vec3<f32>(0.0), 0u);
        return;
    }

    // The set-up loops above took at most 12 trips (see TRAVERSAL_TRIPS).
    var flags = 0u;
    var best = bound * bound;
    var best_slot = 0xffffffffu;
    var on_core = vec3<f32>(0.0);
    var on_mesh = vec3<f32>(0.0);
    var stack: array<u32, STACK>;
    var dist: array<f32, STACK>;
    var top = 1u;
    stack[0] = stack_entry(0u);
    dist[0] = node_bound(0u);
    // The triangles of the leaf being tested: slots slot..slot_end. A trip tests one
    // and takes at most one node beside it (see take_node).
    var slot = 0u;
    var slot_end = 0u;
    var trips = 0u;
    loop {
        if slot < slot_end {
            let x = triangle_test(corners[slot], features[slot].face, best);
            if x.d2 < best {
                best = x.d2;
                best_slot = slot;
                on_core = x.on_a;
                on_mesh = x.on_b;
            }
            slot += 1u;
        }
        let l = take_node(&stack, &dist, &top, &slot, &slot_end, best);
        if l == TRAVERSAL_DONE {
            break;
        }
        if l != NO_CHILDREN && !push_children(&stack, &dist, &top, l, node_bound(l), node_bound(l + 1u), best) {
            flags |= FLAG_STACK_OVERFLOW;
            break;
        }
        if out_of_trips(&trips, TRAVERSAL_TRIPS, slot < slot_end || top > 0u, &flags) {
            break;
        }
    }
    if best_slot == 0xffffffffu {
        collisions[id] = CollisionReading(vec3<f32>(0.0), bound, vec3<f32>(0.0), flags);
        return;
    }
    let d = sqrt(best);
    var s = d;
    if d != 0.0 {
        let t = corners[best_slot];
        let hit = closest_on_triangle(on_core, t.a.xyz, t.b.xyz, t.c.xyz);
        if inside_near(on_core, hit.point, best_slot, hit.feature, &flags) {
            s = -d;
        }
    }
    collisions[id] = CollisionReading(on_mesh, s, on_core, flags | FLAG_FOUND);
}
