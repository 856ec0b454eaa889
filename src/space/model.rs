//! Grasp-space models: PCA + GMM + tau for one class of grasps, and model sets (a
//! general model and one per grasp type) in one versioned JSON file.

use std::borrow::Cow;
use std::path::{Path, PathBuf};

use glam::Mat3;
use serde::{Deserialize, Serialize};

use super::gmm::{BicRow, Gmm};
use super::pca::{MAX_DIMS, Pca};
use crate::hand::{Hand, JOINT_COUNT, POSTURE_LEN, Posture, Side};

pub const MODEL_FORMAT: &str = "graspforge-grasp-space";
pub const MODEL_VERSION: u32 = 1;
/// The label of the model trained on every demonstration of a set.
pub const GENERAL_LABEL: &str = "all";

/// How tau, the feasibility threshold on the log-density, is chosen.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "rule", rename_all = "lowercase")]
pub enum TauRule {
    /// This percentile of the training samples' log-densities: that share of the
    /// demonstrations counts as implausible (the default is 1%).
    Percentile { percentile: f64 },
}

impl Default for TauRule {
    fn default() -> Self {
        TauRule::Percentile { percentile: 1.0 }
    }
}

/// Where a model comes from.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    pub sources: Vec<Source>,
    pub seed: u64,
    pub program_version: String,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Source {
    pub file: String,
    pub format: String,
    pub rows_read: usize,
    pub rows_kept: usize,
}

/// What a posture's zero is: the flat hand (every finger straight along its
/// metacarpal, the thumb's phalanges leaving its metacarpal as the default hand's do;
/// see [`crate::hand::gltf_hand`]), with each joint turning about the default hand's
/// anatomical axes. It is the only reference graspforge's hands use: a model that says
/// otherwise cannot be mapped onto a hand and does not load.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum PostureZero {
    #[default]
    Flat,
}

impl TryFrom<String> for PostureZero {
    type Error = String;
    fn try_from(s: String) -> Result<Self, String> {
        match s.as_str() {
            "flat" => Ok(PostureZero::Flat),
            _ => Err(format!(
                "its postures' zero is \"{s}\", and only flat-referenced postures (\"flat\") map onto a hand: train it from postures measured from the flat hand"
            )),
        }
    }
}

impl From<PostureZero> for String {
    fn from(_: PostureZero) -> String {
        "flat".into()
    }
}

/// The joint order of a posture's 45 numbers.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(try_from = "String", into = "String")]
pub enum JointOrder {
    /// MANO's: index, middle, pinky, ring, thumb; three joints each.
    #[default]
    Mano,
}

impl TryFrom<String> for JointOrder {
    type Error = String;
    fn try_from(s: String) -> Result<Self, String> {
        match s.as_str() {
            "mano" => Ok(JointOrder::Mano),
            _ => Err(format!(
                "its postures' joint order is \"{s}\", and only MANO's (\"mano\") maps onto a hand: import the postures with one of train's formats, which reorder them"
            )),
        }
    }
}

impl From<JointOrder> for String {
    fn from(_: JointOrder) -> String {
        "mano".into()
    }
}

/// Which postures a model was trained on: the side of the hand, what zero means, the
/// joint order. Files without it hold flat right-hand postures in MANO order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PostureFrame {
    pub side: Side,
    #[serde(default)]
    pub zero: PostureZero,
    #[serde(default)]
    pub joint_order: JointOrder,
}

impl Default for PostureFrame {
    fn default() -> Self {
        PostureFrame {
            side: Side::Right,
            zero: PostureZero::Flat,
            joint_order: JointOrder::Mano,
        }
    }
}

/// Each joint's turn from the default hand's anatomical axes (of `hand`'s side) to
/// `hand`'s own, `A_hand A_defaultᵀ` with the axes (flexion, abduction, twist) as
/// columns; `None` when every joint's axes are the default hand's. A rotation vector
/// about the default hand's axes is `turn * r` about `hand`'s.
pub fn joint_turns(hand: &Hand) -> Option<[Mat3; JOINT_COUNT]> {
    let reference = match hand.side {
        Side::Right => Hand::default_right(),
        Side::Left => Hand::default_right().mirrored(),
    };
    let frame = |a: &crate::hand::JointAxes| Mat3::from_cols(a.flexion, a.abduction, a.twist);
    let turns: [Mat3; JOINT_COUNT] =
        std::array::from_fn(|j| frame(&hand.joints[j].axes) * frame(&reference.joints[j].axes).transpose());
    turns
        .iter()
        .any(|q| !q.abs_diff_eq(Mat3::IDENTITY, 1e-6))
        .then_some(turns)
}

