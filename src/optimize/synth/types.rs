//! What synthesis is asked and answers: the requirement, configuration and input,
//! the synthesized grasps and the result; the ranking's offsets; the search's objective.

use rayon::prelude::*;

use crate::eval::{Backend, Batch, EvalError, Evaluator, Intrinsics};
use crate::hand::{Hand, Posture, WristPose};
use crate::mesh::{AreaOfInterest, Surface};
use crate::metric::{CollisionReading, Metric, MetricConfig, SensorReading};
use crate::optimize::OptimizerKind;
use crate::optimize::close::Closing;
use crate::optimize::params::{Fixed, SearchSpace};
use crate::optimize::skin::SkinReading;
use crate::space::GraspSpace;

/// What a grasp must be to be kept.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Require {
    /// Sound ([`Metric::is_sound`]); those in force closure are ranked first.
    Sound,
    /// Sound and in force closure (Ferrari–Canny epsilon > 0 at the hand's contacts,
    /// [`crate::metric::epsilon::grasp_contacts`]): rounds go on until that many are
    /// found.
    #[default]
    ForceClosure,
    /// Sound, in force closure, and passing the caller's hold test
    /// ([`SynthInput::hold`]: the physics test), run on each grasp about to be kept.
    Hold,
}

impl Require {
    pub const ALL: [Require; 3] = [Require::Sound, Require::ForceClosure, Require::Hold];

    pub fn name(self) -> &'static str {
        match self {
            Require::Sound => "sound",
            Require::ForceClosure => "force-closure",
            Require::Hold => "hold",
        }
    }

    /// The requirement when none is asked for: [`Require::Hold`] for a request of
    /// fewer than [`MIN_CHOICE`] grasps (a few grasps for a scene, each worth a physics
    /// test: about 0.1 s of CPU a grasp tested), [`Require::ForceClosure`] for more (a
    /// library's bulk, at the search's full speed).
    pub fn default_for(grasps: usize) -> Require {
        if grasps < MIN_CHOICE {
            Require::Hold
        } else {
            Require::ForceClosure
        }
    }
}

impl std::str::FromStr for Require {
    type Err = String;

    fn from_str(s: &str) -> Result<Require, String> {
        Require::ALL
            .into_iter()
            .find(|r| r.name() == s)
            .ok_or_else(|| format!("unknown requirement '{s}' (expected sound, force-closure or hold)"))
    }
}

impl std::fmt::Display for Require {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[derive(Clone, Copy, Debug)]
pub struct SynthConfig {
    pub grasps: usize,
    /// Evaluations per optimizer run. A round runs `runs_per_grasp` per grasp asked
    /// for; while fewer grasps than that meet the requirement (or, for a request of
    /// fewer than [`MIN_CHOICE`] that does not require the hold test, while fewer than
    /// that many do and some chosen grasp is not stable), another round runs (at most
    /// [`MAX_ROUNDS`]).
    pub budget: usize,
    /// Independent runs per grasp asked for (at least 1): more runs, better optima,
    /// larger evaluator batches. With more than one, the optima closed are the best
    /// distinct [`CLOSED_PER_GRASP`] per grasp asked for of the round.
    pub runs_per_grasp: usize,
    pub optimizer: OptimizerKind,
    pub seed: u64,
    pub backend: Backend,
    pub fixed: Fixed,
    /// What a grasp must be to be kept.
    pub require: Require,
    /// Fill up to `grasps` with grasps that fall short of `require` (ranked after
    /// those that meet it: sound ones first) when too few meet it; by default only
    /// those that meet it are kept.
    pub keep_unsound: bool,
}

/// What is grasped: the object (and a proxy to search on), the approach surface (the
/// object, or its part in the area of interest), hand, grasp space, metric.
pub struct SynthInput<'a> {
    pub surface: &'a Surface,
    /// A simplified copy to search on.
    pub proxy: Option<Proxy<'a>>,
    pub approach_surface: &'a Surface,
    pub aoi: Option<AreaOfInterest>,
    pub hand: &'a Hand,
    pub space: &'a GraspSpace,
    pub metric: MetricConfig,
    /// With [`Require::Hold`], whether a closed grasp (posture, wrist, its collision
    /// readings) holds: the caller's physics test (synthesis knows no physics).
    /// Without one, `Hold` asks what `ForceClosure` does.
    pub hold: Option<&'a HoldTest<'a>>,
    /// A rigged hand's skin: grasps about to be kept are settled on it
    /// ([`crate::optimize::skin`]), and its reading decides whether they are sound and in force
    /// closure.
    pub skin: Option<&'a crate::hand::gltf_hand::SkinnedMesh>,
}

