//! The physics hold test, with rapier3d: does the grasp keep the object when gravity
//! pulls it along each of the six axis directions (the DexGraspNet protocol)?
//!
//! Fixed and seeded (rapier is deterministic for the same input on one machine):
//! - the object: a dynamic body of [`OBJECT_MASS_KG`], its shape parry's convex
//!   decomposition (V-HACD, resolution [`VHACD_RESOLUTION`], at most [`MAX_HULLS`]
//!   hulls) of the mesh simplified to at most [`MAX_TRIANGLES`] triangles; its
//!   centre of mass is the decomposition's;
//! - the hand: its collision geometry (every segment's capsule and the palm's slab),
//!   each a kinematic body; friction [`FRICTION`] everywhere (the hand's and the
//!   object's, averaged);
//! - the squeeze: every digit that touches the object (a segment within 2 mm) flexes
//!   [`SQUEEZE_RAD`] more at each of its joints (within their ranges) over the first
//!   [`SQUEEZE_S`], pressing a few millimetres past contact, and stays there, with no
//!   gravity; then gravity (9.81 m/s²) pulls along one of +x, -x, +y, -y, +z, -z for
//!   [`HOLD_S`]; steps of [`DT_S`];
//! - per direction, the displacement of the object's centre of mass from where it was
//!   before the squeeze; the grasp **holds** when every direction stays under
//!   [`HOLD_M`] (2 cm).

use glam::Vec3;
use rapier3d::parry::transformation::vhacd::VHACDParameters;
use rapier3d::prelude::*;

use crate::hand::collision::{Core, Primitive};
use crate::hand::{Hand, Posture, WristPose};
use crate::mesh::Mesh;
use crate::mesh::proxy::simplify;

pub const OBJECT_MASS_KG: f32 = 0.1;
pub const FRICTION: f32 = 0.5;
pub const SQUEEZE_RAD: f32 = 0.06;
pub const SQUEEZE_S: f32 = 0.1;
pub const HOLD_S: f32 = 0.5;
pub const DT_S: f32 = 1.0 / 120.0;
pub const HOLD_M: f32 = 0.02;
pub const GRAVITY: f32 = 9.81;
pub const MAX_TRIANGLES: usize = 2000;
pub const VHACD_RESOLUTION: u32 = 32;
pub const MAX_HULLS: u32 = 24;
/// A digit touches when one of its segments' surfaces is within this of the object.
pub const TOUCH_M: f32 = 0.002;

/// The six directions gravity pulls along, in order.
pub const DIRECTIONS: [[f32; 3]; 6] = [
    [1.0, 0.0, 0.0],
    [-1.0, 0.0, 0.0],
    [0.0, 1.0, 0.0],
    [0.0, -1.0, 0.0],
    [0.0, 0.0, 1.0],
    [0.0, 0.0, -1.0],
];

/// The object as the physics sees it, built once per object.
pub struct PhysicsObject {
    shape: SharedShape,
}

fn v(p: Vec3) -> Vector {
    Vector::new(p.x, p.y, p.z)
}

impl PhysicsObject {
    /// The convex decomposition of `mesh` (see the module docs).
    pub fn new(mesh: &Mesh) -> PhysicsObject {
        let (small, _) = simplify(mesh, MAX_TRIANGLES);
        let vertices: Vec<Vector> = small.positions.iter().map(|&p| v(p)).collect();
        let params = VHACDParameters {
            resolution: VHACD_RESOLUTION,
            max_convex_hulls: MAX_HULLS,
            ..VHACDParameters::default()
        };
        PhysicsObject {
            shape: SharedShape::convex_decomposition_with_params(&vertices, &small.triangles, &params),
        }
    }
}

/// What the hold test found.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Hold {
    /// Per direction of [`DIRECTIONS`], how far the object's centre of mass moved
    /// (metres).
    pub displacement_m: [f32; 6],
    pub hold: bool,
}

/// A capsule's body pose and half-height for the segment `[a, b]` (rapier's capsule
/// lies along its local y axis).
fn capsule_pose(a: Vec3, b: Vec3) -> (Pose, f32) {
    let d = b - a;
    let len = d.length();
    let dir = if len > 1e-9 { d / len } else { Vec3::Y };
    let q = glam::Quat::from_rotation_arc(Vec3::Y, dir);
    let c = 0.5 * (a + b);
    (
        Pose::from_parts(v(c), Rotation::from_xyzw(q.x, q.y, q.z, q.w)),
        0.5 * len,
    )
}

