//! The physics hold test, with rapier3d: does the hand, squeezing with a stated joint
//! torque, keep the object when gravity pulls it along each of the six axis
//! directions? The protocol, in physical terms ([`PROTOCOL`], written into every
//! record that is measured):
//!
//! - **the object**: a free rigid body of [`Protocol::object_mass_kg`] (uniform
//!   density), its shape the mesh itself as a triangle mesh (simplified to at most
//!   [`MAX_TRIANGLES`] triangles; see [`PhysicsObject::new`]);
//! - **the hand**: the palm's slab fixed in space (the wrist does not move); each digit
//!   a chain of its three segments' capsules (solid, [`Protocol::link_density_kg_m3`]),
//!   hinged at each joint about the joint's flexion axis (abduction and twist held),
//!   within the joint's ranges of motion; the hand's own weight carried (gravity acts
//!   on the object only); hand parts collide with the object, not with each other;
//! - **the squeeze**: every digit that touches the object (a segment's surface within
//!   [`Protocol::touch_m`]: true gaps, never assumed) presses with a digit force of
//!   [`Protocol::digit_force_n`] at the grasp's posture: each of its joints is a
//!   torsional spring of stiffness `F d / delta` (`d` the joint's distance to the
//!   digit's tip, `delta` [`Protocol::squeeze_rad`]) pulled towards its grasp angle
//!   plus `delta`, so that at the grasp's posture it turns with the torque `F d` (the
//!   torques that would press a straight digit's tip with `F`), more as the object
//!   pushes it back and less as it gives way, as a person's grip does (a torque alone
//!   pushes an object it does not balance out of the hand). The spring's set point
//!   rises linearly from the grasp angle over [`Protocol::ramp_s`] and then stays, against a viscous
//!   joint damping of [`Protocol::joint_damping_nms`]; the digits that do not touch
//!   keep their posture;
//! - **friction** [`Protocol::friction`] (Coulomb) between hand and object, no
//!   restitution; contacts as stiff as a damped spring of time constant
//!   [`Protocol::contact_time_constant_s`] and damping ratio
//!   [`Protocol::contact_damping_ratio`] (MuJoCo's `solref`; rapier's own default, a
//!   30 Hz spring damped ten times over, is a game's: under it a 100 g object creeps
//!   centimetres through a grasp that MuJoCo holds to a tenth of a millimetre);
//! - **the disturbance**: [`Protocol::squeeze_s`] of squeeze with no gravity, then
//!   gravity ([`Protocol::gravity_m_s2`]) along one of +x, -x, +y, -y, +z, -z (object
//!   frame) for [`Protocol::hold_s`], each direction in a fresh world, steps of
//!   [`Protocol::dt_s`];
//! - **the verdict**: per direction the displacement of the object's centre of mass
//!   under the disturbance, from where the squeeze left it; the grasp **holds** when
//!   every direction stays under [`Protocol::pass_m`]. How far the squeeze itself
//!   moved the object (the hand settling on it) is kept too
//!   (`squeeze_displacement_m`).
//!
//! `tests/tools/check_hold.py` runs the same protocol on the same hands in MuJoCo (its
//! own convex decomposition, CoACD) from the scenes [`HoldScene`] writes
//! (`quality --hold-scenes`).

use glam::{Affine3A, Vec3};
use rapier3d::parry::transformation::vhacd::VHACDParameters;
use rapier3d::prelude::*;
use serde::{Deserialize, Serialize};

use crate::hand::collision::segment_of;
use crate::hand::{Hand, Posture, WristPose};
use crate::mesh::Mesh;
use crate::mesh::proxy::simplify;

