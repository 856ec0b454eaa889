//! `cargo bench --bench train [-- --runs N --out FILE --shared DIR]`
//!
//! Grasp-space training time on the shared CyberGlove recordings (55,069 rows, K up to
//! 10), the median of N timed runs after a warm-up, with the fastest and slowest; prints
//! a table and writes JSON (default `target/bench/train.json`).
//!
//! Grasp-space training time on the shared CyberGlove recordings: import, then PCA +
//! EM for K = 1..10 + tau, for 2 and 3 dimensions.

mod common;

use std::path::Path;
use std::time::Instant;

use graspforge::hand::Hand;
use graspforge::space::import::glove::{self, GloveMapping};
use graspforge::space::{TrainConfig, train};

pub const CYBERGLOVE: &str = "data/cyberglove_reach_to_grasp/reach_to_grasp.csv";

#[derive(Clone, Debug, serde::Serialize)]
pub struct TrainResult {
    pub dims: usize,
    pub max_k: usize,
    pub k: usize,
    /// The median run.
    pub train_s: f64,
    /// The fastest and the slowest run.
    pub train_spread_s: [f64; 2],
    pub explained_variance_ratio: Vec<f64>,
    pub cumulative_explained_variance: f64,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct TrainReport {
    pub program_version: &'static str,
    pub threads: usize,
    pub samples: usize,
    pub import_s: f64,
    pub runs: Vec<TrainResult>,
}

/// Trains once to warm up, then `runs` times per dimension: the median time and the
/// spread.
pub fn run(shared: &Path, runs: usize) -> anyhow::Result<TrainReport> {
    let hand = Hand::embedded_default();
    let mapping = GloveMapping::parse(glove::CYBERGLOVE_MAPPING, Path::new("cyberglove mapping"))?;
    let t = Instant::now();
    let demos = glove::read(&shared.join(CYBERGLOVE), &mapping, &hand, None)?;
    let import_s = t.elapsed().as_secs_f64();
    let mut results = Vec::new();
    for dims in [2, 3] {
        let config = TrainConfig {
            dims,
            ..Default::default()
        };
        let mut m = train(&demos, &hand, "all", &config).map_err(|e| anyhow::anyhow!(e))?; // warm-up
        let mut times = Vec::new();
        for _ in 0..runs.max(1) {
            let t = Instant::now();
            m = train(&demos, &hand, "all", &config).map_err(|e| anyhow::anyhow!(e))?;
            times.push(t.elapsed().as_secs_f64());
        }
        times.sort_by(f64::total_cmp);
        let (train_s, train_spread_s) = (times[times.len() / 2], [times[0], times[times.len() - 1]]);
        let evr = m.pca.explained_variance_ratio();
        results.push(TrainResult {
            dims,
            max_k: config.max_k,
            k: m.gmm.k(),
            train_s,
            train_spread_s,
            cumulative_explained_variance: evr.iter().sum(),
            explained_variance_ratio: evr,
        });
    }
    Ok(TrainReport {
        program_version: graspforge::PROGRAM_VERSION,
        threads: rayon::current_num_threads(),
        samples: demos.len(),
        import_s,
        runs: results,
    })
}

pub fn print(r: &TrainReport) {
    println!(
        "grasp-space training on {} CyberGlove samples ({} threads); import {:.2} s",
        r.samples, r.threads, r.import_s
    );
    for run in &r.runs {
        println!(
            "  {} dims, K up to {}: K = {:>2}, {:.2} s (import + training {:.2} s); variance explained {:.1}%",
            run.dims,
            run.max_k,
            run.k,
            run.train_s,
            r.import_s + run.train_s,
            100.0 * run.cumulative_explained_variance
        );
    }
}

fn main() -> anyhow::Result<()> {
    let args = common::BenchArgs::parse("runs", 1, "target/bench/train.json")?;
    let report = run(&args.shared, args.count)?;
    print(&report);
    args.write(&report)
}
