//! Simulated annealing (Kirkpatrick et al. 1983): one Gaussian proposal per step, the
//! Metropolis rule, a geometric temperature schedule over the budget from
//! `T0_SHARE` of the first value found down by `COOLING`, and a proposal width
//! shrinking with it.

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use super::optimizer::{Optimizer, clip, normal};

/// The starting temperature as a share of the first value's magnitude (M of a random
/// grasp is in the hundreds, so about 10 to 100 for grasps).
pub const T0_SHARE: f64 = 0.1;
/// The last temperature over the first.
pub const COOLING: f64 = 1e-4;
/// Proposal width (share of each range) at the start and the end.
pub const SIGMA0: f64 = 0.2;
pub const SIGMA_END: f64 = 0.005;

pub struct Annealing {
    rng: Pcg64,
    budget: usize,
    used: usize,
    x: Vec<f64>,
    fx: f64,
    best: (Vec<f64>, f64),
    pending: Vec<f64>,
    t0: f64,
}

impl Annealing {
    pub fn new(dims: usize, budget: usize, seed: u64) -> Annealing {
        let mut rng = Pcg64::seed_from_u64(seed);
        let x: Vec<f64> = (0..dims).map(|_| rng.random::<f64>()).collect();
        Annealing {
            rng,
            budget,
            used: 0,
            best: (x.clone(), f64::INFINITY),
            x,
            fx: f64::INFINITY,
            pending: Vec::new(),
            t0: 1.0,
        }
    }

    fn progress(&self) -> f64 {
        self.used as f64 / self.budget.max(1) as f64
    }
}

impl Optimizer for Annealing {
    fn ask(&mut self) -> Vec<Vec<f64>> {
        if self.used >= self.budget {
            return Vec::new();
        }
        let p = if !self.fx.is_finite() {
            self.x.clone()
        } else {
            let t = self.progress();
            let sigma = SIGMA0 * (SIGMA_END / SIGMA0).powf(t);
            clip(self.x.iter().map(|v| v + sigma * normal(&mut self.rng)).collect())
        };
        self.used += 1;
        self.pending = p.clone();
        vec![p]
    }

    fn tell(&mut self, values: &[f64]) {
        let Some(&f) = values.first() else { return };
        if !self.fx.is_finite() {
            self.t0 = T0_SHARE * f.abs().max(1e-12);
        }
        let temperature = self.t0 * COOLING.powf(self.progress());
        let accept =
            !self.fx.is_finite() || f < self.fx || self.rng.random::<f64>() < (-(f - self.fx) / temperature).exp();
        if accept {
            self.x = std::mem::take(&mut self.pending);
            self.fx = f;
        }
        if f < self.best.1 {
            self.best = (self.x.clone(), f);
            if !accept {
                self.best.0 = std::mem::take(&mut self.pending);
            }
        }
    }

    fn optima(&self) -> Vec<(Vec<f64>, f64)> {
        vec![self.best.clone()]
    }

    fn evaluations(&self) -> usize {
        self.used
    }
}
