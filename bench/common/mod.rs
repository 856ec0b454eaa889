//! The harness every `cargo bench` target shares: arguments, shared-data paths and
//! the JSON report.
#![allow(dead_code)]

use std::path::PathBuf;

/// The arguments every `cargo bench` target takes: `--<count_flag> N --out FILE
/// --shared DIR` (cargo's own `--bench` is ignored).
pub struct BenchArgs {
    pub count: usize,
    pub out: PathBuf,
    pub shared: PathBuf,
}

impl BenchArgs {
    pub fn parse(count_flag: &str, default_count: usize, default_out: &str) -> anyhow::Result<BenchArgs> {
        let mut a = BenchArgs {
            count: default_count,
            out: default_out.into(),
            shared: "../shared".into(),
        };
        let mut args = std::env::args().skip(1);
        while let Some(arg) = args.next() {
            let mut value = || args.next().ok_or_else(|| anyhow::anyhow!("{arg} needs a value"));
            match arg.trim_start_matches('-') {
                f if f == count_flag => a.count = value()?.parse()?,
                "out" => a.out = value()?.into(),
                "shared" => a.shared = value()?.into(),
                "bench" => {}
                _ => anyhow::bail!("unknown argument '{arg}' (expected --{count_flag}, --out, --shared)"),
            }
        }
        Ok(a)
    }

    /// The shared meshes, resolved.
    pub fn meshes(&self, rel: &[&str]) -> Vec<PathBuf> {
        rel.iter().map(|m| self.shared.join(m)).collect()
    }

    /// Writes the report as pretty JSON to `--out`.
    pub fn write(&self, report: &impl serde::Serialize) -> anyhow::Result<()> {
        if let Some(dir) = self.out.parent() {
            std::fs::create_dir_all(dir)?;
        }
        std::fs::write(&self.out, serde_json::to_string_pretty(report)?)?;
        println!("wrote {}", self.out.display());
        Ok(())
    }
}
