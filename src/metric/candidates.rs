//! Seeded random grasp candidates near an object: for tests, benchmarks and parity
//! checks. Each faces a random surface point with the palm at a stand-off of up to
//! 3 cm, turned by a random roll, the fingers half-closed at random within their
//! ranges of motion.

use glam::Vec3;
use rand::Rng;

use crate::hand::{Hand, JOINT_COUNT, POSTURE_LEN, Posture, WristPose};
use crate::mesh::{Surface, sample};

/// A posture and a wrist pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Candidate {
    pub posture: Posture,
    pub wrist: WristPose,
}

/// A random posture inside the ranges of motion (which contain zero, so scaling a
/// component towards zero keeps it inside): flexion only forwards, up to 80% of its
/// range, abduction and twist damped.
pub fn random_posture(hand: &Hand, rng: &mut impl Rng) -> Posture {
    let mut p = [0.0; POSTURE_LEN];
    for j in 0..JOINT_COUNT {
        let joint = &hand.joints[j];
        let g = &joint.range;
        let mut pick = |[lo, hi]: [f32; 2]| rng.random_range(lo.to_radians()..=hi.to_radians());
        let r = joint.axes.flexion * pick([0.0f32.max(g.flexion[0]), g.flexion[1]]) * 0.8
            + joint.axes.abduction * pick(g.abduction) * 0.5
            + joint.axes.twist * pick(g.twist) * 0.3;
        p[3 * j..3 * j + 3].copy_from_slice(&r.to_array());
    }
    p
}

/// `n` candidates around `surface`.
pub fn random_candidates(surface: &Surface, hand: &Hand, n: usize, rng: &mut impl Rng) -> Vec<Candidate> {
    let (palm, facing) = hand.palm();
    let radius = hand
        .sensors
        .iter()
        .find(|s| s.name == "palm_center")
        .map(|s| s.radius)
        .unwrap_or(0.01);
    sample::surface_points(&surface.mesh, n, rng)
        .into_iter()
        .map(|s| {
            let standoff = radius + rng.random_range(0.0..0.03f32);
            let roll = rng.random_range(0.0..std::f32::consts::TAU);
            let target = s.point + s.normal * standoff;
            Candidate {
                posture: random_posture(hand, rng),
                wrist: WristPose::facing(palm, facing, target, -s.normal, roll),
            }
        })
        .collect()
}

/// The point a palm-centred candidate aims at, for checks.
pub fn palm_target(hand: &Hand, c: &Candidate) -> Vec3 {
    c.wrist.matrix().transform_point3(hand.palm().0)
}
