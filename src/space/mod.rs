//! The grasp space (paper §3): postures from demonstrations reduced by PCA to a few
//! dimensions, a Gaussian mixture over them that says which postures are natural, and
//! the threshold tau below which a posture is not.
//!
//! ```text
//! import (exp-map | glove | bvh | mano | synthetic) -> continuity -> PCA -> GMM (K by BIC) -> tau
//! ```

pub mod gmm;
pub mod import;
pub mod model;
pub mod pca;
pub mod synthetic;
pub mod training;

use crate::hand::Hand;
use rand::SeedableRng;
use rand::seq::index::sample;
use serde::Serialize;

pub use gmm::{EmConfig, Gmm};
pub use import::{Demonstrations, ImportReport};
pub use model::{GENERAL_LABEL, GraspSpace, ModelSet, TauRule};
pub use pca::Pca;
pub use synthetic::GraspType;

/// How a grasp space is trained.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TrainConfig {
    /// Grasp-space dimensions (1 to 10; the paper uses 2 or 3).
    pub dims: usize,
    /// Largest K tried.
    pub max_k: usize,
    pub seed: u64,
    pub em: EmConfig,
    pub tau: TauRule,
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig {
            dims: 2,
            max_k: 10,
            seed: synthetic::DEFAULT_SEED,
            em: EmConfig::default(),
            tau: TauRule::default(),
        }
    }
}

impl TrainConfig {
    pub fn validate(&self) -> Result<(), String> {
        if !(1..=pca::MAX_DIMS).contains(&self.dims) {
            return Err(format!("--dims must be 1 to {}, not {}", pca::MAX_DIMS, self.dims));
        }
        if !(1..=64).contains(&self.max_k) {
            return Err(format!("--max-k must be 1 to 64, not {}", self.max_k));
        }
        let TauRule::Percentile { percentile } = self.tau;
        if !(0.0..=100.0).contains(&percentile) {
            return Err(format!("the tau percentile must be 0 to 100, not {percentile}"));
        }
        Ok(())
    }
}

/// Trains one grasp space on demonstrations, which are postures of `hand`. The model
/// holds them as the default hand's of that side (see [`GraspSpace::for_hand`]): a
/// hand whose joints' axes are not the default hand's has each joint's rotation carried
/// back onto the default hand's axes first, so that using the model with `hand` gives
/// its demonstrations back.
pub fn train(demos: &Demonstrations, hand: &Hand, label: &str, config: &TrainConfig) -> Result<GraspSpace, String> {
    config.validate()?;
    let n = demos.len();
    let needed = minimum_samples(config.dims);
    if n < needed {
        return Err(format!(
            "{n} postures for \"{label}\": at least {needed} are needed for a {}-D grasp space",
            config.dims
        ));
    }
    let mut postures = demos.postures.clone();
    if let Some(turns) = model::joint_turns(hand) {
        for p in &mut postures {
            for (j, q) in turns.iter().enumerate() {
                let r = q.transpose() * glam::Vec3::from_slice(&p[3 * j..3 * j + 3]);
                p[3 * j..3 * j + 3].copy_from_slice(&r.to_array());
            }
        }
    }
    pca::make_continuous(&mut postures, &demos.sequence);
    let pca = Pca::fit(&postures, config.dims);
    let coords: Vec<f64> = postures.iter().flat_map(|p| pca.project(p)).collect();
    let samples = gmm::Samples {
        data: &coords,
        d: config.dims,
    };
    let (gmm, bic) = gmm::select(&samples, config.max_k, config.seed, &config.em);
    let mut logs: Vec<f64> = coords.chunks(config.dims).map(|x| gmm.log_density(x)).collect();
    let mean_log_likelihood = logs.iter().sum::<f64>() / n as f64;
    logs.sort_by(f64::total_cmp);
    let TauRule::Percentile { percentile } = config.tau;
    let at = (((percentile / 100.0) * n as f64).floor() as usize).min(n - 1);
    let log_tau = logs[at];
    let mut rng = rand_pcg::Pcg64::seed_from_u64(config.seed);
    let mut picks = sample(&mut rng, n, n.min(1000)).into_vec();
    picks.sort_unstable();
    let preview = picks
        .iter()
        .map(|&i| coords[i * config.dims..(i + 1) * config.dims].to_vec())
        .collect();
    let mut space = GraspSpace {
        label: label.to_string(),
        hand: hand.id.clone(),
        postures: model::PostureFrame {
            side: hand.side,
            ..Default::default()
        },
        samples: n,
        pca,
        gmm,
        log_tau,
        tau_rule: config.tau,
        bic,
        mean_log_likelihood,
        preview,
        provenance: model::Provenance {
            sources: demos
                .reports
                .iter()
                .map(|r| model::Source {
                    file: r.file.clone(),
                    format: r.format.to_string(),
                    rows_read: r.rows_read,
                    rows_kept: r.rows_kept,
                })
                .collect(),
            seed: config.seed,
            program_version: crate::PROGRAM_VERSION.to_string(),
        },
        log_tau_full: None,
    };
    let mut full: Vec<f64> = postures.iter().map(|p| space.full_log_density(p)).collect();
    full.sort_by(f64::total_cmp);
    space.log_tau_full = Some(full[at]);
    Ok(space)
}

