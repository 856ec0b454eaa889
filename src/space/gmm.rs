//! Gaussian mixtures with full covariances in the grasp space (paper eq. 3-4): EM from
//! k-means++ seeds with several seeded restarts and a covariance floor, K chosen by
//! minimum BIC. Sums are taken over fixed chunks in a fixed order, so a fit is the
//! same for a seed whatever the number of threads.

use rand::{Rng, SeedableRng};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use super::pca::MAX_DIMS;

/// Floats per component in [`Gmm::packed`]: the mean (`MAX_DIMS`), the lower Cholesky
/// factor (`MAX_DIMS` x `MAX_DIMS`, row-major), then the log of weight x normaliser.
pub const PACKED_STRIDE: usize = MAX_DIMS + MAX_DIMS * MAX_DIMS + 1;

/// How EM runs.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct EmConfig {
    /// Restarts per K from different k-means++ seeds; the best likelihood is kept.
    pub restarts: usize,
    pub max_iterations: usize,
    /// Stop when the mean log-likelihood per sample improves by less than this
    /// (1e-3, scikit-learn's default for its GaussianMixture).
    pub tolerance: f64,
    /// Added to every covariance's diagonal, relative to the data's mean variance per
    /// dimension: keeps components from collapsing onto a point.
    pub covariance_floor: f64,
}

impl Default for EmConfig {
    fn default() -> Self {
        EmConfig {
            restarts: 3,
            max_iterations: 300,
            tolerance: 1e-3,
            covariance_floor: 1e-4,
        }
    }
}

/// A fitted mixture, plus what evaluating it needs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Gmm {
    pub weights: Vec<f64>,
    pub means: Vec<Vec<f64>>,
    /// Row-major d x d per component.
    pub covariances: Vec<Vec<Vec<f64>>>,
    #[serde(skip)]
    cache: Vec<Component>,
}

/// A component ready to evaluate: the inverse of its Cholesky factor and its log of
/// weight x normaliser.
#[derive(Clone, Debug, PartialEq, Default)]
struct Component {
    mean: [f64; MAX_DIMS],
    /// Lower-triangular Cholesky factor L (Σ = L Lᵀ), row-major MAX_DIMS x MAX_DIMS.
    chol: [[f64; MAX_DIMS]; MAX_DIMS],
    log_scale: f64,
}

fn cholesky(c: &[Vec<f64>]) -> Option<[[f64; MAX_DIMS]; MAX_DIMS]> {
    let d = c.len();
    let mut l = [[0f64; MAX_DIMS]; MAX_DIMS];
    for i in 0..d {
        for j in 0..=i {
            let s: f64 = (0..j).map(|k| l[i][k] * l[j][k]).sum();
            if i == j {
                let v = c[i][i] - s;
                if !(v > 0.0) || !v.is_finite() {
                    return None;
                }
                l[i][j] = v.sqrt();
            } else {
                l[i][j] = (c[i][j] - s) / l[j][j];
            }
        }
    }
    Some(l)
}

impl Gmm {
    /// Builds a mixture from its parameters, checking them.
    pub fn new(weights: Vec<f64>, means: Vec<Vec<f64>>, covariances: Vec<Vec<Vec<f64>>>) -> Result<Gmm, String> {
        let k = weights.len();
        if k == 0 {
            return Err("a mixture needs at least one component".into());
        }
        if means.len() != k || covariances.len() != k {
            return Err(format!(
                "{k} weights but {} means and {} covariances",
                means.len(),
                covariances.len()
            ));
        }
        let d = means[0].len();
        if d == 0 || d > MAX_DIMS {
            return Err(format!("{d} dimensions: 1 to {MAX_DIMS} are supported"));
        }
        let sum: f64 = weights.iter().sum();
        if weights.iter().any(|w| !(w.is_finite() && *w >= 0.0)) || (sum - 1.0).abs() > 1e-6 {
            return Err(format!(
                "the weights must be non-negative and sum to 1 (they sum to {sum})"
            ));
        }
        let mut cache = Vec::with_capacity(k);
        for c in 0..k {
            if means[c].len() != d || covariances[c].len() != d || covariances[c].iter().any(|r| r.len() != d) {
                return Err(format!("component {c} is not {d}-dimensional"));
            }
            if means[c]
                .iter()
                .chain(covariances[c].iter().flatten())
                .any(|v| !v.is_finite())
            {
                return Err(format!("component {c} has a non-finite number"));
            }
            for i in 0..d {
                for j in 0..i {
                    if (covariances[c][i][j] - covariances[c][j][i]).abs() > 1e-9 * (1.0 + covariances[c][i][j].abs()) {
                        return Err(format!("the covariance of component {c} is not symmetric"));
                    }
                }
            }
            let chol = cholesky(&covariances[c])
                .ok_or_else(|| format!("the covariance of component {c} is not positive definite"))?;
            let log_det: f64 = (0..d).map(|i| 2.0 * chol[i][i].ln()).sum();
            let mut mean = [0f64; MAX_DIMS];
            mean[..d].copy_from_slice(&means[c]);
            cache.push(Component {
                mean,
                chol,
                log_scale: weights[c].ln() - 0.5 * (d as f64 * (2.0 * std::f64::consts::PI).ln() + log_det),
            });
        }
        Ok(Gmm {
            weights,
            means,
            covariances,
            cache,
        })
    }

