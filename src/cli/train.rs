//! `graspforge train`: grasp-space models (PCA + GMM, K by BIC, tau) from
//! demonstrations in any of the importers' formats.

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use clap::{Args, ValueEnum};

use graspforge::hand::Hand;
use graspforge::space::import::{self, Demonstrations, glove::GloveMapping};
use graspforge::space::{self, ModelSet, TauRule, TrainConfig, synthetic};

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
struct ModelSummary {
    label: String,
    samples: usize,
    explained_variance_ratio: Vec<f64>,
    spectrum: Vec<f64>,
    bic: Vec<f64>,
    k: usize,
    mean_log_likelihood: f64,
    tau: f64,
    log_tau: f64,
}

#[derive(serde::Serialize)]
struct Summary {
    output: String,
    #[serde(flatten)]
    general: ModelSummary,
    classes: Vec<ModelSummary>,
    /// Classes with too few postures for a model, and why.
    skipped_classes: Vec<String>,
    imports: Vec<import::ImportReport>,
    seconds: f64,
}

pub fn run(args: TrainArgs) -> anyhow::Result<ExitCode> {
    let start = Instant::now();
    let config = TrainConfig {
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
    };
    config.validate().map_err(|e| anyhow::anyhow!(e))?;
    let hand = Hand::resolve(&args.hand, None)?;
    if args.format == Format::Synthetic {
        if !args.inputs.is_empty() {
            anyhow::bail!("--format synthetic generates its demonstrations: give no INPUT files");
        }
    } else if args.inputs.is_empty() {
        anyhow::bail!("no INPUT files: give the demonstrations to train on");
    }
    if !args.labels.is_empty() && args.labels.len() != args.inputs.len() {
        anyhow::bail!(
            "{} --label values for {} input files: give one per file",
            args.labels.len(),
            args.inputs.len()
        );
    }
    if !args.labels.is_empty() && args.class_column.is_some() {
        anyhow::bail!("--label and --class-column both give classes: use one");
    }
    let mut demos = Demonstrations::default();
    let glove_mapping = match (args.format, &args.mapping) {
        (Format::Glove, Some(p)) => Some(GloveMapping::load(p)?),
        (Format::Glove, None) => Some(GloveMapping::parse(
            import::glove::CYBERGLOVE_MAPPING,
            std::path::Path::new("assets/mappings/cyberglove-reach-to-grasp.json"),
        )?),
        _ => None,
    };
    let bvh_map = match (args.format, &args.mapping) {
        (Format::Bvh, Some(p)) => Some(import::bvh::BvhNameMap::load(p)?),
        _ => None,
    };
    if args.format == Format::Synthetic {
        demos = synthetic::generate(&hand, &synthetic::SyntheticConfig::default(), args.seed);
    }
    for (i, path) in args.inputs.iter().enumerate() {
        let class = args.class_column.as_deref();
        let mut d = match args.format {
            Format::ExpMap => import::exp_map::read(path, class, args.sequence_column.as_deref())?,
            Format::Glove => import::glove::read(path, glove_mapping.as_ref().expect("set for glove"), &hand, class)?,
            Format::Bvh => import::bvh::read(path, bvh_map.as_ref(), &hand)?,
            Format::Mano => {
                let side = graspforge::hand::Side::from(args.side);
                let mut d = import::mano::read(path, class, side)?;
                if side != hand.side {
                    d.postures
                        .iter_mut()
                        .for_each(|p| *p = graspforge::hand::posture::mirror(p));
                    if let Some(r) = d.reports.last_mut() {
                        r.notes.push(format!(
                            "{}-hand MANO poses mirrored onto {}, a {} hand",
                            side.name(),
                            hand.id,
                            hand.side.name()
                        ));
                    }
                }
                d
            }
            Format::Synthetic => unreachable!("no inputs"),
        };
        if let Some(label) = args.labels.get(i) {
            d.labels.iter_mut().for_each(|l| *l = label.clone());
        }
        demos.extend(d);
    }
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
    let description = if args.format == Format::Synthetic {
        synthetic::DESCRIPTION.to_string()
    } else {
        format!(
            "trained from {} ({:?} format)",
            args.inputs
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", "),
            args.format
        )
    };
    let (set, skipped): (ModelSet, Vec<String>) =
        space::train_set(&demos, &hand, &config, &description).map_err(|e| anyhow::anyhow!(e))?;
    for s in &skipped {
        eprintln!("warning: no model for {s}");
    }
    std::fs::write(&args.output, set.to_json()).with_context(|| format!("cannot write {}", args.output.display()))?;
    let summarize = |m: &space::GraspSpace| {
        let total: f64 = m.pca.spectrum.iter().sum();
        ModelSummary {
            label: m.label.clone(),
            samples: m.samples,
            explained_variance_ratio: m.pca.explained_variance_ratio(),
            spectrum: m.pca.spectrum.iter().map(|v| v / total).collect(),
            bic: m.bic.iter().map(|b| b.bic).collect(),
            k: m.gmm.k(),
            mean_log_likelihood: m.mean_log_likelihood,
            tau: m.tau(),
            log_tau: m.log_tau,
        }
    };
    let summary = Summary {
        output: args.output.display().to_string(),
        general: summarize(&set.models[0]),
        classes: set.models[1..].iter().map(summarize).collect(),
        skipped_classes: skipped,
        imports: demos.reports.clone(),
        seconds: start.elapsed().as_secs_f64(),
    };
    if args.json {
        println!("{}", serde_json::to_string(&summary)?);
        return Ok(ExitCode::SUCCESS);
    }
    let print = |m: &ModelSummary| {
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
    println!("wrote {} in {:.2} s", summary.output, summary.seconds);
    print(&summary.general);
    for c in &summary.classes {
        print(c);
    }
    let bic: Vec<String> = summary
        .general
        .bic
        .iter()
        .enumerate()
        .map(|(k, b)| format!("K={} {:.0}", k + 1, b))
        .collect();
    println!("  BIC ({}): {}", summary.general.label, bic.join(", "));
    Ok(ExitCode::SUCCESS)
}