/// The fewest postures a grasp space of `dims` dimensions is trained on.
pub fn minimum_samples(dims: usize) -> usize {
    (gmm::Gmm::parameters(1, dims) + 1).max(dims + 2)
}

/// Trains the general model ("all": on every posture but those of the classes the
/// demonstrations keep out of it, [`Demonstrations::not_general`]) and, when the
/// demonstrations carry labels, one model per label. Labels with too few postures for a model are skipped and named in
/// the second value, with the reason.
pub fn train_set(
    demos: &Demonstrations,
    hand: &Hand,
    config: &TrainConfig,
    description: &str,
) -> Result<(ModelSet, Vec<String>), String> {
    let mut models = vec![train(&demos.general(), hand, GENERAL_LABEL, config)?];
    let mut skipped = Vec::new();
    for class in demos.classes() {
        if class == GENERAL_LABEL {
            return Err(format!(
                "\"{GENERAL_LABEL}\" is reserved for the general model: rename that class"
            ));
        }
        let subset = demos.of_class(&class);
        if subset.len() < minimum_samples(config.dims) {
            skipped.push(format!(
                "class \"{class}\": {} postures, a {}-D model needs at least {}",
                subset.len(),
                config.dims,
                minimum_samples(config.dims)
            ));
            continue;
        }
        models.push(train(&subset, hand, &class, config)?);
    }
    Ok((ModelSet::new(description, models), skipped))
}

/// The hand whose antagonistic pairs score grasps of the model labelled `label`: for
/// a grasp type, only the pairs of the roles it uses ([`GraspType::roles`]); for the
/// general model (or a class that is not one of the six types, or a hand with none of
/// those roles), every pair.
pub fn scoring_hand<'a>(hand: &'a Hand, label: &str) -> std::borrow::Cow<'a, Hand> {
    let Some(t) = GraspType::from_name(label) else {
        return std::borrow::Cow::Borrowed(hand);
    };
    let roles = t.roles();
    let pairs: Vec<_> = hand
        .pairs
        .iter()
        .filter(|p| roles.contains(&p.role.as_str()))
        .cloned()
        .collect();
    if pairs.is_empty() {
        return std::borrow::Cow::Borrowed(hand);
    }
    let mut scoring = hand.clone();
    scoring.pairs = pairs;
    std::borrow::Cow::Owned(scoring)
}

/// The shipped default model set: the general model and one per Schlesinger type,
/// trained from the synthetic demonstrations with the default settings.
pub fn default_model_set() -> ModelSet {
    let hand = Hand::embedded_default();
    let demos = synthetic::generate(&hand, &synthetic::SyntheticConfig::default(), synthetic::DEFAULT_SEED);
    train_set(&demos, &hand, &TrainConfig::default(), synthetic::DESCRIPTION)
        .expect("the synthetic demonstrations train")
        .0
}