/// The hold test of primitives that move from `start` to `squeezed` (same order and
/// kinds; a quadrilateral stays where it starts) on `object`.
pub fn hold_primitives(object: &PhysicsObject, start: &[Primitive], squeezed: &[Primitive]) -> Hold {
    let mut displacement_m = [0.0f32; 6];
    for (k, g) in DIRECTIONS.iter().enumerate() {
        displacement_m[k] = simulate(object, start, squeezed, Vec3::from(*g));
    }
    Hold {
        displacement_m,
        hold: displacement_m.iter().all(|&d| d < HOLD_M),
    }
}

fn simulate(object: &PhysicsObject, start: &[Primitive], squeezed: &[Primitive], g: Vec3) -> f32 {
    let mut world = PhysicsWorld::default();
    world.gravity = Vector::ZERO;
    world.integration_parameters.dt = DT_S;
    let (body, _) = world.insert(
        RigidBodyBuilder::dynamic().ccd_enabled(true),
        ColliderBuilder::new(object.shape.clone())
            .mass(OBJECT_MASS_KG)
            .friction(FRICTION),
    );
    // One kinematic body per moving capsule; the palm's slab stays put.
    let mut movers = Vec::new();
    for (i, p) in start.iter().enumerate() {
        match p.core {
            Core::Segment([a, b]) => {
                let (pose, half) = capsule_pose(a, b);
                let (h, _) = world.insert(
                    RigidBodyBuilder::kinematic_position_based().pose(pose),
                    ColliderBuilder::capsule_y(half, p.radius).friction(FRICTION),
                );
                movers.push((h, i));
            }
            Core::Quad(q) => {
                let n = (q[1] - q[0]).cross(q[2] - q[0]).normalize_or_zero() * 1e-4;
                let points: Vec<Vector> = q.iter().flat_map(|&c| [v(c + n), v(c - n)]).collect();
                if let Some(c) = ColliderBuilder::round_convex_hull(&points, p.radius) {
                    world.insert_collider(c.friction(FRICTION), None);
                }
            }
        }
    }
    let centre = |w: &PhysicsWorld| {
        let c = w.bodies[body].center_of_mass();
        Vec3::new(c.x, c.y, c.z)
    };
    let before = centre(&world);
    let squeeze_steps = (SQUEEZE_S / DT_S).round() as usize;
    let hold_steps = (HOLD_S / DT_S).round() as usize;
    for step in 0..squeeze_steps + hold_steps {
        let s = ((step + 1) as f32 / squeeze_steps as f32).min(1.0);
        for &(h, i) in &movers {
            if let (Core::Segment([a0, b0]), Core::Segment([a1, b1])) = (start[i].core, squeezed[i].core) {
                let (pose, _) = capsule_pose(a0.lerp(a1, s), b0.lerp(b1, s));
                world.bodies[h].set_next_kinematic_position(pose);
            }
        }
        if step == squeeze_steps {
            world.gravity = v(g * GRAVITY);
        }
        world.step();
    }
    (centre(&world) - before).length()
}

/// `posture` with every digit that touches `object` flexed [`SQUEEZE_RAD`] more at
/// each joint, within the ranges of motion.
pub fn squeezed(hand: &Hand, posture: &Posture, touching: [bool; 5]) -> Posture {
    let mut p = *posture;
    for (d, &t) in touching.iter().enumerate() {
        if !t {
            continue;
        }
        for j in 3 * d..3 * d + 3 {
            let (now, _, hi) = hand.flexion(&p, j);
            hand.flex(&mut p, j, SQUEEZE_RAD.min((hi - now).max(0.0)));
        }
    }
    p
}

/// The hold test of a grasp: the hand's primitives at the grasp, and squeezed (see
/// the module docs). `gaps` are the 15 capsules' gaps to the object (metres, joint
/// order), which say which digits touch.
pub fn hold(object: &PhysicsObject, hand: &Hand, posture: &Posture, wrist: &WristPose, gaps: &[f32]) -> Hold {
    let touching: [bool; 5] =
        std::array::from_fn(|d| (0..3).any(|k| gaps.get(3 * d + k).is_some_and(|&g| g <= TOUCH_M)));
    let m = wrist.matrix();
    let start = hand.collision.place(&hand.forward(posture), &m);
    let end = hand
        .collision
        .place(&hand.forward(&squeezed(hand, posture, touching)), &m);
    hold_primitives(object, &start, &end)
}
