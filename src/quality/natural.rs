//! How human a set of postures is, against a reference set of human grasps (MANO
//! pose CSV, e.g. YCB-Affordance's annotations): every measure on joint rotations, so
//! independent of the hands' shapes.
//!
//! - the **distance** of two postures: the mean over the 15 joints of the geodesic
//!   angle between their rotations (degrees);
//! - per posture, `human_nn_deg`: its distance to the nearest reference posture;
//! - **precision**: the share of the postures inside some reference posture's 3-NN
//!   ball (the distance from that reference posture to its third nearest other
//!   reference posture); **recall**: the share of the reference inside some posture's
//!   3-NN ball among the postures (Kynkäänniemi et al., *Improved precision and recall
//!   metric for assessing generative models*, NeurIPS 2019);
//! - the **joint profile** error: the mean over joints of |the postures' mean rotation
//!   angle - the reference's| (degrees; angles only, so independent of axis
//!   conventions).
//!
//! Postures of a left hand are compared as the right hand's mirror image (each joint's
//! rotation `(x, y, z)` read as `(-x, y, -z)`), the reference being right hands.

use std::path::Path;

use glam::{Quat, Vec3};
use serde::Serialize;

use crate::hand::{JOINT_COUNT, Posture, Side};
use crate::space::import::{ImportError, mano};

/// The neighbours whose distance sets a ball's radius.
pub const K: usize = 3;

/// Reference postures, with what the measures need of them precomputed.
pub struct Reference {
    rotations: Vec<[Quat; JOINT_COUNT]>,
    /// Each posture's distance to its K-th nearest other reference posture.
    radii: Vec<f32>,
    mean_angles_deg: [f32; JOINT_COUNT],
}

fn rotations(p: &Posture) -> [Quat; JOINT_COUNT] {
    std::array::from_fn(|j| Quat::from_scaled_axis(Vec3::new(p[3 * j], p[3 * j + 1], p[3 * j + 2])))
}

/// A posture of a hand of `side` as a right hand's.
pub fn as_right(p: &Posture, side: Side) -> Posture {
    let mut out = *p;
    if side == Side::Left {
        for j in 0..JOINT_COUNT {
            out[3 * j] = -p[3 * j];
            out[3 * j + 2] = -p[3 * j + 2];
        }
    }
    out
}

/// A rotation's angle (radians), well conditioned near 0.
fn angle(q: Quat) -> f32 {
    2.0 * Vec3::new(q.x, q.y, q.z).length().atan2(q.w.abs())
}

/// The distance of two postures' rotations (see the module docs), degrees.
pub fn distance_deg(a: &[Quat; JOINT_COUNT], b: &[Quat; JOINT_COUNT]) -> f32 {
    let sum: f32 = a.iter().zip(b).map(|(x, y)| angle(x.conjugate() * *y)).sum();
    (sum / JOINT_COUNT as f32).to_degrees()
}

fn mean_angles_deg(all: &[[Quat; JOINT_COUNT]]) -> [f32; JOINT_COUNT] {
    let n = all.len().max(1) as f32;
    std::array::from_fn(|j| all.iter().map(|r| angle(r[j]).to_degrees()).sum::<f32>() / n)
}

/// Each set member's distance to its K-th nearest other member (infinite for a set
/// of K members or fewer).
fn kth_radii(all: &[[Quat; JOINT_COUNT]]) -> Vec<f32> {
    use rayon::prelude::*;
    all.par_iter()
        .enumerate()
        .map(|(i, a)| {
            let mut d: Vec<f32> = all
                .iter()
                .enumerate()
                .filter(|&(k, _)| k != i)
                .map(|(_, b)| distance_deg(a, b))
                .collect();
            if d.len() < K {
                return f32::INFINITY;
            }
            d.select_nth_unstable_by(K - 1, f32::total_cmp);
            d[K - 1]
        })
        .collect()
}

