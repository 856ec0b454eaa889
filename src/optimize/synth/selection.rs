//! The pool of closed grasps, one [`Candidate`] row each, and choosing from it: which
//! are sound, in force closure, meet the requirement; their ranking; the best distinct.

use super::types::*;
use crate::hand::WristPose;
use crate::metric::MetricConfig;
use crate::metric::epsilon::STABLE_EPSILON;
use crate::optimize::distinct::best_distinct;

/// A pooled grasp: closed and scored on the full object (on a rig, later settled on
/// its skin, and perhaps hold-tested), ready for selection; a kept one is its grasp.
pub(super) struct Candidate {
    pub(super) grasp: Synthesized,
    /// A contact lies outside the area of interest: never kept.
    pub(super) outside_aoi: bool,
}

/// Every grasp closed so far, with what selection needs to know of the synthesis.
pub(super) struct Pool {
    pub(super) rows: Vec<Candidate>,
    pub(super) config: MetricConfig,
    /// A rigged hand: grasps are settled on its skin before they are kept.
    pub(super) rig: bool,
}

impl Pool {
    /// Whether row `i` is a rig's grasp not yet settled on its skin.
    pub(super) fn unsettled(&self, i: usize) -> bool {
        self.rig && self.rows[i].grasp.skin.is_none()
    }
}

/// Whether pooled grasp `i` is sound ([`is_sound`]).
pub(super) fn sound(pool: &Pool, i: usize) -> bool {
    let g = &pool.rows[i].grasp;
    if pool.unsettled(i) {
        // Not settled on the skin yet: the primitives only approximate it (their
        // depth is not the skin's), so a natural grasp whose sensors touch as a sound
        // one's do may settle into one.
        let m = &g.metric;
        return m.feasibility == 0.0
            && m.contacts >= crate::metric::MIN_CONTACTS
            && m.contact_groups >= crate::metric::MIN_CONTACT_GROUPS;
    }
    g.is_sound(&pool.config)
}

/// Whether pooled grasp `i` meets `require`; one whose hold test has not run yet may.
pub(super) fn meets(pool: &Pool, i: usize, require: Require) -> bool {
    sound(pool, i)
        && match require {
            Require::Sound => true,
            Require::ForceClosure => in_force_closure(pool, i),
            Require::Hold => in_force_closure(pool, i) && pool.rows[i].grasp.held != Some(false),
        }
}

/// Whether pooled grasp `i` is in force closure; with a rigged hand not yet settled on
/// its skin, it may be: the skin's contacts decide (the primitives' sensors are a few
/// of them).
pub(super) fn in_force_closure(pool: &Pool, i: usize) -> bool {
    pool.unsettled(i) || pool.rows[i].grasp.epsilon > 0.0
}

/// Whether pooled grasp `i` is stable ([`STABLE_EPSILON`]); a rig's grasp not yet
/// settled on its skin may be (the skin's contacts decide).
pub(super) fn stable(pool: &Pool, i: usize) -> bool {
    pool.unsettled(i) || pool.rows[i].grasp.epsilon >= STABLE_EPSILON
}

/// The ranking value of every pooled grasp: M; sound grasps in force closure first
/// (the stable ones before the others), then the other sound ones, then the unsound
/// ones; infinite (never chosen) for
/// those that fall short of `require` unless they are kept, and for those with a
/// contact outside the area of interest.
pub(super) fn ranking(pool: &Pool, require: Require, keep_unsound: bool) -> Vec<f64> {
    (0..pool.rows.len())
        .map(|i| {
            let g = &pool.rows[i].grasp;
            let total = g.metric.total as f64;
            let value = match (sound(pool, i), in_force_closure(pool, i)) {
                (true, true) if g.held == Some(false) => total + NO_HOLD,
                (true, true) if pool.unsettled(i) && !(g.epsilon > 0.0) => total + UNSETTLED_NO_FORCE_CLOSURE,
                (true, true) if !stable(pool, i) => total + UNSTABLE,
                (true, true) => total,
                (true, false) => total + NO_FORCE_CLOSURE,
                (false, _) => total + UNSOUND,
            };
            if pool.rows[i].outside_aoi || !(keep_unsound || meets(pool, i, require)) {
                f64::INFINITY
            } else {
                value
            }
        })
        .collect()
}

/// The best distinct grasps of the pool, by [`ranking`], at most `n`.
pub(super) fn select(pool: &Pool, require: Require, keep_unsound: bool, sigmas: &[f64], n: usize) -> Vec<usize> {
    let values = ranking(pool, require, keep_unsound);
    let identities: Vec<(Vec<f32>, WristPose)> = pool
        .rows
        .iter()
        .map(|r| (r.grasp.coords.clone(), r.grasp.wrist))
        .collect();
    best_distinct(&values, &identities, sigmas, n)
        .into_iter()
        .filter(|&i| values[i].is_finite())
        .collect()
}