    pub fn k(&self) -> usize {
        self.weights.len()
    }

    pub fn dims(&self) -> usize {
        self.means[0].len()
    }

    /// Rebuilds the evaluation cache after deserializing.
    pub fn prepared(self) -> Result<Gmm, String> {
        Gmm::new(self.weights, self.means, self.covariances)
    }

    /// `log(w_k N(x | mu_k, Sigma_k))` for every component.
    #[inline]
    fn component_logs(&self, x: &[f64], out: &mut [f64]) {
        let d = self.dims();
        for (c, o) in self.cache.iter().zip(out.iter_mut()) {
            // Solve L y = x - mu; the Mahalanobis distance is |y|^2.
            let mut y = [0f64; MAX_DIMS];
            let mut m = 0.0;
            for i in 0..d {
                let s: f64 = (0..i).map(|k| c.chol[i][k] * y[k]).sum();
                y[i] = (x[i] - c.mean[i] - s) / c.chol[i][i];
                m += y[i] * y[i];
            }
            *o = c.log_scale - 0.5 * m;
        }
    }

    /// The natural log of the density at `x` (eq. 3), by log-sum-exp.
    pub fn log_density(&self, x: &[f64]) -> f64 {
        let mut logs = [0f64; 64];
        let k = self.k();
        if k > logs.len() {
            let mut v = vec![0f64; k];
            self.component_logs(x, &mut v);
            return log_sum_exp(&v);
        }
        self.component_logs(x, &mut logs[..k]);
        log_sum_exp(&logs[..k])
    }

    /// The density at `x` (eq. 3).
    pub fn density(&self, x: &[f64]) -> f64 {
        self.log_density(x).exp()
    }

    /// The mixture as the GPU evaluator reads it: per component its mean (MAX_DIMS
    /// numbers), the lower Cholesky factor of its covariance (MAX_DIMS x MAX_DIMS,
    /// row-major) and the log of weight x normaliser.
    pub fn packed(&self) -> Vec<f32> {
        let mut out = Vec::with_capacity(self.k() * PACKED_STRIDE);
        for c in &self.cache {
            out.extend(c.mean.iter().map(|&v| v as f32));
            out.extend(c.chol.iter().flatten().map(|&v| v as f32));
            out.push(c.log_scale as f32);
        }
        out
    }

    /// Free parameters: K - 1 weights, K d means, K d (d + 1) / 2 covariance entries.
    pub fn parameters(k: usize, d: usize) -> usize {
        k - 1 + k * d + k * d * (d + 1) / 2
    }

    /// The mixture of the first `dims` coordinates (exact marginal).
    pub fn marginal(&self, dims: usize) -> Gmm {
        Gmm::new(
            self.weights.clone(),
            self.means.iter().map(|m| m[..dims].to_vec()).collect(),
            self.covariances
                .iter()
                .map(|c| c[..dims].iter().map(|r| r[..dims].to_vec()).collect())
                .collect(),
        )
        .expect("a marginal of a valid mixture is valid")
    }
}

fn log_sum_exp(v: &[f64]) -> f64 {
    let m = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    if !m.is_finite() {
        return m;
    }
    m + v.iter().map(|x| (x - m).exp()).sum::<f64>().ln()
}

/// Samples (rows of `d` numbers, flattened).
pub struct Samples<'a> {
    pub data: &'a [f64],
    pub d: usize,
}

impl Samples<'_> {
    pub fn len(&self) -> usize {
        self.data.len() / self.d
    }
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }
    fn row(&self, i: usize) -> &[f64] {
        &self.data[i * self.d..(i + 1) * self.d]
    }
}

const CHUNK: usize = 2048;

/// Sufficient statistics of one E-step.
struct Stats {
    n: Vec<f64>,
    sx: Vec<Vec<f64>>,
    sxx: Vec<Vec<Vec<f64>>>,
    log_likelihood: f64,
}

