//! A rigged hand's own skin as the surface that touches the object: the skin a user
//! sees (posed by linear blend skinning, as glTF viewers and Blender pose it) must not
//! sink into the object, and it is the skin that touches.
//!
//! The search and the closing run on the hand's collision primitives, fitted to the
//! skin but only an approximation of it. A grasp about to be kept is then settled on
//! the skin itself ([`settle`]): wherever the posed skin reaches deeper than the
//! penetration allowance, the digit that carries that skin opens along its synergy (or,
//! for the palm's skin, the wrist backs away); then each digit whose skin touches
//! nothing closes along its synergy until its skin does, never stepping out of the
//! model's natural postures. The skin's reading ([`SkinReading`]: its deepest point, its
//! contacts by opposition group, their force closure) decides whether the grasp is
//! sound.
//!
//! The skin is read by [`crate::eval::skin`].

use glam::Vec3;

use super::close::Synergy;
pub use crate::eval::skin::{SkinProbe, SkinReading, TOUCH_M};
use crate::hand::{Hand, Posture, WristPose};
use crate::mesh::Surface;
use crate::mesh::centre::Extent;
use crate::metric::MetricConfig;
use crate::space::GraspSpace;

/// Steps of settling at most (opening, then closing).
pub const MAX_STEPS: usize = 40;

/// Settles a grasp on the skin (see the module docs): the settled posture and wrist,
/// and the skin's reading there. `space` keeps the closing natural.
#[allow(clippy::too_many_arguments)]
pub fn settle(
    surface: &Surface,
    extent: &Extent,
    hand: &Hand,
    probe: &SkinProbe,
    synergy: &Synergy,
    space: Option<&GraspSpace>,
    posture: &Posture,
    wrist: &WristPose,
    config: &MetricConfig,
) -> (Posture, WristPose, SkinReading) {
    let natural = |from: &Posture, to: &Posture| {
        space.is_none_or(|s| s.is_natural(to) || s.full_log_density(to) >= s.full_log_density(from))
    };
    let (mut p, mut w) = (*posture, *wrist);
    let mut reading = probe.read(surface, extent, hand, &p, &w, config);
    // 1. Out of the object: open the digit that carries the deepest skin, or back the
    //    wrist away for the palm's.
    for _ in 0..MAX_STEPS {
        if !config.penetrates(reading.depth_m) {
            break;
        }
        match reading.deepest.flatten() {
            Some(d) => {
                let mut next = p;
                if !synergy.extend(hand, &mut next, d, 0.05) {
                    // Open already: the wrist has to give.
                    w.translation += w.matrix().transform_vector3(Vec3::Z).normalize_or_zero() * reading.depth_m;
                } else {
                    p = next;
                }
            }
            None => {
                let back = reading.depth_m - 0.5 * config.penetration_allowance_m;
                w.translation += w.matrix().transform_vector3(Vec3::Z).normalize_or_zero() * back.max(1e-4);
            }
        }
        reading = probe.read(surface, extent, hand, &p, &w, config);
    }
    // 2. Each digit whose skin touches nothing closes until it does.
    for d in 0..5 {
        let mut step = 0.05f32;
        for _ in 0..MAX_STEPS {
            if reading.digit_gap[d] <= TOUCH_M || step < 0.002 {
                break;
            }
            let mut next = p;
            if !synergy.flex(hand, &mut next, d, step) || !natural(&p, &next) {
                step *= 0.5;
                continue;
            }
            let trial = probe.read(surface, extent, hand, &next, &w, config);
            if config.penetrates(trial.depth_m) {
                step *= 0.5;
                continue;
            }
            p = next;
            reading = trial;
        }
    }
    (p, w, reading)
}
