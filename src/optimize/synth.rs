//! Synthesis: N optimizer runs in lockstep on the object (or a simplified proxy of
//! it), every local optimum found re-evaluated on the full object with every sensor,
//! grasps with a contact outside the area of interest dropped, and the N best
//! distinct kept.

use std::time::Instant;

use rayon::prelude::*;

use super::distinct::best_distinct;
use super::params::{Fixed, SearchSpace};
use super::population::run_lockstep;
use super::{Optimizer, OptimizerKind};
use crate::eval::{self, Backend, Batch, EvalError, Evaluator, Intrinsics, Scene};
use crate::hand::{Hand, Posture, WristPose};
use crate::mesh::{AreaOfInterest, Surface};
use crate::metric::{Metric, MetricConfig, SensorReading};
use crate::space::GraspSpace;

#[derive(Clone, Copy, Debug)]
pub struct SynthConfig {
    pub grasps: usize,
    /// Evaluations per grasp: each of the `grasps` runs has this budget.
    pub budget: usize,
    pub optimizer: OptimizerKind,
    pub seed: u64,
    pub backend: Backend,
    pub fixed: Fixed,
}

/// What is grasped: the object (and a proxy to search on), the approach surface (the
/// object, or its part in the area of interest), hand, grasp space, metric.
pub struct SynthInput<'a> {
    pub surface: &'a Surface,
    /// A simplified copy to search on, and how far it deviates from the object
    /// (metres): sensors that close to the proxy count as penetrating in the search.
    pub proxy: Option<(&'a Surface, f32)>,
    pub approach_surface: &'a Surface,
    pub aoi: Option<AreaOfInterest>,
    pub hand: &'a Hand,
    pub space: &'a GraspSpace,
    pub metric: MetricConfig,
}

#[derive(Clone, Debug)]
pub struct Synthesized {
    pub coords: Vec<f32>,
    pub posture: Posture,
    pub wrist: WristPose,
    pub metric: Metric,
    pub sensors: Vec<SensorReading>,
    /// Evaluations of the run that found it.
    pub evaluations: usize,
    pub run: usize,
}

#[derive(Clone, Debug)]
pub struct SynthResult {
    pub grasps: Vec<Synthesized>,
    pub runs: usize,
    pub evaluations: usize,
    pub optima: usize,
    /// Optima dropped because a contact lay outside the area of interest.
    pub outside_aoi: usize,
    pub evaluator: String,
    pub search_s: f64,
    pub total_s: f64,
}

/// Added to the ranking value of a grasp that penetrates, touches with fewer than
/// two opposition groups, or is below tau: such grasps are kept only when too few
/// sound ones were found.
pub const UNSOUND: f64 = 1e6;

/// The seed of run `r`.
pub fn run_seed(seed: u64, r: usize) -> u64 {
    seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (r as u64).wrapping_mul(0xBF58_476D_1CE4_E5B9).wrapping_add(1)
}

/// Decodes normalised points into coordinates and wrist poses (in parallel: each
/// needs a closest-point query for its approach point).
fn decode_all(search: &SearchSpace, xs: &[Vec<f64>]) -> Vec<(Vec<f32>, WristPose)> {
    xs.par_iter().map(|x| search.decode(x)).collect()
}

fn batch_of(decoded: &[(Vec<f32>, WristPose)]) -> (Vec<f32>, Vec<WristPose>) {
    (
        decoded.iter().flat_map(|d| d.0.iter().copied()).collect(),
        decoded.iter().map(|d| d.1).collect(),
    )
}

/// Decodes normalised points and evaluates them: the optimizers' objective.
pub fn evaluate_points(
    search: &SearchSpace,
    evaluator: &mut dyn Evaluator,
    xs: &[Vec<f64>],
) -> Result<Vec<Metric>, EvalError> {
    let (coords, wrists) = batch_of(&decode_all(search, xs));
    let out = evaluator.evaluate(
        &Batch {
            intrinsics: Intrinsics::Coords(&coords),
            wrists: &wrists,
        },
        false,
    )?;
    Ok(out.metrics)
}

