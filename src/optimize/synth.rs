//! Synthesis: N optimizer runs in lockstep on the object (or a simplified proxy of
//! it); every local optimum found closed on the full object ([`super::close`]) and
//! scored there with every reading; grasps with a contact outside the area of
//! interest dropped; the N best distinct sound grasps kept. While fewer than N are
//! sound, another round of N runs searches (at most [`MAX_ROUNDS`]).

use std::time::Instant;

use rayon::prelude::*;

use super::close::{Closing, close};
use super::distinct::best_distinct;
use super::params::{Fixed, SearchSpace};
use super::population::run_lockstep;
use super::{Optimizer, OptimizerKind};
use crate::eval::{self, Backend, Batch, EvalError, Evaluator, Intrinsics, Scene};
use crate::hand::collision::PRIMITIVE_COUNT;
use crate::hand::{Hand, Posture, WristPose};
use crate::mesh::{AreaOfInterest, Surface};
use crate::metric::{CollisionReading, Metric, MetricConfig, SensorReading};
use crate::space::GraspSpace;

#[derive(Clone, Copy, Debug)]
pub struct SynthConfig {
    pub grasps: usize,
    /// Evaluations per optimizer run. A round runs one per grasp asked for; while
    /// fewer sound grasps than that are found, another round runs (at most
    /// [`MAX_ROUNDS`]).
    pub budget: usize,
    pub optimizer: OptimizerKind,
    pub seed: u64,
    pub backend: Backend,
    pub fixed: Fixed,
    /// Fill up to `grasps` with unsound grasps (ranked after the sound ones) when too
    /// few sound ones were found; by default only sound grasps are kept.
    pub keep_unsound: bool,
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
    /// The grasp-space coordinates the search found.
    pub coords: Vec<f32>,
    /// The closed posture and wrist (see [`super::close`]).
    pub posture: Posture,
    pub wrist: WristPose,
    /// Of the closed grasp; its log-density is the closed posture's projection's.
    pub metric: Metric,
    pub sensors: Vec<SensorReading>,
    pub collisions: Vec<CollisionReading>,
    pub closing: Closing,
    /// The log-density of the closed posture's projection into the grasp space.
    pub closed_log_density: f32,
    /// Evaluations of the run that found it.
    pub evaluations: usize,
    pub run: usize,
}

#[derive(Clone, Debug)]
pub struct SynthResult {
    pub grasps: Vec<Synthesized>,
    pub runs: usize,
    /// Rounds of runs searched (see [`MAX_ROUNDS`]).
    pub rounds: usize,
    pub evaluations: usize,
    /// Local optima the runs found. Those below tau cannot be sound and are not
    /// closed, unless unsound grasps are kept.
    pub optima: usize,
    /// Optima that are sound once closed.
    pub sound_optima: usize,
    /// Optima dropped because a contact lay outside the area of interest.
    pub outside_aoi: usize,
    pub evaluator: String,
    pub search_s: f64,
    pub total_s: f64,
}

/// Added to the ranking value of a grasp that is not sound, when unsound grasps are
/// kept: they come after every sound one.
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

/// Decodes normalised points and evaluates them: the optimizers' objective. A point
/// whose value reaches its bound (see [`super::Optimizer::bounds`]) may get a lower
/// bound of it.
pub fn evaluate_points(
    search: &SearchSpace,
    evaluator: &mut dyn Evaluator,
    xs: &[Vec<f64>],
    bounds: &[f64],
) -> Result<Vec<Metric>, EvalError> {
    let (coords, wrists) = batch_of(&decode_all(search, xs));
    let bounds: Vec<f32> = bounds.iter().map(|&b| b as f32).collect();
    let out = evaluator.evaluate(
        &Batch {
            intrinsics: Intrinsics::Coords(&coords),
            wrists: &wrists,
            bounds: Some(&bounds),
        },
        false,
    )?;
    Ok(out.metrics)
}

/// Rounds of runs at most: while fewer sound grasps than asked for are found, another
/// round (new seeds) searches, with as many runs as the rounds so far needed per
/// sound grasp times the shortfall, a quarter more, and at most one per grasp asked.
pub const MAX_ROUNDS: usize = 4;

/// The runs of the next round: enough, at the yield so far, for the shortfall.
fn next_round_runs(asked: usize, found: usize, runs_so_far: usize) -> usize {
    let per_run = (found as f64 / runs_so_far.max(1) as f64).max(0.1);
    let missing = asked.saturating_sub(found) as f64;
    ((1.25 * missing / per_run).ceil() as usize).clamp(1, asked)
}