impl Reference {
    /// Right-hand postures.
    pub fn new(postures: &[Posture]) -> Reference {
        let rotations: Vec<_> = postures.iter().map(rotations).collect();
        Reference {
            radii: kth_radii(&rotations),
            mean_angles_deg: mean_angles_deg(&rotations),
            rotations,
        }
    }

    /// A MANO pose CSV (the layout `train --format mano` reads); at least K + 1 rows.
    pub fn load(path: &Path) -> Result<Reference, ImportError> {
        let d = mano::read(path, None, crate::hand::Side::Right)?;
        if d.postures.len() <= K {
            return Err(ImportError::File {
                path: path.to_path_buf(),
                message: format!(
                    "{} postures, and a reference needs more than {K} (its 3-NN balls)",
                    d.postures.len()
                ),
            });
        }
        Ok(Reference::new(&d.postures))
    }

    pub fn len(&self) -> usize {
        self.rotations.len()
    }

    pub fn is_empty(&self) -> bool {
        self.rotations.is_empty()
    }

    /// A right-hand posture's distance to its nearest reference posture, degrees.
    pub fn nearest_deg(&self, p: &Posture) -> f32 {
        let r = rotations(p);
        self.rotations
            .iter()
            .map(|q| distance_deg(&r, q))
            .fold(f32::INFINITY, f32::min)
    }
}

/// A set's naturalness against a reference (see the module docs).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Naturalness {
    pub postures: usize,
    pub reference_postures: usize,
    /// Per posture, its distance to the nearest reference posture (degrees).
    pub human_nn_deg: Vec<f32>,
    pub human_nn_deg_median: f32,
    pub precision: f64,
    /// `None` for a set of K postures or fewer (no 3-NN balls).
    pub recall: Option<f64>,
    pub profile_deg: f32,
    /// Per joint (MANO order), the mean rotation angle of the set and of the
    /// reference (degrees).
    pub mean_angle_deg: [f32; JOINT_COUNT],
    pub reference_mean_angle_deg: [f32; JOINT_COUNT],
}

/// The naturalness of right-hand `postures` (see [`as_right`]) against `reference`.
pub fn naturalness(reference: &Reference, postures: &[Posture]) -> Naturalness {
    use rayon::prelude::*;
    let ours: Vec<_> = postures.iter().map(rotations).collect();
    // Distances, ours x reference.
    let d: Vec<Vec<f32>> = ours
        .par_iter()
        .map(|a| reference.rotations.iter().map(|b| distance_deg(a, b)).collect())
        .collect();
    let human_nn_deg: Vec<f32> = d
        .iter()
        .map(|row| row.iter().copied().fold(f32::INFINITY, f32::min))
        .collect();
    let n = ours.len().max(1) as f64;
    let precision = d
        .iter()
        .filter(|row| row.iter().zip(&reference.radii).any(|(x, r)| x <= r))
        .count() as f64
        / n;
    let recall = (ours.len() > K).then(|| {
        let radii = kth_radii(&ours);
        (0..reference.len())
            .filter(|&k| d.iter().zip(&radii).any(|(row, r)| row[k] <= *r))
            .count() as f64
            / reference.len() as f64
    });
    let mean_angle_deg = mean_angles_deg(&ours);
    let profile_deg = mean_angle_deg
        .iter()
        .zip(&reference.mean_angles_deg)
        .map(|(a, b)| (a - b).abs())
        .sum::<f32>()
        / JOINT_COUNT as f32;
    let mut sorted = human_nn_deg.clone();
    sorted.sort_by(f32::total_cmp);
    let median = match sorted.len() {
        0 => f32::NAN,
        n if n % 2 == 1 => sorted[n / 2],
        n => 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]),
    };
    Naturalness {
        postures: ours.len(),
        reference_postures: reference.len(),
        human_nn_deg,
        human_nn_deg_median: median,
        precision,
        recall,
        profile_deg,
        mean_angle_deg,
        reference_mean_angle_deg: reference.mean_angles_deg,
    }
}
