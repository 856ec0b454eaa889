//! `cargo bench --bench evaluator [-- --out FILE --shared DIR]`
//!
//! GPU and CPU candidate evaluations per second, side by side, on bunny_453,
//! bunny_16301, bunny_146148 and dragon_150000 at batch sizes 1,024 to 65,536; prints
//! a table and writes JSON (default `target/bench/evaluator.json`).

use graspforge::bench::{BenchArgs, evaluator};

fn main() -> anyhow::Result<()> {
    let args = BenchArgs::parse("runs", 1, "target/bench/evaluator.json")?;
    let reports = evaluator::run(&args.meshes(evaluator::DEFAULT_MESHES), evaluator::DEFAULT_BATCHES)?;
    evaluator::print(&reports);
    args.write(&reports)
}
