//! MANO's canonical frames, the one place graspforge turns vectors into them and back.
//!
//! MANO's right hand (its template, `flat_hand_mean=True`) has its fingers along -x,
//! its thumb towards +z and its palm facing -y: the mean shape's wrist joint sits at
//! x ≈ +0.096 m and the fingertips at negative x, the index at +z and the little
//! finger at -z, and every finger flexes by a positive rotation about +z. MANO's left
//! hand is the right one mirrored across MANO's y-z plane (x negated: its fingers
//! along +x, thumb still towards +z, palm still -y; a right pose's axis-angle
//! `(x, y, z)` is the mirrored left pose `(x, -y, -z)`, and the left model's
//! `shapedirs` x column is the right one negated, the known smplx fix).
//!
//! graspforge's right hand frame has the fingers along +x, the thumb towards +y and
//! the back of the hand towards +z (the palm faces -z); its left hand is the mirror
//! image across the hand frame's x-z plane (thumb towards -y, palm still -z). So:
//! - right: a vector `(a, b, c)` in MANO's frame is `(-a, c, b)` in the hand frame;
//! - left: a vector `(a, b, c)` in MANO's left frame is `(a, -c, b)` in the left
//!   hand frame (mirror into MANO's right frame, turn, mirror into the left hand).
//!
//! Both maps are rotations, so rotation vectors (MANO's axis-angle pose numbers) turn
//! the same way as positions.

use glam::{Mat3, Vec3};

use super::Side;

/// The rotation taking MANO-frame coordinates of `side`'s model to hand-frame
/// coordinates of the hand of that side.
///
/// ```
/// use graspforge::hand::Side;
/// use graspforge::hand::mano::{mano_to_hand, from_mano_frame};
/// for side in [Side::Right, Side::Left] {
///     let v = glam::Vec3::new(0.1, 0.2, 0.3);
///     let w = from_mano_frame(side, [0.1, 0.2, 0.3]);
///     assert!((mano_to_hand(side) * v - glam::Vec3::new(w[0] as f32, w[1] as f32, w[2] as f32)).length() < 1e-7);
///     assert!((mano_to_hand(side).determinant() - 1.0).abs() < 1e-6);
/// }
/// // The fingers: MANO's -x (right) and +x (left) are the hand frame's +x.
/// assert_eq!(mano_to_hand(Side::Right) * glam::Vec3::NEG_X, glam::Vec3::X);
/// assert_eq!(mano_to_hand(Side::Left) * glam::Vec3::X, glam::Vec3::X);
/// ```
pub fn mano_to_hand(side: Side) -> Mat3 {
    match side {
        Side::Right => Mat3::from_cols(Vec3::NEG_X, Vec3::Z, Vec3::Y),
        Side::Left => Mat3::from_cols(Vec3::X, Vec3::Z, Vec3::NEG_Y),
    }
}

/// A vector in the MANO frame of `side`'s model, in the hand frame of that side.
#[inline]
pub fn from_mano_frame(side: Side, v: [f64; 3]) -> [f64; 3] {
    match side {
        Side::Right => [-v[0], v[2], v[1]],
        Side::Left => [v[0], -v[2], v[1]],
    }
}

/// A hand-frame vector of `side`'s hand in the MANO frame of that side's model (the
/// inverse of [`from_mano_frame`]).
#[inline]
pub fn to_mano_frame(side: Side, v: [f64; 3]) -> [f64; 3] {
    match side {
        Side::Right => [-v[0], v[2], v[1]],
        Side::Left => [v[0], v[2], -v[1]],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_maps_are_inverse_rotations_and_the_left_one_mirrors_the_right() {
        let v = [0.3, -0.7, 1.1];
        for side in [Side::Right, Side::Left] {
            let back = from_mano_frame(side, to_mano_frame(side, v));
            assert!(back.iter().zip(v).all(|(a, b)| (a - b).abs() < 1e-12));
        }
        // Mirror into MANO's right frame (x), turn, mirror into the left hand (y).
        let mirrored_mano = [-v[0], v[1], v[2]];
        let right = from_mano_frame(Side::Right, mirrored_mano);
        let left = from_mano_frame(Side::Left, v);
        assert_eq!(left, [right[0], -right[1], right[2]]);
    }
}
