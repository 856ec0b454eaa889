//! `graspforge train` as a library call: demonstrations of one format read from
//! files (or the synthetic ones generated), one model over all of them and one per
//! class, and a summary of what was read and made. The command line and the Python
//! package both train through [`train`].

use std::path::{Path, PathBuf};
use std::time::Instant;

use super::import::{self, Demonstrations, ImportReport, glove::GloveMapping};
use super::{ModelSet, TrainConfig, synthetic};
use crate::hand::{Hand, Side};

/// The formats demonstrations come in.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DemoFormat {
    /// 45 exponential-map numbers per row (radians, MANO joint order).
    ExpMap,
    /// Data-glove joint angles with a mapping file.
    Glove,
    /// BVH motion capture (default joint names, or a mapping).
    Bvh,
    /// MANO pose rows (global rotation, 45 pose numbers, translation).
    Mano,
    /// graspforge's synthetic demonstrations (no inputs): how the default models are made.
    Synthetic,
}

impl DemoFormat {
    pub const ALL: [DemoFormat; 5] = [
        DemoFormat::ExpMap,
        DemoFormat::Glove,
        DemoFormat::Bvh,
        DemoFormat::Mano,
        DemoFormat::Synthetic,
    ];

    pub fn name(self) -> &'static str {
        match self {
            DemoFormat::ExpMap => "exp-map",
            DemoFormat::Glove => "glove",
            DemoFormat::Bvh => "bvh",
            DemoFormat::Mano => "mano",
            DemoFormat::Synthetic => "synthetic",
        }
    }
}

/// What to train on and how.
#[derive(Clone, Debug)]
pub struct TrainRequest {
    pub inputs: Vec<PathBuf>,
    pub format: DemoFormat,
    /// Glove: the column mapping (default: the shipped CyberGlove mapping). BVH: a
    /// joint-name mapping.
    pub mapping: Option<PathBuf>,
    /// A column holding each row's class; or `labels`, one per input file.
    pub class_column: Option<String>,
    pub labels: Vec<String>,
    /// Exp-map CSV: a column naming each row's sequence.
    pub sequence_column: Option<String>,
    /// MANO: the side of the MANO model the rows are poses of.
    pub mano_side: Side,
    pub config: TrainConfig,
}

/// One trained model, in a summary.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ModelSummary {
    pub label: String,
    pub samples: usize,
    pub explained_variance_ratio: Vec<f64>,
    pub spectrum: Vec<f64>,
    pub bic: Vec<f64>,
    pub k: usize,
    pub mean_log_likelihood: f64,
    pub tau: f64,
    pub log_tau: f64,
}

/// What a training read and made.
#[derive(Clone, Debug, serde::Serialize)]
pub struct TrainSummary {
    #[serde(flatten)]
    pub general: ModelSummary,
    pub classes: Vec<ModelSummary>,
    /// Classes with too few postures for a model, and why.
    pub skipped_classes: Vec<String>,
    pub imports: Vec<ImportReport>,
    pub seconds: f64,
}

/// Trains the models `request` asks for, for `hand`'s postures:
/// [`read_demonstrations`] then [`train_on`].
pub fn train(request: &TrainRequest, hand: &Hand) -> anyhow::Result<(ModelSet, TrainSummary)> {
    let start = Instant::now();
    let demos = read_demonstrations(request, hand)?;
    train_on(request, hand, &demos, start)
}

