// Data shared by the grasp evaluator's kernels (kinematics, sensors, score_sensors,
// collide, score).
// Twins: src/gpu/structs.rs (EvalParams, GpuHand, SensorOut, CollisionOut, GpuRecord).

const MAX_SENSORS: u32 = 32u;
const MAX_PAIRS: u32 = 64u;
const JOINTS: u32 = 15u;
const POSTURE: u32 = 45u;
const MAX_DIMS: u32 = 10u;
const MAX_COMPONENTS: u32 = 16u;
// Collision primitives: 15 capsules, then the palm.
const PRIMITIVES: u32 = 16u;
// The most nats below log tau the feasibility slope counts.
const MAX_INFEASIBLE_EXCESS: f32 = 100.0;

// Flags of a reading and of a record. A sensor's centre is inside the object.
const FLAG_INSIDE: u32 = 1u;
// The traversal stack would have overflowed: the reading is not exact.
const FLAG_STACK_OVERFLOW: u32 = 2u;
// The traversal hit its iteration budget (kept under Mesa 22.3's silent 65,535).
const FLAG_BUDGET: u32 = 4u;
// A collision query found the mesh within its bound.
const FLAG_FOUND: u32 = 8u;

// Twin: EvalParams.
struct Params {
    candidates: u32,
    sensors: u32,
    pairs: u32,
    // 0: candidates carry 45-number postures; else: `dims` grasp-space coordinates.
    dims: u32,
    components: u32,
    // Floats per candidate: the intrinsics (45 or dims), then the wrist's rotation (3)
    // and translation (3), then the bound its value must beat (3e38 or more: none).
    stride: u32,
    // Invocations per row of a 2-D dispatch.
    row_stride: u32,
    has_model: u32,
    penetration_penalty: f32,
    distance_unit_m: f32,
    contact_tolerance_m: f32,
    cone_angle: f32,
    infeasible_penalty: f32,
    joint_limit_weight: f32,
    log_tau: f32,
    // Added to every depth before it is compared with the allowance (metres).
    penetration_margin_m: f32,
    penetration_allowance_m: f32,
    depth_weight: f32,
    primitives: u32,
    // Added to the infeasible penalty per nat the log-density is below log tau.
    feasibility_slope: f32,
}

// Twin: GpuHand. Axes per joint: flexion, abduction, twist. Ranges in radians:
// (flexion lo, hi, abduction lo, hi), (twist lo, hi, -, -).
struct Hand {
    joint_rest: array<vec4<f32>, 15>,
    tips: array<vec4<f32>, 5>,
    axes: array<vec4<f32>, 45>,
    ranges: array<vec4<f32>, 30>,
    // Rest centre (xyz) and radius (w).
    sensor_rest: array<vec4<f32>, 32>,
    // (joint + 1, 0 for the palm; group; -; -).
    sensor_info: array<vec4<u32>, 32>,
    // Two pairs per entry: (i0, j0, i1, j1).
    pairs: array<vec4<u32>, 32>,
    // Collision primitives (15 capsules in joint order, then the palm), four per
    // entry: radius, anchor sensor.
    primitive_radius: array<vec4<f32>, 4>,
    primitive_anchor: array<vec4<u32>, 4>,
    // The palm's quadrilateral, hand frame (xyz).
    palm: array<vec4<f32>, 4>,
}

// Twin: CollisionOut. One per (candidate, primitive).
struct CollisionReading {
    on_mesh: vec3<f32>,
    // The core's signed distance (metres; +-bound when nothing is within it).
    signed_distance: f32,
    on_core: vec3<f32>,
    flags: u32,
}

// Twin: SensorOut. One per (candidate, sensor).
struct SensorReading {
    // Closest point (xyz) and signed distance of the centre (w).
    closest: vec4<f32>,
    // Outward normal of the closest feature.
    normal: vec3<f32>,
    flags: u32,
}

// Twin: GpuRecord. One per candidate: every component of the metric.
struct Record {
    total: f32,
    distance: f32,
    angle: f32,
    penetration: f32,
    depth: f32,
    penetrating: u32,
    max_penetration_m: f32,
    colliding: u32,
    hand_penetration_m: f32,
    contacts: u32,
    contact_groups: u32,
    pairs_in_cone: u32,
    stable_pairs: u32,
    joint_limit: f32,
    joints_out_of_range: u32,
    feasibility: f32,
    log_density: f32,
    flags: u32,
}

// As MetricConfig::penetrates.
fn penetrates(depth: f32, p: Params) -> bool {
    return depth + p.penetration_margin_m > p.penetration_allowance_m;
}

// Rodrigues' formula; the same branches as hand::posture::exp_map.
fn exp_map(v: vec3<f32>) -> mat3x3<f32> {
    let t2 = dot(v, v);
    let t = sqrt(t2);
    var a: f32;
    var b: f32;
    if t < 1e-4 {
        a = 1.0 - t2 / 6.0;
        b = 0.5 - t2 / 24.0;
    } else {
        a = sin(t) / t;
        b = (1.0 - cos(t)) / t2;
    }
    let k = mat3x3<f32>(vec3<f32>(0.0, v.z, -v.y), vec3<f32>(-v.z, 0.0, v.x), vec3<f32>(v.y, -v.x, 0.0));
    let i = mat3x3<f32>(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), vec3<f32>(0.0, 0.0, 1.0));
    return i + k * a + (k * k) * b;
}
