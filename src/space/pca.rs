//! PCA of postures (paper eq. 1-2): the mean posture and the leading eigenvectors of
//! the covariance, from nalgebra's symmetric eigendecomposition; projection into the
//! grasp space and re-projection back to a posture. Exponential maps are made
//! continuous first ([`make_continuous`]).

use nalgebra::{DMatrix, SymmetricEigen};
use serde::{Deserialize, Serialize};

use crate::hand::{JOINT_COUNT, POSTURE_LEN, Posture};

/// Most grasp-space dimensions.
pub const MAX_DIMS: usize = 10;

/// What the continuity pass changed.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Continuity {
    /// Joint rotations of more than pi turned into their equivalent below pi.
    pub wrapped: usize,
    /// Antipodal flips undone along a sequence.
    pub flips_undone: usize,
}

/// Makes exponential maps continuous: each joint's angle is brought below pi (`v` and
/// `v (1 - 2 pi / |v|)` are the same rotation), then, along each sequence, the
/// representation nearer the previous sample is kept, so that a rotation passing
/// through pi does not jump to its antipode.
pub fn make_continuous(postures: &mut [Posture], sequence: &[u32]) -> Continuity {
    use std::f64::consts::PI;
    let mut c = Continuity::default();
    let other = |v: [f64; 3]| {
        let t = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        if t < 1e-12 {
            v
        } else {
            let s = 1.0 - 2.0 * PI / t;
            [v[0] * s, v[1] * s, v[2] * s]
        }
    };
    let dist = |a: [f64; 3], b: [f64; 3]| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f64>();
    for i in 0..postures.len() {
        for j in 0..JOINT_COUNT {
            let get = |p: &Posture| [p[3 * j] as f64, p[3 * j + 1] as f64, p[3 * j + 2] as f64];
            let mut v = get(&postures[i]);
            if v.iter().map(|x| x * x).sum::<f64>() > PI * PI {
                v = other(v);
                c.wrapped += 1;
            }
            if i > 0 && sequence.get(i) == sequence.get(i - 1) {
                let prev = get(&postures[i - 1]);
                let alt = other(v);
                if dist(alt, prev) < dist(v, prev) {
                    v = alt;
                    c.flips_undone += 1;
                }
            }
            for k in 0..3 {
                postures[i][3 * j + k] = v[k] as f32;
            }
        }
    }
    c
}

/// A fitted PCA.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pca {
    /// The mean posture.
    pub mean: Vec<f64>,
    /// The kept components, one row of 45 each, by decreasing variance.
    pub components: Vec<Vec<f64>>,
    /// Variance along each kept component.
    pub variances: Vec<f64>,
    /// Every eigenvalue of the covariance, decreasing.
    pub spectrum: Vec<f64>,
}

impl Pca {
    /// Fits `dims` components. Eigenvector signs are fixed (largest entry positive)
    /// so that a fit is reproducible.
    pub fn fit(postures: &[Posture], dims: usize) -> Pca {
        let n = postures.len().max(1) as f64;
        let mut mean = vec![0f64; POSTURE_LEN];
        for p in postures {
            for k in 0..POSTURE_LEN {
                mean[k] += p[k] as f64;
            }
        }
        mean.iter_mut().for_each(|m| *m /= n);
        let mut cov = DMatrix::<f64>::zeros(POSTURE_LEN, POSTURE_LEN);
        let mut centred = [0f64; POSTURE_LEN];
        for p in postures {
            for k in 0..POSTURE_LEN {
                centred[k] = p[k] as f64 - mean[k];
            }
            for a in 0..POSTURE_LEN {
                for b in a..POSTURE_LEN {
                    cov[(a, b)] += centred[a] * centred[b];
                }
            }
        }
        for a in 0..POSTURE_LEN {
            for b in a..POSTURE_LEN {
                let v = cov[(a, b)] / (n - 1.0).max(1.0);
                cov[(a, b)] = v;
                cov[(b, a)] = v;
            }
        }
        let eig = SymmetricEigen::new(cov);
        let mut order: Vec<usize> = (0..POSTURE_LEN).collect();
        order.sort_by(|&a, &b| eig.eigenvalues[b].total_cmp(&eig.eigenvalues[a]).then(a.cmp(&b)));
        let spectrum: Vec<f64> = order.iter().map(|&i| eig.eigenvalues[i].max(0.0)).collect();
        let components: Vec<Vec<f64>> = order[..dims]
            .iter()
            .map(|&i| {
                let col: Vec<f64> = eig.eigenvectors.column(i).iter().copied().collect();
                let big = col
                    .iter()
                    .copied()
                    .fold(0f64, |m, v| if v.abs() > m.abs() { v } else { m });
                let s = if big < 0.0 { -1.0 } else { 1.0 };
                col.into_iter().map(|v| v * s).collect()
            })
            .collect();
        Pca {
            mean,
            variances: spectrum[..dims].to_vec(),
            components,
            spectrum,
        }
    }

    pub fn dims(&self) -> usize {
        self.components.len()
    }

    /// Share of the total variance along each kept component.
    pub fn explained_variance_ratio(&self) -> Vec<f64> {
        let total: f64 = self.spectrum.iter().sum();
        self.variances
            .iter()
            .map(|v| if total > 0.0 { v / total } else { 0.0 })
            .collect()
    }

    /// The PCA of the mirrored postures ([`crate::hand::posture::mirror`]): mirroring
    /// is linear and orthogonal (it negates two numbers of each joint), so the mean and
    /// components are mirrored and every coordinate, variance and density stays.
    pub fn mirrored(&self) -> Pca {
        let flip = |v: &Vec<f64>| -> Vec<f64> {
            v.iter()
                .enumerate()
                .map(|(k, &x)| if k % 3 == 1 { x } else { -x })
                .collect()
        };
        Pca {
            mean: flip(&self.mean),
            components: self.components.iter().map(flip).collect(),
            variances: self.variances.clone(),
            spectrum: self.spectrum.clone(),
        }
    }

    /// The PCA of the postures with joint `j`'s rotation vector turned by `turns[j]`
    /// (the same rotation in another frame): linear and orthogonal like
    /// [`Pca::mirrored`], so every coordinate, variance and density stays.
    pub fn rotated(&self, turns: &[glam::Mat3; JOINT_COUNT]) -> Pca {
        let turn = |v: &Vec<f64>| -> Vec<f64> {
            let mut out = v.clone();
            for (j, q) in turns.iter().enumerate() {
                let q = q.as_dmat3();
                let r = q * glam::DVec3::from_slice(&v[3 * j..3 * j + 3]);
                out[3 * j..3 * j + 3].copy_from_slice(&r.to_array());
            }
            out
        };
        Pca {
            mean: turn(&self.mean),
            components: self.components.iter().map(turn).collect(),
            variances: self.variances.clone(),
            spectrum: self.spectrum.clone(),
        }
    }

    /// Grasp-space coordinates of a posture.
    pub fn project(&self, p: &Posture) -> Vec<f64> {
        self.components
            .iter()
            .map(|c| (0..POSTURE_LEN).map(|k| (p[k] as f64 - self.mean[k]) * c[k]).sum())
            .collect()
    }

    /// The posture of grasp-space coordinates (eq. 2): the mean plus the components
    /// weighted by the coordinates.
    pub fn reproject(&self, x: &[f64]) -> Posture {
        let mut p = [0f32; POSTURE_LEN];
        for k in 0..POSTURE_LEN {
            let v = self.mean[k] + self.components.iter().zip(x).map(|(c, xi)| c[k] * xi).sum::<f64>();
            p[k] = v as f32;
        }
        p
    }
}