/// The demonstrations `request` names, read (or generated), with each file's
/// import report; the request checked first.
pub fn read_demonstrations(request: &TrainRequest, hand: &Hand) -> anyhow::Result<Demonstrations> {
    let r = request;
    r.config.validate().map_err(|e| anyhow::anyhow!(e))?;
    if r.format == DemoFormat::Synthetic {
        if !r.inputs.is_empty() {
            anyhow::bail!("--format synthetic generates its demonstrations: give no INPUT files");
        }
    } else if r.inputs.is_empty() {
        anyhow::bail!("no INPUT files: give the demonstrations to train on");
    }
    if !r.labels.is_empty() && r.labels.len() != r.inputs.len() {
        anyhow::bail!(
            "{} --label values for {} input files: give one per file",
            r.labels.len(),
            r.inputs.len()
        );
    }
    if !r.labels.is_empty() && r.class_column.is_some() {
        anyhow::bail!("--label and --class-column both give classes: use one");
    }
    let mut demos = Demonstrations::default();
    let glove_mapping = match (r.format, &r.mapping) {
        (DemoFormat::Glove, Some(p)) => Some(GloveMapping::load(p)?),
        (DemoFormat::Glove, None) => Some(GloveMapping::parse(
            import::glove::CYBERGLOVE_MAPPING,
            Path::new("assets/mappings/cyberglove-reach-to-grasp.json"),
        )?),
        _ => None,
    };
    let bvh_map = match (r.format, &r.mapping) {
        (DemoFormat::Bvh, Some(p)) => Some(import::bvh::BvhNameMap::load(p)?),
        _ => None,
    };
    if r.format == DemoFormat::Synthetic {
        demos = synthetic::generate(hand, &synthetic::SyntheticConfig::default(), r.config.seed);
    }
    for (i, path) in r.inputs.iter().enumerate() {
        let class = r.class_column.as_deref();
        let mut d = match r.format {
            DemoFormat::ExpMap => import::exp_map::read(path, class, r.sequence_column.as_deref())?,
            DemoFormat::Glove => {
                import::glove::read(path, glove_mapping.as_ref().expect("set for glove"), hand, class)?
            }
            DemoFormat::Bvh => import::bvh::read(path, bvh_map.as_ref(), hand)?,
            DemoFormat::Mano => mano_onto(import::mano::read(path, class, r.mano_side)?, r.mano_side, hand),
            DemoFormat::Synthetic => unreachable!("no inputs"),
        };
        if let Some(label) = r.labels.get(i) {
            d.labels.iter_mut().for_each(|l| *l = label.clone());
        }
        demos.extend(d);
    }
    Ok(demos)
}

/// The models of `demos` (read by [`read_demonstrations`] for `request`); the
/// summary's seconds count from `start`.
pub fn train_on(
    request: &TrainRequest,
    hand: &Hand,
    demos: &Demonstrations,
    start: Instant,
) -> anyhow::Result<(ModelSet, TrainSummary)> {
    let r = request;
    let description = if r.format == DemoFormat::Synthetic {
        synthetic::DESCRIPTION.to_string()
    } else {
        format!(
            "trained from {} ({} format)",
            r.inputs
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(", "),
            r.format.debug_name()
        )
    };
    let (set, skipped) = super::train_set(demos, hand, &r.config, &description).map_err(|e| anyhow::anyhow!(e))?;
    let summarize = |m: &super::GraspSpace| {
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
    let summary = TrainSummary {
        general: summarize(&set.models[0]),
        classes: set.models[1..].iter().map(summarize).collect(),
        skipped_classes: skipped,
        imports: demos.reports.clone(),
        seconds: start.elapsed().as_secs_f64(),
    };
    Ok((set, summary))
}

impl DemoFormat {
    /// The name models have recorded their format by (`ExpMap`, `Mano`, ...).
    fn debug_name(self) -> &'static str {
        match self {
            DemoFormat::ExpMap => "ExpMap",
            DemoFormat::Glove => "Glove",
            DemoFormat::Bvh => "Bvh",
            DemoFormat::Mano => "Mano",
            DemoFormat::Synthetic => "Synthetic",
        }
    }
}

/// MANO rows of `side`'s model onto `hand`: mirrored when it is of the other side.
fn mano_onto(mut d: Demonstrations, side: Side, hand: &Hand) -> Demonstrations {
    if side != hand.side {
        d.postures.iter_mut().for_each(|p| *p = crate::hand::posture::mirror(p));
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
