//! MANO's canonical frame, the one place graspforge turns vectors into it and back.
//! MANO's right hand (its template, `flat_hand_mean=True`) has its fingers along -x,
//! its thumb towards +z and its palm facing -y: the mean shape's wrist joint sits at
//! x ≈ +0.096 m and the fingertips at negative x, the index at +z and the little
//! finger at -z, and every finger flexes by a positive rotation about +z. graspforge's
//! hand frame has the fingers along +x, the thumb towards +y and the back of the hand
//! towards +z (the palm faces -z). A vector `(a, b, c)` in MANO's frame is
//! `(-a, c, b)` in the hand frame. Rotation vectors (MANO's axis-angle pose numbers)
//! turn the same way: the map is a rotation (a half turn about the bisector of the
//! hand frame's y and z).

use glam::Mat3;

/// A MANO-frame vector in the hand frame.
#[inline]
pub fn from_mano_frame(v: [f64; 3]) -> [f64; 3] {
    [-v[0], v[2], v[1]]
}

/// A hand-frame vector in MANO's frame (the inverse of [`from_mano_frame`]; the map
/// is its own inverse).
#[inline]
pub fn to_mano_frame(v: [f64; 3]) -> [f64; 3] {
    [-v[0], v[2], v[1]]
}

/// The rotation taking MANO-frame coordinates to hand-frame coordinates.
///
/// ```
/// use graspforge::hand::mano::{mano_to_hand, from_mano_frame};
/// let v = glam::Vec3::new(0.1, 0.2, 0.3);
/// let w = from_mano_frame([0.1, 0.2, 0.3]);
/// assert!((mano_to_hand() * v - glam::Vec3::new(w[0] as f32, w[1] as f32, w[2] as f32)).length() < 1e-7);
/// assert!((mano_to_hand().determinant() - 1.0).abs() < 1e-6);
/// ```
pub fn mano_to_hand() -> Mat3 {
    Mat3::from_cols(glam::Vec3::NEG_X, glam::Vec3::Z, glam::Vec3::Y)
}