fn e_step(g: &Gmm, s: &Samples) -> Stats {
    let (k, d) = (g.k(), s.d);
    let zero = || Stats {
        n: vec![0.0; k],
        sx: vec![vec![0.0; d]; k],
        sxx: vec![vec![vec![0.0; d]; d]; k],
        log_likelihood: 0.0,
    };
    let chunks: Vec<Stats> = (0..s.len().div_ceil(CHUNK))
        .into_par_iter()
        .map(|c| {
            let mut st = zero();
            let mut logs = vec![0f64; k];
            for i in c * CHUNK..((c + 1) * CHUNK).min(s.len()) {
                let x = s.row(i);
                g.component_logs(x, &mut logs);
                // One exp per component: responsibilities are exp(l - max) / their sum;
                // components more than 40 nats below the best (r < 4e-18) are skipped.
                let m = logs.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                let mut sum = 0.0;
                for l in logs.iter_mut() {
                    *l = if *l - m > -40.0 { (*l - m).exp() } else { 0.0 };
                    sum += *l;
                }
                st.log_likelihood += m + sum.ln();
                for j in 0..k {
                    if logs[j] == 0.0 {
                        continue;
                    }
                    let r = logs[j] / sum;
                    st.n[j] += r;
                    for a in 0..d {
                        st.sx[j][a] += r * x[a];
                        for b in 0..=a {
                            st.sxx[j][a][b] += r * x[a] * x[b];
                        }
                    }
                }
            }
            st
        })
        .collect();
    // Summed in chunk order: the same result on any number of threads.
    chunks.into_iter().fold(zero(), |mut acc, c| {
        acc.log_likelihood += c.log_likelihood;
        for j in 0..k {
            acc.n[j] += c.n[j];
            for a in 0..d {
                acc.sx[j][a] += c.sx[j][a];
                for b in 0..=a {
                    acc.sxx[j][a][b] += c.sxx[j][a][b];
                }
            }
        }
        acc
    })
}

fn m_step(st: &Stats, n: usize, d: usize, floor: f64, old: &Gmm) -> Gmm {
    let k = st.n.len();
    let mut weights = Vec::with_capacity(k);
    let mut means = Vec::with_capacity(k);
    let mut covs = Vec::with_capacity(k);
    for j in 0..k {
        if st.n[j] < 1e-9 * n as f64 + 1e-12 {
            // An empty component keeps its place and shape, with a negligible weight.
            weights.push(1e-12);
            means.push(old.means[j].clone());
            covs.push(old.covariances[j].clone());
            continue;
        }
        let nj = st.n[j];
        let mu: Vec<f64> = st.sx[j].iter().map(|v| v / nj).collect();
        let mut c = vec![vec![0f64; d]; d];
        for a in 0..d {
            for b in 0..=a {
                let v = st.sxx[j][a][b] / nj - mu[a] * mu[b];
                c[a][b] = v;
                c[b][a] = v;
            }
            c[a][a] += floor;
        }
        weights.push(nj / n as f64);
        means.push(mu);
        covs.push(c);
    }
    let total: f64 = weights.iter().sum();
    weights.iter_mut().for_each(|w| *w /= total);
    Gmm::new(weights, means, covs).unwrap_or_else(|_| old.clone())
}

/// k-means++ seeding (Arthur & Vassilvitskii 2007) and a few Lloyd iterations: the
/// starting mixture of EM.
fn kmeans_pp(s: &Samples, k: usize, floor: f64, rng: &mut impl Rng) -> Gmm {
    let (n, d) = (s.len(), s.d);
    let dist2 = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>();
    let mut centres: Vec<Vec<f64>> = vec![s.row(rng.random_range(0..n)).to_vec()];
    let mut best: Vec<f64> = (0..n).map(|i| dist2(s.row(i), &centres[0])).collect();
    while centres.len() < k {
        let total: f64 = best.iter().sum();
        let next = if total > 0.0 {
            let mut x = rng.random::<f64>() * total;
            let mut pick = n - 1;
            for (i, b) in best.iter().enumerate() {
                if x < *b {
                    pick = i;
                    break;
                }
                x -= b;
            }
            pick
        } else {
            rng.random_range(0..n)
        };
        centres.push(s.row(next).to_vec());
        let c = centres.last().expect("just pushed");
        for i in 0..n {
            best[i] = best[i].min(dist2(s.row(i), c));
        }
    }
    let mut assign = vec![0usize; n];
    for _ in 0..10 {
        assign.par_iter_mut().enumerate().for_each(|(i, a)| {
            let x = s.row(i);
            *a = (0..k)
                .min_by(|&a, &b| dist2(x, &centres[a]).total_cmp(&dist2(x, &centres[b])))
                .unwrap_or(0);
        });
        let mut sums = vec![vec![0f64; d]; k];
        let mut counts = vec![0usize; k];
        for i in 0..n {
            counts[assign[i]] += 1;
            for a in 0..d {
                sums[assign[i]][a] += s.row(i)[a];
            }
        }
        for j in 0..k {
            if counts[j] > 0 {
                centres[j] = sums[j].iter().map(|v| v / counts[j] as f64).collect();
            }
        }
    }
    // Covariances and weights from the hard assignment.
    let mut covs = vec![vec![vec![0f64; d]; d]; k];
    let mut counts = vec![0f64; k];
    for i in 0..n {
        let (j, x) = (assign[i], s.row(i));
        counts[j] += 1.0;
        for a in 0..d {
            for b in 0..d {
                covs[j][a][b] += (x[a] - centres[j][a]) * (x[b] - centres[j][b]);
            }
        }
    }
    for j in 0..k {
        for a in 0..d {
            for b in 0..d {
                covs[j][a][b] = if counts[j] > 1.0 {
                    covs[j][a][b] / counts[j]
                } else {
                    0.0
                };
            }
            covs[j][a][a] += floor.max(1e-300);
        }
    }
    let weights: Vec<f64> = counts
        .iter()
        .map(|c| (c + 1e-9) / (n as f64 + 1e-9 * k as f64))
        .collect();
    let total: f64 = weights.iter().sum();
    Gmm::new(weights.iter().map(|w| w / total).collect(), centres, covs).expect("k-means gives a valid mixture")
}

