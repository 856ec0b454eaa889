//! `cargo bench --bench evaluator [-- --runs N --out FILE --shared DIR]`
//!
//! GPU and CPU candidate evaluations per second, side by side, on bunny_453,
//! bunny_16301, bunny_146148 and dragon_150000 at batch sizes 1,024 to 65,536, each
//! figure the median of N timed runs (default 3) after a warm-up, with its spread;
//! then synthesis's search (100 DHC runs of 100 evaluations) on the CPU, on the GPU as
//! it chooses and on the GPU with whole chains; prints a table and writes JSON
//! (default `target/bench/evaluator.json`).

mod common;

use graspforge::eval::throughput::{DEFAULT_BATCHES, display_name, run_surface, table};
use graspforge::mesh::{self, Surface};
use graspforge::optimize::throughput as search;

const MESHES: &[&str] = &[
    "meshes/stanford/bunny_453.ply",
    "meshes/stanford/bunny_16301.ply",
    "meshes/stanford/bunny_146148.ply",
    "meshes/stanford/dragon_150000.ply",
];

fn main() -> anyhow::Result<()> {
    let args = common::BenchArgs::parse("runs", 3, "target/bench/evaluator.json")?;
    let mut reports = Vec::new();
    for m in args.meshes(MESHES) {
        let surface = Surface::new(mesh::load(&m, &Default::default())?.0);
        let raw = run_surface(&display_name(&m), &surface, DEFAULT_BATCHES, args.count)?;
        let searched = search::run_search(&surface, 100, 100)?;
        print!("{}{}", table(std::slice::from_ref(&raw)), search::table(&searched));
        reports.push(serde_json::json!({"evaluator": raw, "search": searched}));
    }
    args.write(&reports)
}
