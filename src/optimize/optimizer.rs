//! The ask/tell interface every optimizer implements, and helpers they share.

/// An optimizer that asks for batches of points in [0, 1]^n and is told their values
/// (lower is better). It never asks for more than its remaining budget.
pub trait Optimizer: Send {
    /// The next points to evaluate; empty when the budget is spent.
    fn ask(&mut self) -> Vec<Vec<f64>>;
    /// For each point of the last `ask`, the value it must beat to change anything:
    /// a value at or above it may be any value at or above it (an evaluator may stop
    /// early and give a lower bound), and the run goes on exactly as with the exact
    /// one. Infinity (the default) asks for the exact value.
    fn bounds(&self) -> Vec<f64> {
        Vec::new()
    }
    /// Whether the points of the last `ask` form a chain: moves tried in turn, each
    /// mattering only when none before it beat its bound. `tell` then takes the values
    /// of any prefix that reaches the first point beating its bound, or of them all:
    /// the run goes on the same either way, and counts only the evaluations it used.
    /// An evaluator that prefers batches evaluates a chain at once; one that does not
    /// evaluates it in turn and stops at the first success ([`super::population`]).
    fn chained(&self) -> bool {
        false
    }
    /// The values of the points of the last `ask`, in order (of a prefix of them, for
    /// a chain: see [`Optimizer::chained`]).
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
