//! A set's measures: the shares that touch, are in force closure and hold; the mean,
//! median and standard deviation of each grasp's measures; and the set's diversity.

use serde::Serialize;

use super::Quality;
use super::diversity::{Diversity, diversity};

/// Mean, median and (population) standard deviation of a measure over a set.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Stat {
    pub mean: f64,
    pub median: f64,
    pub std: f64,
}

/// The statistics of `v`; `None` when it is empty.
pub fn stat(mut v: Vec<f64>) -> Option<Stat> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    let median = if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    };
    let mean = v.iter().sum::<f64>() / n as f64;
    Some(Stat {
        mean,
        median,
        std: (v.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n as f64).sqrt(),
    })
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SetQuality {
    pub grasps: usize,
    /// The share of grasps in contact.
    pub contact_ratio: f64,
    pub penetration_depth_m: Option<Stat>,
    pub penetration_volume_cm3: Option<Stat>,
    pub epsilon: Option<Stat>,
    /// The share of grasps in force closure.
    pub force_closure: f64,
    /// Each grasp's simulation displacement, the mean over the six directions
    /// (metres).
    pub sim_displacement_m: Option<Stat>,
    /// The share of grasps that hold in all six directions.
    pub hold: f64,
    pub diversity: Option<Diversity>,
}

/// The measures of a set of grasps, from each one's and its posed hand's joint
/// positions ([`super::diversity::joint_positions`]).
pub fn set_quality(grasps: &[Quality], joints: &[Vec<f64>]) -> SetQuality {
    let n = grasps.len().max(1) as f64;
    let share = |f: &dyn Fn(&Quality) -> bool| grasps.iter().filter(|q| f(q)).count() as f64 / n;
    SetQuality {
        grasps: grasps.len(),
        contact_ratio: share(&|q| q.in_contact),
        penetration_depth_m: stat(grasps.iter().map(|q| q.penetration_depth_m as f64).collect()),
        penetration_volume_cm3: stat(grasps.iter().map(|q| q.penetration_volume_cm3).collect()),
        epsilon: stat(grasps.iter().map(|q| q.epsilon).collect()),
        force_closure: share(&|q| q.force_closure),
        sim_displacement_m: stat(
            grasps
                .iter()
                .map(|q| q.sim_displacement_m.iter().map(|&d| d as f64).sum::<f64>() / 6.0)
                .collect(),
        ),
        hold: share(&|q| q.hold),
        diversity: diversity(joints),
    }
}

/// A grasp to measure: its hand, a rigged hand's skin, and its pose.
pub struct Measured<'a> {
    pub hand: &'a crate::hand::Hand,
    pub skin: Option<&'a crate::hand::gltf_hand::SkinnedMesh>,
    pub posture: crate::hand::Posture,
    pub wrist: crate::hand::WristPose,
}

/// A set's measures: each grasp's ([`measure_drawn`]), the set's
/// ([`set_quality`], diversity over the joints), and with a reference of human
/// grasps the naturalness ([`super::natural::naturalness`], left hands mirrored onto the
/// right reference).
#[derive(Clone, Debug, serde::Serialize)]
pub struct SetMeasures {
    pub grasps: Vec<Quality>,
    pub summary: SetQuality,
    pub naturalness: Option<super::natural::Naturalness>,
}

/// Measures every grasp (in parallel) and the set.
pub fn measure_set(
    object: &super::Object<'_>,
    grasps: &[Measured<'_>],
    config: &crate::metric::MetricConfig,
    reference: Option<&super::natural::Reference>,
) -> SetMeasures {
    use rayon::prelude::*;
    let measured: Vec<Quality> = grasps
        .par_iter()
        .map(|g| super::measure_drawn(object, g.hand, g.skin, &g.posture, &g.wrist, config))
        .collect();
    let naturalness = reference.map(|r| {
        let postures: Vec<crate::hand::Posture> = grasps
            .iter()
            .map(|g| super::natural::as_right(&g.posture, g.hand.side))
            .collect();
        super::natural::naturalness(r, &postures)
    });
    let joints: Vec<Vec<f64>> = grasps
        .iter()
        .map(|g| super::diversity::joint_positions(g.hand, &g.posture, &g.wrist))
        .collect();
    SetMeasures {
        summary: set_quality(&measured, &joints),
        grasps: measured,
        naturalness,
    }
}