/// The mean of every dimension's variance: the scale of the covariance floor.
fn mean_variance(s: &Samples) -> f64 {
    let (n, d) = (s.len() as f64, s.d);
    (0..d)
        .map(|a| {
            let m = (0..s.len()).map(|i| s.row(i)[a]).sum::<f64>() / n;
            (0..s.len()).map(|i| (s.row(i)[a] - m).powi(2)).sum::<f64>() / n
        })
        .sum::<f64>()
        / d as f64
}

/// EM for `k` components: the best of `config.restarts` seeded runs. Returns the
/// mixture and its total log-likelihood.
pub fn fit(s: &Samples, k: usize, seed: u64, config: &EmConfig) -> (Gmm, f64) {
    let floor = config.covariance_floor * mean_variance(s).max(1e-12);
    let n = s.len();
    // Restarts run side by side; the best likelihood wins, ties to the first restart.
    let runs: Vec<(Gmm, f64)> = (0..config.restarts.max(1))
        .into_par_iter()
        .map(|r| {
            let mut rng = rand_pcg::Pcg64::seed_from_u64(
                seed ^ ((k as u64) << 32) ^ (r as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15),
            );
            let mut g = kmeans_pp(s, k.min(n), floor, &mut rng);
            let mut last = f64::NEG_INFINITY;
            for _ in 0..config.max_iterations {
                let st = e_step(&g, s);
                if (st.log_likelihood - last) / (n as f64) < config.tolerance {
                    // Converged: `g` is the mixture this likelihood belongs to.
                    return (g, st.log_likelihood);
                }
                last = st.log_likelihood;
                g = m_step(&st, n, s.d, floor, &g);
            }
            let ll = e_step(&g, s).log_likelihood;
            (g, ll)
        })
        .collect();
    runs.into_iter()
        .fold(None, |best: Option<(Gmm, f64)>, run| match best {
            Some(b) if b.1 >= run.1 => Some(b),
            _ => Some(run),
        })
        .expect("at least one restart")
}

/// One row of the BIC table.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BicRow {
    pub k: usize,
    pub bic: f64,
    pub log_likelihood: f64,
}

/// The largest K worth trying on `n` samples: at most one free parameter per two
/// samples, so that components cannot collapse onto single points of a small set.
pub fn largest_k(n: usize, d: usize, max_k: usize) -> usize {
    (1..=max_k)
        .take_while(|&k| Gmm::parameters(k, d) * 2 <= n)
        .last()
        .unwrap_or(1)
}

/// Fits K = 1..=max_k (see [`largest_k`]) and keeps the mixture of minimum
/// BIC = -2 log L + p ln n.
pub fn select(s: &Samples, max_k: usize, seed: u64, config: &EmConfig) -> (Gmm, Vec<BicRow>) {
    let n = s.len();
    let mut table = Vec::new();
    let mut best: Option<(Gmm, f64)> = None;
    for k in 1..=largest_k(n, s.d, max_k) {
        let (g, ll) = fit(s, k, seed, config);
        let bic = -2.0 * ll + Gmm::parameters(k, s.d) as f64 * (n as f64).ln();
        table.push(BicRow {
            k,
            bic,
            log_likelihood: ll,
        });
        if best.as_ref().is_none_or(|(_, b)| bic < *b) {
            best = Some((g, bic));
        }
    }
    (best.expect("at least K = 1").0, table)
}
