//! Grasp quality as the field measures it, for one grasp and for a set: how deep and
//! how much of the hand is inside the object, whether it touches, the Ferrari–Canny
//! epsilon of its contacts, and the diversity of a set.
//!
//! Every measure is deterministic, in metres unless its name says otherwise, and its
//! conventions are fixed here:
//! - `penetration_depth_m`: the deepest point of the hand's surface inside the
//!   object — the surface drawn and exported: every segment's capsule and the palm's
//!   slab (exact: a primitive of radius r whose core's signed distance is s reaches
//!   r - s in), and every sensor's sphere;
//! - `penetration_volume_cm3`: the volume inside both the hand and the object, on a
//!   grid of 1 mm voxels ([`volume`]; the HALO/GraspTTA protocol, its voxel size fixed);
//! - `in_contact`: some part of the hand within 2 mm of the surface; `contacts`: the
//!   sensors within the contact tolerance (2 mm), the points the epsilon uses;
//! - `epsilon` and `force_closure`: [`crate::metric::epsilon`] at those contacts
//!   (friction 0.5, 8-edge cones, torques over the object's radius about its centre of
//!   mass);
//! - `in_contact` reads true gaps: every sensor's, and every collision primitive's
//!   looked for 2 mm beyond its surface; a hand that touches nothing is not in contact,
//!   however its queries were bounded;
//! - `hold` and `sim_displacement_m`: [`hold`], the physics test with rapier3d
//!   (the touching digits squeeze with a stated joint torque, then gravity pulls along
//!   each of the six axis directions; the protocol in [`hold::PROTOCOL`], carried by
//!   each record as `hold_protocol`);
//! - per set, [`diversity`]: entropy and mean cluster size of k-means with 20 clusters
//!   over the posed hands' joint positions;
//! - against human grasps, [`natural`]: each posture's distance to the nearest human
//!   one, the set's precision and recall (3-NN balls) and joint-profile error.

pub mod diversity;
pub mod hold;
pub mod natural;
pub mod set;
pub mod volume;

use glam::Vec3;
use serde::Serialize;

use crate::eval::cpu::evaluate;
use crate::hand::{Hand, JOINT_COUNT, Posture, WristPose};
use crate::mesh::Surface;
use crate::mesh::centre::Extent;
use crate::metric::epsilon::{CONE_EDGES, epsilon, grasp_contacts};
use crate::metric::{CollisionReading, MetricConfig};

/// How near (metres) the hand must come to the surface to be in contact.
pub const CONTACT_M: f32 = 0.002;

/// The protocol of the hold test every measured record states
/// ([`hold::PROTOCOL`]).
pub fn hold_protocol() -> hold::Protocol {
    hold::PROTOCOL
}

/// One grasp's measures (see the module docs).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, serde::Deserialize)]
pub struct Quality {
    pub penetration_depth_m: f32,
    pub penetration_volume_cm3: f64,
    pub in_contact: bool,
    pub contacts: usize,
    pub epsilon: f64,
    pub force_closure: bool,
    /// How far the object moved under gravity along each axis direction (metres;
    /// +x, -x, +y, -y, +z, -z), and whether every one stayed under 2 cm.
    pub sim_displacement_m: [f32; 6],
    /// How far the squeeze alone moved the object (metres).
    pub squeeze_displacement_m: f32,
    pub hold: bool,
    /// The hold test's protocol: masses, torques, friction, disturbance, threshold.
    pub hold_protocol: hold::Protocol,
}

/// What is measured against: the object and its centre and radius.
pub struct Object<'a> {
    pub surface: &'a Surface,
    pub extent: Extent,
    pub physics: hold::PhysicsObject,
}

