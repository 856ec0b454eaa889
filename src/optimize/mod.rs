//! Grasp synthesis: optimizers over a box-bounded, normalised parameter space
//! ([`params::SearchSpace`]: grasp-space coordinates and the wrist pose), advanced in
//! lockstep so that every evaluator submission carries the candidates of every run
//! ([`population`]), and the best distinct grasps picked from what they found
//! ([`distinct`]). [`synth`] ties it together for the `synth` command.

pub mod anneal;
pub mod dhc;
pub mod distinct;
pub mod experiment;
pub mod genetic;
pub mod params;
pub mod population;
pub mod synth;

use serde::{Deserialize, Serialize};

/// Which optimizer.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum OptimizerKind {
    /// Dynamic hill climbing (Yuret & de la Maza 1993), the paper's choice.
    Dhc,
    /// Simulated annealing.
    Sa,
    /// A genetic algorithm.
    Ga,
}

impl OptimizerKind {
    pub fn name(self) -> &'static str {
        match self {
            OptimizerKind::Dhc => "dhc",
            OptimizerKind::Sa => "sa",
            OptimizerKind::Ga => "ga",
        }
    }

    /// A seeded optimizer over `dims` parameters in [0, 1], with `budget` evaluations.
    pub fn create(self, dims: usize, budget: usize, seed: u64) -> Box<dyn Optimizer> {
        match self {
            OptimizerKind::Dhc => Box::new(dhc::Dhc::new(dims, budget, seed)),
            OptimizerKind::Sa => Box::new(anneal::Annealing::new(dims, budget, seed)),
            OptimizerKind::Ga => Box::new(genetic::Genetic::new(dims, budget, seed)),
        }
    }
}

/// An optimizer that asks for batches of points in [0, 1]^n and is told their values
/// (lower is better). It never asks for more than its remaining budget.
pub trait Optimizer: Send {
    /// The next points to evaluate; empty when the budget is spent.
    fn ask(&mut self) -> Vec<Vec<f64>>;
    /// The values of the points of the last `ask`, in order.
    fn tell(&mut self, values: &[f64]);
    /// Every local optimum found (a run may restart), best first; the overall best is
    /// the first.
    fn optima(&self) -> Vec<(Vec<f64>, f64)>;
    fn evaluations(&self) -> usize;
}

/// Clamps a point into the unit box.
pub(crate) fn clip(mut x: Vec<f64>) -> Vec<f64> {
    x.iter_mut().for_each(|v| *v = v.clamp(0.0, 1.0));
    x
}

/// A standard normal sample (Box-Muller).
pub(crate) fn normal(rng: &mut impl rand::Rng) -> f64 {
    let u: f64 = rng.random_range(f64::EPSILON..1.0);
    (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * rng.random::<f64>()).cos()
}
