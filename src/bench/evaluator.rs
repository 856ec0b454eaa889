//! Candidate evaluations per second, GPU and CPU measured side by side in one run on
//! the same seeded candidates, over batch sizes; the GPU time split into upload,
//! dispatch and readback.

use std::path::{Path, PathBuf};
use std::time::Instant;

use rand::SeedableRng;

use crate::eval::cpu::CpuEvaluator;
use crate::eval::gpu::GpuEvaluator;
use crate::eval::{Batch, Evaluator, Intrinsics, Scene};
use crate::hand::Hand;
use crate::mesh::{self, LoadOptions, Surface};
use crate::metric::MetricConfig;
use crate::metric::candidates::random_candidates;

pub const DEFAULT_MESHES: &[&str] = &[
    "meshes/stanford/bunny_453.ply",
    "meshes/stanford/bunny_16301.ply",
    "meshes/stanford/bunny_146148.ply",
    "meshes/stanford/dragon_150000.ply",
];
pub const DEFAULT_BATCHES: &[usize] = &[1024, 4096, 16384, 65536];

#[derive(Clone, Debug, serde::Serialize)]
pub struct BatchResult {
    pub batch: usize,
    pub gpu_candidates_per_s: f64,
    pub upload_s: f64,
    pub dispatch_s: f64,
    pub readback_s: f64,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct EvaluatorReport {
    pub mesh: String,
    pub triangles: usize,
    pub adapter: String,
    pub sensors_per_candidate: usize,
    /// At the largest batch.
    pub gpu_candidates_per_s: f64,
    pub cpu_candidates_per_s: f64,
    /// GPU over CPU.
    pub ratio: f64,
    pub cpu_threads: usize,
    /// Mesh, BVH and hand upload, pipelines included.
    pub setup_s: f64,
    pub batches: Vec<BatchResult>,
    pub program_version: &'static str,
}

/// Measures one mesh: each batch size on the GPU (after one warm-up batch), then the
/// CPU on the largest batch's candidates.
pub fn run_mesh(path: &Path, batches: &[usize]) -> anyhow::Result<EvaluatorReport> {
    let (m, _) = mesh::load(path, &LoadOptions::default())?;
    let surface = Surface::new(m);
    let hand = Hand::embedded_default();
    let largest = batches.iter().copied().max().unwrap_or(1024).max(1);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
    let cands = random_candidates(&surface, &hand, largest, &mut rng);
    let postures: Vec<_> = cands.iter().map(|c| c.posture).collect();
    let wrists: Vec<_> = cands.iter().map(|c| c.wrist).collect();
    let scene = Scene {
        surface: &surface,
        hand: &hand,
        space: None,
        config: MetricConfig::default(),
    };
    let batch = |n: usize| Batch {
        intrinsics: Intrinsics::Postures(&postures[..n]),
        wrists: &wrists[..n],
    };
    let t = Instant::now();
    let mut gpu = GpuEvaluator::new(scene)?;
    let setup_s = t.elapsed().as_secs_f64();
    gpu.evaluate(&batch(batches[0].min(largest)), false)?;
    let mut results = Vec::new();
    for &n in batches {
        let before = gpu.stats();
        let t = Instant::now();
        gpu.evaluate(&batch(n), false)?;
        let s = t.elapsed().as_secs_f64();
        let after = gpu.stats();
        results.push(BatchResult {
            batch: n,
            gpu_candidates_per_s: n as f64 / s,
            upload_s: after.upload_s - before.upload_s,
            dispatch_s: after.dispatch_s - before.dispatch_s,
            readback_s: after.readback_s - before.readback_s,
        });
    }
    let mut cpu = CpuEvaluator::new(scene);
    let t = Instant::now();
    cpu.evaluate(&batch(largest), false)?;
    let cpu_rate = largest as f64 / t.elapsed().as_secs_f64();
    let gpu_rate = results.last().map_or(0.0, |r| r.gpu_candidates_per_s);
    Ok(EvaluatorReport {
        mesh: super::geometry::display_name(path),
        triangles: surface.mesh.triangles.len(),
        adapter: gpu.adapter(),
        sensors_per_candidate: hand.sensors.len(),
        gpu_candidates_per_s: gpu_rate,
        cpu_candidates_per_s: cpu_rate,
        ratio: gpu_rate / cpu_rate,
        cpu_threads: rayon::current_num_threads(),
        setup_s,
        batches: results,
        program_version: crate::PROGRAM_VERSION,
    })
}

pub fn run(meshes: &[PathBuf], batches: &[usize]) -> anyhow::Result<Vec<EvaluatorReport>> {
    meshes.iter().map(|m| run_mesh(m, batches)).collect()
}

pub fn print(reports: &[EvaluatorReport]) {
    if let Some(r) = reports.first() {
        println!(
            "grasp evaluation, candidates/s: GPU {} vs CPU ({} threads)",
            r.adapter, r.cpu_threads
        );
    }
    for r in reports {
        println!(
            "{:<18} {:>7} tris  GPU {:>9.0}/s  CPU {:>9.0}/s  ratio {:>5.2}  (setup {:.2} s)",
            r.mesh, r.triangles, r.gpu_candidates_per_s, r.cpu_candidates_per_s, r.ratio, r.setup_s
        );
        for b in &r.batches {
            println!(
                "    batch {:>6}: {:>9.0}/s  upload {:.4} s  dispatch {:.4} s  readback {:.4} s",
                b.batch, b.gpu_candidates_per_s, b.upload_s, b.dispatch_s, b.readback_s
            );
        }
    }
}
