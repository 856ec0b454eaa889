//! The search space: intrinsic parameters (the grasp-space coordinates) and extrinsic
//! ones (the wrist pose), every one normalised to [0, 1]. Any extrinsic parameter may
//! be fixed by the user and then leaves the search.
//!
//! The automatic wrist pose: a target point in the object's bounds (or the area of
//! interest) gives the approach point, its closest point on the surface (on the part
//! inside the area of interest when there is one); the palm faces it along the
//! surface normal tilted by up to 30 degrees about two tangent axes, at a stand-off,
//! turned by a roll angle about the approach direction (a left hand's roll and second
//! tilt turn the other way, so that the same parameters give the mirror image of a
//! right hand's wrist on the mirrored object).

use glam::{Mat3, Vec3};

use crate::hand::{Hand, Side, WristPose};
use crate::mesh::{AreaOfInterest, Surface};
use crate::space::GraspSpace;

/// How far the search reaches along each grasp-space axis, in standard deviations.
pub const COORD_SIGMAS: f64 = 3.0;
/// Largest tilt of the approach from the surface normal.
pub const MAX_TILT_DEG: f32 = 30.0;

/// Extrinsic parameters the user fixed.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Fixed {
    /// The approach point's target (its closest surface point is approached).
    pub approach: Option<Vec3>,
    /// Palm-centre distance from the approach point, metres.
    pub standoff: Option<f32>,
    /// Roll about the approach direction, radians.
    pub roll: Option<f32>,
    /// No tilt: the palm faces along the surface normal.
    pub no_tilt: bool,
}

pub struct SearchSpace<'a> {
    pub hand: &'a Hand,
    pub space: &'a GraspSpace,
    /// Where approach points are taken from: the object, or its part in the AOI.
    pub approach_surface: &'a Surface,
    pub fixed: Fixed,
    /// Box of target points.
    lo: Vec3,
    hi: Vec3,
    palm_radius: f32,
}

impl<'a> SearchSpace<'a> {
    pub fn new(
        hand: &'a Hand,
        space: &'a GraspSpace,
        approach_surface: &'a Surface,
        aoi: Option<&AreaOfInterest>,
        fixed: Fixed,
    ) -> SearchSpace<'a> {
        let (lo, hi) = match aoi {
            Some(a) => (a.center - Vec3::splat(a.radius), a.center + Vec3::splat(a.radius)),
            None => {
                let (lo, hi) = approach_surface.mesh.bounds().expect("a loaded mesh has vertices");
                let pad = 0.05 * (hi - lo);
                (lo - pad, hi + pad)
            }
        };
        let palm_radius = hand
            .sensors
            .iter()
            .find(|s| s.name == "palm_center")
            .map_or(0.01, |s| s.radius);
        SearchSpace {
            hand,
            space,
            approach_surface,
            fixed,
            lo,
            hi,
            palm_radius,
        }
    }

    /// Parameters searched.
    pub fn dims(&self) -> usize {
        let f = &self.fixed;
        self.space.dims()
            + if f.approach.is_none() { 3 } else { 0 }
            + if f.no_tilt { 0 } else { 2 }
            + f.roll.is_none() as usize
            + f.standoff.is_none() as usize
    }

    /// The grasp-space coordinates and wrist pose of a normalised point.
    pub fn decode(&self, x: &[f64]) -> (Vec<f32>, WristPose) {
        let mut it = x.iter().copied();
        let mut next = || it.next().unwrap_or(0.5);
        let coords: Vec<f32> = self
            .space
            .pca
            .variances
            .iter()
            .map(|v| ((2.0 * next() - 1.0) * COORD_SIGMAS * v.sqrt()) as f32)
            .collect();
        let target = match self.fixed.approach {
            Some(p) => p,
            None => {
                let t = Vec3::new(next() as f32, next() as f32, next() as f32);
                self.lo + t * (self.hi - self.lo)
            }
        };
        let c = self.approach_surface.closest_point(target);
        let n = if c.normal.length_squared() > 0.5 {
            c.normal
        } else {
            Vec3::Z
        };
        let dir = if self.fixed.no_tilt {
            n
        } else {
            let t1 = n.any_orthonormal_vector();
            let t2 = n.cross(t1);
            let (a, b) = (
                ((2.0 * next() - 1.0) as f32) * MAX_TILT_DEG.to_radians(),
                ((2.0 * next() - 1.0) as f32) * MAX_TILT_DEG.to_radians(),
            );
            // On the mirrored object the tangents mirror as t1 -> -M t1, t2 -> M t2, so
            // the same tilt of a left hand turns the other way about t2.
            let b = match self.hand.side {
                Side::Right => b,
                Side::Left => -b,
            };
            (Mat3::from_axis_angle(t1, a) * Mat3::from_axis_angle(t2, b) * n).normalize()
        };
        let roll = self
            .fixed
            .roll
            .unwrap_or_else(|| (next() as f32) * std::f32::consts::TAU);
        // A left hand turns the other way: the same roll gives the mirror image of the
        // right hand's wrist (a reflection reverses the sense of a rotation).
        let roll = match self.hand.side {
            Side::Right => roll,
            Side::Left => -roll,
        };
        let standoff = self
            .fixed
            .standoff
            .unwrap_or_else(|| self.palm_radius - 0.005 + (next() as f32) * 0.035);
        let (palm, facing) = self.hand.palm();
        (
            coords,
            WristPose::facing(palm, facing, c.point + dir * standoff, -dir, roll),
        )
    }
}