/// The hold test's protocol, every quantity in SI units.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Protocol {
    pub object_mass_kg: f32,
    pub friction: f32,
    /// The force a squeezing digit presses with at the grasp's posture (N): each
    /// joint's torque there is this times the joint's distance to the digit's tip.
    pub digit_force_n: f32,
    /// How far past its grasp angle each squeezing joint's spring pulls (radians):
    /// its stiffness is its torque at the grasp's posture over this.
    pub squeeze_rad: f32,
    /// How long the springs' set points take to rise from the grasp's angles to
    /// [`Protocol::squeeze_rad`] past them (s).
    pub ramp_s: f32,
    pub link_density_kg_m3: f32,
    /// Viscous damping of each squeezing joint (N·m·s per radian).
    pub joint_damping_nms: f32,
    /// A digit squeezes when one of its segments' surfaces is within this of the
    /// object (metres).
    pub touch_m: f32,
    pub squeeze_s: f32,
    pub hold_s: f32,
    pub gravity_m_s2: f32,
    pub pass_m: f32,
    pub dt_s: f32,
    /// How soft a contact is: it pushes back as a damped spring of this time constant
    /// (s; natural frequency 1 / (2 pi this)) ...
    pub contact_time_constant_s: f32,
    /// ... and this damping ratio (1: critically damped).
    pub contact_damping_ratio: f32,
    /// A direction ends early once its outcome is settled: when the object has
    /// moved [`Protocol::pass_m`] it has failed; when, after at least
    /// [`Protocol::rest_after_s`] of gravity, its centre of mass has moved slower than
    /// this (m/s) over the last [`Protocol::rest_window_s`], and would stay within
    /// half of `pass_m` at this speed for the rest of [`Protocol::hold_s`], it is at
    /// rest and holds (its displacement is where it rests). 0: every direction runs
    /// to the end. On 219 grasps (`tests/tools/believable.py`'s 120 on ten objects
    /// and 100 of bunny_146148, 144 holding) the verdicts are those of whole runs
    /// (no rest before the end of [`Protocol::hold_s`]), every one; a direction that
    /// holds rests within 0.46 mm (median; 1.4 mm at the 95th percentile) of where the
    /// whole run ends. (With 0.2 s, the value before, on 144 grasps of six objects: the
    /// verdicts of the whole runs too, 2.6 times as fast as they.)
    #[serde(default)]
    pub rest_speed_m_s: f32,
    #[serde(default)]
    pub rest_after_s: f32,
    #[serde(default)]
    pub rest_window_s: f32,
}

/// The protocol of [`hold`].
pub const PROTOCOL: Protocol = Protocol {
    object_mass_kg: 0.1,
    friction: 0.5,
    digit_force_n: 3.0,
    squeeze_rad: 0.3,
    ramp_s: 0.1,

    link_density_kg_m3: 1100.0,
    joint_damping_nms: 0.01,
    touch_m: 0.002,
    squeeze_s: 0.25,
    hold_s: 1.0,
    gravity_m_s2: 9.81,
    pass_m: 0.02,
    dt_s: 1.0 / 240.0,
    contact_time_constant_s: 0.002,
    contact_damping_ratio: 1.0,
    rest_speed_m_s: 0.002,
    rest_after_s: 0.1,
    rest_window_s: 0.05,
};

/// How far ahead (metres) rapier looks for contacts that are about to happen (its
/// predictive contacts): the protocol's touch distance. Rapier's default, 2 cm, is a
/// game's: parts a centimetre or more apart already constrain each other, and a
/// squeeze could drive the object out of the hand at a steady 18 cm/s where MuJoCo
/// (margin 0) has it settle within 2 cm. On 24 banana and mustard-bottle grasps the
/// two engines agreed on 20 with rapier's default and on 21 with this; its tests take
/// about half the time. (Rapier scales it by `length_unit`, 1 here: metres.)
pub const PREDICTION_M: f32 = 0.002;

pub const MAX_TRIANGLES: usize = 10_000;
pub const VHACD_RESOLUTION: u32 = 32;
pub const MAX_HULLS: u32 = 24;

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
    mass: MassProperties,
}

fn v(p: Vec3) -> Vector {
    Vector::new(p.x, p.y, p.z)
}

fn g(p: Vector) -> Vec3 {
    Vec3::new(p.x, p.y, p.z)
}

