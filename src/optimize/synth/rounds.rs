//! The synthesis driver: rounds of lockstep runs, their optima closed and pooled, the
//! grasps to keep chosen, settled and tested, until enough meet the requirement.

use std::time::Instant;

use rayon::prelude::*;

use super::closing::{close_and_score, grasp_epsilon, settle_on_skin};
use super::selection::{Candidate, Pool, select, sound, stable};
use super::types::*;
use crate::eval::{self, Backend, EvalError, Evaluator, Scene};
use crate::hand::WristPose;
use crate::mesh::centre::Extent;
use crate::metric::MetricConfig;
use crate::optimize::Optimizer;
use crate::optimize::distinct::best_distinct;
use crate::optimize::params::SearchSpace;
use crate::optimize::population::run_lockstep;
use crate::optimize::skin::SkinProbe;

/// The runs of the next round: enough, at the yield so far, for the shortfall.
pub(super) fn next_round_runs(asked: usize, found: usize, runs_so_far: usize) -> usize {
    let per_run = (found as f64 / runs_so_far.max(1) as f64).max(0.05);
    let missing = asked.saturating_sub(found) as f64;
    ((1.25 * missing / per_run).ceil() as usize).clamp(1, 2 * asked)
}

/// The evaluators of a synthesis: the search's (on the proxy, when there is one,
/// sensors that close to it counting as penetrating), and the full object's that
/// scores the closed grasps when the search ran on a proxy.
pub(super) struct Evaluators<'a> {
    search: Box<dyn Evaluator + 'a>,
    full: Option<Box<dyn Evaluator + 'a>>,
}