/// A simplified copy of the object that the search runs on.
#[derive(Clone, Copy)]
pub struct Proxy<'a> {
    pub surface: &'a Surface,
    /// How far it deviates from the object (metres): sensors that close to the proxy
    /// count as penetrating in the search, and closing on it presses that much
    /// shallower.
    pub deviation_m: f32,
}

/// A hold test: the posture and wrist of a closed grasp.
pub type HoldTest<'a> = dyn Fn(&Posture, &WristPose) -> bool + Sync + 'a;

#[derive(Clone, Debug)]
pub struct Synthesized {
    /// The grasp-space coordinates the search found.
    pub coords: Vec<f32>,
    /// The closed posture and wrist (see [`crate::optimize::close`]).
    pub posture: Posture,
    pub wrist: WristPose,
    /// Of the closed grasp; its log-density is the searched point's, and its
    /// feasibility counts the closed posture's full density too.
    pub metric: Metric,
    pub sensors: Vec<SensorReading>,
    pub collisions: Vec<CollisionReading>,
    pub closing: Closing,
    /// The closed posture's full log-density, all 45 numbers
    /// ([`crate::space::GraspSpace::full_log_density`]).
    pub closed_log_density: f32,
    /// The Ferrari–Canny epsilon of the hand's contacts ([`crate::metric::epsilon::grasp_contacts`]):
    /// force closure when positive.
    pub epsilon: f64,
    /// The hold test's verdict, when it ran ([`Require::Hold`]).
    pub held: Option<bool>,
    /// With a rigged hand, what its skin meets where the grasp settled on it.
    pub skin: Option<SkinReading>,
    /// Evaluations of the run that found it.
    pub evaluations: usize,
    pub run: usize,
}

impl Synthesized {
    /// Whether it is sound ([`is_sound`]).
    pub fn is_sound(&self, config: &MetricConfig) -> bool {
        is_sound(&self.metric, self.skin.as_ref(), config)
    }
}

#[derive(Clone, Debug)]
pub struct SynthResult {
    pub grasps: Vec<Synthesized>,
    pub runs: usize,
    /// Rounds of runs searched (see [`MAX_ROUNDS`]).
    pub rounds: usize,
    pub evaluations: usize,
    /// Local optima the runs found. Those below tau cannot be sound and are not
    /// closed, unless unsound grasps are kept.
    pub optima: usize,
    /// Optima that are sound once closed.
    pub sound_optima: usize,
    /// Of those, the ones in force closure.
    pub force_closure_optima: usize,
    /// Optima dropped because a contact lay outside the area of interest.
    pub outside_aoi: usize,
    /// The search's evaluator, in words.
    pub evaluator: String,
    /// The backend that scored the grasps.
    pub scored_on: Backend,
    /// The evaluator that scored the grasps (the full object's when the search ran on
    /// a proxy), in words.
    pub scorer: String,
    /// The evaluators' calls (batches submitted, the search's and the scoring's) and
    /// the candidates in them.
    pub evaluator_calls: u64,
    pub evaluated_candidates: u64,
    pub search_s: f64,
    pub total_s: f64,
}

impl SynthResult {
    /// Which backend scored the grasps: "cpu" or "gpu".
    pub fn backend(&self) -> &'static str {
        self.scored_on.name()
    }

    /// What the records say scored them: "cpu" (the same on any machine, whatever its
    /// threads), or the GPU evaluator in words (adapter and graphics backend).
    pub fn scored_by(&self) -> &str {
        match self.scored_on {
            Backend::Gpu => &self.scorer,
            _ => self.scored_on.name(),
        }
    }

    /// How many of the grasps are sound, sound and in force closure, and held in the
    /// hold test.
    pub fn tally(&self, config: &MetricConfig) -> Tally {
        let sound = |g: &&Synthesized| g.is_sound(config);
        Tally {
            sound: self.grasps.iter().filter(sound).count(),
            force_closure: self.grasps.iter().filter(sound).filter(|g| g.epsilon > 0.0).count(),
            held: self.grasps.iter().filter(|g| g.held == Some(true)).count(),
        }
    }

    /// How many of the grasps meet `require`.
    pub fn meeting(&self, require: Require, config: &MetricConfig) -> usize {
        let t = self.tally(config);
        match require {
            Require::Sound => t.sound,
            Require::ForceClosure => t.force_closure,
            Require::Hold => t.held,
        }
    }
}

/// Counts of a synthesis's grasps ([`SynthResult::tally`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Tally {
    pub sound: usize,
    /// Sound and in force closure.
    pub force_closure: usize,
    /// Passed the hold test ([`Require::Hold`]).
    pub held: usize,
}

