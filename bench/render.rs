//! `cargo bench --bench render [-- --runs N --out FILE --shared DIR]`
//!
//! Thumbnail render time at 256 x 256 on bunny_146148 (N thumbnails after warm-up,
//! default 50) and library throughput over ../shared/meshes/ycb; JSON to
//! `target/bench/render.json`.

use graspforge::bench::{BenchArgs, render};

fn main() -> anyhow::Result<()> {
    let args = BenchArgs::parse("runs", 50, "target/bench/render.json")?;
    let report = render::run(&args.shared, args.count)?;
    render::print(&report);
    args.write(&report)
}
