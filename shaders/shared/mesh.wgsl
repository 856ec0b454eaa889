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

// Mesa 22.3 (lavapipe) cuts loops silently after 65,535 trips, counted per vector of
// 8 lanes over every loop of an invocation. Each traversal here is one flat loop, at
// most one BVH node and one triangle a trip, so a vector's trips in it are its slowest lane's:
// at most the loop's budget. An invocation runs one query traversal (at most
// TRAVERSAL_TRIPS) and at most one winding number (WINDING_TRIPS), after at most 12
// set-up trips: 40,000 + 24,000 + 12 < 65,535. A lane that reaches a budget with work
// left flags FLAG_BUDGET, and its candidate is evaluated on the CPU.
// Twins: TRAVERSAL_TRIPS, WINDING_TRIPS (src/gpu/structs.rs, which asserts the sum).
const TRAVERSAL_TRIPS: u32 = 40000u;
const WINDING_TRIPS: u32 = 24000u;

// Counts a trip of a flat traversal loop: true when the loop must stop at its
// budget, flagging FLAG_BUDGET if work was left (`pending`).
fn out_of_trips(trips: ptr<function, u32>, budget: u32, pending: bool, flags: ptr<function, u32>) -> bool {
    *trips += 1u;
    if *trips < budget {
        return false;
    }
    if pending {
        *flags |= FLAG_BUDGET;
    }
    return true;
}

// A traversal stack entry: a node's index, with LEAF_ENTRY set for a leaf, so that a
// traversal knows a leaf before it loads it.
const LEAF_ENTRY: u32 = 0x80000000u;

fn stack_entry(i: u32) -> u32 {
    return select(i, i | LEAF_ENTRY, nodes[i].count > 0u);
}

// Pushes the children l and l + 1 of a node, with lower bounds dl and dr, that can
// beat `best`: the nearer last, so that it is taken first. False, with nothing
// pushed, when the stack could overflow.
fn push_children(
    stack: ptr<function, array<u32, STACK>>,
    dist: ptr<function, array<f32, STACK>>,
    top: ptr<function, u32>,
    l: u32,
    dl: f32,
    dr: f32,
    best: f32,
) -> bool {
    if *top + 2u > STACK {
        return false;
    }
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
    if df < best {
        (*stack)[*top] = stack_entry(far);
        (*dist)[*top] = df;
        *top += 1u;
    }
    if dn < best {
        (*stack)[*top] = stack_entry(near);
        (*dist)[*top] = dn;
        *top += 1u;
    }
    return true;
}

// What take_node returns when the traversal is done, and when it has no interior
// node to expand this trip.
const TRAVERSAL_DONE: u32 = 0xffffffffu;
const NO_CHILDREN: u32 = 0xfffffffeu;

// A query traversal's stack step, once a trip: takes the top entry where it is an
// interior node (beside the triangle under test) or a leaf once the last leaf's
// triangles are done, and passes it over unless its bound beats `best`. A leaf's
// triangles become slots slot..slot_end; an interior node's first child is returned
// for the caller to push with its own bounds (push_children). TRAVERSAL_DONE when
// nothing is left, NO_CHILDREN when there is nothing to push.
fn take_node(
    stack: ptr<function, array<u32, STACK>>,
    dist: ptr<function, array<f32, STACK>>,
    top: ptr<function, u32>,
    slot: ptr<function, u32>,
    slot_end: ptr<function, u32>,
    best: f32,
) -> u32 {
    let leaf_pending = *slot < *slot_end;
    if *top == 0u || (leaf_pending && ((*stack)[*top - 1u] & LEAF_ENTRY) != 0u) {
        return select(TRAVERSAL_DONE, NO_CHILDREN, leaf_pending || *top > 0u);
    }
    *top -= 1u;
    if (*dist)[*top] >= best {
        return NO_CHILDREN;
    }
    let node = nodes[(*stack)[*top] & ~LEAF_ENTRY];
    if node.count > 0u {
        *slot = node.left_first;
        *slot_end = node.left_first + node.count;
        return NO_CHILDREN;
    }
    return node.left_first;
}

// The winding number at q, as Surface::winding_number (second-order far field).
fn winding_number(q: vec3<f32>, flags: ptr<function, u32>) -> f32 {
    var stack: array<u32, STACK>;
    var sum = 0.0;
    var top = 1u;
    stack[0] = 0u;
    // The triangles of the leaf being summed: slots slot..slot_end.
    var slot = 0u;
    var slot_end = 0u;
    var trips = 0u;
    loop {
        if slot < slot_end {
            let t = corners[slot];
            sum += solid_angle(q, t.a.xyz, t.b.xyz, t.c.xyz);
            slot += 1u;
        } else {
            if top == 0u {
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
            } else {
                let node = nodes[i];
                if node.count > 0u {
                    slot = node.left_first;
                    slot_end = node.left_first + node.count;
                } else {
                    if top + 2u > STACK {
                        *flags |= FLAG_STACK_OVERFLOW;
                        break;
                    }
                    stack[top] = node.left_first;
                    stack[top + 1u] = node.left_first + 1u;
                    top += 2u;
                }
            }
        }
        if out_of_trips(&trips, WINDING_TRIPS, slot < slot_end || top > 0u, flags) {
            break;
        }
    }
    return sum / (4.0 * PI);
}

// Whether q is inside, given its closest mesh point lies on `slot` as `feature`: the
// pseudonormal's side where the mesh is closed there, else the winding number.
fn inside_near(q: vec3<f32>, point: vec3<f32>, slot: u32, feature: u32, flags: ptr<function, u32>) -> bool {
    let f = feature_normal(slot, feature);
    if f.closed {
        return dot(q - point, f.normal) < 0.0;
    }
    return winding_number(q, flags) > 0.5;
}
