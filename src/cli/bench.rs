//! `graspforge bench MESH`: GPU and CPU candidate evaluations per second side by side
//! on one mesh ([`graspforge::eval::throughput`]), as a table or JSON.

use std::process::ExitCode;

use clap::Args;

use graspforge::eval::throughput as evaluator;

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
    let r = evaluator::run_mesh(&args.mesh, &args.batches, args.runs)?;
    if args.json {
        println!("{}", serde_json::to_string(&r)?);
    } else {
        print!("{}", evaluator::table(std::slice::from_ref(&r)));
    }
    Ok(ExitCode::SUCCESS)
}
