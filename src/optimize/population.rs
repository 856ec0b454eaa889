//! Many independent optimizer runs advanced in lockstep: every round gathers the asks
//! of every run into one batch for the evaluator and hands each run its values back.
//! A chained ask ([`Optimizer::chained`]: DHC's next moves, tried in turn) goes into
//! the batch whole when the evaluator prefers large batches (`speculate`: a hardware
//! GPU), the values past its first success unused and uncounted; otherwise one point a
//! round, the chain ending at its first success, so that no evaluation is wasted (the
//! CPU, lavapipe). The runs are the same either way.

use super::Optimizer;

/// A run's open ask: its points and bounds, whether they form a chain, and the values
/// it has so far.
struct Asked {
    points: Vec<Vec<f64>>,
    bounds: Vec<f64>,
    chained: bool,
    values: Vec<f64>,
}

impl Asked {
    /// The points of this round: the chain's next one when it is taken in turn, else
    /// every point.
    fn now(&self, speculate: bool) -> std::ops::Range<usize> {
        if self.chained && !speculate {
            self.values.len()..self.values.len() + 1
        } else {
            0..self.points.len()
        }
    }

    /// Whether the run can be told: every value is in, or the chain's last one beat
    /// its bound.
    fn complete(&self) -> bool {
        let n = self.values.len();
        n == self.points.len() || (self.chained && n > 0 && self.values[n - 1] < self.bounds[n - 1])
    }
}

/// Runs every optimizer until its budget is spent. `evaluate` scores a batch of
/// points (from any runs, in order) given each point's bound (see
/// [`Optimizer::bounds`]); `speculate` sends chains whole (see the module's doc);
/// `progress` hears the evaluations the runs have used so far.
pub fn run_lockstep<E>(
    runs: &mut [Box<dyn Optimizer>],
    speculate: bool,
    mut evaluate: impl FnMut(&[Vec<f64>], &[f64]) -> Result<Vec<f64>, E>,
    mut progress: impl FnMut(usize),
) -> Result<(), E> {
    let mut asked: Vec<Option<Asked>> = runs.iter().map(|_| None).collect();
    loop {
        for (run, a) in runs.iter_mut().zip(asked.iter_mut()) {
            if a.is_none() {
                let points = run.ask();
                if !points.is_empty() {
                    let b = run.bounds();
                    let bounds = (0..points.len())
                        .map(|i| b.get(i).copied().unwrap_or(f64::INFINITY))
                        .collect();
                    *a = Some(Asked {
                        points,
                        bounds,
                        chained: run.chained(),
                        values: Vec::new(),
                    });
                }
            }
        }
        let (mut batch, mut bounds) = (Vec::new(), Vec::new());
        for a in asked.iter().flatten() {
            let now = a.now(speculate);
            batch.extend_from_slice(&a.points[now.clone()]);
            bounds.extend_from_slice(&a.bounds[now]);
        }
        if batch.is_empty() {
            return Ok(());
        }
        let values = evaluate(&batch, &bounds)?;
        let mut at = 0;
        for (run, slot) in runs.iter_mut().zip(asked.iter_mut()) {
            let Some(a) = slot else { continue };
            let n = a.now(speculate).len();
            a.values.extend_from_slice(&values[at..at + n]);
            at += n;
            if a.complete() {
                run.tell(&a.values);
                *slot = None;
            }
        }
        progress(runs.iter().map(|r| r.evaluations()).sum());
    }
}
