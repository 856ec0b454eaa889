//! `#[repr(C)]` twins of the WGSL structs, byte for byte (tests/shaders.rs checks them
//! against naga's layout).

use bytemuck::{Pod, Zeroable};
use glam::Vec3;

pub use crate::mesh::BvhNode;

/// Sensors a hand may have on the GPU (`MAX_SENSORS` in shaders/shared/evaluator.wgsl).
pub const MAX_SENSORS: usize = 32;
/// Antagonistic pairs a hand may have on the GPU.
pub const MAX_PAIRS: usize = 64;
/// Mixture components a grasp space may have on the GPU.
pub const MAX_COMPONENTS: usize = 16;
/// Collision primitives of a hand on the GPU: 15 capsules, then the palm.
pub const PRIMITIVES: usize = crate::hand::collision::PRIMITIVE_COUNT;
/// Flags of a reading and of a record: a sensor's centre is inside the object.
pub const FLAG_INSIDE: u32 = 1;
/// The traversal stack would have overflowed: the reading is not exact.
pub const FLAG_STACK_OVERFLOW: u32 = 2;
/// The traversal hit its iteration budget.
pub const FLAG_BUDGET: u32 = 4;
/// A collision query found the mesh within its bound.
pub const FLAG_FOUND: u32 = 8;
/// Entries of a traversal stack in shaders/sensors.wgsl (the BVH is at most
/// [`crate::mesh::bvh::MAX_DEPTH`] deep; deeper would be flagged).
pub const SENSOR_STACK: usize = 64;
/// Trips (at most one BVH node and one triangle each) a sensor's or a collision primitive's
/// query traversal may take (shaders/shared/mesh.wgsl); one more lands in
/// FLAG_BUDGET and the CPU.
pub const TRAVERSAL_TRIPS: u32 = 40_000;
/// Trips a winding number's traversal may take.
pub const WINDING_TRIPS: u32 = 24_000;
/// The trips of the loops before a query traversal (collide.wgsl's set-up).
pub const SETUP_TRIPS: u32 = 12;
/// Mesa 22.3 cuts loops silently after this many trips, counted per vector of lanes
/// over every loop of an invocation. Each traversal is one flat loop, so a vector's
/// trips in it are its slowest lane's, at most its budget: an invocation's loops stay
/// under the cap.
pub const MESA_LOOP_CAP: u32 = 65_535;
const _: () = assert!(SETUP_TRIPS + TRAVERSAL_TRIPS + WINDING_TRIPS < MESA_LOOP_CAP);
/// Feature codes of shaders/shared/geometry.wgsl (mesh::Feature: face, edge k,
/// vertex k).
pub const FEATURE_FACE: u32 = 0;
pub const FEATURE_EDGE: u32 = 1;
pub const FEATURE_VERTEX: u32 = 4;