impl PhysicsObject {
    /// The object's surface as a triangle mesh (simplified to at most
    /// [`MAX_TRIANGLES`]: detail finer than the simplifier's deviation is lost), its
    /// mass properties those of the solid it bounds at [`Protocol::object_mass_kg`],
    /// or of its convex hull where the mesh bounds no volume (an open scan). A mesh the
    /// triangle-mesh builder refuses is taken as parry's convex decomposition of it
    /// (V-HACD, resolution [`VHACD_RESOLUTION`], at most [`MAX_HULLS`] hulls).
    pub fn new(mesh: &Mesh) -> PhysicsObject {
        let (small, _) = simplify(mesh, MAX_TRIANGLES);
        let vertices: Vec<Vector> = small.positions.iter().map(|&p| v(p)).collect();
        let indices = small.triangles.clone();
        let solid = MassProperties::from_trimesh(1.0, &vertices, &indices);
        let mut mass = if solid.mass() > 1e-9 {
            solid
        } else {
            SharedShape::convex_hull(&vertices).map_or(solid, |h| h.mass_properties(1.0))
        };
        mass.set_mass(PROTOCOL.object_mass_kg, true);
        let flags = TriMeshFlags::ORIENTED | TriMeshFlags::FIX_INTERNAL_EDGES;
        let shape = SharedShape::trimesh_with_flags(vertices.clone(), indices.clone(), flags).unwrap_or_else(|_| {
            let params = VHACDParameters {
                resolution: VHACD_RESOLUTION,
                max_convex_hulls: MAX_HULLS,
                ..VHACDParameters::default()
            };
            SharedShape::convex_decomposition_with_params(&vertices, &indices, &params)
        });
        PhysicsObject { shape, mass }
    }
}

/// One segment of a digit as the physics builds it: its capsule and the hinge it
/// hangs from (object frame, metres and radians).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Link {
    pub a: [f32; 3],
    pub b: [f32; 3],
    pub radius: f32,
    pub joint: Hinge,
}

/// A hinge at `centre` about the unit `axis` (a positive turn flexes), free from
/// `min_rad` to `max_rad` of where it starts (the joint's ranges of motion), driven
/// (when its digit squeezes) by a spring that turns it with `torque_nm` where it
/// starts at full squeeze, of stiffness `torque_nm` over [`Protocol::squeeze_rad`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Hinge {
    pub centre: [f32; 3],
    pub axis: [f32; 3],
    pub min_rad: f32,
    pub max_rad: f32,
    pub torque_nm: f32,
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Digit {
    pub name: &'static str,
    /// Whether it squeezes (it touches the object); otherwise it keeps its posture.
    pub squeeze: bool,
    pub links: [Link; 3],
}

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct PalmSlab {
    pub corners: [[f32; 3]; 4],
    pub radius: f32,
}

/// A grasp's hand as the hold test builds it, in the object's frame: what
/// `tests/tools/check_hold.py` rebuilds in MuJoCo.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct HoldScene {
    pub palm: PalmSlab,
    pub digits: [Digit; 5],
}

const DIGIT_NAMES: [&str; 5] = ["index", "middle", "pinky", "ring", "thumb"];

impl HoldScene {
    /// The hand of a grasp; `gaps` are the 15 capsules' true gaps to the object in
    /// joint order (`None`: farther than anything looked for), which say which digits
    /// touch and squeeze.
    pub fn new(hand: &Hand, posture: &Posture, wrist: &WristPose, gaps: &[Option<f32>]) -> HoldScene {
        let pose = hand.forward(posture);
        let m: Affine3A = wrist.matrix();
        let p = |x: Vec3| m.transform_point3(x).to_array();
        let digits = std::array::from_fn(|d| {
            let squeeze = (0..3).any(|k| {
                gaps.get(3 * d + k)
                    .copied()
                    .flatten()
                    .is_some_and(|g| g <= PROTOCOL.touch_m)
            });
            let links = std::array::from_fn(|k| {
                let j = 3 * d + k;
                let [a, b] = segment_of(&pose, j);
                // The flexion axis turns with the parent segment (the hand frame for
                // a digit's first joint).
                let parent = if k == 0 {
                    glam::Mat3::IDENTITY
                } else {
                    pose.rotations[j - 1]
                };
                let axis = m.transform_vector3(parent * hand.joints[j].axes.flexion).normalize();
                let (now, lo, hi) = hand.flexion(posture, j);
                let lever = pose.positions[j].distance(pose.tips[d]);
                Link {
                    a: p(a),
                    b: p(b),
                    radius: hand.collision.capsules[j].radius,
                    joint: Hinge {
                        centre: p(pose.positions[j]),
                        axis: axis.to_array(),
                        min_rad: (lo - now).min(0.0),
                        max_rad: (hi - now).max(0.0),
                        torque_nm: PROTOCOL.digit_force_n * lever,
                    },
                }
            });
            Digit {
                name: DIGIT_NAMES[d],
                squeeze,
                links,
            }
        });
        HoldScene {
            palm: PalmSlab {
                corners: hand.collision.palm.corners.map(p),
                radius: hand.collision.palm.radius,
            },
            digits,
        }
    }
}

