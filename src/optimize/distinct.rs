//! The best distinct grasps: candidates sorted by M, each kept unless a kept one is a
//! near-duplicate — grasp-space coordinates within a quarter standard deviation, and
//! the wrist within 1 cm and 15 degrees.

use crate::hand::WristPose;
use crate::hand::posture::exp_map;

pub const SAME_COORDS_SIGMA: f64 = 0.25;
pub const SAME_POSITION_M: f32 = 0.01;
pub const SAME_ANGLE_DEG: f32 = 15.0;

/// Whether two grasps are near-duplicates (`sigmas`: the grasp space's standard
/// deviations).
pub fn near_duplicate(a: (&[f32], &WristPose), b: (&[f32], &WristPose), sigmas: &[f64]) -> bool {
    let coords =
        a.0.iter()
            .zip(b.0)
            .zip(sigmas)
            .all(|((x, y), s)| ((x - y).abs() as f64) < SAME_COORDS_SIGMA * s);
    let (wa, wb) = (a.1, b.1);
    let position = (wa.translation - wb.translation).length() < SAME_POSITION_M;
    let r = exp_map(wa.rotation).transpose() * exp_map(wb.rotation);
    let angle = ((r.x_axis.x + r.y_axis.y + r.z_axis.z - 1.0) / 2.0)
        .clamp(-1.0, 1.0)
        .acos();
    coords && position && angle < SAME_ANGLE_DEG.to_radians()
}

/// Indices of up to `n` distinct candidates, best first (`values` lower is better).
pub fn best_distinct(values: &[f64], grasps: &[(Vec<f32>, WristPose)], sigmas: &[f64], n: usize) -> Vec<usize> {
    let mut order: Vec<usize> = (0..values.len()).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]).then(a.cmp(&b)));
    let mut kept: Vec<usize> = Vec::new();
    for i in order {
        if kept.len() == n {
            break;
        }
        if !kept
            .iter()
            .any(|&k| near_duplicate((&grasps[i].0, &grasps[i].1), (&grasps[k].0, &grasps[k].1), sigmas))
        {
            kept.push(i);
        }
    }
    kept
}