/// Every constant the WGSL shares with Rust: (WGSL module, name, the Rust value).
/// tests/shaders.rs checks each against naga's evaluation of the shader.
pub fn constants() -> Vec<(&'static str, &'static str, f64)> {
    use crate::hand::{JOINT_COUNT, POSTURE_LEN};
    use crate::space::{gmm::PACKED_STRIDE, pca::MAX_DIMS};
    vec![
        ("evaluator", "MAX_SENSORS", MAX_SENSORS as f64),
        ("evaluator", "MAX_PAIRS", MAX_PAIRS as f64),
        ("evaluator", "JOINTS", JOINT_COUNT as f64),
        ("evaluator", "POSTURE", POSTURE_LEN as f64),
        ("evaluator", "MAX_DIMS", MAX_DIMS as f64),
        ("evaluator", "MAX_COMPONENTS", MAX_COMPONENTS as f64),
        ("evaluator", "PRIMITIVES", PRIMITIVES as f64),
        (
            "evaluator",
            "MAX_INFEASIBLE_EXCESS",
            crate::metric::MAX_INFEASIBLE_EXCESS as f64,
        ),
        ("evaluator", "FLAG_INSIDE", FLAG_INSIDE as f64),
        ("evaluator", "FLAG_FOUND", FLAG_FOUND as f64),
        ("evaluator", "FLAG_STACK_OVERFLOW", FLAG_STACK_OVERFLOW as f64),
        ("evaluator", "FLAG_BUDGET", FLAG_BUDGET as f64),
        ("kinematics", "COMPONENT_STRIDE", PACKED_STRIDE as f64),
        ("mesh", "STACK", SENSOR_STACK as f64),
        ("mesh", "TRAVERSAL_TRIPS", TRAVERSAL_TRIPS as f64),
        ("mesh", "WINDING_TRIPS", WINDING_TRIPS as f64),
        ("mesh", "FAR_FIELD_BETA", crate::mesh::signed_distance::FAR_FIELD_BETA),
        ("mesh", "PI", std::f64::consts::PI),
        ("geometry", "FEATURE_FACE", FEATURE_FACE as f64),
        ("geometry", "FEATURE_EDGE", FEATURE_EDGE as f64),
        ("geometry", "FEATURE_VERTEX", FEATURE_VERTEX as f64),
    ]
}

/// `Triangle` in shaders/shared/geometry.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuTriangle {
    pub a: [f32; 4],
    pub b: [f32; 4],
    pub c: [f32; 4],
}

impl GpuTriangle {
    pub fn new([a, b, c]: [Vec3; 3]) -> Self {
        Self {
            a: a.extend(0.0).to_array(),
            b: b.extend(0.0).to_array(),
            c: c.extend(0.0).to_array(),
        }
    }
}

/// `Params` in shaders/point_triangle_distance.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct PointTriangleParams {
    pub queries: u32,
    pub triangles: u32,
    pub row_stride: u32,
    pub _pad: u32,
}

/// `Params` in shaders/shared/evaluator.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct EvalParams {
    pub candidates: u32,
    pub sensors: u32,
    pub pairs: u32,
    pub dims: u32,
    pub components: u32,
    pub stride: u32,
    pub row_stride: u32,
    pub has_model: u32,
    pub penetration_penalty: f32,
    pub distance_unit_m: f32,
    pub contact_tolerance_m: f32,
    pub cone_angle: f32,
    pub infeasible_penalty: f32,
    pub joint_limit_weight: f32,
    pub log_tau: f32,
    pub penetration_margin_m: f32,
    pub penetration_allowance_m: f32,
    pub depth_weight: f32,
    pub primitives: u32,
    pub feasibility_slope: f32,
}

/// `Hand` in shaders/shared/evaluator.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct GpuHand {
    pub joint_rest: [[f32; 4]; 15],
    pub tips: [[f32; 4]; 5],
    pub axes: [[f32; 4]; 45],
    pub ranges: [[f32; 4]; 30],
    pub sensor_rest: [[f32; 4]; 32],
    pub sensor_info: [[u32; 4]; 32],
    pub pairs: [[u32; 4]; 32],
    pub primitive_radius: [[f32; 4]; 4],
    pub primitive_anchor: [[u32; 4]; 4],
    pub palm: [[f32; 4]; 4],
}

/// `CollisionReading` in shaders/shared/evaluator.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct CollisionOut {
    pub on_mesh: [f32; 3],
    pub signed_distance: f32,
    pub on_core: [f32; 3],
    pub flags: u32,
}

/// `SensorReading` in shaders/shared/evaluator.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct SensorOut {
    pub closest: [f32; 4],
    pub normal: [f32; 3],
    pub flags: u32,
}