pub fn synthesize(
    input: &SynthInput,
    cfg: &SynthConfig,
    mut progress: impl FnMut(usize, usize),
) -> Result<SynthResult, EvalError> {
    let start = Instant::now();
    let search = SearchSpace::new(
        input.hand,
        input.space,
        input.approach_surface,
        input.aoi.as_ref(),
        cfg.fixed,
    );
    let dims = search.dims();
    let mut runs: Vec<Box<dyn Optimizer>> = (0..cfg.grasps)
        .map(|r| cfg.optimizer.create(dims, cfg.budget, run_seed(cfg.seed, r)))
        .collect();
    let scene = Scene {
        surface: input.proxy.map_or(input.surface, |p| p.0),
        hand: input.hand,
        space: Some(input.space),
        config: MetricConfig {
            penetration_margin_m: input.metric.penetration_margin_m + input.proxy.map_or(0.0, |p| p.1),
            ..input.metric
        },
    };
    let mut evaluator = eval::open(cfg.backend, scene)?;
    let total = cfg.grasps * cfg.budget;
    run_lockstep(
        &mut runs,
        |xs| {
            Ok::<_, EvalError>(
                evaluate_points(&search, evaluator.as_mut(), xs)?
                    .iter()
                    .map(|m| m.total as f64)
                    .collect(),
            )
        },
        |done| progress(done, total),
    )?;
    let search_s = start.elapsed().as_secs_f64();
    let evaluator_name = evaluator.describe();

    // Every optimum, re-evaluated on the full object with its sensors.
    let mut found: Vec<(Vec<f64>, usize)> = Vec::new();
    for (r, run) in runs.iter().enumerate() {
        for (x, _) in run.optima() {
            found.push((x, r));
        }
    }
    let xs: Vec<Vec<f64>> = found.iter().map(|f| f.0.clone()).collect();
    let decoded = decode_all(&search, &xs);
    let (coords, wrists) = batch_of(&decoded);
    let full = Scene {
        surface: input.surface,
        config: input.metric,
        ..scene
    };
    let mut final_eval = if input.proxy.is_some() {
        eval::open(cfg.backend, full)?
    } else {
        evaluator
    };
    let out = final_eval.evaluate(
        &Batch {
            intrinsics: Intrinsics::Coords(&coords),
            wrists: &wrists,
        },
        true,
    )?;
    let s = input.hand.sensors.len();
    let readings = out.sensors.expect("sensors were asked for");
    let tol = input.metric.contact_tolerance_m;
    let mut values: Vec<f64> = out.metrics.iter().map(|m| m.total as f64).collect();
    let mut outside = 0;
    if let Some(aoi) = &input.aoi {
        for (i, v) in values.iter_mut().enumerate() {
            let contact_outside = readings[i * s..(i + 1) * s]
                .iter()
                .any(|r| r.gap <= tol && r.closest_point.distance(aoi.center) > aoi.radius);
            if contact_outside {
                *v = f64::INFINITY;
                outside += 1;
            }
        }
    }
    // Grasps that hold come first: no penetrating sensor, contacts from at least two
    // opposition groups, a natural posture (density above tau); then by M.
    for (v, m) in values.iter_mut().zip(&out.metrics) {
        if !m.is_sound() {
            *v += UNSOUND;
        }
    }
    let sigmas: Vec<f64> = input.space.pca.variances.iter().map(|v| v.sqrt()).collect();
    let keep: Vec<usize> = best_distinct(&values, &decoded, &sigmas, cfg.grasps)
        .into_iter()
        .filter(|&i| values[i].is_finite())
        .collect();
    let grasps = keep
        .into_iter()
        .map(|i| {
            let x: Vec<f64> = decoded[i].0.iter().map(|&v| v as f64).collect();
            Synthesized {
                coords: decoded[i].0.clone(),
                posture: input.space.pca.reproject(&x),
                wrist: decoded[i].1,
                metric: out.metrics[i],
                sensors: readings[i * s..(i + 1) * s].to_vec(),
                evaluations: runs[found[i].1].evaluations(),
                run: found[i].1,
            }
        })
        .collect();
    Ok(SynthResult {
        grasps,
        runs: runs.len(),
        evaluations: runs.iter().map(|r| r.evaluations()).sum(),
        optima: found.len(),
        outside_aoi: outside,
        evaluator: evaluator_name,
        search_s,
        total_s: start.elapsed().as_secs_f64(),
    })
}
