//! Dynamic hill climbing after Yuret & de la Maza (1993), "Dynamic hill climbing:
//! overcoming the limitations of optimization techniques". Every direction (+ and -
//! along each dimension) has its own step; the directions are tried in turn, one
//! move per evaluation, a success doubling that direction's step and a failure
//! halving it. After a success the sum of the last two successful moves is tried as a
//! combined move, doubled while it keeps succeeding. When every step is tiny the run
//! records its local optimum and restarts at the point, among several random ones,
//! farthest from the optima found so far. Runs advance in lockstep
//! ([`super::population`]), so their moves share evaluator batches.
//!
//! A run asks for a chain ([`Optimizer::chained`]): the moves it would try in turn
//! were each to fail, [`CHAIN_PASSES`] passes over the directions (each direction
//! once, and the combined move) at most, ending where a failure would restart
//! it. Told the values, it replays them in order up to the first success: the run is
//! that of sequential DHC whether the chain was evaluated whole or in turn.

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use super::optimizer::{Optimizer, clip};

/// Initial step, as a share of each parameter's range.
pub const INITIAL_STEP: f64 = 0.25;
/// A run restarts when its largest step is below this.
pub const MIN_STEP: f64 = 2e-3;
/// Random points considered for a restart.
pub const RESTART_CANDIDATES: usize = 16;
/// The longest chain, in passes over the directions (each pass: every direction
/// once, and a combined move).
pub const CHAIN_PASSES: usize = 1;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Pending {
    Start,
    Direction(usize),
    Combined,
}

#[derive(Clone)]
pub struct Dhc {
    rng: Pcg64,
    budget: usize,
    used: usize,
    x: Vec<f64>,
    fx: f64,
    /// Step of direction k: dimension k / 2, sign + for even k.
    steps: Vec<f64>,
    next: usize,
    last_move: Option<Vec<f64>>,
    combined: Option<Vec<f64>>,
    /// The chain asked for: each move and its point.
    pending: Vec<(Pending, Vec<f64>)>,
    optima: Vec<(Vec<f64>, f64)>,
}

impl Dhc {
    pub fn new(dims: usize, budget: usize, seed: u64) -> Dhc {
        let mut rng = Pcg64::seed_from_u64(seed);
        let x = (0..dims).map(|_| rng.random::<f64>()).collect();
        Dhc {
            rng,
            budget,
            used: 0,
            x,
            fx: f64::INFINITY,
            steps: vec![INITIAL_STEP; 2 * dims],
            next: 0,
            last_move: None,
            combined: None,
            pending: Vec::new(),
            optima: Vec::new(),
        }
    }

    fn restart(&mut self) {
        self.optima.push((self.x.clone(), self.fx));
        let n = self.x.len();
        let mut best: Option<(Vec<f64>, f64)> = None;
        for _ in 0..RESTART_CANDIDATES {
            let p: Vec<f64> = (0..n).map(|_| self.rng.random::<f64>()).collect();
            let d = self
                .optima
                .iter()
                .map(|(o, _)| o.iter().zip(&p).map(|(a, b)| (a - b).powi(2)).sum::<f64>())
                .fold(f64::INFINITY, f64::min);
            if best.as_ref().is_none_or(|(_, bd)| d > *bd) {
                best = Some((p, d));
            }
        }
        self.x = best.expect("at least one candidate").0;
        self.fx = f64::INFINITY;
        self.steps = vec![INITIAL_STEP; 2 * n];
        self.last_move = None;
        self.combined = None;
    }