/// What the hold test found.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Hold {
    /// Per direction of [`DIRECTIONS`], how far the object's centre of mass moved
    /// under the disturbance, from where the squeeze left it (metres).
    pub displacement_m: [f32; 6],
    /// How far the squeeze moved it, before gravity (metres).
    pub squeeze_displacement_m: f32,
    pub hold: bool,
}

/// The hold test of a grasp's hand on `object` (see the module docs).
pub fn hold_scene(object: &PhysicsObject, scene: &HoldScene) -> Hold {
    hold_scene_with(object, scene, &PROTOCOL)
}

/// The hold test under another protocol (for tests of the physics: friction, force).
/// The scene's torques scale with the protocol's digit force.
pub fn hold_scene_with(object: &PhysicsObject, scene: &HoldScene, protocol: &Protocol) -> Hold {
    run_directions(object, scene, protocol, false)
}

/// Whether the hand holds the object: [`hold_scene`]'s verdict, its directions run
/// until one fails (the verdict is then known; the rest are not run).
pub fn holds_scene(object: &PhysicsObject, scene: &HoldScene) -> bool {
    run_directions(object, scene, &PROTOCOL, true).hold
}

/// The squeeze, once, and each direction of [`DIRECTIONS`] from where it left the
/// world (a copy of it per direction: the squeeze is the same in every direction, as
/// gravity only starts after it); with `until_fail`, no direction after the first
/// that fails (their displacements NaN).
fn run_directions(object: &PhysicsObject, scene: &HoldScene, p: &Protocol, until_fail: bool) -> Hold {
    let (mut world, body, springs) = build_world(object, scene, p);
    let centre = |w: &PhysicsWorld| g(w.bodies[body].center_of_mass());
    let before = centre(&world);
    let squeeze_steps = (p.squeeze_s / p.dt_s).round() as usize;
    for step in 0..squeeze_steps {
        set_springs(&mut world, &springs, step, p);
        world.step();
    }
    let settled = centre(&world);
    let mut displacement_m = [f32::NAN; 6];
    for (k, d) in DIRECTIONS.iter().enumerate() {
        let mut w = fork(&world);
        displacement_m[k] = disturb(&mut w, body, &springs, Vec3::from(*d), settled, squeeze_steps, p);
        if until_fail && displacement_m[k] >= p.pass_m {
            break;
        }
    }
    Hold {
        displacement_m,
        squeeze_displacement_m: (settled - before).length(),
        hold: displacement_m.iter().all(|&d| d < p.pass_m),
    }
}

/// A copy of `world` to step on its own: every body, collider, joint and contact
/// (with its warm-start impulses), fresh pipelines (their workspaces only).
fn fork(world: &PhysicsWorld) -> PhysicsWorld {
    PhysicsWorld {
        gravity: world.gravity,
        integration_parameters: world.integration_parameters,
        islands: world.islands.clone(),
        broad_phase: world.broad_phase.clone(),
        narrow_phase: world.narrow_phase.clone(),
        bodies: world.bodies.clone(),
        colliders: world.colliders.clone(),
        impulse_joints: world.impulse_joints.clone(),
        multibody_joints: world.multibody_joints.clone(),
        soft_bodies: world.soft_bodies.clone(),
        ..PhysicsWorld::default()
    }
}