/// `Record` in shaders/shared/evaluator.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuRecord {
    pub total: f32,
    pub distance: f32,
    pub angle: f32,
    pub penetration: f32,
    pub depth: f32,
    pub penetrating: u32,
    pub max_penetration_m: f32,
    pub colliding: u32,
    pub hand_penetration_m: f32,
    pub contacts: u32,
    pub contact_groups: u32,
    pub pairs_in_cone: u32,
    pub stable_pairs: u32,
    pub joint_limit: f32,
    pub joints_out_of_range: u32,
    pub feasibility: f32,
    pub log_density: f32,
    pub flags: u32,
}

/// `SlotFeatures` in shaders/shared/mesh.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct SlotFeatures {
    pub face: [f32; 3],
    pub open: u32,
    pub edges: [[f32; 4]; 3],
    pub vertices: [[f32; 4]; 3],
}

/// `WindingNode` in shaders/shared/mesh.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuWindingNode {
    pub center_radius: [f32; 4],
    pub dipole: [f32; 4],
    pub quadrupole: [[f32; 4]; 3],
}

/// `Camera` in shaders/shared/thumbnail.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct ThumbnailCamera {
    pub view_proj: [[f32; 4]; 4],
    pub light: [f32; 4],
    pub eye: [f32; 4],
}

/// `Joints` in shaders/shared/thumbnail.wgsl.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, Pod, Zeroable)]
pub struct ThumbnailJoints {
    pub matrices: [[[f32; 4]; 4]; 32],
}

/// A `#[repr(C)]` twin's layout, for checking against the WGSL struct it mirrors.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Layout {
    /// The shader module (file stem) that declares the WGSL struct.
    pub module: &'static str,
    /// The WGSL struct's name.
    pub name: &'static str,
    pub size: usize,
    /// The fields' offsets, in declaration order.
    pub offsets: Vec<usize>,
}

/// The layout of twin `$ty` of WGSL struct `$name` in shader module `$module`.
macro_rules! layout {
    ($module:literal, $name:literal, $ty:ty { $($field:ident),+ }) => {
        Layout {
            module: $module,
            name: $name,
            size: std::mem::size_of::<$ty>(),
            offsets: vec![$(std::mem::offset_of!($ty, $field)),+],
        }
    };
}

/// Every twin with the WGSL struct it mirrors.
// One line per twin: a table, kept as one.
#[rustfmt::skip]
pub fn layouts() -> Vec<Layout> {
    vec![
        layout!("geometry", "Triangle", GpuTriangle { a, b, c }),
        layout!("point_triangle_distance", "Params", PointTriangleParams { queries, triangles, row_stride, _pad }),
        layout!("evaluator", "Params", EvalParams { candidates, sensors, pairs, dims, components, stride, row_stride, has_model, penetration_penalty, distance_unit_m, contact_tolerance_m, cone_angle, infeasible_penalty, joint_limit_weight, log_tau, penetration_margin_m, penetration_allowance_m, depth_weight, primitives, feasibility_slope }),
        layout!("evaluator", "Hand", GpuHand { joint_rest, tips, axes, ranges, sensor_rest, sensor_info, pairs, primitive_radius, primitive_anchor, palm }),
        layout!("evaluator", "CollisionReading", CollisionOut { on_mesh, signed_distance, on_core, flags }),
        layout!("evaluator", "SensorReading", SensorOut { closest, normal, flags }),
        layout!("evaluator", "Record", GpuRecord { total, distance, angle, penetration, depth, penetrating, max_penetration_m, colliding, hand_penetration_m, contacts, contact_groups, pairs_in_cone, stable_pairs, joint_limit, joints_out_of_range, feasibility, log_density, flags }),
        layout!("mesh", "SlotFeatures", SlotFeatures { face, open, edges, vertices }),
        layout!("mesh", "WindingNode", GpuWindingNode { center_radius, dipole, quadrupole }),
        layout!("thumbnail", "Camera", ThumbnailCamera { view_proj, light, eye }),
        layout!("thumbnail", "Joints", ThumbnailJoints { matrices }),
        layout!("bvh", "BvhNode", BvhNode { min, left_first, max, count }),
    ]
}