/// A model made ready for one hand by [`GraspSpace::for_hand`].
#[derive(Clone, Debug)]
pub struct HandModel<'a> {
    pub space: Cow<'a, GraspSpace>,
    /// The model's postures were mirrored: the hand is of the other side.
    pub mirrored: bool,
    /// Each joint's rotation was carried onto the hand's own anatomical axes: its
    /// bones point elsewhere than the default hand's.
    pub retargeted: bool,
}

/// One grasp space.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GraspSpace {
    /// The grasp type or class it was trained on, or "all".
    pub label: String,
    /// The hand whose postures it models.
    pub hand: String,
    /// The side, zero and joint order of those postures.
    #[serde(default)]
    pub postures: PostureFrame,
    pub samples: usize,
    pub pca: Pca,
    pub gmm: Gmm,
    /// Natural log of tau.
    pub log_tau: f64,
    pub tau_rule: TauRule,
    pub bic: Vec<BicRow>,
    /// Mean log-likelihood per training sample of the chosen mixture (natural log).
    pub mean_log_likelihood: f64,
    /// Up to 1,000 training samples' coordinates (seeded pick), for pictures.
    pub preview: Vec<Vec<f64>>,
    pub provenance: Provenance,
    /// Log tau of the full posture density ([`GraspSpace::full_log_density`]): the
    /// same percentile of the training samples' full log-densities. Files from
    /// before it have none; then it follows from `log_tau` and the residual's
    /// chi-square quantile ([`GraspSpace::full_log_tau`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub log_tau_full: Option<f64>,
}

impl GraspSpace {
    pub fn dims(&self) -> usize {
        self.pca.dims()
    }

    pub fn tau(&self) -> f64 {
        self.log_tau.exp()
    }

    /// The log-density of a posture's grasp-space coordinates.
    pub fn log_density(&self, coords: &[f64]) -> f64 {
        self.gmm.log_density(coords)
    }

    /// The log-density of a posture (projected first).
    pub fn posture_log_density(&self, p: &Posture) -> f64 {
        self.gmm.log_density(&self.pca.project(p))
    }

    pub fn is_feasible(&self, coords: &[f64]) -> bool {
        self.log_density(coords) >= self.log_tau
    }

    /// The variance of each direction the PCA discards: probabilistic PCA's residual
    /// (Tipping & Bishop 1999), the mean of the spectrum past the kept components
    /// (floored at 1e-6 rad²).
    pub fn residual_variance(&self) -> f64 {
        let rest = &self.pca.spectrum[self.dims().min(self.pca.spectrum.len())..];
        let mean = if rest.is_empty() {
            0.0
        } else {
            rest.iter().sum::<f64>() / rest.len() as f64
        };
        mean.max(1e-6)
    }

    /// The log-density of a whole posture, all 45 numbers: the mixture's density of
    /// its grasp-space coordinates times an isotropic Gaussian of its residual off the
    /// grasp space (variance [`GraspSpace::residual_variance`] per discarded
    /// direction). A posture the projection alone calls natural can still be far
    /// from every demonstration; this one cannot.
    pub fn full_log_density(&self, p: &Posture) -> f64 {
        let z = self.pca.project(p);
        let total: f64 = (0..POSTURE_LEN)
            .map(|k| {
                let d = p[k] as f64 - self.pca.mean[k];
                d * d
            })
            .sum();
        let residual = (total - z.iter().map(|c| c * c).sum::<f64>()).max(0.0);
        let free = (POSTURE_LEN - self.dims()) as f64;
        let var = self.residual_variance();
        self.gmm.log_density(&z) - 0.5 * free * (std::f64::consts::TAU * var).ln() - 0.5 * residual / var
    }

    /// Log tau of the full density: the trained one, or for older files `log_tau`
    /// plus the residual's log-density at its chi-square quantile of the tau
    /// percentile (Wilson–Hilferty's approximation).
    pub fn full_log_tau(&self) -> f64 {
        if let Some(t) = self.log_tau_full {
            return t;
        }
        let TauRule::Percentile { percentile } = self.tau_rule;
        let free = (POSTURE_LEN - self.dims()) as f64;
        let z = normal_quantile(1.0 - percentile / 100.0);
        let h = 2.0 / (9.0 * free);
        let chi2 = free * (1.0 - h + z * h.sqrt()).powi(3);
        let var = self.residual_variance();
        self.log_tau - 0.5 * free * (std::f64::consts::TAU * var).ln() - 0.5 * chi2
    }

