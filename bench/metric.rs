//! `cargo bench --bench metric [-- --candidates N --out FILE --shared DIR]`
//!
//! CPU grasp-metric throughput on the shared bunnies; prints a table and writes JSON
//! (default `target/bench/metric.json`).

use graspforge::bench::{BenchArgs, metric};

fn main() -> anyhow::Result<()> {
    let args = BenchArgs::parse("candidates", 50_000, "target/bench/metric.json")?;
    let report = metric::run(&args.meshes(metric::DEFAULT_MESHES), args.count)?;
    metric::print(&report);
    args.write(&report)
}
