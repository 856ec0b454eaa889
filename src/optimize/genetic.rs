//! A real-coded genetic algorithm: a population of 20, tournament selection (3),
//! BLX-0.5 crossover, Gaussian mutation shrinking over the budget, two elites.

use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64;

use super::optimizer::{Optimizer, clip, normal};

pub const POPULATION: usize = 20;
pub const TOURNAMENT: usize = 3;
pub const ELITES: usize = 2;
pub const BLX_ALPHA: f64 = 0.5;

pub struct Genetic {
    rng: Pcg64,
    budget: usize,
    used: usize,
    population: Vec<(Vec<f64>, f64)>,
    pending: Vec<Vec<f64>>,
    best: (Vec<f64>, f64),
    dims: usize,
}

impl Genetic {
    pub fn new(dims: usize, budget: usize, seed: u64) -> Genetic {
        Genetic {
            rng: Pcg64::seed_from_u64(seed),
            budget,
            used: 0,
            population: Vec::new(),
            pending: Vec::new(),
            best: (vec![0.5; dims], f64::INFINITY),
            dims,
        }
    }

    fn pick(&mut self) -> usize {
        (0..TOURNAMENT)
            .map(|_| self.rng.random_range(0..self.population.len()))
            .min_by(|&a, &b| self.population[a].1.total_cmp(&self.population[b].1))
            .expect("a tournament has entrants")
    }
}

impl Optimizer for Genetic {
    fn ask(&mut self) -> Vec<Vec<f64>> {
        let left = self.budget - self.used;
        if left == 0 {
            return Vec::new();
        }
        let size = POPULATION.min(left);
        let mut next = Vec::with_capacity(size);
        if self.population.is_empty() {
            for _ in 0..size {
                next.push((0..self.dims).map(|_| self.rng.random::<f64>()).collect());
            }
        } else {
            self.population.sort_by(|a, b| a.1.total_cmp(&b.1));
            for e in self.population.iter().take(ELITES.min(size)) {
                next.push(e.0.clone());
            }
            let t = self.used as f64 / self.budget.max(1) as f64;
            let sigma = 0.1 * (1.0 - t) + 0.01;
            while next.len() < size {
                let (a, b) = (self.pick(), self.pick());
                let child: Vec<f64> = (0..self.dims)
                    .map(|k| {
                        let (x, y) = (self.population[a].0[k], self.population[b].0[k]);
                        let (lo, hi) = (x.min(y), x.max(y));
                        let span = hi - lo;
                        let mut v = self.rng.random_range(lo - BLX_ALPHA * span..=hi + BLX_ALPHA * span);
                        if self.rng.random::<f64>() < 1.0 / self.dims as f64 {
                            v += sigma * normal(&mut self.rng);
                        }
                        v
                    })
                    .collect();
                next.push(clip(child));
            }
        }
        self.used += next.len();
        self.pending = next.clone();
        next
    }

    fn tell(&mut self, values: &[f64]) {
        let pending = std::mem::take(&mut self.pending);
        self.population = pending.into_iter().zip(values.iter().copied()).collect();
        for (x, f) in &self.population {
            if *f < self.best.1 {
                self.best = (x.clone(), *f);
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