    /// Whether a whole posture is natural: its full density at or above
    /// [`GraspSpace::full_log_tau`].
    pub fn is_natural(&self, p: &Posture) -> bool {
        self.full_log_density(p) >= self.full_log_tau()
    }

    /// The model of the mirrored postures: a left hand's from a right hand's and back.
    /// Coordinates, the mixture and tau stay; a point means the mirror image posture.
    pub fn mirrored(&self) -> GraspSpace {
        let mut out = self.clone();
        out.pca = self.pca.mirrored();
        out.postures.side = self.postures.side.mirrored();
        out
    }

    /// The model for `hand`, the one rule every command follows. A model's postures
    /// are those of graspforge's default hand of its side (flat-referenced, MANO's
    /// joint order, each joint's rotation about the default hand's anatomical axes; see
    /// [`PostureFrame`]). For a hand of the other side they are mirrored; for a hand
    /// whose joints' axes point elsewhere (another rig's bones) each joint's rotation
    /// is carried from the default hand's axes onto the hand's own, so that a
    /// grasp-space point flexes, spreads and twists every joint of any hand by the
    /// same angles. Both maps are orthogonal, so coordinates, densities and tau stay.
    pub fn for_hand(&self, hand: &Hand) -> HandModel<'_> {
        let mirrored = hand.side != self.postures.side;
        let mut space = if mirrored {
            Cow::Owned(self.mirrored())
        } else {
            Cow::Borrowed(self)
        };
        let turns = joint_turns(hand);
        let retargeted = turns.is_some();
        if let Some(turns) = turns {
            space.to_mut().pca = space.pca.rotated(&turns);
        }
        HandModel {
            space,
            mirrored,
            retargeted,
        }
    }

    fn check(&self) -> Result<(), String> {
        let d = self.pca.dims();
        if d == 0 || d > MAX_DIMS {
            return Err(format!("{d} grasp-space dimensions: 1 to {MAX_DIMS} are supported"));
        }
        if self.pca.mean.len() != POSTURE_LEN {
            return Err(format!(
                "the PCA mean has {} numbers, a posture {POSTURE_LEN}",
                self.pca.mean.len()
            ));
        }
        if let Some(c) = self.pca.components.iter().find(|c| c.len() != POSTURE_LEN) {
            return Err(format!(
                "a PCA component has {} numbers, a posture {POSTURE_LEN}",
                c.len()
            ));
        }
        if self.pca.variances.len() != d {
            return Err(format!("{} PCA variances for {d} components", self.pca.variances.len()));
        }
        if self
            .pca
            .mean
            .iter()
            .chain(self.pca.components.iter().flatten())
            .any(|v| !v.is_finite())
        {
            return Err("the PCA has a non-finite number".into());
        }
        if self.gmm.dims() != d {
            return Err(format!(
                "the mixture is {}-dimensional, the PCA keeps {d} components",
                self.gmm.dims()
            ));
        }
        if !self.log_tau.is_finite() {
            return Err("log_tau is not a finite number".into());
        }
        if self.preview.iter().any(|p| p.len() != d) {
            return Err("a preview point has the wrong dimension".into());
        }
        Ok(())
    }
}

/// A model file: one or more grasp spaces keyed by label.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelSet {
    pub format: String,
    pub version: u32,
    pub description: String,
    pub models: Vec<GraspSpace>,
}

#[derive(Debug, thiserror::Error)]
pub enum ModelError {
    #[error("cannot read model {path}: {source}")]
    Read { path: PathBuf, source: std::io::Error },
    #[error("model {path} is not a valid grasp-space model: {message}")]
    Invalid { path: PathBuf, message: String },
    #[error("model {path} has no grasp type \"{label}\"; it has: {available}")]
    NoLabel {
        path: PathBuf,
        label: String,
        available: String,
    },
}

/// The default model set, trained from the synthetic demonstrations
/// (`assets/models/default.json`; see [`super::synthetic`]).
pub const DEFAULT_MODEL_JSON: &str = include_str!("../../assets/models/default.json");

