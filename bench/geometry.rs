//! `cargo bench --bench geometry [-- --queries N --out FILE --shared DIR]`
//!
//! Closest-point throughput on the shared meshes; prints a table and writes JSON
//! (default `target/bench/geometry.json`).

use graspforge::bench::{BenchArgs, geometry};

fn main() -> anyhow::Result<()> {
    let args = BenchArgs::parse("queries", 200_000, "target/bench/geometry.json")?;
    let report = geometry::run(&args.meshes(geometry::DEFAULT_MESHES), args.count)?;
    geometry::print(&report);
    args.write(&report)
}
