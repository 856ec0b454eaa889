//! A rigged hand's own skin as the surface that touches the object: the skin a user
//! sees (posed by linear blend skinning, as glTF viewers and Blender pose it) must not
//! sink into the object, and it is the skin that touches.
//!
//! The search and the closing run on the hand's collision primitives, fitted to the
//! skin but only an approximation of it. A grasp about to be kept is then settled on
//! the skin itself ([`settle`]): wherever the posed skin reaches deeper than the
//! penetration allowance, the digit that carries that skin opens along its synergy (or,
//! for the palm's skin, or where opening would leave the model's natural postures, the
//! wrist backs away); then each digit whose skin touches nothing closes along its
//! synergy until its skin does, never stepping out of the natural postures. The skin's
//! reading ([`SkinReading`]: its deepest point, its contacts by opposition group,
//! their force closure) decides whether the grasp is sound and in force closure; the
//! primitives' own force closure only orders which grasps settle first.
//!
//! The skin is read by [`crate::eval::skin`]; a step that moves one digit re-reads
//! only the skin that digit moves.

use glam::Vec3;

use super::close::Synergy;
pub use crate::eval::skin::{SkinProbe, SkinReading, TOUCH_M, Touch};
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
    // A touch of the whole skin, or with `digit`, of the skin it moves (the rest as in
    // `since`).
    let touch = |p: &Posture, w: &WristPose, since: Option<(&Touch, usize)>| {
        let t = probe.touch(surface, hand, p, w, config, since);
        let reading = probe.reading(&t).0;
        (t, reading)
    };
    let (mut now, mut reading) = touch(&p, &w, None);
    // 1. Out of the object: open the digit that carries the deepest skin, or back the
    //    wrist away for the palm's.
    for _ in 0..MAX_STEPS {
        if !config.penetrates(reading.depth_m) {
            break;
        }
        let mut opened = None;
        if let Some(Some(d)) = reading.deepest {
            let mut next = p;
            if synergy.extend(hand, &mut next, d, 0.05) && natural(&p, &next) {
                opened = Some((next, d));
            }
        }
        (now, reading) = match opened {
            Some((next, d)) => {
                p = next;
                touch(&p, &w, Some((&now, d)))
            }
            None => {
                // The palm's skin, or a digit open already or whose opening would leave
                // the natural postures: the wrist has to give.
                let back = match reading.deepest {
                    Some(None) => (reading.depth_m - 0.5 * config.penetration_allowance_m).max(1e-4),
                    _ => reading.depth_m,
                };
                w.translation += w.matrix().transform_vector3(Vec3::Z).normalize_or_zero() * back;
                touch(&p, &w, None)
            }
        };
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
            let trial = touch(&next, &w, Some((&now, d)));
            if config.penetrates(trial.1.depth_m) {
                step *= 0.5;
                continue;
            }
            p = next;
            (now, reading) = trial;
        }
    }
    // The force closure of where it settled (the loops above need only the touch).
    let reading = probe.reading_with_epsilon(&now, extent, config);
    (p, w, reading)
}