impl ModelSet {
    pub fn new(description: &str, models: Vec<GraspSpace>) -> ModelSet {
        ModelSet {
            format: MODEL_FORMAT.into(),
            version: MODEL_VERSION,
            description: description.into(),
            models,
        }
    }

    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("a model serializes");
        s.push('\n');
        s
    }

    pub fn from_json(text: &str, path: &Path) -> Result<ModelSet, ModelError> {
        let invalid = |message: String| ModelError::Invalid {
            path: path.to_path_buf(),
            message,
        };
        let v: serde_json::Value = serde_json::from_str(text).map_err(|e| invalid(format!("not JSON: {e}")))?;
        match v.get("format").and_then(|f| f.as_str()) {
            Some(MODEL_FORMAT) => {}
            other => return Err(invalid(format!("format is {other:?}, expected \"{MODEL_FORMAT}\""))),
        }
        match v.get("version").and_then(|f| f.as_u64()) {
            Some(x) if x == MODEL_VERSION as u64 => {}
            other => {
                return Err(invalid(format!(
                    "version {other:?}: this program reads version {MODEL_VERSION}"
                )));
            }
        }
        // Files from before models recorded their postures' frame: the side is the
        // hand's; a glTF hand's postures were then rest-referenced, which no longer maps.
        let framed: Vec<bool> = v
            .get("models")
            .and_then(|m| m.as_array())
            .map(|a| a.iter().map(|m| m.get("postures").is_some()).collect())
            .unwrap_or_default();
        let mut set: ModelSet = serde_json::from_value(v).map_err(|e| invalid(e.to_string()))?;
        if set.models.is_empty() {
            return Err(invalid("it holds no models".into()));
        }
        for (m, framed) in set.models.iter_mut().zip(framed) {
            if framed {
                continue;
            }
            let hand = m.hand.to_ascii_lowercase();
            if hand.ends_with(".glb") || hand.ends_with(".gltf") {
                return Err(invalid(format!(
                    "model \"{}\" was trained on the glTF hand {} before postures were flat-referenced: train it again",
                    m.label, m.hand
                )));
            }
            if hand.ends_with("left") || hand.ends_with("left.json") {
                m.postures.side = Side::Left;
            }
        }
        for m in &mut set.models {
            m.gmm = m
                .gmm
                .clone()
                .prepared()
                .map_err(|e| invalid(format!("model \"{}\": {e}", m.label)))?;
            m.check().map_err(|e| invalid(format!("model \"{}\": {e}", m.label)))?;
        }
        Ok(set)
    }

    pub fn load(path: &Path) -> Result<ModelSet, ModelError> {
        let text = std::fs::read_to_string(path).map_err(|source| ModelError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        ModelSet::from_json(&text, path)
    }

    /// The shipped default set.
    pub fn embedded_default() -> ModelSet {
        ModelSet::from_json(DEFAULT_MODEL_JSON, Path::new("assets/models/default.json"))
            .expect("the embedded default model is valid (tests/space.rs)")
    }

    /// The model of a label; `None` asks for the general one (or the only one).
    pub fn get(&self, label: Option<&str>, path: &Path) -> Result<&GraspSpace, ModelError> {
        let want = label.unwrap_or(GENERAL_LABEL);
        self.models
            .iter()
            .find(|m| m.label == want)
            .or_else(|| if label.is_none() { self.models.first() } else { None })
            .ok_or_else(|| ModelError::NoLabel {
                path: path.to_path_buf(),
                label: want.to_string(),
                available: self
                    .models
                    .iter()
                    .map(|m| m.label.as_str())
                    .collect::<Vec<_>>()
                    .join(", "),
            })
    }
}

/// The standard normal quantile (Acklam's rational approximation, relative error
/// under 1.2e-9), for `p` in (0, 1).
fn normal_quantile(p: f64) -> f64 {
    let p = p.clamp(1e-12, 1.0 - 1e-12);
    let a = [
        -3.969683028665376e1,
        2.209460984245205e2,
        -2.759285104469687e2,
        1.383577518672690e2,
        -3.066479806614716e1,
        2.506628277459239,
    ];
    let b = [
        -5.447609879822406e1,
        1.615858368580409e2,
        -1.556989798598866e2,
        6.680131188771972e1,
        -1.328068155288572e1,
    ];
    let c = [
        -7.784894002430293e-3,
        -3.223964580411365e-1,
        -2.400758277161838,
        -2.549732539343734,
        4.374664141464968,
        2.938163982698783,
    ];
    let d = [
        7.784695709041462e-3,
        3.224671290700398e-1,
        2.445134137142996,
        3.754408661907416,
    ];
    let tail = |q: f64| {
        (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5])
            / ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0)
    };
    if p < 0.02425 {
        tail((-2.0 * p.ln()).sqrt())
    } else if p > 1.0 - 0.02425 {
        -tail((-2.0 * (1.0 - p).ln()).sqrt())
    } else {
        let q = p - 0.5;
        let r = q * q;
        (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q
            / (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0)
    }
}
