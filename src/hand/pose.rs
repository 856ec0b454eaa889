//! A posed hand as plain data: what forward kinematics gives.

use glam::{Mat3, Vec3};

use super::posture::JOINT_COUNT;

/// A posed hand in its own frame: each joint's position and global rotation, and the
/// digit tips.
#[derive(Clone, Debug, PartialEq)]
pub struct Pose {
    pub positions: [Vec3; JOINT_COUNT],
    pub rotations: [Mat3; JOINT_COUNT],
    pub tips: [Vec3; 5],
}
