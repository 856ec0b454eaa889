//! Many independent optimizer runs advanced in lockstep: every round gathers the asks
//! of every run into one batch for the evaluator and hands each run its values back.

use super::Optimizer;

/// Runs every optimizer until its budget is spent. `evaluate` scores a batch of
/// points (from any runs, in order) given each point's bound (see
/// [`Optimizer::bounds`]); `progress` hears the evaluations done so far.
pub fn run_lockstep<E>(
    runs: &mut [Box<dyn Optimizer>],
    mut evaluate: impl FnMut(&[Vec<f64>], &[f64]) -> Result<Vec<f64>, E>,
    mut progress: impl FnMut(usize),
) -> Result<(), E> {
    let mut done = 0;
    loop {
        let asks: Vec<Vec<Vec<f64>>> = runs.iter_mut().map(|r| r.ask()).collect();
        let batch: Vec<Vec<f64>> = asks.iter().flatten().cloned().collect();
        if batch.is_empty() {
            return Ok(());
        }
        let mut bounds = Vec::with_capacity(batch.len());
        for (run, ask) in runs.iter().zip(&asks) {
            let b = run.bounds();
            bounds.extend((0..ask.len()).map(|i| b.get(i).copied().unwrap_or(f64::INFINITY)));
        }
        let values = evaluate(&batch, &bounds)?;
        let mut at = 0;
        for (run, ask) in runs.iter_mut().zip(&asks) {
            if !ask.is_empty() {
                run.tell(&values[at..at + ask.len()]);
                at += ask.len();
            }
        }
        done += batch.len();
        progress(done);
    }
}
