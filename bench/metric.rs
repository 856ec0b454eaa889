//! `cargo bench --bench metric [-- --candidates N --out FILE --shared DIR]`
//!
//! CPU grasp-metric throughput on the shared bunnies; prints a table and writes JSON
//! (default `target/bench/metric.json`).
//!
//! CPU grasp-metric throughput: candidates per second (posture + wrist in, every
//! component out) with one thread and with all threads, side by side in one run.

mod common;

use std::path::PathBuf;
use std::time::Instant;

use rand::SeedableRng;
use rayon::prelude::*;

use graspforge::eval::cpu::evaluate;
use graspforge::eval::throughput::{Candidate, random_candidates};
use graspforge::hand::Hand;
use graspforge::mesh::{self, LoadOptions, Surface};
use graspforge::metric::MetricConfig;

/// Meshes of the shared data set, smallest first.
pub const DEFAULT_MESHES: &[&str] = &["meshes/stanford/bunny_453.ply", "meshes/stanford/bunny_146148.ply"];

#[derive(Clone, Debug, serde::Serialize)]
pub struct MeshResult {
    pub mesh: String,
    pub triangles: usize,
    pub candidates: usize,
    pub sensors_per_candidate: usize,
    pub candidates_per_s_1_thread: f64,
    pub candidates_per_s_all_threads: f64,
    pub us_per_candidate_1_thread: f64,
    /// Share of candidates with a penetrating sensor (the workload's mix).
    pub penetrating_share: f64,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct MetricReport {
    pub program_version: &'static str,
    pub threads: usize,
    pub hand: String,
    pub meshes: Vec<MeshResult>,
    /// Single-thread time per candidate on the largest mesh over the smallest.
    pub per_candidate_growth: f64,
}

fn run_all(surface: &Surface, hand: &Hand, cands: &[Candidate], config: &MetricConfig) -> usize {
    cands
        .par_iter()
        .map(|c| {
            evaluate(surface, hand, &c.posture, &c.wrist, config, None)
                .metric
                .penetrating
                .min(1) as usize
        })
        .sum()
}

pub fn run(meshes: &[PathBuf], candidates: usize) -> anyhow::Result<MetricReport> {
    let hand = Hand::embedded_default();
    let config = MetricConfig::default();
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let mut results = Vec::new();
    for path in meshes {
        let (m, _) = mesh::load(path, &LoadOptions::default())?;
        let surface = Surface::new(m);
        let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
        let cands = random_candidates(&surface, &hand, candidates, &mut rng);
        // Warm-up, then one thread, then all threads, on the same candidates.
        run_all(&surface, &hand, &cands[..cands.len().min(1000)], &config);
        let t = Instant::now();
        let penetrating = one.install(|| run_all(&surface, &hand, &cands, &config));
        let one_s = t.elapsed().as_secs_f64();
        let t = Instant::now();
        run_all(&surface, &hand, &cands, &config);
        let all_s = t.elapsed().as_secs_f64();
        results.push(MeshResult {
            mesh: graspforge::eval::throughput::display_name(path),
            triangles: surface.mesh.triangles.len(),
            candidates,
            sensors_per_candidate: hand.sensors.len(),
            candidates_per_s_1_thread: candidates as f64 / one_s,
            candidates_per_s_all_threads: candidates as f64 / all_s,
            us_per_candidate_1_thread: one_s * 1e6 / candidates as f64,
            penetrating_share: penetrating as f64 / candidates as f64,
        });
    }
    let growth = match (results.first(), results.last()) {
        (Some(a), Some(b)) => b.us_per_candidate_1_thread / a.us_per_candidate_1_thread,
        _ => 0.0,
    };
    Ok(MetricReport {
        program_version: graspforge::PROGRAM_VERSION,
        threads: rayon::current_num_threads(),
        hand: hand.id,
        meshes: results,
        per_candidate_growth: growth,
    })
}

pub fn print(r: &MetricReport) {
    println!(
        "CPU grasp metric ({} sensors, {} threads, hand {})",
        r.meshes.first().map_or(0, |m| m.sensors_per_candidate),
        r.threads,
        r.hand
    );
    println!(
        "{:<16} {:>9} {:>14} {:>16} {:>12} {:>11}",
        "mesh", "triangles", "cand/s 1 thr", "cand/s all thr", "us/cand 1thr", "penetrating"
    );
    for m in &r.meshes {
        println!(
            "{:<16} {:>9} {:>14.0} {:>16.0} {:>12.2} {:>10.0}%",
            m.mesh,
            m.triangles,
            m.candidates_per_s_1_thread,
            m.candidates_per_s_all_threads,
            m.us_per_candidate_1_thread,
            100.0 * m.penetrating_share
        );
    }
    println!(
        "per-candidate cost growth, largest over smallest mesh: {:.2}x",
        r.per_candidate_growth
    );
}

fn main() -> anyhow::Result<()> {
    let args = common::BenchArgs::parse("candidates", 50_000, "target/bench/metric.json")?;
    let report = run(&args.meshes(DEFAULT_MESHES), args.count)?;
    print(&report);
    args.write(&report)
}
