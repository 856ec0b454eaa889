//! `cargo bench --bench evaluator [-- --out FILE --shared DIR]`
//!
//! GPU and CPU candidate evaluations per second, side by side, on bunny_453,
//! bunny_16301, bunny_146148 and dragon_150000 at batch sizes 1,024 to 65,536; prints
//! a table and writes JSON (default `target/bench/evaluator.json`).

mod common;

use graspforge::eval::throughput::{DEFAULT_BATCHES, run_mesh, table};

const MESHES: &[&str] = &[
    "meshes/stanford/bunny_453.ply",
    "meshes/stanford/bunny_16301.ply",
    "meshes/stanford/bunny_146148.ply",
    "meshes/stanford/dragon_150000.ply",
];

fn main() -> anyhow::Result<()> {
    let args = common::BenchArgs::parse("runs", 1, "target/bench/evaluator.json")?;
    let reports = args
        .meshes(MESHES)
        .iter()
        .map(|m| run_mesh(m, DEFAULT_BATCHES))
        .collect::<anyhow::Result<Vec<_>>>()?;
    print!("{}", table(&reports));
    args.write(&reports)
}