    fn propose(&mut self) -> (Pending, Vec<f64>) {
        if !self.fx.is_finite() {
            return (Pending::Start, self.x.clone());
        }
        if let Some(c) = &self.combined {
            return (
                Pending::Combined,
                clip(self.x.iter().zip(c).map(|(a, b)| a + b).collect()),
            );
        }
        // The next direction whose move stays inside the box and moves at all.
        for _ in 0..self.steps.len() {
            let k = self.next;
            self.next = (self.next + 1) % self.steps.len();
            let (dim, sign) = (k / 2, if k % 2 == 0 { 1.0 } else { -1.0 });
            let mut p = self.x.clone();
            p[dim] = (p[dim] + sign * self.steps[k]).clamp(0.0, 1.0);
            if p[dim] != self.x[dim] {
                return (Pending::Direction(k), p);
            }
            self.steps[k] *= 0.5;
        }
        // Every direction is blocked by the box: restart.
        self.restart();
        (Pending::Start, self.x.clone())
    }

    /// Takes the value `f` of move `kind` to `p` (the last proposed): true when it
    /// ends a chain, by starting, succeeding or restarting the run.
    fn take(&mut self, kind: Pending, p: Vec<f64>, f: f64) -> bool {
        if let Pending::Start = kind {
            self.x = p;
            self.fx = f;
            return true;
        }
        if f < self.fx {
            let mv: Vec<f64> = p.iter().zip(&self.x).map(|(a, b)| a - b).collect();
            match kind {
                Pending::Direction(k) => {
                    self.steps[k] = (self.steps[k] * 2.0).min(0.5);
                    self.combined = self
                        .last_move
                        .as_ref()
                        .map(|l| l.iter().zip(&mv).map(|(a, b)| a + b).collect());
                    self.next = k;
                }
                Pending::Combined => {
                    self.combined = Some(mv.iter().map(|v| 2.0 * v).collect());
                }
                Pending::Start => unreachable!("handled above"),
            }
            self.last_move = Some(mv);
            self.x = p;
            self.fx = f;
            return true;
        }
        match kind {
            Pending::Direction(k) => self.steps[k] *= 0.5,
            _ => self.combined = None,
        }
        if self.steps.iter().copied().fold(0.0, f64::max) < MIN_STEP {
            self.restart();
            return true;
        }
        false
    }
}

impl Optimizer for Dhc {
    /// The moves sequential DHC would try in turn were each to fail (found by trying
    /// them on a copy), at most [`CHAIN_PASSES`] passes and the budget left.
    fn ask(&mut self) -> Vec<Vec<f64>> {
        let left = self.budget.saturating_sub(self.used);
        let longest = left.min(CHAIN_PASSES * (self.steps.len() + 1));
        self.pending.clear();
        if longest == 0 {
            return Vec::new();
        }
        let mut trial = self.clone();
        while self.pending.len() < longest {
            let (kind, p) = trial.propose();
            self.pending.push((kind, p.clone()));
            if trial.take(kind, p, f64::INFINITY) {
                break;
            }
        }
        self.pending.iter().map(|(_, p)| p.clone()).collect()
    }

    fn chained(&self) -> bool {
        true
    }

    /// A move matters only when it beats the current point; the start, always.
    fn bounds(&self) -> Vec<f64> {
        self.pending
            .iter()
            .map(|(kind, _)| match kind {
                Pending::Start => f64::INFINITY,
                _ => self.fx,
            })
            .collect()
    }

    /// Replays the chain's moves on the run, one evaluation each, up to the first
    /// that ends it; the rest are neither used nor counted.
    fn tell(&mut self, values: &[f64]) {
        let pending = std::mem::take(&mut self.pending);
        for ((kind, p), &f) in pending.into_iter().zip(values) {
            let (again, q) = self.propose();
            debug_assert!(again == kind && q == p, "a chain replays as it was asked");
            self.used += 1;
            if self.take(kind, p, f) {
                break;
            }
        }
    }

    fn optima(&self) -> Vec<(Vec<f64>, f64)> {
        let mut o = self.optima.clone();
        if self.fx.is_finite() {
            o.push((self.x.clone(), self.fx));
        }
        o.sort_by(|a, b| a.1.total_cmp(&b.1));
        o
    }

    fn evaluations(&self) -> usize {
        self.used
    }
}