/// Optima closed and scored on the full object, ready for selection.
struct Pool {
    coords: Vec<Vec<f32>>,
    postures: Vec<Posture>,
    wrists: Vec<WristPose>,
    closings: Vec<Closing>,
    closed_density: Vec<f32>,
    metrics: Vec<Metric>,
    sensors: Vec<SensorReading>,
    collisions: Vec<CollisionReading>,
    /// Run index and its evaluations.
    runs: Vec<(usize, usize)>,
    outside_aoi: Vec<bool>,
}

/// Closes each optimum on the full object (see [`super::close`]) and scores the closed
/// grasps there with every reading. The posture counts as natural when the
/// grasp-space point the search found is; the closed posture's own log-density (of
/// its projection into the grasp space) is kept beside it.
fn close_and_score(
    input: &SynthInput,
    evaluator: &mut dyn Evaluator,
    decoded: Vec<(Vec<f32>, WristPose)>,
    runs: Vec<(usize, usize)>,
    pool: &mut Pool,
) -> Result<(), EvalError> {
    let closed: Vec<(Posture, WristPose, Closing)> = decoded
        .par_iter()
        .map(|(c, w)| {
            let x: Vec<f64> = c.iter().map(|&v| v as f64).collect();
            close(
                input.surface,
                input.hand,
                &input.space.pca.reproject(&x),
                w,
                &input.metric,
            )
        })
        .collect();
    let postures: Vec<Posture> = closed.iter().map(|c| c.0).collect();
    let wrists: Vec<WristPose> = closed.iter().map(|c| c.1).collect();
    let out = evaluator.evaluate(&Batch::new(Intrinsics::Postures(&postures), &wrists), true)?;

    let readings = out.sensors.expect("sensors were asked for");
    let collisions = out.collisions.expect("collisions come with the sensors");
    let s = input.hand.sensors.len();
    let log_tau = input.space.log_tau as f32;
    for (i, ((coords, _), (posture, wrist, closing))) in decoded.into_iter().zip(closed).enumerate() {
        let x: Vec<f64> = coords.iter().map(|&v| v as f64).collect();
        let m = out.metrics[i].with_density(input.space.log_density(&x) as f32, log_tau, &input.metric);
        let sensors = &readings[i * s..(i + 1) * s];
        let tol = input.metric.contact_tolerance_m;
        pool.outside_aoi.push(input.aoi.as_ref().is_some_and(|aoi| {
            sensors
                .iter()
                .any(|r| r.gap <= tol && r.closest_point.distance(aoi.center) > aoi.radius)
        }));
        pool.closed_density
            .push(input.space.log_density(&input.space.pca.project(&posture)) as f32);
        pool.coords.push(coords);
        pool.postures.push(posture);
        pool.wrists.push(wrist);
        pool.closings.push(closing);
        pool.metrics.push(m);
        pool.sensors.extend_from_slice(sensors);
        pool.collisions
            .extend_from_slice(&collisions[i * PRIMITIVE_COUNT..(i + 1) * PRIMITIVE_COUNT]);
    }
    pool.runs.extend(runs);
    Ok(())
}

/// The ranking value of every pooled grasp: M, after every sound one when unsound
/// ones are kept, infinite (never chosen) when not or when a contact lies outside
/// the area of interest.
fn ranking(pool: &Pool, keep_unsound: bool) -> Vec<f64> {
    pool.metrics
        .iter()
        .zip(&pool.outside_aoi)
        .map(|(m, &outside)| match (outside, m.is_sound()) {
            (true, _) => f64::INFINITY,
            (false, true) => m.total as f64,
            (false, false) if keep_unsound => m.total as f64 + UNSOUND,
            (false, false) => f64::INFINITY,
        })
        .collect()
}

