//! MANO's canonical frame, the one place graspforge turns vectors into it and back.
//! MANO's right hand has its fingers along +x, its palm facing +y and its thumb towards
//! +z; graspforge's hand frame has the fingers along +x, the thumb towards +y and the
//! back of the hand towards +z (the palm faces -z). A vector `(a, b, c)` in MANO's
//! frame is `(a, c, -b)` in the hand frame. Rotation vectors (MANO's axis-angle pose
//! numbers) turn the same way: the map is a rotation.

use glam::Mat3;

/// A MANO-frame vector in the hand frame.
#[inline]
pub fn from_mano_frame(v: [f64; 3]) -> [f64; 3] {
    [v[0], v[2], -v[1]]
}

/// A hand-frame vector in MANO's frame (the inverse of [`from_mano_frame`]).
#[inline]
pub fn to_mano_frame(v: [f64; 3]) -> [f64; 3] {
    [v[0], -v[2], v[1]]
}

/// The rotation taking MANO-frame coordinates to hand-frame coordinates.
///
/// ```
/// use graspforge::hand::mano::{mano_to_hand, from_mano_frame};
/// let v = glam::Vec3::new(0.1, 0.2, 0.3);
/// let w = from_mano_frame([0.1, 0.2, 0.3]);
/// assert!((mano_to_hand() * v - glam::Vec3::new(w[0] as f32, w[1] as f32, w[2] as f32)).length() < 1e-7);
/// ```
pub fn mano_to_hand() -> Mat3 {
    Mat3::from_cols(glam::Vec3::X, glam::Vec3::NEG_Z, glam::Vec3::Y)
}
