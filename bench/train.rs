//! `cargo bench --bench train [-- --runs N --out FILE --shared DIR]`
//!
//! Grasp-space training time on the shared CyberGlove recordings (55,069 rows, K up to
//! 10), the fastest of N runs; prints a table and writes JSON (default `target/bench/train.json`).

use graspforge::bench::{BenchArgs, train};

fn main() -> anyhow::Result<()> {
    let args = BenchArgs::parse("runs", 1, "target/bench/train.json")?;
    let report = train::run(&args.shared, args.count)?;
    train::print(&report);
    args.write(&report)
}
