//! The hand's collision geometry, which is also the surface that is drawn and exported
//! ([`super::shape`]): a capsule per finger segment (the segment from its joint to the
//! next joint or the tip, swept by a sphere) and the palm as a rounded slab (a planar
//! convex quadrilateral in the hand frame, swept by a sphere). A primitive's *core* is
//! its segment or quadrilateral; its surface is everything at its radius from the core.
//!
//! Each primitive names an *anchor*: a sensor whose centre lies on (capsules) or near
//! (the palm) its core. A bounded collision query that finds no mesh within the bound
//! of the core leaves the core's side of the surface open; the anchor, whose signed
//! distance is known exactly, decides it, which is exact as long as the anchor is
//! closer to the core than the bound ([`Collision::check`]).

use glam::{Affine3A, Vec3};
use serde::{Deserialize, Serialize};

use super::pose::Pose;
use super::posture::JOINT_COUNT;
pub use crate::mesh::proximity::Core;

/// A finger segment: from joint `joint` to the next joint of its digit, or its tip.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Capsule {
    pub joint: usize,
    /// Metres.
    pub radius: f32,
    /// The sensor on its axis.
    pub anchor: usize,
}

/// The palm: a planar convex quadrilateral in the hand frame, corners in order, swept
/// by a sphere of `radius` (half the palm's thickness).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Palm {
    pub corners: [Vec3; 4],
    pub radius: f32,
    /// A palm sensor whose centre is inside the slab, near the quadrilateral.
    pub anchor: usize,
}

/// Every primitive of a hand: the 15 segments in joint order, then the palm.
#[derive(Clone, Debug, PartialEq)]
pub struct Collision {
    pub capsules: Vec<Capsule>,
    pub palm: Palm,
}

/// A primitive placed in the object's frame: its core, radius and anchor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Primitive {
    pub core: Core,
    pub radius: f32,
    pub anchor: usize,
}

/// Primitives of a hand: its 15 capsules and the palm.
pub const PRIMITIVE_COUNT: usize = JOINT_COUNT + 1;

impl Collision {
    /// Checks the geometry against the hand's sensors: one capsule per joint in order,
    /// positive radii, a convex planar palm, anchors that exist, lie on their capsule's
    /// axis or within half the palm's radius of its quadrilateral. `sensor(i)` is
    /// sensor `i`'s name, joint and rest centre (`None` past the last);
    /// `rest_core(j)` is joint `j`'s segment at rest.
    pub fn check<'a>(
        &self,
        sensor: impl Fn(usize) -> Option<(&'a str, Option<usize>, Vec3)>,
        rest_core: impl Fn(usize) -> [Vec3; 2],
    ) -> Result<(), String> {
        if self.capsules.len() != JOINT_COUNT {
            return Err(format!(
                "{} collision capsules, expected {JOINT_COUNT} (one per segment, joint order)",
                self.capsules.len()
            ));
        }
        for (j, c) in self.capsules.iter().enumerate() {
            if c.joint != j {
                return Err(format!("collision capsule {j} is on joint {}, expected {j}", c.joint));
            }
            if !(c.radius.is_finite() && c.radius > 0.0) {
                return Err(format!("collision capsule {j} has radius {}", c.radius));
            }
            let (name, joint, rest) = sensor(c.anchor).ok_or_else(|| {
                format!(
                    "collision capsule {j} anchors on sensor {}, which does not exist",
                    c.anchor
                )
            })?;
            let [a, b] = rest_core(j);
            let off = point_segment_distance(rest, a, b);
            if joint != Some(j) || off > 1e-4 {
                return Err(format!(
                    "collision capsule {j}'s anchor {name} is not on its axis ({:.1} mm off)",
                    off * 1e3
                ));
            }
        }
        let p = &self.palm;
        if !(p.radius.is_finite() && p.radius > 0.0) || p.corners.iter().any(|c| !c.is_finite()) {
            return Err("the palm's collision slab has a non-finite or non-positive number".into());
        }
        let n = (p.corners[2] - p.corners[0]).cross(p.corners[3] - p.corners[1]);
        if n.length() < 1e-8 {
            return Err("the palm's quadrilateral is degenerate".into());
        }
        let n = n.normalize();
        for k in 0..4 {
            if n.dot(p.corners[k] - p.corners[0]).abs() > 1e-4 {
                return Err("the palm's quadrilateral is not planar".into());
            }
            let (a, b, c) = (p.corners[k], p.corners[(k + 1) % 4], p.corners[(k + 2) % 4]);
            if (b - a).cross(c - b).dot(n) <= 0.0 {
                return Err("the palm's quadrilateral is not convex (or its corners are out of order)".into());
            }
        }
        let (name, joint, rest) =
            sensor(p.anchor).ok_or_else(|| format!("the palm anchors on sensor {}, which does not exist", p.anchor))?;
        let off = self.palm_anchor_offset(rest);
        if joint.is_some() || off > 0.5 * p.radius {
            return Err(format!(
                "the palm's anchor {name} is {:.1} mm from its quadrilateral; it must be a palm sensor within half the palm's radius",
                off * 1e3
            ));
        }
        Ok(())
    }

    /// How far a point (hand frame) is from the palm's quadrilateral.
    pub fn palm_anchor_offset(&self, p: Vec3) -> f32 {
        let q = self.palm.corners.map(glam::Vec3A::from);
        crate::mesh::segment::point_quad(p.into(), &q).0.sqrt()
    }

    /// Every primitive placed by a pose (hand frame) and the wrist (`to_object`).
    pub fn place(&self, pose: &Pose, to_object: &Affine3A) -> [Primitive; PRIMITIVE_COUNT] {
        let t = |p: Vec3| to_object.transform_point3(p);
        std::array::from_fn(|i| {
            if i < JOINT_COUNT {
                let c = &self.capsules[i];
                let [a, b] = segment_of(pose, i);
                Primitive {
                    core: Core::Segment([t(a), t(b)]),
                    radius: c.radius,
                    anchor: c.anchor,
                }
            } else {
                Primitive {
                    core: Core::Quad(self.palm.corners.map(t)),
                    radius: self.palm.radius,
                    anchor: self.palm.anchor,
                }
            }
        })
    }

    /// The mirror image across the hand frame's x-z plane (a left hand from a right
    /// one): corners flip y and reverse their order to stay convex in order.
    pub fn mirrored(&self) -> Collision {
        let mut out = self.clone();
        let c = self.palm.corners.map(|v| Vec3::new(v.x, -v.y, v.z));
        out.palm.corners = [c[3], c[2], c[1], c[0]];
        out
    }
}

/// Joint `j`'s segment in a pose: from the joint to the next joint of its digit, or
/// to the digit's tip.
pub fn segment_of(pose: &Pose, j: usize) -> [Vec3; 2] {
    let b = if j % 3 == 2 {
        pose.tips[j / 3]
    } else {
        pose.positions[j + 1]
    };
    [pose.positions[j], b]
}

pub(crate) fn point_segment_distance(p: Vec3, a: Vec3, b: Vec3) -> f32 {
    let ab = b - a;
    let t = ((p - a).dot(ab) / ab.length_squared().max(1e-20)).clamp(0.0, 1.0);
    (p - (a + t * ab)).length()
}
