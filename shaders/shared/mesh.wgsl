// The object's mesh as the evaluator's queries read it, and the queries' shared parts:
// box distances, feature normals and the sign by the hierarchical winding number.
// Bindings 1-4 of every kernel that imports it (sensors, collide). Twins:
// mesh::Surface (closest_point.rs, signed_distance.rs).

#import evaluator
#import bvh
#import geometry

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

@group(0) @binding(1) var<storage, read> nodes: array<BvhNode>;
@group(0) @binding(2) var<storage, read> corners: array<Triangle>;
@group(0) @binding(3) var<storage, read> features: array<SlotFeatures>;
@group(0) @binding(4) var<storage, read> winding: array<WindingNode>;

// Entries of a traversal stack (the BVH is at most MAX_DEPTH deep). Twin: SENSOR_STACK.
const STACK: u32 = 64u;
const FAR_FIELD_BETA: f32 = 3.0;
const PI: f32 = 3.14159265358979;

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

// The normal of a slot's feature, and whether the mesh is closed there.
struct FeatureNormal {
    normal: vec3<f32>,
    closed: bool,
}

fn feature_normal(slot: u32, feature: u32) -> FeatureNormal {
    let f = features[slot];
    if feature >= FEATURE_VERTEX {
        let k = feature - FEATURE_VERTEX;
        return FeatureNormal(f.vertices[k].xyz, (f.open & (1u << (3u + k))) == 0u);
    }
    if feature >= FEATURE_EDGE {
        let k = feature - FEATURE_EDGE;
        return FeatureNormal(f.edges[k].xyz, (f.open & (1u << k)) == 0u);
    }
    return FeatureNormal(f.face, true);
}

// The loop counter of one invocation: every trip of every loop adds to it, and a query
// stops and flags FLAG_BUDGET when it reaches its kernel's budget.
struct Budget {
    iterations: u32,
    limit: u32,
    flags: u32,
}

// The winding number at q, as Surface::winding_number (second-order far field).
fn winding_number(q: vec3<f32>, budget: ptr<function, Budget>) -> f32 {
    var stack: array<u32, STACK>;
    var sum = 0.0;
    var top = 1u;
    stack[0] = 0u;
    while top > 0u {
        (*budget).iterations += 1u;
        if (*budget).iterations > (*budget).limit {
            (*budget).flags |= FLAG_BUDGET;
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
            (*budget).iterations += node.count;
        } else {
            if top + 2u > STACK {
                (*budget).flags |= FLAG_STACK_OVERFLOW;
                break;
            }
            stack[top] = node.left_first;
            stack[top + 1u] = node.left_first + 1u;
            top += 2u;
        }
    }
    return sum / (4.0 * PI);
}

// Whether q is inside, given its closest mesh point lies on `slot` as `feature`: the
// pseudonormal's side where the mesh is closed there, else the winding number.
fn inside_near(q: vec3<f32>, point: vec3<f32>, slot: u32, feature: u32, budget: ptr<function, Budget>) -> bool {
    let f = feature_normal(slot, feature);
    if f.closed {
        return dot(q - point, f.normal) < 0.0;
    }
    return winding_number(q, budget) > 0.5;
}
