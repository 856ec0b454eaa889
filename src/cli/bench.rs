//! `graspforge bench MESH`: GPU and CPU candidate evaluations per second side by side
//! on one mesh ([`graspforge::eval::throughput`]), then synthesis's search on each
//! ([`graspforge::optimize::throughput`]), as a table or JSON.

use std::process::ExitCode;

use clap::Args;

use graspforge::eval::throughput as evaluator;
use graspforge::mesh::{self, Surface};
use graspforge::optimize::throughput as search;

#[derive(Args)]
pub struct BenchArgs {
    /// The mesh to measure on.
    mesh: std::path::PathBuf,
    /// Batch sizes to time on the GPU.
    #[arg(long, value_delimiter = ',', default_values_t = evaluator::DEFAULT_BATCHES.to_vec())]
    batches: Vec<usize>,
    /// Timed runs per figure, after one warm-up: the median is reported, with the
    /// slowest and the fastest.
    #[arg(long, default_value_t = 3)]
    runs: usize,
    /// DHC runs of synthesis's search timed on each evaluator (0: none).
    #[arg(long, default_value_t = 100)]
    search_runs: usize,
    /// Evaluations per search run.
    #[arg(long, default_value_t = 100)]
    search_budget: usize,
    #[arg(long)]
    json: bool,
}

pub fn run(args: BenchArgs) -> anyhow::Result<ExitCode> {
    if args.batches.is_empty() || args.batches.contains(&0) {
        anyhow::bail!("--batches needs sizes of at least 1");
    }
    if !(1..=1000).contains(&args.runs) {
        anyhow::bail!("--runs must be 1 to 1000, not {}", args.runs);
    }
    if args.search_runs > 100_000 || !(1..=100_000).contains(&args.search_budget) {
        anyhow::bail!("--search-runs must be at most 100000 and --search-budget 1 to 100000");
    }
    let (m, _) = mesh::load(&args.mesh, &Default::default())?;
    let surface = Surface::new(m);
    let r = evaluator::run_surface(&evaluator::display_name(&args.mesh), &surface, &args.batches, args.runs)?;
    let s = (args.search_runs > 0)
        .then(|| search::run_search(&surface, args.search_runs, args.search_budget))
        .transpose()?;
    if args.json {
        let mut v = serde_json::to_value(&r)?;
        v["search"] = serde_json::to_value(&s)?;
        println!("{v}");
    } else {
        print!("{}", evaluator::table(std::slice::from_ref(&r)));
        if let Some(s) = &s {
            print!("{}", search::table(s));
        }
    }
    Ok(ExitCode::SUCCESS)
}
