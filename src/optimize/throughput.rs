//! The search as synthesis runs it, timed on each evaluator side by side: the same
//! seeded DHC runs on one mesh, their batches what synthesis sends (chains whole to an
//! evaluator that speculates, one move a round otherwise; see [`super::population`]),
//! evaluated on the CPU and on the GPU, the GPU both ways. The runs are the same
//! whichever way they go (tested), so the figure that compares them is the
//! evaluations the runs count per second; the candidates sent per second and per call
//! say what the evaluator saw. `graspforge bench` runs [`run_search`].

use std::time::Instant;

use super::params::{Fixed, SearchSpace};
use super::population::run_lockstep;
use super::synth::{evaluate_points, run_seed};
use super::{Optimizer, OptimizerKind};
use crate::eval::cpu::CpuEvaluator;
use crate::eval::gpu::GpuEvaluator;
use crate::eval::{EvalError, Evaluator, Scene};
use crate::hand::Hand;
use crate::mesh::Surface;
use crate::metric::MetricConfig;
use crate::space::ModelSet;

/// One evaluator's search.
#[derive(Clone, Debug, serde::Serialize)]
pub struct SearchRate {
    /// "cpu", "gpu" (its own choice: chains whole only on a hardware GPU), or "gpu,
    /// whole chains" (forced).
    pub path: String,
    pub speculate: bool,
    pub calls: u64,
    pub candidates: u64,
    /// Counted by the runs: the same on every path.
    pub evaluations: usize,
    pub seconds: f64,
    pub evaluations_per_s: f64,
    pub candidates_per_s: f64,
    pub candidates_per_call: f64,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct SearchReport {
    pub runs: usize,
    pub budget: usize,
    pub adapter: String,
    pub paths: Vec<SearchRate>,
    /// The GPU's own path over the CPU's, in evaluations per second.
    pub ratio: f64,
}

/// `runs` seeded DHC runs of `budget` evaluations each on `surface` (the embedded
/// default hand and grasp space, the automatic wrist pose), on the CPU, on the GPU as
/// it chooses, and on the GPU with whole chains.
pub fn run_search(surface: &Surface, runs: usize, budget: usize) -> anyhow::Result<SearchReport> {
    let hand = Hand::embedded_default();
    let set = ModelSet::embedded_default();
    let space = set.get(None, std::path::Path::new("default"))?;
    let search = SearchSpace::new(&hand, space, surface, None, Fixed::default());
    let scene = Scene {
        surface,
        hand: &hand,
        space: Some(space),
        config: MetricConfig::default(),
    };
    let time = |evaluator: &mut dyn Evaluator, speculate: bool| -> Result<(usize, f64), EvalError> {
        let mut opt: Vec<Box<dyn Optimizer>> = (0..runs)
            .map(|r| OptimizerKind::Dhc.create(search.dims(), budget, run_seed(1, r)))
            .collect();
        let t = Instant::now();
        run_lockstep(
            &mut opt,
            speculate,
            |xs, bounds| {
                Ok::<_, EvalError>(
                    evaluate_points(&search, evaluator, xs, bounds)?
                        .iter()
                        .map(|m| m.total as f64)
                        .collect(),
                )
            },
            |_| {},
        )?;
        Ok((opt.iter().map(|r| r.evaluations()).sum(), t.elapsed().as_secs_f64()))
    };
    let rate = |path: &str, speculate: bool, evaluator: &mut dyn Evaluator| -> anyhow::Result<SearchRate> {
        let before = evaluator.stats();
        let (evaluations, seconds) = time(evaluator, speculate)?;
        let after = evaluator.stats();
        let (calls, candidates) = (
            after.submissions - before.submissions,
            after.candidates - before.candidates,
        );
        Ok(SearchRate {
            path: path.into(),
            speculate,
            calls,
            candidates,
            evaluations,
            seconds,
            evaluations_per_s: evaluations as f64 / seconds,
            candidates_per_s: candidates as f64 / seconds,
            candidates_per_call: candidates as f64 / calls.max(1) as f64,
        })
    };
    let mut cpu = CpuEvaluator::new(scene);
    let mut gpu = GpuEvaluator::new(scene)?;
    let own = gpu.speculates();
    let mut paths = vec![rate("cpu", false, &mut cpu)?, rate("gpu", own, &mut gpu)?];
    if !own {
        paths.push(rate("gpu, whole chains", true, &mut gpu)?);
    }
    Ok(SearchReport {
        runs,
        budget,
        adapter: gpu.adapter(),
        ratio: paths[1].evaluations_per_s / paths[0].evaluations_per_s,
        paths,
    })
}

/// The report as lines under a mesh's line in `graspforge bench`.
pub fn table(r: &SearchReport) -> String {
    use std::fmt::Write;
    let mut out = format!(
        "    synthesis search, {} DHC runs x {} evaluations (GPU over CPU {:.2}):\n",
        r.runs, r.budget, r.ratio
    );
    for p in &r.paths {
        let _ = writeln!(
            out,
            "      {:<18} {:>9.0} evaluations/s  {:>9.0} candidates/s  {:>6} calls of {:>7.1}  ({:.2} s)",
            p.path, p.evaluations_per_s, p.candidates_per_s, p.calls, p.candidates_per_call, p.seconds
        );
    }
    out
}
