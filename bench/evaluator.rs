//! `cargo bench --bench evaluator [-- --runs N --out FILE --shared DIR]`
//!
//! GPU and CPU candidate evaluations per second, side by side, on bunny_453,
//! bunny_16301, bunny_146148 and dragon_150000 at batch sizes 1,024 to 65,536, each
//! figure the median of N timed runs (default 3) after a warm-up, with its spread;
//! prints a table and writes JSON (default `target/bench/evaluator.json`).

mod common;

use graspforge::eval::throughput::{DEFAULT_BATCHES, run_mesh, table};

const MESHES: &[&str] = &[
    "meshes/stanford/bunny_453.ply",
    "meshes/stanford/bunny_16301.ply",
    "meshes/stanford/bunny_146148.ply",
    "meshes/stanford/dragon_150000.ply",
];

fn main() -> anyhow::Result<()> {
    let args = common::BenchArgs::parse("runs", 3, "target/bench/evaluator.json")?;
    let reports = args
        .meshes(MESHES)
        .iter()
        .map(|m| run_mesh(m, DEFAULT_BATCHES, args.count))
        .collect::<anyhow::Result<Vec<_>>>()?;
    print!("{}", table(&reports));
    args.write(&reports)
}
