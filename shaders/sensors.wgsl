// Sensor readings: one invocation per (candidate, sensor). The closest point of the
// mesh by an ordered BVH traversal, the normal of its feature, and the sign: the
// feature's pseudonormal where the mesh is closed there, else the hierarchical
// winding number. Loops are bounded by ITERATION_BUDGET for both traversals
// together, under Mesa 22.3's silent 65,535; running out or overflowing the stack is
// flagged, never silent.
// CPU twin: eval::cpu::sensors (mesh::Surface::signed_distance). Host: eval::gpu.

#import evaluator
#import geometry
#import bvh

// Twin: SlotFeatures. Per BVH leaf slot: face normal and the open-feature bits (as
// Surface::open_features), edge normals 0..2, vertex normals 0..2 (w unused).
struct SlotFeatures {
    face: vec3<f32>,
    open: u32,
    edges: array<vec4<f32>, 3>,
    vertices: array<vec4<f32>, 3>,
}

// Twin: GpuWindingNode. Far-field data of a BVH node (Barill et al. 2018).
struct WindingNode {
    center_radius: vec4<f32>,
    dipole: vec4<f32>,
    quadrupole: array<vec4<f32>, 3>,
}

const STACK: u32 = 64u;
const ITERATION_BUDGET: u32 = 60000u;
const FAR_FIELD_BETA: f32 = 3.0;
const PI: f32 = 3.14159265358979;

@group(0) @binding(0) var<uniform> params: Params;
@group(0) @binding(1) var<storage, read> nodes: array<BvhNode>;
@group(0) @binding(2) var<storage, read> corners: array<Triangle>;
@group(0) @binding(3) var<storage, read> features: array<SlotFeatures>;
@group(0) @binding(4) var<storage, read> winding: array<WindingNode>;
@group(0) @binding(5) var<storage, read> centres: array<vec4<f32>>;
@group(0) @binding(6) var<storage, read_write> readings: array<SensorReading>;

fn box_distance_squared(p: vec3<f32>, lo: vec3<f32>, hi: vec3<f32>) -> f32 {
    let d = max(max(lo - p, p - hi), vec3<f32>(0.0));
    return dot(d, d);
}

fn node_d2(p: vec3<f32>, i: u32) -> f32 {
    let n = nodes[i];
    return box_distance_squared(p, n.min, n.max);
}

fn solid_angle(p: vec3<f32>, a0: vec3<f32>, b0: vec3<f32>, c0: vec3<f32>) -> f32 {
    let a = a0 - p;
    let b = b0 - p;
    let c = c0 - p;
    let la = length(a);
    let lb = length(b);
    let lc = length(c);
    let num = dot(a, cross(b, c));
    let den = la * lb * lc + dot(a, b) * lc + dot(a, c) * lb + dot(b, c) * la;
    return 2.0 * atan2(num, den);
}

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    let id = gid.x + gid.y * params.row_stride;
    if id >= params.candidates * params.sensors {
        return;
    }
    let q = centres[id].xyz;
    var flags = 0u;
    var iterations = 0u;

    // Closest point, as Surface::closest_point: nearest child first.
    var best = 3.4e38;
    var best_slot = 0u;
    var best_point = vec3<f32>(0.0);
    var best_feature = 0u;
    var stack: array<u32, STACK>;
    var dist: array<f32, STACK>;
    var top = 1u;
    stack[0] = 0u;
    dist[0] = node_d2(q, 0u);
    while top > 0u {
        iterations += 1u;
        if iterations > ITERATION_BUDGET {
            flags |= FLAG_BUDGET;
            break;
        }
        top -= 1u;
        if dist[top] >= best {
            continue;
        }
        let node = nodes[stack[top]];
        if node.count > 0u {
            for (var slot = node.left_first; slot < node.left_first + node.count; slot++) {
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
            }
            iterations += node.count;
        } else {
            let l = node.left_first;
            let dl = node_d2(q, l);
            let dr = node_d2(q, l + 1u);
            var near = l;
            var dn = dl;
            var far = l + 1u;
            var df = dr;
            if dl > dr {
                near = l + 1u;
                dn = dr;
                far = l;
                df = dl;
            }
            if top + 2u > STACK {
                flags |= FLAG_STACK_OVERFLOW;
                break;
            }
            if df < best {
                stack[top] = far;
                dist[top] = df;
                top += 1u;
            }
            if dn < best {
                stack[top] = near;
                dist[top] = dn;
                top += 1u;
            }
        }
    }
    let f = features[best_slot];
    let open_bits = f.open;
    var normal = f.face;
    var closed = true;
    if best_feature >= FEATURE_VERTEX {
        let k = best_feature - FEATURE_VERTEX;
        normal = f.vertices[k].xyz;
        closed = (open_bits & (1u << (3u + k))) == 0u;
    } else if best_feature >= FEATURE_EDGE {
        let k = best_feature - FEATURE_EDGE;
        normal = f.edges[k].xyz;
        closed = (open_bits & (1u << k)) == 0u;
    }
    let distance = sqrt(best);
    var inside = false;
    if closed {
        inside = dot(q - best_point, normal) < 0.0;
    } else {
        // The winding number, as Surface::winding_number (second-order far field).
        var sum = 0.0;
        top = 1u;
        stack[0] = 0u;
        while top > 0u {
            iterations += 1u;
            if iterations > ITERATION_BUDGET {
                flags |= FLAG_BUDGET;
                break;
            }
            top -= 1u;
            let i = stack[top];
            let w = winding[i];
            let r = w.center_radius.xyz - q;
            let d = length(r);
            if d > FAR_FIELD_BETA * w.center_radius.w {
                let d3 = d * d * d;
                let m = mat3x3<f32>(w.quadrupole[0].xyz, w.quadrupole[1].xyz, w.quadrupole[2].xyz);
                let trace = m[0].x + m[1].y + m[2].z;
                sum += dot(r, w.dipole.xyz) / d3 + trace / d3 - 3.0 * dot(r, m * r) / (d3 * d * d);
                continue;
            }
            let node = nodes[i];
            if node.count > 0u {
                for (var slot = node.left_first; slot < node.left_first + node.count; slot++) {
                    let t = corners[slot];
                    sum += solid_angle(q, t.a.xyz, t.b.xyz, t.c.xyz);
                }
                iterations += node.count;
            } else {
                if top + 2u > STACK {
                    flags |= FLAG_STACK_OVERFLOW;
                    break;
                }
                stack[top] = node.left_first;
                stack[top + 1u] = node.left_first + 1u;
                top += 2u;
            }
        }
        inside = sum / (4.0 * PI) > 0.5;
    }
    var sd = distance;
    if inside {
        sd = -distance;
        flags |= FLAG_PENETRATING;
    }
    readings[id] = SensorReading(vec4<f32>(best_point, sd), normal, flags);
}
