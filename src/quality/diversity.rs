//! The diversity of a set of grasps, by the GraspTTA/GRAB protocol: k-means with 20
//! clusters over the posed hands' 21 joint positions (the wrist, the 15 joints and the
//! 5 fingertips, in the object frame; 63 numbers per grasp), then
//! - `entropy`: of the share of grasps in each cluster, in nats (ln 20 = 3.00 when
//!   every cluster holds as many);
//! - `cluster_size_cm`: the mean distance (63-D, in centimetres) of a grasp to its
//!   cluster's centre.
//!
//! k-means++ seeding from a fixed seed ([`SEED`]), then Lloyd's iterations until no
//! grasp changes cluster (at most [`MAX_ITERATIONS`]); with fewer grasps than
//! clusters, every grasp is its own cluster.

use glam::Vec3;
use rand::{Rng, SeedableRng};
use serde::Serialize;

use crate::hand::{Hand, Posture, WristPose};

pub const CLUSTERS: usize = 20;
pub const SEED: u64 = 0;
pub const MAX_ITERATIONS: usize = 100;

#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Diversity {
    pub entropy: f64,
    pub cluster_size_cm: f64,
    pub clusters: usize,
}

/// The 21 joint positions (metres, object frame) of a posed hand, flattened.
pub fn joint_positions(hand: &Hand, posture: &Posture, wrist: &WristPose) -> Vec<f64> {
    let pose = hand.forward(posture);
    let m = wrist.matrix();
    std::iter::once(Vec3::ZERO)
        .chain(pose.positions)
        .chain(pose.tips)
        .flat_map(|p| m.transform_point3(p).as_dvec3().to_array())
        .collect()
}

fn dist2(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// The diversity of `points` (one row per grasp, metres); `None` for an empty set.
pub fn diversity(points: &[Vec<f64>]) -> Option<Diversity> {
    let n = points.len();
    if n == 0 {
        return None;
    }
    let k = CLUSTERS.min(n);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(SEED);
    // k-means++: each next centre drawn with probability proportional to the squared
    // distance to the nearest centre so far.
    let mut centres: Vec<Vec<f64>> = vec![points[rng.random_range(0..n)].clone()];
    let mut near: Vec<f64> = points.iter().map(|p| dist2(p, &centres[0])).collect();
    while centres.len() < k {
        let total: f64 = near.iter().sum();
        let next = if total > 0.0 {
            let mut t = rng.random::<f64>() * total;
            let mut pick = n - 1;
            for (i, &d) in near.iter().enumerate() {
                if t < d {
                    pick = i;
                    break;
                }
                t -= d;
            }
            pick
        } else {
            // Every grasp coincides with a centre: take any not yet taken.
            centres.len()
        };
        centres.push(points[next].clone());
        for (i, p) in points.iter().enumerate() {
            near[i] = near[i].min(dist2(p, &centres[centres.len() - 1]));
        }
    }
    let assign = |centres: &[Vec<f64>], p: &[f64]| {
        (0..centres.len())
            .min_by(|&a, &b| dist2(p, &centres[a]).total_cmp(&dist2(p, &centres[b])))
            .expect("at least one centre")
    };
    let mut label: Vec<usize> = points.iter().map(|p| assign(&centres, p)).collect();
    for _ in 0..MAX_ITERATIONS {
        for (c, centre) in centres.iter_mut().enumerate() {
            let members: Vec<&Vec<f64>> = points
                .iter()
                .zip(&label)
                .filter(|(_, l)| **l == c)
                .map(|(p, _)| p)
                .collect();
            if members.is_empty() {
                continue;
            }
            for (d, v) in centre.iter_mut().enumerate() {
                *v = members.iter().map(|m| m[d]).sum::<f64>() / members.len() as f64;
            }
        }
        let next: Vec<usize> = points.iter().map(|p| assign(&centres, p)).collect();
        if next == label {
            break;
        }
        label = next;
    }
    let mut counts = vec![0usize; k];
    for &l in &label {
        counts[l] += 1;
    }
    let entropy = counts
        .iter()
        .filter(|&&c| c > 0)
        .map(|&c| {
            let p = c as f64 / n as f64;
            -p * p.ln()
        })
        .sum();
    let size = points
        .iter()
        .zip(&label)
        .map(|(p, &l)| dist2(p, &centres[l]).sqrt())
        .sum::<f64>()
        / n as f64;
    Some(Diversity {
        entropy,
        cluster_size_cm: 100.0 * size,
        clusters: k,
    })
}
