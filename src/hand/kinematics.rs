//! Forward kinematics: a posture and a wrist pose to joint, tip and sensor positions.

use glam::{Affine3A, Mat3, Vec3};
use serde::{Deserialize, Serialize};

pub use super::pose::Pose;
use super::posture::{self, Posture, exp_map};
use super::{Hand, JOINT_COUNT, Sensor};

/// Where the hand is: the hand frame in the object's frame. `rotation` is an
/// exponential map (axis x angle, radians), `translation` the wrist joint centre in
/// metres: `p_object = R(rotation) p_hand + translation`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WristPose {
    pub rotation: Vec3,
    pub translation: Vec3,
}

impl WristPose {
    pub fn matrix(&self) -> Affine3A {
        Affine3A::from_mat3_translation(exp_map(self.rotation), self.translation)
    }

    /// The pose that puts the hand-frame point `anchor` at `target` with the hand's
    /// `facing` direction (hand frame, e.g. the palm normal -z) pointing along
    /// `direction` (object frame), turned by `roll` radians about that direction.
    ///
    /// ```
    /// use glam::Vec3;
    /// use graspforge::hand::WristPose;
    /// let w = WristPose::facing(Vec3::new(0.0, 0.0, 0.05), Vec3::NEG_Z, Vec3::new(1.0, 2.0, 3.0), Vec3::X, 0.3);
    /// let m = w.matrix();
    /// assert!((m.transform_point3(Vec3::new(0.0, 0.0, 0.05)) - Vec3::new(1.0, 2.0, 3.0)).length() < 1e-5);
    /// assert!((m.transform_vector3(Vec3::NEG_Z) - Vec3::X).length() < 1e-5);
    /// ```
    pub fn facing(anchor: Vec3, facing: Vec3, target: Vec3, direction: Vec3, roll: f32) -> WristPose {
        let align = glam::Quat::from_rotation_arc(facing.normalize(), direction.normalize());
        let spin = glam::Quat::from_axis_angle(direction.normalize(), roll);
        let r = Mat3::from_quat((spin * align).normalize());
        let rotation = posture::log_map(r);
        // Recompute from the stored exponential map so that the anchor lands exactly.
        let r = exp_map(rotation);
        WristPose {
            rotation,
            translation: target - r * anchor,
        }
    }
}

impl Hand {
    /// Forward kinematics in the hand frame. Each joint turns about its rest position
    /// in its parent's frame: `R_j = R_parent exp(r_j)`,
    /// `p_j = p_parent + R_parent (rest_j - rest_parent)`; a digit's first joint hangs
    /// from the wrist (the hand frame).
    ///
    /// ```
    /// use graspforge::hand::{Hand, POSTURE_LEN};
    /// let hand = Hand::default_right();
    /// let pose = hand.forward(&[0.0; POSTURE_LEN]);
    /// assert_eq!(pose.positions[0], hand.joints[0].rest); // zero posture = rest pose
    /// ```
    pub fn forward(&self, posture: &Posture) -> Pose {
        let mut positions = [Vec3::ZERO; JOINT_COUNT];
        let mut rotations = [Mat3::IDENTITY; JOINT_COUNT];
        let mut tips = [Vec3::ZERO; 5];
        for (d, tip) in tips.iter_mut().enumerate() {
            let (mut p, mut r, mut rest) = (Vec3::ZERO, Mat3::IDENTITY, Vec3::ZERO);
            for k in 0..3 {
                let j = 3 * d + k;
                let joint_rest = self.joints[j].rest;
                p += r * (joint_rest - rest);
                r *= exp_map(posture::joint(posture, j));
                rest = joint_rest;
                positions[j] = p;
                rotations[j] = r;
            }
            *tip = p + r * (self.tips[d] - rest);
        }
        Pose {
            positions,
            rotations,
            tips,
        }
    }

    /// Where a sensor's centre is in the hand frame for a pose.
    #[inline]
    pub fn sensor_center(&self, sensor: &Sensor, pose: &Pose) -> Vec3 {
        match sensor.joint {
            None => sensor.rest,
            Some(j) => pose.positions[j] + pose.rotations[j] * (sensor.rest - self.joints[j].rest),
        }
    }

    /// Every sensor's centre in the object's frame.
    pub fn sensor_centers(&self, posture: &Posture, wrist: &WristPose) -> Vec<Vec3> {
        let pose = self.forward(posture);
        let m = wrist.matrix();
        self.sensors
            .iter()
            .map(|s| m.transform_point3(self.sensor_center(s, &pose)))
            .collect()
    }
}