impl<'a> Evaluators<'a> {
    fn open(input: &SynthInput<'a>, backend: Backend) -> Result<Evaluators<'a>, EvalError> {
        let scene = Scene {
            surface: input.proxy.map_or(input.surface, |p| p.surface),
            hand: input.hand,
            space: Some(input.space),
            config: MetricConfig {
                penetration_margin_m: input.metric.penetration_margin_m + input.proxy.map_or(0.0, |p| p.deviation_m),
                ..input.metric
            },
        };
        let search = eval::open(backend, scene)?;
        let full = match input.proxy {
            Some(_) => Some(eval::open(
                backend,
                Scene {
                    surface: input.surface,
                    config: input.metric,
                    ..scene
                },
            )?),
            None => None,
        };
        Ok(Evaluators { search, full })
    }

    /// The evaluator that scores on the full object.
    fn scorer(&mut self) -> &mut (dyn Evaluator + 'a) {
        self.full.as_deref_mut().unwrap_or(self.search.as_mut())
    }
}

/// A round's runs from run `first`, `count` of them, searched in lockstep.
pub(super) fn search_round(
    search: &SearchSpace,
    evaluator: &mut dyn Evaluator,
    cfg: &SynthConfig,
    first: usize,
    count: usize,
    done_before: usize,
    progress: &mut impl FnMut(usize, usize),
) -> Result<Vec<Box<dyn Optimizer>>, EvalError> {
    let mut runs: Vec<Box<dyn Optimizer>> = (first..first + count)
        .map(|r| cfg.optimizer.create(search.dims(), cfg.budget, run_seed(cfg.seed, r)))
        .collect();
    let total = (first + count) * cfg.budget;
    let speculate = evaluator.speculates();
    run_lockstep(
        &mut runs,
        speculate,
        |xs, bounds| {
            Ok::<_, EvalError>(
                evaluate_points(search, evaluator, xs, bounds)?
                    .iter()
                    .map(|m| m.total as f64)
                    .collect(),
            )
        },
        |done| progress(done_before + done, total),
    )?;
    Ok(runs)
}

/// The optima of a round's runs (`first` the first run's index) worth closing,
/// decoded, each with its run and that run's evaluations: every local optimum (a run
/// restarts), those below tau left out unless unsound grasps are kept (a posture is
/// natural when the searched point is, so they can never be sound), and with several
/// runs per grasp, the best distinct [`CLOSED_PER_GRASP`] per grasp searched for.
/// Also how many optima the runs found.
pub(super) fn round_optima(
    input: &SynthInput,
    search: &SearchSpace,
    cfg: &SynthConfig,
    runs: &[Box<dyn Optimizer>],
    first: usize,
    count: usize,
    sigmas: &[f64],
) -> (Vec<(Vec<f32>, WristPose)>, Vec<(usize, usize)>, usize) {
    let mut xs = Vec::new();
    let mut found = Vec::new();
    for (k, run) in runs.iter().enumerate() {
        for (x, f) in run.optima() {
            xs.push(x);
            found.push((first + k, run.evaluations(), f));
        }
    }
    let optima = xs.len();
    let log_tau = input.space.log_tau;
    let (mut decoded, mut found): (Vec<_>, Vec<_>) = decode_all(search, &xs)
        .into_iter()
        .zip(found)
        .filter(|((c, _), _)| {
            cfg.keep_unsound
                || input
                    .space
                    .log_density(&c.iter().map(|&v| v as f64).collect::<Vec<_>>())
                    >= log_tau
        })
        .unzip();
    if cfg.runs_per_grasp.max(1) > 1 {
        let values: Vec<f64> = found.iter().map(|f| f.2).collect();
        let mut best = best_distinct(&values, &decoded, sigmas, count * CLOSED_PER_GRASP);
        best.sort_unstable();
        decoded = best.iter().map(|&i| decoded[i].clone()).collect();
        found = best.iter().map(|&i| found[i]).collect();
    }
    let which = found.iter().map(|f| (f.0, f.1)).collect();
    (decoded, which, optima)
}

/// The grasps to keep from the pool: the best distinct that meet `require`; what is
/// about to be kept settles on the rig's skin and takes the hold test, and what then
/// falls short is dropped and the next chosen, until the choice stands.
pub(super) fn choose(
    input: &SynthInput,
    cfg: &SynthConfig,
    extent: &Extent,
    probe: Option<&SkinProbe>,
    scorer: &mut dyn Evaluator,
    sigmas: &[f64],
    pool: &mut Pool,
) -> Result<Vec<usize>, EvalError> {
    loop {
        let keep = select(pool, cfg.require, false, sigmas, cfg.grasps);
        let mut changed = false;
        if let Some(probe) = probe {
            let unsettled: Vec<usize> = keep.iter().copied().filter(|&i| pool.unsettled(i)).collect();
            if !unsettled.is_empty() {
                settle_on_skin(input, extent, probe, scorer, &unsettled, pool)?;
                changed = true;
            }
        }
        if let (Require::Hold, Some(test)) = (cfg.require, input.hold) {
            let untested: Vec<usize> = keep
                .iter()
                .copied()
                .filter(|&i| pool.rows[i].grasp.held.is_none())
                .collect();
            if !untested.is_empty() {
                let verdicts: Vec<bool> = untested
                    .par_iter()
                    .map(|&i| test(&pool.rows[i].grasp.posture, &pool.rows[i].grasp.wrist))
                    .collect();
                for (i, v) in untested.into_iter().zip(verdicts) {
                    pool.rows[i].grasp.held = Some(v);
                }
                changed = true;
            }
        }
        if !changed {
            return Ok(keep);
        }
    }
}

/// Whether the pool is short of enough to choose from: as many as asked, all
/// stable or held in the physics test (`--require hold`: every kept grasp has held
/// there, a stronger check than its epsilon), or at least [`MIN_CHOICE`] that meet
/// the requirement (a choice of `target` holds the kept grasps: the same ranking,
/// more of it). When short, the choice aimed for and the choice there is.
fn short_of_choice(pool: &Pool, cfg: &SynthConfig, keep: &[usize], sigmas: &[f64]) -> Option<(usize, usize)> {
    let target = if cfg.require == Require::Hold || keep.iter().all(|&i| stable(pool, i)) {
        cfg.grasps
    } else {
        cfg.grasps.max(MIN_CHOICE)
    };
    let choice = if target > cfg.grasps {
        select(pool, cfg.require, false, sigmas, target).len()
    } else {
        keep.len()
    };
    (choice < target).then_some((target, choice))
}

/// The epsilon of each kept grasp that was not measured while choosing.
fn fill_epsilons(input: &SynthInput, extent: &Extent, pool: &mut Pool, keep: &[usize]) {
    for &i in keep {
        let g = &mut pool.rows[i].grasp;
        if g.epsilon.is_nan() {
            g.epsilon = grasp_epsilon(input, extent, &g.sensors, &g.posture, &g.wrist);
        }
    }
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
    let mut evaluators = Evaluators::open(input, cfg.backend)?;
    let extent = crate::mesh::centre::extent(input.surface).unwrap_or(Extent {
        centre: glam::Vec3::ZERO,
        radius: 1.0,
    });
    let sigmas: Vec<f64> = input.space.pca.variances.iter().map(|v| v.sqrt()).collect();
    let mut pool = Pool {
        rows: Vec::new(),
        config: input.metric,
        rig: input.skin.is_some(),
    };
    let (mut rounds, mut evaluations, mut search_s, mut optima) = (0, 0, 0.0, 0);
    // Rounds search for `count` grasps with `count * per` runs; `first` is the next
    // run's index.
    let per = cfg.runs_per_grasp.max(1);
    let (mut first, mut count, mut runs_total) = (0, cfg.grasps, 0);
    let mut keep = Vec::new();
    // A rig's skin, grouped for reading once for the whole synthesis.
    let probe = input.skin.map(SkinProbe::new);
    while rounds < MAX_ROUNDS {
        let t = Instant::now();
        let runs = search_round(
            &search,
            evaluators.search.as_mut(),
            cfg,
            first,
            count * per,
            evaluations,
            &mut progress,
        )?;
        search_s += t.elapsed().as_secs_f64();
        rounds += 1;
        runs_total += runs.len();
        evaluations += runs.iter().map(|r| r.evaluations()).sum::<usize>();
        let (decoded, which, found) = round_optima(input, &search, cfg, &runs, first, count, &sigmas);
        optima += found;
        close_and_score(
            input,
            &extent,
            cfg.require,
            evaluators.scorer(),
            decoded,
            which,
            &mut pool,
        )?;
        keep = choose(
            input,
            cfg,
            &extent,
            probe.as_ref(),
            evaluators.scorer(),
            &sigmas,
            &mut pool,
        )?;
        let Some((target, choice)) = short_of_choice(&pool, cfg, &keep, &sigmas) else {
            break;
        };
        first += count * per;
        count = next_round_runs(target, choice, first / per);
    }
    if cfg.keep_unsound && keep.len() < cfg.grasps {
        keep = select(&pool, cfg.require, true, &sigmas, cfg.grasps);
    }
    fill_epsilons(input, &extent, &mut pool, &keep);
    let sound_optima = pool.rows.iter().filter(|r| r.grasp.metric.is_sound()).count();
    // Known to be in force closure (a rig's grasps not settled on the skin are not
    // known to be).
    let force_closure_optima = (0..pool.rows.len())
        .filter(|&i| sound(&pool, i) && pool.rows[i].grasp.epsilon > 0.0)
        .count();
    let outside_aoi = pool.rows.iter().filter(|r| r.outside_aoi).count();
    let (search_ev, full_ev) = (&evaluators.search, &evaluators.full);
    let grasps = {
        let mut rows: Vec<Option<Candidate>> = pool.rows.into_iter().map(Some).collect();
        keep.into_iter()
            .map(|i| rows[i].take().expect("kept once").grasp)
            .collect()
    };
    Ok(SynthResult {
        grasps,
        runs: runs_total,
        rounds,
        evaluations,
        optima,
        sound_optima,
        force_closure_optima,
        outside_aoi,
        evaluator: search_ev.describe(),
        scored_on: full_ev.as_ref().map_or_else(|| search_ev.backend(), |e| e.backend()),
        scorer: full_ev.as_ref().map_or_else(|| search_ev.describe(), |e| e.describe()),
        evaluator_calls: search_ev.stats().submissions + full_ev.as_ref().map_or(0, |e| e.stats().submissions),
        evaluated_candidates: search_ev.stats().candidates + full_ev.as_ref().map_or(0, |e| e.stats().candidates),
        search_s,
        total_s: start.elapsed().as_secs_f64(),
    })
}
