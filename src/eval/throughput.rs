//! Candidate evaluations per second, GPU and CPU measured side by side in one run on
//! the same seeded candidates, over batch sizes; the GPU time split into upload,
//! dispatch and readback. `graspforge bench` and `cargo bench --bench evaluator` both
//! run [`run_surface`], and then the search (`optimize::throughput`).
//!
//! The workload is [`random_candidates`]: seeded random grasp candidates around the
//! object, each facing a random surface point with the palm at a stand-off of up to
//! 3 cm, turned by a random roll, the fingers half-closed at random within their
//! ranges of motion.

use std::path::Path;
use std::time::Instant;

use rand::{Rng, SeedableRng};

use super::batch::{Batch, Evaluator, Intrinsics, Scene};
use super::cpu::CpuEvaluator;
use super::gpu::GpuEvaluator;
use crate::hand::{Hand, JOINT_COUNT, POSTURE_LEN, Posture, WristPose};
use crate::mesh::{Surface, sample};
use crate::metric::MetricConfig;

/// A posture and a wrist pose.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Candidate {
    pub posture: Posture,
    pub wrist: WristPose,
}

/// A random posture inside the ranges of motion (which contain zero, so scaling a
/// component towards zero keeps it inside): flexion only forwards, up to 80% of its
/// range, abduction and twist damped.
pub fn random_posture(hand: &Hand, rng: &mut impl Rng) -> Posture {
    let mut p = [0.0; POSTURE_LEN];
    for j in 0..JOINT_COUNT {
        let joint = &hand.joints[j];
        let g = &joint.range;
        let mut pick = |[lo, hi]: [f32; 2]| rng.random_range(lo.to_radians()..=hi.to_radians());
        let r = joint.axes.flexion * pick([0.0f32.max(g.flexion[0]), g.flexion[1]]) * 0.8
            + joint.axes.abduction * pick(g.abduction) * 0.5
            + joint.axes.twist * pick(g.twist) * 0.3;
        p[3 * j..3 * j + 3].copy_from_slice(&r.to_array());
    }
    p
}

/// `n` candidates around `surface`.
pub fn random_candidates(surface: &Surface, hand: &Hand, n: usize, rng: &mut impl Rng) -> Vec<Candidate> {
    let (palm, facing) = hand.palm();
    let radius = hand
        .sensors
        .iter()
        .find(|s| s.name == "palm_center")
        .map(|s| s.radius)
        .unwrap_or(0.01);
    sample::surface_points(&surface.mesh, n, rng)
        .into_iter()
        .map(|s| {
            let standoff = radius + rng.random_range(0.0..0.03f32);
            let roll = rng.random_range(0.0..std::f32::consts::TAU);
            let target = s.point + s.normal * standoff;
            Candidate {
                posture: random_posture(hand, rng),
                wrist: WristPose::facing(palm, facing, target, -s.normal, roll),
            }
        })
        .collect()
}

/// Candidates as a batch's columns: their postures and their wrist poses.
pub fn columns(cands: &[Candidate]) -> (Vec<Posture>, Vec<WristPose>) {
    cands.iter().map(|c| (c.posture, c.wrist)).unzip()
}

pub const DEFAULT_BATCHES: &[usize] = &[1024, 4096, 16384, 65536];

#[derive(Clone, Debug, serde::Serialize)]
pub struct BatchResult {
    pub batch: usize,
    /// The median run's rate.
    pub gpu_candidates_per_s: f64,
    /// The slowest and the fastest run's rates.
    pub gpu_spread: [f64; 2],
    /// Per run.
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
    /// The slowest and the fastest run's rates.
    pub cpu_spread: [f64; 2],
    /// GPU over CPU.
    pub ratio: f64,
    pub cpu_threads: usize,
    /// Timed runs per figure (after one warm-up), medians reported.
    pub runs: usize,
    /// Mesh, BVH and hand upload, pipelines included.
    pub setup_s: f64,
    pub batches: Vec<BatchResult>,
    pub program_version: &'static str,
}

/// The median and the spread (fastest, slowest) of timings, as rates of `n` per second.
fn rates(n: usize, seconds: &mut [f64]) -> (f64, [f64; 2]) {
    seconds.sort_by(f64::total_cmp);
    let median = seconds[seconds.len() / 2];
    let rate = |s: f64| n as f64 / s;
    (rate(median), [rate(seconds[seconds.len() - 1]), rate(seconds[0])])
}