/// The springs' set points at `step` (their value at the step's end): rising over
/// the ramp, then staying.
fn set_springs(world: &mut PhysicsWorld, springs: &[Spring], step: usize, p: &Protocol) {
    let rise = ((step + 1) as f32 * p.dt_s / p.ramp_s).min(1.0);
    for &(h, torque) in springs {
        if let Some((mb, id)) = world.multibody_joints.get_mut(h)
            && let Some(link) = mb.link_mut(id)
        {
            let delta = p.squeeze_rad;
            link.joint
                .data
                .set_motor_position(JointAxis::AngX, rise * delta, torque / delta, 0.0);
        }
    }
}

/// One direction's disturbance (gravity along `gravity`, a unit vector) from the
/// squeezed world: how far the object's centre of mass moved from `settled`, where
/// the squeeze left it, by the end of [`Protocol::hold_s`] or when the outcome is
/// settled (see [`Protocol::rest_speed_m_s`]).
fn disturb(
    world: &mut PhysicsWorld,
    body: RigidBodyHandle,
    springs: &[Spring],
    gravity: Vec3,
    settled: Vec3,
    first_step: usize,
    p: &Protocol,
) -> f32 {
    world.gravity = v(gravity * p.gravity_m_s2);
    let hold_steps = (p.hold_s / p.dt_s).round() as usize;
    let after = (p.rest_after_s / p.dt_s).round() as usize;
    let window = ((p.rest_window_s / p.dt_s).round() as usize).max(1);
    let early = p.rest_speed_m_s > 0.0;
    let mut slow = 0usize;
    let mut moved = 0.0;
    for k in 0..hold_steps {
        set_springs(world, springs, first_step + k, p);
        world.step();
        let b = &world.bodies[body];
        moved = (g(b.center_of_mass()) - settled).length();
        if !early {
            continue;
        }
        if moved >= p.pass_m {
            return moved;
        }
        let speed = g(b.linvel()).length();
        let left_s = (hold_steps - k - 1) as f32 * p.dt_s;
        slow = if speed < p.rest_speed_m_s && moved + speed * left_s < 0.5 * p.pass_m {
            slow + 1
        } else {
            0
        };
        if k + 1 >= after && slow >= window {
            return moved;
        }
    }
    moved
}

/// The hold test of a grasp: `gaps` as for [`HoldScene::new`].
pub fn hold(object: &PhysicsObject, hand: &Hand, posture: &Posture, wrist: &WristPose, gaps: &[Option<f32>]) -> Hold {
    hold_scene(object, &HoldScene::new(hand, posture, wrist, gaps))
}

const HAND: Group = Group::GROUP_1;
const OBJECT: Group = Group::GROUP_2;

fn capsule_collider(l: &Link, origin: Vec3) -> ColliderBuilder {
    let a = Vec3::from(l.a) - origin;
    let b = Vec3::from(l.b) - origin;
    ColliderBuilder::capsule_from_endpoints(v(a), v(b), l.radius)
}

fn hand_groups() -> InteractionGroups {
    InteractionGroups::new(HAND, OBJECT, InteractionTestMode::And)
}

/// A squeezing hinge's spring: its joint, and its torque at full squeeze (N·m).
type Spring = (MultibodyJointHandle, f32);

