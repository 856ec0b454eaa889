//! Dynamic hill climbing after Yuret & de la Maza (1993), "Dynamic hill climbing:
//! overcoming the limitations of optimization techniques". Each dimension has its own
//! step, which doubles when a move along it succeeds and halves for every dimension
//! when none does; the sum of the last two successful moves is tried as a combined
//! move (and doubled when it wins); when every step is tiny the run records its local
//! optimum and restarts at the point, among several random ones, farthest from the
//! optima found so far. One ask evaluates every move of an iteration (2n + 1
//! candidates), so many runs fill large batches.

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use super::{Optimizer, clip};

/// Initial step, as a share of each parameter's range.
pub const INITIAL_STEP: f64 = 0.25;
/// A run restarts when its largest step is below this.
pub const MIN_STEP: f64 = 2e-3;
/// Random points considered for a restart.
pub const RESTART_CANDIDATES: usize = 16;

pub struct Dhc {
    rng: Pcg64,
    budget: usize,
    used: usize,
    x: Vec<f64>,
    fx: f64,
    steps: Vec<f64>,
    combined: Vec<f64>,
    last_move: Vec<f64>,
    pending: Vec<Vec<f64>>,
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
            steps: vec![INITIAL_STEP; dims],
            combined: vec![0.0; dims],
            last_move: vec![0.0; dims],
            pending: Vec::new(),
            optima: Vec::new(),
        }
    }

    fn restart(&mut self) {
        if self.fx.is_finite() {
            self.optima.push((self.x.clone(), self.fx));
        }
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
        self.steps = vec![INITIAL_STEP; n];
        self.combined = vec![0.0; n];
        self.last_move = vec![0.0; n];
    }
}

impl Optimizer for Dhc {
    fn ask(&mut self) -> Vec<Vec<f64>> {
        let left = self.budget - self.used;
        if left == 0 {
            return Vec::new();
        }
        let mut c = Vec::new();
        if !self.fx.is_finite() {
            c.push(self.x.clone());
        } else {
            if self.combined.iter().any(|v| *v != 0.0) {
                c.push(clip(self.x.iter().zip(&self.combined).map(|(a, b)| a + b).collect()));
            }
            for i in 0..self.x.len() {
                for s in [1.0, -1.0] {
                    let mut p = self.x.clone();
                    p[i] = (p[i] + s * self.steps[i]).clamp(0.0, 1.0);
                    if p[i] != self.x[i] {
                        c.push(p);
                    }
                }
            }
        }
        c.truncate(left);
        self.used += c.len();
        self.pending = c.clone();
        c
    }

    fn tell(&mut self, values: &[f64]) {
        let pending = std::mem::take(&mut self.pending);
        if !self.fx.is_finite() {
            self.fx = values.first().copied().unwrap_or(f64::INFINITY);
            return;
        }
        let best = (0..values.len()).min_by(|&a, &b| values[a].total_cmp(&values[b]));
        match best {
            Some(b) if values[b] < self.fx => {
                let mv: Vec<f64> = pending[b].iter().zip(&self.x).map(|(a, c)| a - c).collect();
                let was_combined = self.combined.iter().any(|v| *v != 0.0) && b == 0;
                if was_combined {
                    self.combined.iter_mut().for_each(|v| *v *= 2.0);
                } else {
                    for (i, m) in mv.iter().enumerate() {
                        if *m != 0.0 {
                            self.steps[i] = (self.steps[i] * 2.0).min(0.5);
                        }
                    }
                    self.combined = mv.iter().zip(&self.last_move).map(|(a, b)| a + b).collect();
                }
                self.last_move = mv;
                self.x = pending[b].clone();
                self.fx = values[b];
            }
            _ => {
                self.steps.iter_mut().for_each(|s| *s *= 0.5);
                self.combined.iter_mut().for_each(|v| *v = 0.0);
                if self.steps.iter().copied().fold(0.0, f64::max) < MIN_STEP {
                    self.restart();
                }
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
