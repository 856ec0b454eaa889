//! `cargo bench --bench geometry [-- --queries N --out FILE --shared DIR]`
//!
//! Closest-point throughput on the shared meshes; prints a table and writes JSON
//! (default `target/bench/geometry.json`).

use std::path::PathBuf;

fn main() -> anyhow::Result<()> {
    let mut queries = 200_000;
    let mut out = PathBuf::from("target/bench/geometry.json");
    let mut shared = PathBuf::from("../shared");
    let mut args = std::env::args().skip(1);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--queries" => queries = args.next().unwrap_or_default().parse()?,
            "--out" => out = args.next().unwrap_or_default().into(),
            "--shared" => shared = args.next().unwrap_or_default().into(),
            "--bench" => {}
            other => anyhow::bail!("unknown argument '{other}' (expected --queries, --out, --shared)"),
        }
    }
    let meshes: Vec<PathBuf> = graspforge::bench::geometry::DEFAULT_MESHES
        .iter()
        .map(|m| shared.join(m))
        .collect();
    let report = graspforge::bench::geometry::run(&meshes, queries)?;
    graspforge::bench::geometry::print(&report);
    if let Some(dir) = out.parent() {
        std::fs::create_dir_all(dir)?;
    }
    std::fs::write(&out, serde_json::to_string_pretty(&report)?)?;
    println!("wrote {}", out.display());
    Ok(())
}