/// The world of one hold test before any step, without gravity: the object (its
/// body returned), the palm and every digit that keeps its posture fixed in space,
/// and each squeezing digit a chain of hinged links with its springs.
fn build_world(
    object: &PhysicsObject,
    scene: &HoldScene,
    p: &Protocol,
) -> (PhysicsWorld, RigidBodyHandle, Vec<Spring>) {
    let mut world = PhysicsWorld::default();
    world.gravity = Vector::ZERO;
    world.integration_parameters.dt = p.dt_s;
    let contact = SpringCoefficients {
        natural_frequency: 1.0 / (std::f32::consts::TAU * p.contact_time_constant_s),
        damping_ratio: p.contact_damping_ratio,
    };
    world.integration_parameters.contact_softness = contact;
    world.integration_parameters.static_contact_softness = contact;
    world.integration_parameters.normalized_prediction_distance = PREDICTION_M;
    let (body, _) = world.insert(
        RigidBodyBuilder::dynamic().ccd_enabled(true).can_sleep(false),
        ColliderBuilder::new(object.shape.clone())
            .mass_properties({
                let mut m = object.mass;
                m.set_mass(p.object_mass_kg, true);
                m
            })
            .friction(p.friction)
            .restitution(0.0)
            .collision_groups(InteractionGroups::new(OBJECT, HAND, InteractionTestMode::And)),
    );
    // The palm, and every digit that keeps its posture, fixed in space.
    let palm = world.insert_body(RigidBodyBuilder::fixed());
    let q = scene.palm.corners.map(Vec3::from);
    let n = (q[1] - q[0]).cross(q[2] - q[0]).normalize_or_zero() * 1e-4;
    let points: Vec<Vector> = q.iter().flat_map(|&c| [v(c + n), v(c - n)]).collect();
    if let Some(c) = ColliderBuilder::round_convex_hull(&points, scene.palm.radius) {
        world.insert_collider(c.friction(p.friction).collision_groups(hand_groups()), Some(palm));
    }
    // Each squeezing hinge's spring: (joint, torque where it starts at full squeeze).
    let scale = p.digit_force_n / PROTOCOL.digit_force_n;
    let mut springs: Vec<Spring> = Vec::new();
    for digit in &scene.digits {
        if !digit.squeeze {
            for l in &digit.links {
                world.insert_collider(
                    capsule_collider(l, Vec3::ZERO)
                        .friction(p.friction)
                        .collision_groups(hand_groups()),
                    Some(palm),
                );
            }
            continue;
        }
        // Each squeezing digit is a multibody of its own, rooted on a fixed body where
        // the palm is: with the palm fixed the digits' motions are independent, so
        // one multibody for the whole hand would solve the same dynamics with a
        // mass matrix five times as large (and each contact with every hinge).
        let mut parent = world.insert_body(RigidBodyBuilder::fixed());
        let mut parent_origin = Vec3::ZERO;
        for l in &digit.links {
            let centre = Vec3::from(l.joint.centre);
            let child = world.insert_body(
                RigidBodyBuilder::dynamic()
                    .translation(v(centre))
                    .gravity_scale(0.0)
                    .can_sleep(false),
            );
            world.insert_collider(
                capsule_collider(l, centre)
                    .density(p.link_density_kg_m3)
                    .friction(p.friction)
                    .collision_groups(hand_groups()),
                Some(child),
            );
            let axis = v(Vec3::from(l.joint.axis));
            // Every body starts unturned, so the axis reads the same in both frames
            // and the hinge's angle is 0 where the grasp has it. The spring is
            // rapier's joint motor, force-based (its stiffness in N·m per radian) and
            // solved implicitly: an explicit spring on links this light would not be
            // stable at these steps.
            let torque = l.joint.torque_nm * scale;
            let joint = RevoluteJointBuilder::new(axis)
                .local_anchor1(v(centre - parent_origin))
                .local_anchor2(Vector::ZERO)
                .limits([l.joint.min_rad, l.joint.max_rad])
                .motor_model(MotorModel::ForceBased)
                .motor_position(0.0, torque / p.squeeze_rad, 0.0)
                .contacts_enabled(false);
            if let Some(h) = world.insert_multibody_joint(parent, child, joint) {
                springs.push((h, torque));
            }
            parent = child;
            parent_origin = centre;
        }
    }
    // Every hinge's viscous damping is the protocol's (rapier's multibodies default
    // to 0.1 N·m·s per radian, which would swallow most of the squeeze).
    for &(h, _) in &springs {
        if let Some((mb, _)) = world.multibody_joints.get_mut(h) {
            mb.damping_mut().fill(p.joint_damping_nms);
        }
    }
    (world, body, springs)
}