impl<'a> Object<'a> {
    /// The object of `surface`, its extent from its mesh (a unit ball about the origin
    /// for a mesh without area).
    pub fn new(surface: &'a Surface) -> Object<'a> {
        let extent = crate::mesh::centre::extent(&surface).unwrap_or(Extent {
            centre: Vec3::ZERO,
            radius: 1.0,
        });
        Object {
            surface,
            extent,
            physics: hold::PhysicsObject::new(&surface.mesh),
        }
    }
}

/// The true gap (metres) of each collision primitive's surface to the object, looked
/// for up to `reach` beyond it: 0 for a primitive that reaches in, `None` where the
/// object is farther than `reach` (the 15 capsules in joint order, then the palm).
pub fn primitive_gaps(
    surface: &Surface,
    hand: &Hand,
    posture: &Posture,
    wrist: &WristPose,
    collisions: &[CollisionReading],
    reach: f32,
) -> Vec<Option<f32>> {
    let placed = hand.collision.place(&hand.forward(posture), &wrist.matrix());
    placed
        .iter()
        .zip(collisions)
        .map(|(p, c)| {
            if c.depth > 0.0 {
                return Some(0.0);
            }
            surface
                .proximity(p.core, p.radius + reach)
                .map(|x| (x.distance - p.radius).max(0.0))
        })
        .collect()
}

/// The hand of a grasp as the physics hold test builds it ([`hold::HoldScene`]), its
/// contacts read afresh.
pub fn hold_scene(
    object: &Object,
    hand: &Hand,
    posture: &Posture,
    wrist: &WristPose,
    config: &MetricConfig,
) -> hold::HoldScene {
    let e = evaluate(object.surface, hand, posture, wrist, config, None);
    let gaps = primitive_gaps(
        object.surface,
        hand,
        posture,
        wrist,
        &e.collisions,
        hold::PROTOCOL.touch_m,
    );
    hold::HoldScene::new(hand, posture, wrist, &gaps[..JOINT_COUNT])
}

/// Whether a grasp holds in the physics test ([`hold`]), its contacts read afresh.
pub fn holds(object: &Object, hand: &Hand, posture: &Posture, wrist: &WristPose, config: &MetricConfig) -> bool {
    hold::holds_scene(&object.physics, &hold_scene(object, hand, posture, wrist, config))
}

/// The measures of one grasp of `hand` on `object`. `config` gives the contact
/// tolerance and the friction.
pub fn measure(object: &Object, hand: &Hand, posture: &Posture, wrist: &WristPose, config: &MetricConfig) -> Quality {
    measure_drawn(object, hand, None, posture, wrist, config)
}

/// [`measure`], with a rigged hand's skin: depth and volume are then the skin's (the
/// hand that is drawn, posed by skinning), and contact and force closure its
/// contacts' ([`crate::eval::skin`]).
pub fn measure_drawn(
    object: &Object,
    hand: &Hand,
    skin: Option<&crate::hand::gltf_hand::SkinnedMesh>,
    posture: &Posture,
    wrist: &WristPose,
    config: &MetricConfig,
) -> Quality {
    let mut q = measure_primitives(object, hand, posture, wrist, config);
    if let Some(skin) = skin {
        let reading =
            crate::eval::skin::SkinProbe::new(skin).read(object.surface, &object.extent, hand, posture, wrist, config);
        let posed = crate::mesh::Mesh {
            positions: skin.pose(hand, posture, wrist),
            triangles: skin.triangles.clone(),
        };
        q.penetration_depth_m = reading.depth_m;
        q.penetration_volume_cm3 = volume::skin_overlap_cm3(object.surface, &Surface::new(posed));
        q.in_contact = q.in_contact || reading.contacts > 0;
        q.contacts = reading.contacts;
        q.epsilon = reading.epsilon;
        q.force_closure = reading.epsilon > 0.0;
    }
    q
}

fn measure_primitives(
    object: &Object,
    hand: &Hand,
    posture: &Posture,
    wrist: &WristPose,
    config: &MetricConfig,
) -> Quality {
    let e = evaluate(object.surface, hand, posture, wrist, config, None);
    let gaps = primitive_gaps(object.surface, hand, posture, wrist, &e.collisions, CONTACT_M);
    let nearest = e
        .sensors
        .iter()
        .map(|r| Some(r.gap))
        .chain(gaps.iter().copied())
        .flatten()
        .fold(f32::INFINITY, f32::min);
    let contacts = grasp_contacts(
        &e.sensors,
        object.surface,
        hand,
        posture,
        wrist,
        config.contact_tolerance_m,
    );
    let eps = epsilon(
        &contacts,
        object.extent.centre,
        object.extent.radius,
        config.friction,
        CONE_EDGES,
    );
    let held = hold::hold(&object.physics, hand, posture, wrist, &gaps[..JOINT_COUNT]);
    Quality {
        penetration_depth_m: e.metric.hand_penetration_m,
        penetration_volume_cm3: volume::overlap_cm3(object.surface, hand, posture, wrist),
        in_contact: nearest <= CONTACT_M,
        contacts: contacts.len(),
        epsilon: eps,
        force_closure: eps > 0.0,
        sim_displacement_m: held.displacement_m,
        squeeze_displacement_m: held.squeeze_displacement_m,
        hold: held.hold,
        hold_protocol: hold::PROTOCOL,
    }
}
