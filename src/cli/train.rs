//! `graspforge train`: grasp-space models (PCA + GMM, K by BIC, tau) from
//! demonstrations in any of the importers' formats.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::{Args, ValueEnum};

use graspforge::hand::Hand;
use graspforge::space::training::{DemoFormat, TrainRequest, TrainSummary, read_demonstrations, train_on};
use graspforge::space::{self, TauRule, TrainConfig, synthetic};

#[derive(Clone, Copy, Debug, PartialEq, ValueEnum)]
pub enum Format {
    /// 45 exponential-map numbers per row (radians, MANO joint order).
    ExpMap,
    /// Data-glove joint angles with a --mapping file.
    Glove,
    /// BVH motion capture (default joint names, or --mapping).
    Bvh,
    /// MANO pose rows (global rotation, 45 pose numbers, translation).
    Mano,
    /// graspforge's synthetic demonstrations (no INPUT): how the default models are made.
    Synthetic,
}

#[derive(Args)]
pub struct TrainArgs {
    /// Demonstration files.
    inputs: Vec<PathBuf>,
    #[arg(long, value_enum)]
    format: Format,
    /// Glove: the column mapping (default: the shipped CyberGlove mapping). BVH: a
    /// joint-name mapping.
    #[arg(long)]
    mapping: Option<PathBuf>,
    /// A column holding each row's class (grasp type): one model is trained per class
    /// besides the general one.
    #[arg(long)]
    class_column: Option<String>,
    /// A class label per input file, in order (instead of --class-column).
    #[arg(long = "label")]
    labels: Vec<String>,
    /// Exp-map CSV: a column naming each row's sequence (trial).
    #[arg(long)]
    sequence_column: Option<String>,
    /// Grasp-space dimensions.
    #[arg(long, default_value_t = 2)]
    dims: usize,
    /// Largest number of mixture components tried (K is picked by minimum BIC).
    #[arg(long, default_value_t = 10)]
    max_k: usize,
    #[arg(long, default_value_t = synthetic::DEFAULT_SEED)]
    seed: u64,
    /// EM restarts per K.
    #[arg(long, default_value_t = 3)]
    restarts: usize,
    /// tau is this percentile of the training log-densities.
    #[arg(long, default_value_t = 1.0)]
    tau_percentile: f64,
    /// The hand whose postures these are (its joint axes turn glove angles into
    /// exponential maps).
    #[arg(long, default_value = "default-right")]
    hand: String,
    /// MANO: the side of the MANO model the rows are poses of (`export --format mano`
    /// writes a left hand's grasps for MANO's left model). Postures of the other side
    /// than --hand's are mirrored onto it.
    #[arg(long, value_enum, default_value_t = super::args::SideArg::Right)]
    side: super::args::SideArg,
    /// Where to write the model set.
    #[arg(short, long)]
    output: PathBuf,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

#[derive(serde::Serialize)]
struct Summary {
    output: String,
    #[serde(flatten)]
    trained: TrainSummary,
}

impl From<Format> for DemoFormat {
    fn from(f: Format) -> DemoFormat {
        match f {
            Format::ExpMap => DemoFormat::ExpMap,
            Format::Glove => DemoFormat::Glove,
            Format::Bvh => DemoFormat::Bvh,
            Format::Mano => DemoFormat::Mano,
            Format::Synthetic => DemoFormat::Synthetic,
        }
    }
}

pub fn run(args: TrainArgs) -> anyhow::Result<ExitCode> {
    let start = std::time::Instant::now();
    let hand = Hand::resolve(&args.hand, None)?;
    let request = TrainRequest {
        inputs: args.inputs.clone(),
        format: args.format.into(),
        mapping: args.mapping.clone(),
        class_column: args.class_column.clone(),
        labels: args.labels.clone(),
        sequence_column: args.sequence_column.clone(),
        mano_side: args.side.into(),
        config: TrainConfig {
            dims: args.dims,
            max_k: args.max_k,
            seed: args.seed,
            em: space::EmConfig {
                restarts: args.restarts,
                ..Default::default()
            },
            tau: TauRule::Percentile {
                percentile: args.tau_percentile,
            },
        },
    };
    let demos = read_demonstrations(&request, &hand)?;
    for r in &demos.reports {
        let why: Vec<String> = r.skipped_because.iter().map(|(w, n)| format!("{n} {w}")).collect();
        eprintln!(
            "{}: {} rows read, {} kept, {} skipped{}{}\n",
            r.file,
            r.rows_read,
            r.rows_kept,
            r.rows_skipped,
            if why.is_empty() {
                String::new()
            } else {
                format!(" ({})", why.join("; "))
            },
            if r.ignored_columns.is_empty() {
                String::new()
            } else {
                format!("; ignored columns: {}", r.ignored_columns.join(", "))
            }
        );
    }
    let (set, mut trained) = train_on(&request, &hand, &demos, start)?;
    for s in &trained.skipped_classes {
        eprintln!("warning: no model for {s}");
    }
    std::fs::write(&args.output, set.to_json()).with_context(|| format!("cannot write {}", args.output.display()))?;
    trained.seconds = start.elapsed().as_secs_f64();
    let summary = Summary {
        output: args.output.display().to_string(),
        trained,
    };
    if args.json {
        println!("{}", serde_json::to_string(&summary)?);
        return Ok(ExitCode::SUCCESS);
    }
    let print = |m: &graspforge::space::training::ModelSummary| {
        let evr: Vec<String> = m
            .explained_variance_ratio
            .iter()
            .map(|v| format!("{:.1}%", 100.0 * v))
            .collect();
        println!(
            "  {:<12} {:>7} samples  variance explained {}  K = {}  mean log-likelihood {:.3}  log tau {:.3}",
            m.label,
            m.samples,
            evr.join(" + "),
            m.k,
            m.mean_log_likelihood,
            m.log_tau
        );
    };
    println!("wrote {} in {:.2} s", summary.output, summary.trained.seconds);
    print(&summary.trained.general);
    for c in &summary.trained.classes {
        print(c);
    }
    let bic: Vec<String> = summary
        .trained
        .general
        .bic
        .iter()
        .enumerate()
        .map(|(k, b)| format!("K={} {:.0}", k + 1, b))
        .collect();
    println!("  BIC ({}): {}", summary.trained.general.label, bic.join(", "));
    Ok(ExitCode::SUCCESS)
}
