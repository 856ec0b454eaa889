//! The hand that grasps: a skeleton of 15 ball joints, 18 spherical sensors in three
//! opposition groups, and the antagonistic sensor pairs the grasp metric scores.
//!
//! # Frames
//! Everything of a hand is given in its **hand frame** (metres), right-handed:
//! origin at the wrist joint centre, **+x** from the wrist towards the middle finger's
//! MCP joint (along the fingers), **+y** towards the thumb (radial) on a right hand,
//! **+z** out of the back of the hand (dorsal), so the palm faces **-z**. Flexing a
//! finger is a positive rotation about its joint's flexion axis (+y for a straight
//! finger), which turns the finger from +x towards -z, into the palm.
//!
//! A left hand is the mirror image of a right one across the hand frame's x-z plane:
//! the thumb is on -y, the palm still faces -z (see [`Hand::mirrored`] and
//! [`posture::mirror`]).
//!
//! A [`Posture`] rotates the joints; a [`WristPose`] places the hand frame in the
//! object's frame: `p_object = R(rotation) p_hand + translation`.

pub mod anthropometry;
pub mod collision;
pub mod error;
pub mod file;
pub mod gltf_hand;
pub mod kinematics;
pub mod mano;
pub mod pose;
pub mod posture;
pub mod shape;

use glam::Vec3;
use serde::{Deserialize, Serialize};

pub use error::HandError;
pub use kinematics::{Pose, WristPose};
pub use posture::{JOINT_COUNT, POSTURE_LEN, Posture};

/// Sensors on a hand built by graspforge: one per finger segment and three in the palm.
pub const SENSOR_COUNT: usize = 18;

/// The digits in MANO's order, which is the order of joints in a posture.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Digit {
    Index,
    Middle,
    Pinky,
    Ring,
    Thumb,
}

impl Digit {
    pub const ALL: [Digit; 5] = [Digit::Index, Digit::Middle, Digit::Pinky, Digit::Ring, Digit::Thumb];

    pub fn name(self) -> &'static str {
        match self {
            Digit::Index => "index",
            Digit::Middle => "middle",
            Digit::Pinky => "pinky",
            Digit::Ring => "ring",
            Digit::Thumb => "thumb",
        }
    }

    /// The digit of joint `j` (posture order).
    pub fn of_joint(j: usize) -> Digit {
        Digit::ALL[j / 3]
    }
}

/// The 15 joints in posture order: for the fingers MCP, PIP, DIP; for the thumb CMC,
/// MCP, IP (MANO's index1-3, middle1-3, pinky1-3, ring1-3, thumb1-3).
pub const JOINT_NAMES: [&str; JOINT_COUNT] = [
    "index_mcp",
    "index_pip",
    "index_dip",
    "middle_mcp",
    "middle_pip",
    "middle_dip",
    "pinky_mcp",
    "pinky_pip",
    "pinky_dip",
    "ring_mcp",
    "ring_pip",
    "ring_dip",
    "thumb_cmc",
    "thumb_mcp",
    "thumb_ip",
];

/// The parent of joint `j`: `None` for the first joint of a digit (its parent is the
/// wrist, the hand frame itself).
#[inline]
pub fn parent(j: usize) -> Option<usize> {
    if j % 3 == 0 { None } else { Some(j - 1) }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Side {
    Right,
    Left,
}

impl Side {
    pub const ALL: [Side; 2] = [Side::Right, Side::Left];

    /// `"right"` or `"left"`.
    pub fn name(self) -> &'static str {
        match self {
            Side::Right => "right",
            Side::Left => "left",
        }
    }

    /// The other side.
    pub fn mirrored(self) -> Side {
        match self {
            Side::Right => Side::Left,
            Side::Left => Side::Right,
        }
    }
}

/// The opposition groups of the paper: sensors of different groups can push against
/// each other.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Group {
    Thumb,
    Fingers,
    Palm,
}

impl Group {
    pub const ALL: [Group; 3] = [Group::Thumb, Group::Fingers, Group::Palm];
    pub fn index(self) -> usize {
        self as usize
    }
}

/// A joint's anatomical axes in the hand frame at rest, orthonormal: flexion (a
/// positive rotation about it curls the digit into the palm), abduction (positive:
/// towards the thumb side) and twist (along the bone to the next joint).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointAxes {
    pub flexion: Vec3,
    pub abduction: Vec3,
    pub twist: Vec3,
}

/// Range of motion, degrees, of each component of the joint's exponential map along
/// its anatomical axes: `[min, max]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RangeOfMotion {
    pub flexion: [f32; 2],
    pub abduction: [f32; 2],
    pub twist: [f32; 2],
}

#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    pub name: &'static str,
    /// Rest position, hand frame, metres.
    pub rest: Vec3,
    pub axes: JointAxes,
    pub range: RangeOfMotion,
}

