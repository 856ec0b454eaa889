//! The paper's experiments: Fig. 5 (DHC, SA and GA, 100 trials of 600 evaluations on
//! the bunny, 5 parameters: two grasp-space coordinates and three hand rotation
//! angles, the hand position given) and Table 1 (time per grasp as the bunny grows).

use std::time::Instant;

use glam::Vec3;

use super::params::{Fixed, SearchSpace};
use super::population::run_lockstep;
use super::synth::{Require, SynthConfig, SynthInput, evaluate_points, run_seed, synthesize};
use super::{Optimizer, OptimizerKind};
use crate::eval::{self, Backend, EvalError, Scene};
use crate::hand::Hand;
use crate::mesh::Surface;
use crate::metric::MetricConfig;
use crate::space::GraspSpace;

#[derive(Clone, Debug, serde::Serialize)]
pub struct OptimizerRow {
    pub optimizer: &'static str,
    pub trials: usize,
    pub budget: usize,
    pub mean_m: f64,
    pub std_m: f64,
    pub min_m: f64,
    pub max_m: f64,
    /// Trials whose best grasp is sound (no penetration, two groups, above tau).
    pub sound: usize,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct OptimizersReport {
    pub mesh: String,
    pub triangles: usize,
    pub parameters: usize,
    /// The given hand position: the approach target and stand-off.
    pub approach: [f32; 3],
    pub standoff_m: f32,
    pub rows: Vec<OptimizerRow>,
    pub evaluator: String,
}

/// The approach of the optimizer experiment: above the object's top (its largest
/// extent's axis), the palm touching.
pub fn default_approach(surface: &Surface) -> Vec3 {
    let (lo, hi) = surface.mesh.bounds().expect("a loaded mesh has vertices");
    let c = 0.5 * (lo + hi);
    let e = hi - lo;
    // Stanford scans are y-up; otherwise the longest axis.
    let up = if e.y >= 0.5 * e.max_element() { Vec3::Y } else { Vec3::Z };
    c + up * (0.5 * e.dot(up) + 0.05)
}

pub fn optimizers(
    mesh: &str,
    surface: &Surface,
    hand: &Hand,
    space: &GraspSpace,
    trials: usize,
    budget: usize,
    seed: u64,
    backend: Backend,
) -> Result<OptimizersReport, EvalError> {
    let approach = default_approach(surface);
    let standoff = hand
        .sensors
        .iter()
        .find(|s| s.name == "palm_center")
        .map_or(0.01, |s| s.radius);
    let fixed = Fixed {
        approach: Some(approach),
        standoff: Some(standoff),
        roll: None,
        no_tilt: false,
    };
    let search = SearchSpace::new(hand, space, surface, None, fixed);
    let dims = search.dims();
    let config = MetricConfig::default();
    let scene = Scene {
        surface,
        hand,
        space: Some(space),
        config,
    };
    let mut evaluator = eval::open(backend, scene)?;
    let mut rows = Vec::new();
    for kind in [OptimizerKind::Dhc, OptimizerKind::Sa, OptimizerKind::Ga] {
        let mut runs: Vec<Box<dyn Optimizer>> = (0..trials)
            .map(|t| kind.create(dims, budget, run_seed(seed, t)))
            .collect();
        let mut sound_of: std::collections::HashMap<Vec<u64>, bool> = Default::default();
        let speculate = evaluator.speculates();
        run_lockstep(
            &mut runs,
            speculate,
            |xs, _| {
                // Every value exactly: the experiment records soundness per point.
                let exact = vec![f64::INFINITY; xs.len()];
                let metrics = evaluate_points(&search, evaluator.as_mut(), xs, &exact)?;
                for (x, m) in xs.iter().zip(&metrics) {
                    sound_of.insert(x.iter().map(|v| v.to_bits()).collect(), m.is_sound());
                }
                Ok::<_, EvalError>(metrics.iter().map(|m| m.total as f64).collect())
            },
            |_| {},
        )?;
        let bests: Vec<(Vec<f64>, f64)> = runs.iter().map(|r| r.optima()[0].clone()).collect();
        let values: Vec<f64> = bests.iter().map(|b| b.1).collect();
        let n = values.len() as f64;
        let mean = values.iter().sum::<f64>() / n;
        let std = (values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
        rows.push(OptimizerRow {
            optimizer: kind.name(),
            trials,
            budget,
            mean_m: mean,
            std_m: std,
            min_m: values.iter().copied().fold(f64::INFINITY, f64::min),
            max_m: values.iter().copied().fold(f64::NEG_INFINITY, f64::max),
            sound: bests
                .iter()
                .filter(|b| {
                    sound_of
                        .get(&b.0.iter().map(|v| v.to_bits()).collect::<Vec<_>>())
                        .copied()
                        .unwrap_or(false)
                })
                .count(),
        });
    }
    Ok(OptimizersReport {
        mesh: mesh.to_string(),
        triangles: surface.mesh.triangles.len(),
        parameters: dims,
        approach: approach.to_array(),
        standoff_m: standoff,
        rows,
        evaluator: evaluator.describe(),
    })
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct ScalingRow {
    pub mesh: String,
    pub triangles: usize,
    /// The paper's Table 1 (DHC, one grasp), where it has the size.
    pub paper_s: Option<f64>,
    /// One grasp of `budget` evaluations, start to end (evaluator set-up included).
    pub one_grasp_s: f64,
    /// `grasps` grasps in one run, per grasp.
    pub per_grasp_s: f64,
    pub grasps_per_s: f64,
    pub sound: usize,
    pub grasps: usize,
}

/// The paper's Table 1: under 1,000 polygons 1 s, 3,851 2 s, 16,301 8 s, 146,148 17 s.
pub fn paper_seconds(triangles: usize) -> Option<f64> {
    match triangles {
        0..=999 => Some(1.0),
        3800..=3900 => Some(2.0),
        16250..=16350 => Some(8.0),
        146000..=146200 => Some(17.0),
        _ => None,
    }
}

pub fn scaling_row(
    mesh: &str,
    surface: &Surface,
    hand: &Hand,
    space: &GraspSpace,
    grasps: usize,
    budget: usize,
    backend: Backend,
) -> Result<ScalingRow, EvalError> {
    let input = SynthInput {
        hold: None,
        skin: None,
        surface,
        proxy: None,
        approach_surface: surface,
        aoi: None,
        hand,
        space,
        metric: MetricConfig::default(),
    };
    let mut cfg = SynthConfig {
        grasps: 1,
        budget,
        runs_per_grasp: 1,
        optimizer: OptimizerKind::Dhc,
        seed: 1,
        backend,
        fixed: Fixed::default(),
        // Timing N grasps of the paper's method: keep N, sound first.
        require: Require::Sound,
        keep_unsound: true,
    };
    let t = Instant::now();
    synthesize(&input, &cfg, |_, _| {})?;
    let one = t.elapsed().as_secs_f64();
    cfg.grasps = grasps;
    let t = Instant::now();
    let r = synthesize(&input, &cfg, |_, _| {})?;
    let all = t.elapsed().as_secs_f64();
    Ok(ScalingRow {
        mesh: mesh.to_string(),
        triangles: surface.mesh.triangles.len(),
        paper_s: paper_seconds(surface.mesh.triangles.len()),
        one_grasp_s: one,
        per_grasp_s: all / r.grasps.len().max(1) as f64,
        grasps_per_s: r.grasps.len() as f64 / all,
        sound: r.grasps.iter().filter(|g| g.metric.is_sound()).count(),
        grasps: r.grasps.len(),
    })
}
