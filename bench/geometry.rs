//! `cargo bench --bench geometry [-- --queries N --out FILE --shared DIR]`
//!
//! Closest-point throughput on the shared meshes; prints a table and writes JSON
//! (default `target/bench/geometry.json`).
//!
//! Closest-point throughput: BVH queries per second on several meshes with one thread
//! and with all threads, against brute force on the smallest, side by side in one run.

mod common;

use std::path::PathBuf;
use std::time::Instant;

use rand::SeedableRng;
use rayon::prelude::*;

use graspforge::mesh::{self, LoadOptions, Surface, sample};

/// Meshes of the shared data set, smallest first.
pub const DEFAULT_MESHES: &[&str] = &[
    "meshes/stanford/bunny_1000.ply",
    "meshes/stanford/bunny_16301.ply",
    "meshes/stanford/bunny_146148.ply",
    "meshes/stanford/dragon_150000.ply",
];

#[derive(Clone, Debug, serde::Serialize)]
pub struct MeshResult {
    pub mesh: String,
    pub triangles: usize,
    pub bvh_build_s: f64,
    pub bvh_depth: usize,
    pub queries: usize,
    /// Points within 5 mm of the surface (where grasp sensors are).
    pub near_qps_1_thread: f64,
    pub near_qps_all_threads: f64,
    pub near_ns_per_query_1_thread: f64,
    /// Points anywhere in the bounding box grown by half its size.
    pub far_qps_all_threads: f64,
    pub signed_distance_qps_all_threads: f64,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct BruteForce {
    pub mesh: String,
    pub triangles: usize,
    pub qps_1_thread: f64,
    pub qps_all_threads: f64,
    /// BVH queries per second over brute-force queries per second, one thread each.
    pub bvh_speedup_1_thread: f64,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct GeometryReport {
    pub program_version: &'static str,
    pub threads: usize,
    pub meshes: Vec<MeshResult>,
    pub brute_force: BruteForce,
    /// Single-thread time per near query on the largest bunny over the smallest mesh.
    pub per_query_growth: f64,
}

fn rate(n: usize, f: impl FnOnce()) -> f64 {
    let t = Instant::now();
    f();
    n as f64 / t.elapsed().as_secs_f64()
}

/// Runs the benchmark on `meshes` (paths), `queries` random points each.
pub fn run(meshes: &[PathBuf], queries: usize) -> anyhow::Result<GeometryReport> {
    anyhow::ensure!(!meshes.is_empty(), "no meshes to benchmark");
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build()?;
    let mut results = Vec::new();
    let mut brute = None;
    for (i, path) in meshes.iter().enumerate() {
        let (m, _) = mesh::load(path, &LoadOptions::default())?;
        let t = Instant::now();
        let surface = Surface::new(m);
        let bvh_build_s = t.elapsed().as_secs_f64();
        let depth = surface.validate().map_err(anyhow::Error::msg)?.depth;
        let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
        let near = sample::near_surface_points(&surface.mesh, queries, 0.005, &mut rng);
        let far = sample::box_points(&surface.mesh, queries / 4, 0.5, &mut rng);
        let sink = |v: f32| std::hint::black_box(v);
        let query = |p: &glam::Vec3| sink(surface.closest_point(*p).distance);
        let near_1 = one.install(|| {
            rate(near.len(), || {
                near.iter().for_each(|p| {
                    query(p);
                })
            })
        });
        let near_all = rate(near.len(), || {
            near.par_iter().for_each(|p| {
                query(p);
            })
        });
        let far_all = rate(far.len(), || {
            far.par_iter().for_each(|p| {
                query(p);
            })
        });
        let sd = &near[..queries / 4];
        let sd_all = rate(sd.len(), || {
            sd.par_iter().for_each(|p| {
                sink(surface.signed_distance(*p).distance);
            })
        });
        let name = graspforge::eval::throughput::display_name(path);
        if i == 0 {
            let few = &near[..(queries / 100).max(100).min(near.len())];
            let bf = |p: &glam::Vec3| sink(surface.closest_point_brute_force(*p).distance);
            let b1 = one.install(|| {
                rate(few.len(), || {
                    few.iter().for_each(|p| {
                        bf(p);
                    })
                })
            });
            let ball = rate(few.len(), || {
                few.par_iter().for_each(|p| {
                    bf(p);
                })
            });
            brute = Some(BruteForce {
                mesh: name.clone(),
                triangles: surface.mesh.triangles.len(),
                qps_1_thread: b1,
                qps_all_threads: ball,
                bvh_speedup_1_thread: near_1 / b1,
            });
        }
        results.push(MeshResult {
            mesh: name,
            triangles: surface.mesh.triangles.len(),
            bvh_build_s,
            bvh_depth: depth,
            queries,
            near_qps_1_thread: near_1,
            near_qps_all_threads: near_all,
            near_ns_per_query_1_thread: 1e9 / near_1,
            far_qps_all_threads: far_all,
            signed_distance_qps_all_threads: sd_all,
        });
    }
    let first = &results[0];
    let largest_bunny = results
        .iter()
        .filter(|r| r.mesh.contains("bunny"))
        .max_by_key(|r| r.triangles)
        .unwrap_or(first);
    Ok(GeometryReport {
        program_version: graspforge::PROGRAM_VERSION,
        threads: rayon::current_num_threads(),
        per_query_growth: largest_bunny.near_ns_per_query_1_thread / first.near_ns_per_query_1_thread,
        meshes: results,
        brute_force: brute.expect("the first mesh sets the brute-force row"),
    })
}

/// The report as a table.
pub fn print(report: &GeometryReport) {
    println!(
        "closest-point queries/s ({} threads; near = within 5 mm of the surface)",
        report.threads
    );
    println!(
        "{:<22} {:>9} {:>8} {:>6} {:>12} {:>12} {:>9} {:>12} {:>12}",
        "mesh", "triangles", "build s", "depth", "near 1 thr", "near all", "ns/query", "far all", "signed all"
    );
    for r in &report.meshes {
        println!(
            "{:<22} {:>9} {:>8.3} {:>6} {:>12.0} {:>12.0} {:>9.0} {:>12.0} {:>12.0}",
            r.mesh,
            r.triangles,
            r.bvh_build_s,
            r.bvh_depth,
            r.near_qps_1_thread,
            r.near_qps_all_threads,
            r.near_ns_per_query_1_thread,
            r.far_qps_all_threads,
            r.signed_distance_qps_all_threads
        );
    }
    let b = &report.brute_force;
    println!(
        "brute force on {} ({} triangles): {:.0} queries/s on 1 thread, {:.0} on all; the BVH is {:.0}x faster",
        b.mesh, b.triangles, b.qps_1_thread, b.qps_all_threads, b.bvh_speedup_1_thread
    );
    println!(
        "time per query, largest bunny over smallest mesh: {:.2}x",
        report.per_query_growth
    );
}

fn main() -> anyhow::Result<()> {
    let args = common::BenchArgs::parse("queries", 200_000, "target/bench/geometry.json")?;
    let report = run(&args.meshes(DEFAULT_MESHES), args.count)?;
    print(&report);
    args.write(&report)
}