/// A spherical proximity sensor. It moves with the segment after `joint` (the palm
/// when `None`); `rest` is its centre at rest, hand frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Sensor {
    pub name: String,
    pub group: Group,
    pub joint: Option<usize>,
    pub rest: Vec3,
    /// Metres.
    pub radius: f32,
}

/// One antagonistic pair: two sensors of different groups and the grasp role that
/// makes them oppose each other.
#[derive(Clone, Debug, PartialEq)]
pub struct SensorPair {
    pub sensors: [usize; 2],
    pub role: String,
}

/// A hand: skeleton, ranges of motion, sensors and antagonistic pairs.
#[derive(Clone, Debug, PartialEq)]
pub struct Hand {
    pub id: String,
    pub side: Side,
    pub description: String,
    /// Where the numbers come from.
    pub source: String,
    /// Wrist joint centre to the middle fingertip at rest, metres.
    pub length: f32,
    pub joints: Vec<Joint>,
    /// Rest position of each digit's tip, in [`Digit::ALL`] order.
    pub tips: [Vec3; 5],
    pub sensors: Vec<Sensor>,
    pub pairs: Vec<SensorPair>,
    /// The capsules and palm slab that collide with the object (and are drawn).
    pub collision: collision::Collision,
}

impl Hand {
    /// Joint `j`'s flexion in `posture` (radians about its flexion axis) and its range
    /// of motion: `(value, lo, hi)`.
    pub fn flexion(&self, posture: &Posture, j: usize) -> (f32, f32, f32) {
        let joint = &self.joints[j];
        (
            posture::joint(posture, j).dot(joint.axes.flexion),
            joint.range.flexion[0].to_radians(),
            joint.range.flexion[1].to_radians(),
        )
    }

    /// Adds `delta` radians to joint `j`'s flexion in `posture`.
    pub fn flex(&self, posture: &mut Posture, j: usize, delta: f32) {
        let a = self.joints[j].axes.flexion;
        for i in 0..3 {
            posture[3 * j + i] += a[i] * delta;
        }
    }

    /// The mirror image across the hand frame's x-z plane: a left hand from a right
    /// one and back. Positions flip y; axes are rotation axes (pseudovectors), so they
    /// become `(-x, y, -z)` and keep their meaning (flexion still curls into the palm).
    pub fn mirrored(&self) -> Hand {
        let point = |v: Vec3| Vec3::new(v.x, -v.y, v.z);
        let axis = |v: Vec3| Vec3::new(-v.x, v.y, -v.z);
        let mut out = self.clone();
        out.side = self.side.mirrored();
        out.id = match (self.id.strip_suffix("-right"), self.id.strip_suffix("-left")) {
            (Some(stem), _) => format!("{stem}-left"),
            (_, Some(stem)) => format!("{stem}-right"),
            _ => format!("{}-mirrored", self.id),
        };
        for j in &mut out.joints {
            j.rest = point(j.rest);
            j.axes = JointAxes {
                flexion: axis(j.axes.flexion),
                abduction: axis(j.axes.abduction),
                twist: axis(j.axes.twist),
            };
        }
        out.tips = self.tips.map(point);
        for s in &mut out.sensors {
            s.rest = point(s.rest);
        }
        out.collision = self.collision.mirrored();
        out
    }

    /// The palm centre sensor's rest position (the point a synthesis run aims at the
    /// object) and the palm's outward normal, hand frame.
    pub fn palm(&self) -> (Vec3, Vec3) {
        let centre = self
            .sensors
            .iter()
            .find(|s| s.name == "palm_center")
            .or_else(|| self.sensors.iter().find(|s| s.group == Group::Palm))
            .map(|s| s.rest)
            .unwrap_or(Vec3::ZERO);
        (centre, Vec3::NEG_Z)
    }

    /// How far a posture leaves the ranges of motion: the sum over joints and axes of
    /// the excess (radians), and the number of joints outside their range.
    pub fn range_excess(&self, posture: &Posture) -> (f32, u32) {
        let mut total = 0.0;
        let mut joints = 0;
        for (j, joint) in self.joints.iter().enumerate() {
            let r = posture::joint(posture, j);
            let a = &joint.axes;
            let g = &joint.range;
            let mut excess = 0.0;
            for (axis, [lo, hi]) in [(a.flexion, g.flexion), (a.abduction, g.abduction), (a.twist, g.twist)] {
                let c = r.dot(axis);
                excess += (lo.to_radians() - c).max(0.0) + (c - hi.to_radians()).max(0.0);
            }
            if excess > 0.0 {
                joints += 1;
            }
            total += excess;
        }
        (total, joints)
    }

    /// Sensors indices of each group.
    pub fn group_of(&self, sensor: usize) -> Group {
        self.sensors[sensor].group
    }
}
