//! Postures: 45 numbers, one exponential map (axis x angle, radians) per joint, in
//! MANO's joint order. Each rotates its joint in the parent's frame, about the
//! joint's rest position; the zero posture is the hand file's rest pose.

use glam::{Mat3, Vec3};

/// Joints in a posture.
pub const JOINT_COUNT: usize = 15;

/// Numbers in a posture: 15 joints x 3.
pub const POSTURE_LEN: usize = JOINT_COUNT * 3;

/// A hand posture: `posture[3 * j..3 * j + 3]` is joint `j`'s exponential map.
pub type Posture = [f32; POSTURE_LEN];

/// Below this angle (radians) the rotation uses its second-order Taylor series, which
/// is exact to f32 precision there and avoids dividing by the angle.
pub const SMALL_ANGLE: f32 = 1e-4;

/// Joint `j`'s exponential map.
#[inline]
pub fn joint(posture: &Posture, j: usize) -> Vec3 {
    Vec3::new(posture[3 * j], posture[3 * j + 1], posture[3 * j + 2])
}

/// The rotation of an exponential map (Rodrigues' formula).
///
/// ```
/// use glam::Vec3;
/// use graspforge::hand::posture::exp_map;
/// let r = exp_map(Vec3::new(0.0, std::f32::consts::FRAC_PI_2, 0.0));
/// // A quarter turn about +y takes +x to -z.
/// assert!((r * Vec3::X - Vec3::NEG_Z).length() < 1e-6);
/// ```
#[inline]
pub fn exp_map(v: Vec3) -> Mat3 {
    let theta2 = v.length_squared();
    let theta = theta2.sqrt();
    // R = I + a [v]x + b [v]x^2 with a = sin t / t, b = (1 - cos t) / t^2.
    let (a, b) = if theta < SMALL_ANGLE {
        (1.0 - theta2 / 6.0, 0.5 - theta2 / 24.0)
    } else {
        (theta.sin() / theta, (1.0 - theta.cos()) / theta2)
    };
    let k = Mat3::from_cols(
        Vec3::new(0.0, v.z, -v.y),
        Vec3::new(-v.z, 0.0, v.x),
        Vec3::new(v.y, -v.x, 0.0),
    );
    Mat3::IDENTITY + k * a + (k * k) * b
}

/// The exponential map of a rotation, angle in `[0, pi]`.
pub fn log_map(r: Mat3) -> Vec3 {
    let q = glam::Quat::from_mat3(&r).normalize();
    let q = if q.w < 0.0 { -q } else { q };
    let (axis, angle) = q.to_axis_angle();
    if angle.is_finite() && axis.is_finite() {
        axis * angle
    } else {
        Vec3::ZERO
    }
}

/// The posture of the mirrored hand that mirrors `posture`: reflecting the hand
/// across its x-z plane (y negated) turns each joint's exponential map `(x, y, z)`
/// into `(-x, y, -z)`.
pub fn mirror(posture: &Posture) -> Posture {
    let mut out = *posture;
    for j in 0..JOINT_COUNT {
        out[3 * j] = -posture[3 * j];
        out[3 * j + 2] = -posture[3 * j + 2];
    }
    out
}