/// The best distinct grasps of the pool, by [`ranking`], at most `n`.
fn select(pool: &Pool, keep_unsound: bool, sigmas: &[f64], n: usize) -> Vec<usize> {
    let values = ranking(pool, keep_unsound);
    let identities: Vec<(Vec<f32>, WristPose)> = pool.coords.iter().cloned().zip(pool.wrists.iter().copied()).collect();
    best_distinct(&values, &identities, sigmas, n)
        .into_iter()
        .filter(|&i| values[i].is_finite())
        .collect()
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
    let mut full_evaluator = match input.proxy {
        Some(_) => Some(eval::open(
            cfg.backend,
            Scene {
                surface: input.surface,
                config: input.metric,
                ..scene
            },
        )?),
        None => None,
    };
    let sigmas: Vec<f64> = input.space.pca.variances.iter().map(|v| v.sqrt()).collect();
    let mut pool = Pool {
        coords: Vec::new(),
        postures: Vec::new(),
        wrists: Vec::new(),
        closings: Vec::new(),
        closed_density: Vec::new(),
        metrics: Vec::new(),
        sensors: Vec::new(),
        collisions: Vec::new(),
        runs: Vec::new(),
        outside_aoi: Vec::new(),
    };
    let (mut rounds, mut evaluations, mut search_s, mut optima) = (0, 0, 0.0, 0);
    let (mut first, mut count, mut runs_total) = (0, cfg.grasps, 0);
    let mut keep = Vec::new();
    while rounds < MAX_ROUNDS {
        // A round: `count` runs in lockstep (one per grasp asked for, the first time).
        let t = Instant::now();
        let mut runs: Vec<Box<dyn Optimizer>> = (first..first + count)
            .map(|r| cfg.optimizer.create(dims, cfg.budget, run_seed(cfg.seed, r)))
            .collect();
        let total = (first + count) * cfg.budget;
        let done_before = evaluations;
        run_lockstep(
            &mut runs,
            |xs, bounds| {
                Ok::<_, EvalError>(
                    evaluate_points(&search, evaluator.as_mut(), xs, bounds)?
                        .iter()
                        .map(|m| m.total as f64)
                        .collect(),
                )
            },
            |done| progress(done_before + done, total),
        )?;
        search_s += t.elapsed().as_secs_f64();
        rounds += 1;
        runs_total += count;
        evaluations += runs.iter().map(|r| r.evaluations()).sum::<usize>();
        // Every optimum of the round (a run restarts), closed and scored.
        let mut xs = Vec::new();
        let mut which = Vec::new();
        for (k, run) in runs.iter().enumerate() {
            for (x, _) in run.optima() {
                xs.push(x);
                which.push((first + k, run.evaluations()));
            }
        }
        // A posture is natural when the searched point is, so an optimum below tau
        // can never be sound: it is closed only to be kept as unsound.
        optima += xs.len();
        let log_tau = input.space.log_tau;
        let (decoded, which): (Vec<_>, Vec<_>) = decode_all(&search, &xs)
            .into_iter()
            .zip(which)
            .filter(|((c, _), _)| {
                cfg.keep_unsound
                    || input
                        .space
                        .log_density(&c.iter().map(|&v| v as f64).collect::<Vec<_>>())
                        >= log_tau
            })
            .unzip();
        let scorer = full_evaluator.as_deref_mut().unwrap_or(evaluator.as_mut());
        close_and_score(input, scorer, decoded, which, &mut pool)?;
        keep = select(&pool, false, &sigmas, cfg.grasps);
        if keep.len() >= cfg.grasps {
            break;
        }
        first += count;
        count = next_round_runs(cfg.grasps, keep.len(), first);
    }
    if cfg.keep_unsound && keep.len() < cfg.grasps {
        keep = select(&pool, true, &sigmas, cfg.grasps);
    }
    let (s, np) = (input.hand.sensors.len(), PRIMITIVE_COUNT);
    let grasps = keep
        .into_iter()
        .map(|i| Synthesized {
            coords: pool.coords[i].clone(),
            posture: pool.postures[i],
            wrist: pool.wrists[i],
            metric: pool.metrics[i],
            sensors: pool.sensors[i * s..(i + 1) * s].to_vec(),
            collisions: pool.collisions[i * np..(i + 1) * np].to_vec(),
            closing: pool.closings[i],
            closed_log_density: pool.closed_density[i],
            evaluations: pool.runs[i].1,
            run: pool.runs[i].0,
        })
        .collect();
    Ok(SynthResult {
        grasps,
        runs: runs_total,
        rounds,
        evaluations,
        optima,
        sound_optima: pool.metrics.iter().filter(|m| m.is_sound()).count(),
        outside_aoi: pool.outside_aoi.iter().filter(|&&o| o).count(),
        evaluator: evaluator.describe(),
        search_s,
        total_s: start.elapsed().as_secs_f64(),
    })
}
