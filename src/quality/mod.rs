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
//! - `hold` and `sim_displacement_m`: [`hold`], the physics test with rapier3d
//!   (squeeze, then gravity along each of the six axis directions);
//! - per set, [`diversity`]: entropy and mean cluster size of k-means with 20 clusters
//!   over the posed hands' joint positions.

pub mod diversity;
pub mod hold;
pub mod set;
pub mod volume;

use glam::Vec3;
use serde::Serialize;

use crate::eval::cpu::evaluate;
use crate::hand::{Hand, Posture, WristPose};
use crate::mesh::Surface;
use crate::mesh::centre::Extent;
use crate::metric::MetricConfig;
use crate::metric::epsilon::{CONE_EDGES, epsilon, sensor_contacts};

/// How near (metres) the hand must come to the surface to be in contact.
pub const CONTACT_M: f32 = 0.002;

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
    pub hold: bool,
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

/// The measures of one grasp of `hand` on `object`. `config` gives the contact
/// tolerance and the friction.
pub fn measure(object: &Object, hand: &Hand, posture: &Posture, wrist: &WristPose, config: &MetricConfig) -> Quality {
    let e = evaluate(object.surface, hand, posture, wrist, config, None);
    let gap = e
        .sensors
        .iter()
        .map(|r| r.gap)
        .chain(e.collisions.iter().map(|c| c.gap))
        .fold(f32::INFINITY, f32::min);
    let contacts = sensor_contacts(&e.sensors, config.contact_tolerance_m);
    let eps = epsilon(
        &contacts,
        object.extent.centre,
        object.extent.radius,
        config.friction,
        CONE_EDGES,
    );
    let gaps: Vec<f32> = e.collisions.iter().map(|c| c.gap).collect();
    let held = hold::hold(&object.physics, hand, posture, wrist, &gaps);
    Quality {
        penetration_depth_m: e.metric.hand_penetration_m,
        penetration_volume_cm3: volume::overlap_cm3(object.surface, hand, posture, wrist),
        in_contact: gap <= CONTACT_M,
        contacts: contacts.len(),
        epsilon: eps,
        force_closure: eps > 0.0,
        sim_displacement_m: held.displacement_m,
        hold: held.hold,
    }
}