/// Added to the ranking value of a grasp that is not sound, when unsound grasps are
/// kept: they come after every sound one.
pub const UNSOUND: f64 = 1e6;
/// Added to the ranking value of a sound grasp that is not in force closure: they come
/// after every sound grasp that is.
pub const NO_FORCE_CLOSURE: f64 = 1e5;
/// Added to the ranking value of a grasp in force closure that failed the hold test.
pub const NO_HOLD: f64 = 1e4;
/// Added to the ranking value of a rigged hand's grasp not yet settled on its skin
/// whose collision primitives are not in force closure: its skin may be, but is less
/// often than when they are, so it is settled after those.
pub const UNSETTLED_NO_FORCE_CLOSURE: f64 = 1e3;

/// Added to the ranking value of a grasp in force closure that is not stable (its
/// epsilon below [`crate::metric::epsilon::STABLE_EPSILON`]): the stable ones lead
/// (and it comes before a rig's unsettled grasp whose primitives are not in force
/// closure).
pub const UNSTABLE: f64 = 5e2;

/// A request for fewer grasps than this is chosen from at least this many that meet
/// the requirement (more rounds search until there are, or until every grasp chosen
/// is stable), so that the stable ones can lead; a larger request is chosen from what
/// its own rounds find, and so is one that requires the hold test (every grasp kept
/// has held in the physics test: no wider choice is needed for robust ones to lead). A rig's grasps not yet settled on its skin, and with
/// `--require hold` grasps not yet tested, count as meeting it (only those about to
/// be kept are settled and tested).
pub const MIN_CHOICE: usize = 32;

/// The seed of run `r`.
pub fn run_seed(seed: u64, r: usize) -> u64 {
    seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (r as u64).wrapping_mul(0xBF58_476D_1CE4_E5B9).wrapping_add(1)
}

/// Decodes normalised points into coordinates and wrist poses (in parallel: each
/// needs a closest-point query for its approach point).
pub(super) fn decode_all(search: &SearchSpace, xs: &[Vec<f64>]) -> Vec<(Vec<f32>, WristPose)> {
    xs.par_iter().map(|x| search.decode(x)).collect()
}

pub(super) fn batch_of(decoded: &[(Vec<f32>, WristPose)]) -> (Vec<f32>, Vec<WristPose>) {
    (
        decoded.iter().flat_map(|d| d.0.iter().copied()).collect(),
        decoded.iter().map(|d| d.1).collect(),
    )
}

/// Decodes normalised points and evaluates them: the optimizers' objective. A point
/// whose value reaches its bound (see [`crate::optimize::Optimizer::bounds`]) may get a lower
/// bound of it.
pub fn evaluate_points(
    search: &SearchSpace,
    evaluator: &mut dyn Evaluator,
    xs: &[Vec<f64>],
    bounds: &[f64],
) -> Result<Vec<Metric>, EvalError> {
    let (coords, wrists) = batch_of(&decode_all(search, xs));
    let bounds: Vec<f32> = bounds.iter().map(|&b| b as f32).collect();
    let out = evaluator.evaluate(
        &Batch {
            intrinsics: Intrinsics::Coords(&coords),
            wrists: &wrists,
            bounds: Some(&bounds),
        },
        false,
    )?;
    Ok(out.metrics)
}

/// Rounds of runs at most: while fewer grasps than asked for meet the requirement
/// (for a small request, fewer than [`MIN_CHOICE`] while one chosen is not stable),
/// another round (new seeds) searches, with as many runs as the rounds so far needed
/// per grasp that met it times the shortfall, a quarter more, and at most twice
/// `runs_per_grasp` per grasp sought (the larger of the request and, for a small
/// one, [`MIN_CHOICE`]).
pub const MAX_ROUNDS: usize = 8;

/// With several runs per grasp, the optima a round closes: the best distinct this
/// many per grasp the round searches for (one run per grasp finds about 7).
pub const CLOSED_PER_GRASP: usize = 8;

/// Whether a grasp is sound: by its metric ([`Metric::is_sound`]), or with a rigged
/// hand settled on its skin, by the skin, the hand that is drawn (no deeper than the
/// allowance, touching at 3 points of 2 groups), and natural. The collision
/// primitives only approximate a rig's skin, so theirs is not the verdict.
pub fn is_sound(metric: &Metric, skin: Option<&SkinReading>, config: &MetricConfig) -> bool {
    match skin {
        None => metric.is_sound(),
        Some(r) => metric.feasibility == 0.0 && r.is_sound(config),
    }
}