/// Measures one mesh (named `mesh` in the report): each batch size on the GPU, then
/// the CPU on the largest batch's candidates, each warmed up once and then timed
/// `runs` times (the median is the figure, the slowest and fastest its spread).
pub fn run_surface(mesh: &str, surface: &Surface, batches: &[usize], runs: usize) -> anyhow::Result<EvaluatorReport> {
    let runs = runs.max(1);
    let hand = Hand::embedded_default();
    let largest = batches.iter().copied().max().unwrap_or(1024).max(1);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
    let cands = random_candidates(surface, &hand, largest, &mut rng);
    let (postures, wrists) = columns(&cands);
    let scene = Scene {
        surface,
        hand: &hand,
        space: None,
        config: MetricConfig::default(),
    };
    let batch = |n: usize| Batch::new(Intrinsics::Postures(&postures[..n]), &wrists[..n]);
    let t = Instant::now();
    let mut gpu = GpuEvaluator::new(scene)?;
    let setup_s = t.elapsed().as_secs_f64();
    let mut results = Vec::new();
    for &n in batches {
        gpu.evaluate(&batch(n), false)?; // warm-up
        let before = gpu.stats();
        let mut seconds = Vec::with_capacity(runs);
        for _ in 0..runs {
            let t = Instant::now();
            gpu.evaluate(&batch(n), false)?;
            seconds.push(t.elapsed().as_secs_f64());
        }
        let after = gpu.stats();
        let (rate, spread) = rates(n, &mut seconds);
        let per_run = |a: f64, b: f64| (a - b) / runs as f64;
        results.push(BatchResult {
            batch: n,
            gpu_candidates_per_s: rate,
            gpu_spread: spread,
            upload_s: per_run(after.upload_s, before.upload_s),
            dispatch_s: per_run(after.dispatch_s, before.dispatch_s),
            readback_s: per_run(after.readback_s, before.readback_s),
        });
    }
    let mut cpu = CpuEvaluator::new(scene);
    cpu.evaluate(&batch(largest.min(1024)), false)?; // warm-up
    let mut seconds = Vec::with_capacity(runs);
    for _ in 0..runs {
        let t = Instant::now();
        cpu.evaluate(&batch(largest), false)?;
        seconds.push(t.elapsed().as_secs_f64());
    }
    let (cpu_rate, cpu_spread) = rates(largest, &mut seconds);
    let gpu_rate = results.last().map_or(0.0, |r| r.gpu_candidates_per_s);
    Ok(EvaluatorReport {
        mesh: mesh.to_string(),
        triangles: surface.mesh.triangles.len(),
        adapter: gpu.adapter(),
        sensors_per_candidate: hand.sensors.len(),
        gpu_candidates_per_s: gpu_rate,
        cpu_candidates_per_s: cpu_rate,
        cpu_spread,
        ratio: gpu_rate / cpu_rate,
        cpu_threads: rayon::current_num_threads(),
        runs,
        setup_s,
        batches: results,
        program_version: crate::PROGRAM_VERSION,
    })
}

/// The reports as a table: a heading, then per mesh a line and a line per batch size.
pub fn table(reports: &[EvaluatorReport]) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    if let Some(r) = reports.first() {
        let _ = writeln!(
            out,
            "grasp evaluation, candidates/s (median of {} runs after a warm-up, slowest..fastest): GPU {} vs CPU ({} threads)",
            r.runs, r.adapter, r.cpu_threads
        );
    }
    for r in reports {
        let _ = writeln!(
            out,
            "{:<18} {:>7} tris  GPU {:>9.0}/s  CPU {:>9.0}/s ({:.0}..{:.0})  ratio {:>5.2}  (setup {:.2} s)",
            r.mesh,
            r.triangles,
            r.gpu_candidates_per_s,
            r.cpu_candidates_per_s,
            r.cpu_spread[0],
            r.cpu_spread[1],
            r.ratio,
            r.setup_s
        );
        for b in &r.batches {
            let _ = writeln!(
                out,
                "    batch {:>6}: {:>9.0}/s ({:.0}..{:.0})  upload {:.4} s  dispatch {:.4} s  readback {:.4} s",
                b.batch,
                b.gpu_candidates_per_s,
                b.gpu_spread[0],
                b.gpu_spread[1],
                b.upload_s,
                b.dispatch_s,
                b.readback_s
            );
        }
    }
    out
}

/// A mesh's name in reports: its file name.
pub fn display_name(path: &Path) -> String {
    path.file_name()
        .map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned())
}
