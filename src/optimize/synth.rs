//! Synthesis: N optimizer runs in lockstep on the object (or a simplified proxy of
//! it); every local optimum found closed ([`super::close`], on the proxy when there is
//! one, pressing shallower by its deviation) and scored on the full object with every
//! reading; grasps with a contact outside the area of
//! interest dropped; the N best distinct sound grasps kept. While fewer than N are
//! sound, another round of N runs searches (at most [`MAX_ROUNDS`]).

use std::time::Instant;

use rayon::prelude::*;

use super::close::{Closing, Start, Synergy, close};
use super::distinct::best_distinct;
use super::params::{Fixed, SearchSpace};
use super::population::run_lockstep;
use super::skin::SkinReading;
use super::{Optimizer, OptimizerKind};
use crate::eval::{self, Backend, Batch, EvalError, Evaluator, Intrinsics, Scene};
use crate::hand::collision::PRIMITIVE_COUNT;
use crate::hand::{Hand, Posture, WristPose};
use crate::mesh::centre::Extent;
use crate::mesh::{AreaOfInterest, Surface};
use crate::metric::epsilon::{CONE_EDGES, epsilon, sensor_contacts};
use crate::metric::{CollisionReading, Metric, MetricConfig, SensorReading};
use crate::space::GraspSpace;

/// What a grasp must be to be kept.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Require {
    /// Sound ([`Metric::is_sound`]); those in force closure are ranked first.
    Sound,
    /// Sound and in force closure (Ferrari–Canny epsilon > 0 at the sensors'
    /// contacts): rounds go on until that many are found.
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
    /// for; while fewer sound grasps than that are found, another round runs (at most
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
    /// ([`super::skin`]), and its reading decides whether they are sound and in force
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
    /// The closed posture and wrist (see [`super::close`]).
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
    /// The Ferrari–Canny epsilon of the sensors' contacts ([`crate::metric::epsilon`]):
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

/// The seed of run `r`.
pub fn run_seed(seed: u64, r: usize) -> u64 {
    seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) ^ (r as u64).wrapping_mul(0xBF58_476D_1CE4_E5B9).wrapping_add(1)
}

/// Decodes normalised points into coordinates and wrist poses (in parallel: each
/// needs a closest-point query for its approach point).
fn decode_all(search: &SearchSpace, xs: &[Vec<f64>]) -> Vec<(Vec<f32>, WristPose)> {
    xs.par_iter().map(|x| search.decode(x)).collect()
}

fn batch_of(decoded: &[(Vec<f32>, WristPose)]) -> (Vec<f32>, Vec<WristPose>) {
    (
        decoded.iter().flat_map(|d| d.0.iter().copied()).collect(),
        decoded.iter().map(|d| d.1).collect(),
    )
}

/// Decodes normalised points and evaluates them: the optimizers' objective. A point
/// whose value reaches its bound (see [`super::Optimizer::bounds`]) may get a lower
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

/// Rounds of runs at most: while fewer sound grasps than asked for are found, another
/// round (new seeds) searches, with as many runs as the rounds so far needed per
/// sound grasp times the shortfall, a quarter more, and at most twice
/// `runs_per_grasp` per grasp asked.
pub const MAX_ROUNDS: usize = 8;

/// With several runs per grasp, the optima a round closes: the best distinct this
/// many per grasp the round searches for (one run per grasp finds about 7).
pub const CLOSED_PER_GRASP: usize = 8;

/// The runs of the next round: enough, at the yield so far, for the shortfall.
fn next_round_runs(asked: usize, found: usize, runs_so_far: usize) -> usize {
    let per_run = (found as f64 / runs_so_far.max(1) as f64).max(0.1);
    let missing = asked.saturating_sub(found) as f64;
    ((1.25 * missing / per_run).ceil() as usize).clamp(1, 2 * asked)
}

/// A pooled grasp: closed and scored on the full object (on a rig, later settled on
/// its skin, and perhaps hold-tested), ready for selection; a kept one is its grasp.
struct Candidate {
    grasp: Synthesized,
    /// A contact lies outside the area of interest: never kept.
    outside_aoi: bool,
}

/// Every grasp closed so far, with what selection needs to know of the synthesis.
struct Pool {
    rows: Vec<Candidate>,
    config: MetricConfig,
    /// A rigged hand: grasps are settled on its skin before they are kept.
    rig: bool,
}

impl Pool {
    /// Whether row `i` is a rig's grasp not yet settled on its skin.
    fn unsettled(&self, i: usize) -> bool {
        self.rig && self.rows[i].grasp.skin.is_none()
    }
}

/// One closed grasp, scored on the full object.
struct Closed {
    posture: Posture,
    wrist: WristPose,
    closing: Closing,
    metric: Metric,
    sensors: Vec<SensorReading>,
    collisions: Vec<CollisionReading>,
    epsilon: f64,
}

impl Closed {
    /// Sound and in force closure.
    fn holds(&self) -> bool {
        self.metric.is_sound() && self.epsilon > 0.0
    }
}

/// The Ferrari–Canny epsilon of a grasp's sensor contacts on the object.
fn grasp_epsilon(input: &SynthInput, extent: &Extent, sensors: &[SensorReading]) -> f64 {
    let contacts = sensor_contacts(sensors, input.metric.contact_tolerance_m);
    epsilon(
        &contacts,
        extent.centre,
        extent.radius,
        input.metric.friction,
        CONE_EDGES,
    )
}

/// Closes the optima `which` of `decoded` from `start` and scores them: the metric
/// (natural when the searched point is), every reading and the epsilon.
fn close_batch(
    input: &SynthInput,
    extent: &Extent,
    evaluator: &mut dyn Evaluator,
    decoded: &[(Vec<f32>, WristPose)],
    which: &[usize],
    start: Start,
) -> Result<Vec<Closed>, EvalError> {
    // Closing needs many small queries: on the proxy, when there is one, pressing
    // shallower by its deviation; the closed grasps are scored on the object.
    let (surface, deviation_m) = input.proxy.map_or((input.surface, 0.0), |p| (p.surface, p.deviation_m));
    let synergy = Synergy::human(input.hand);
    let closed: Vec<(Posture, WristPose, Closing)> = which
        .par_iter()
        .map(|&i| {
            let (c, w) = &decoded[i];
            let x: Vec<f64> = c.iter().map(|&v| v as f64).collect();
            close(
                surface,
                deviation_m,
                input.hand,
                &synergy,
                Some(input.space),
                &input.space.pca.reproject(&x),
                w,
                &input.metric,
                start,
            )
        })
        .collect();
    if closed.is_empty() {
        return Ok(Vec::new());
    }
    let postures: Vec<Posture> = closed.iter().map(|c| c.0).collect();
    let wrists: Vec<WristPose> = closed.iter().map(|c| c.1).collect();
    let out = evaluator.evaluate(&Batch::new(Intrinsics::Postures(&postures), &wrists), true)?;
    let readings = out.sensors.expect("sensors were asked for");
    let collisions = out.collisions.expect("collisions come with the sensors");
    let s = input.hand.sensors.len();
    let log_tau = input.space.log_tau as f32;
    Ok(closed
        .into_par_iter()
        .enumerate()
        .map(|(k, (posture, wrist, closing))| {
            let x: Vec<f64> = decoded[which[k]].0.iter().map(|&v| v as f64).collect();
            // Natural when the searched point is and the closed posture, all 45 numbers,
            // is inside the model's full density.
            let closed_penalty = input.metric.feasibility(
                input.space.full_log_density(&posture) as f32,
                input.space.full_log_tau() as f32,
            );
            let metric = out.metrics[k]
                .with_density(input.space.log_density(&x) as f32, log_tau, &input.metric)
                .with_feasibility_at_least(closed_penalty);
            let sensors = readings[k * s..(k + 1) * s].to_vec();
            // Force closure matters only for a sound grasp (with a rig, one whose
            // sensors touch as a sound one's do: the skin decides the rest); an
            // unsound one kept gets its epsilon at the end (see `synthesize`).
            let plausible = input.skin.is_some()
                && metric.feasibility == 0.0
                && metric.contacts >= crate::metric::MIN_CONTACTS
                && metric.contact_groups >= crate::metric::MIN_CONTACT_GROUPS;
            let epsilon = if metric.is_sound() || plausible {
                grasp_epsilon(input, extent, &sensors)
            } else {
                f64::NAN
            };
            Closed {
                posture,
                wrist,
                closing,
                metric,
                epsilon,
                sensors,
                collisions: collisions[k * PRIMITIVE_COUNT..(k + 1) * PRIMITIVE_COUNT].to_vec(),
            }
        })
        .collect())
}

/// Closes each optimum twice (see [`super::close`]; on the proxy when there is one):
/// as the search found it, and from the open hand with the palm brought to the object
/// ([`Start::OpenFingers`], the power grasp); both are scored on the full object with
/// every reading and the better kept: the one that meets `require` (sound, in force
/// closure), else the sound one, else the lower M. A closed grasp is natural when the
/// grasp-space point the search found is and the closed posture itself, all 45
/// numbers, is inside the model's full density; that density is kept beside it.
fn close_and_score(
    input: &SynthInput,
    extent: &Extent,
    require: Require,
    evaluator: &mut dyn Evaluator,
    decoded: Vec<(Vec<f32>, WristPose)>,
    runs: Vec<(usize, usize)>,
    pool: &mut Pool,
) -> Result<(), EvalError> {
    let all: Vec<usize> = (0..decoded.len()).collect();
    let as_found = close_batch(input, extent, evaluator, &decoded, &all, Start::AsFound)?;
    let open = close_batch(input, extent, evaluator, &decoded, &all, Start::OpenFingers)?;
    let rank = |c: &Closed| {
        let meets = match require {
            Require::Sound => c.metric.is_sound(),
            Require::ForceClosure | Require::Hold => c.holds(),
        };
        (!meets, !c.metric.is_sound(), c.metric.total)
    };
    let closed: Vec<Closed> = as_found
        .into_iter()
        .zip(open)
        .map(|(a, b)| if rank(&b) < rank(&a) { b } else { a })
        .collect();
    let tol = input.metric.contact_tolerance_m;
    for (((coords, _), c), (run, evaluations)) in decoded.into_iter().zip(closed).zip(runs) {
        let outside_aoi = input.aoi.as_ref().is_some_and(|aoi| {
            c.sensors
                .iter()
                .any(|r| r.gap <= tol && r.closest_point.distance(aoi.center) > aoi.radius)
        });
        pool.rows.push(Candidate {
            grasp: Synthesized {
                coords,
                closed_log_density: input.space.full_log_density(&c.posture) as f32,
                posture: c.posture,
                wrist: c.wrist,
                metric: c.metric,
                sensors: c.sensors,
                collisions: c.collisions,
                closing: c.closing,
                epsilon: c.epsilon,
                held: None,
                skin: None,
                evaluations,
                run,
            },
            outside_aoi,
        });
    }
    Ok(())
}

/// Settles the pooled grasps `which` on the rig's skin ([`super::skin::settle`], on
/// the full object) and scores them again there: posture, wrist, every reading, the
/// closed density; their epsilon is the skin's contacts'.
fn settle_on_skin(
    input: &SynthInput,
    extent: &Extent,
    probe: &super::skin::SkinProbe,
    evaluator: &mut dyn Evaluator,
    which: &[usize],
    pool: &mut Pool,
) -> Result<(), EvalError> {
    let synergy = Synergy::human(input.hand);
    let settled: Vec<(Posture, WristPose, SkinReading)> = which
        .par_iter()
        .map(|&i| {
            let g = &pool.rows[i].grasp;
            super::skin::settle(
                input.surface,
                extent,
                input.hand,
                probe,
                &synergy,
                Some(input.space),
                &g.posture,
                &g.wrist,
                &input.metric,
            )
        })
        .collect();
    let postures: Vec<Posture> = settled.iter().map(|s| s.0).collect();
    let wrists: Vec<WristPose> = settled.iter().map(|s| s.1).collect();
    let out = evaluator.evaluate(&Batch::new(Intrinsics::Postures(&postures), &wrists), true)?;
    let readings = out.sensors.expect("sensors were asked for");
    let collisions = out.collisions.expect("collisions come with the sensors");
    let (s, np) = (input.hand.sensors.len(), PRIMITIVE_COUNT);
    let log_tau = input.space.log_tau as f32;
    for (k, (&i, (posture, wrist, reading))) in which.iter().zip(settled).enumerate() {
        let g = &mut pool.rows[i].grasp;
        let x: Vec<f64> = g.coords.iter().map(|&v| v as f64).collect();
        let closed_penalty = input.metric.feasibility(
            input.space.full_log_density(&posture) as f32,
            input.space.full_log_tau() as f32,
        );
        g.metric = out.metrics[k]
            .with_density(input.space.log_density(&x) as f32, log_tau, &input.metric)
            .with_feasibility_at_least(closed_penalty);
        g.posture = posture;
        g.wrist = wrist;
        g.closed_log_density = input.space.full_log_density(&posture) as f32;
        g.sensors.copy_from_slice(&readings[k * s..(k + 1) * s]);
        g.collisions.copy_from_slice(&collisions[k * np..(k + 1) * np]);
        g.epsilon = reading.epsilon;
        g.skin = Some(reading);
    }
    Ok(())
}

/// Whether pooled grasp `i` is sound ([`is_sound`]).
fn sound(pool: &Pool, i: usize) -> bool {
    let g = &pool.rows[i].grasp;
    if pool.unsettled(i) {
        // Not settled on the skin yet: the primitives only approximate it (their
        // depth is not the skin's), so a natural grasp whose sensors touch as a sound
        // one's do may settle into one.
        let m = &g.metric;
        return m.feasibility == 0.0
            && m.contacts >= crate::metric::MIN_CONTACTS
            && m.contact_groups >= crate::metric::MIN_CONTACT_GROUPS;
    }
    g.is_sound(&pool.config)
}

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

/// Whether pooled grasp `i` meets `require`; one whose hold test has not run yet may.
fn meets(pool: &Pool, i: usize, require: Require) -> bool {
    sound(pool, i)
        && match require {
            Require::Sound => true,
            Require::ForceClosure => in_force_closure(pool, i),
            Require::Hold => in_force_closure(pool, i) && pool.rows[i].grasp.held != Some(false),
        }
}

/// Whether pooled grasp `i` is in force closure; with a rigged hand not yet settled on
/// its skin, it may be: the skin's contacts decide (the primitives' sensors are a few
/// of them).
fn in_force_closure(pool: &Pool, i: usize) -> bool {
    pool.unsettled(i) || pool.rows[i].grasp.epsilon > 0.0
}

/// The ranking value of every pooled grasp: M; sound grasps in force closure first,
/// then the other sound ones, then the unsound ones; infinite (never chosen) for
/// those that fall short of `require` unless they are kept, and for those with a
/// contact outside the area of interest.
fn ranking(pool: &Pool, require: Require, keep_unsound: bool) -> Vec<f64> {
    (0..pool.rows.len())
        .map(|i| {
            let g = &pool.rows[i].grasp;
            let total = g.metric.total as f64;
            let value = match (sound(pool, i), in_force_closure(pool, i)) {
                (true, true) if g.held == Some(false) => total + NO_HOLD,
                (true, true) if pool.unsettled(i) && !(g.epsilon > 0.0) => total + UNSETTLED_NO_FORCE_CLOSURE,
                (true, true) => total,
                (true, false) => total + NO_FORCE_CLOSURE,
                (false, _) => total + UNSOUND,
            };
            if pool.rows[i].outside_aoi || !(keep_unsound || meets(pool, i, require)) {
                f64::INFINITY
            } else {
                value
            }
        })
        .collect()
}

/// The best distinct grasps of the pool, by [`ranking`], at most `n`.
fn select(pool: &Pool, require: Require, keep_unsound: bool, sigmas: &[f64], n: usize) -> Vec<usize> {
    let values = ranking(pool, require, keep_unsound);
    let identities: Vec<(Vec<f32>, WristPose)> = pool
        .rows
        .iter()
        .map(|r| (r.grasp.coords.clone(), r.grasp.wrist))
        .collect();
    best_distinct(&values, &identities, sigmas, n)
        .into_iter()
        .filter(|&i| values[i].is_finite())
        .collect()
}

/// The evaluators of a synthesis: the search's (on the proxy, when there is one,
/// sensors that close to it counting as penetrating), and the full object's that
/// scores the closed grasps when the search ran on a proxy.
struct Evaluators<'a> {
    search: Box<dyn Evaluator + 'a>,
    full: Option<Box<dyn Evaluator + 'a>>,
}

impl<'a> Evaluators<'a> {
    fn open(input: &SynthInput<'a>, backend: Backend) -> Result<Evaluators<'a>, EvalError> {
        let scene = Scene {
            surface: input.proxy.map_or(input.surface, |p| p.surface),
            hand: input.hand,
            space: Some(input.space),
            config: MetricConfig {
                penetration_margin_m: input.metric.penetration_margin_m + input.proxy.map_or(0.0, |p| p.deviation_m),
                ..input.metric
            },
        };
        let search = eval::open(backend, scene)?;
        let full = match input.proxy {
            Some(_) => Some(eval::open(
                backend,
                Scene {
                    surface: input.surface,
                    config: input.metric,
                    ..scene
                },
            )?),
            None => None,
        };
        Ok(Evaluators { search, full })
    }

    /// The evaluator that scores on the full object.
    fn scorer(&mut self) -> &mut (dyn Evaluator + 'a) {
        self.full.as_deref_mut().unwrap_or(self.search.as_mut())
    }
}

/// A round's runs from run `first`, `count` of them, searched in lockstep.
fn search_round(
    search: &SearchSpace,
    evaluator: &mut dyn Evaluator,
    cfg: &SynthConfig,
    first: usize,
    count: usize,
    done_before: usize,
    progress: &mut impl FnMut(usize, usize),
) -> Result<Vec<Box<dyn Optimizer>>, EvalError> {
    let mut runs: Vec<Box<dyn Optimizer>> = (first..first + count)
        .map(|r| cfg.optimizer.create(search.dims(), cfg.budget, run_seed(cfg.seed, r)))
        .collect();
    let total = (first + count) * cfg.budget;
    let speculate = evaluator.speculates();
    run_lockstep(
        &mut runs,
        speculate,
        |xs, bounds| {
            Ok::<_, EvalError>(
                evaluate_points(search, evaluator, xs, bounds)?
                    .iter()
                    .map(|m| m.total as f64)
                    .collect(),
            )
        },
        |done| progress(done_before + done, total),
    )?;
    Ok(runs)
}

/// The optima of a round's runs (`first` the first run's index) worth closing,
/// decoded, each with its run and that run's evaluations: every local optimum (a run
/// restarts), those below tau left out unless unsound grasps are kept (a posture is
/// natural when the searched point is, so they can never be sound), and with several
/// runs per grasp, the best distinct [`CLOSED_PER_GRASP`] per grasp searched for.
/// Also how many optima the runs found.
fn round_optima(
    input: &SynthInput,
    search: &SearchSpace,
    cfg: &SynthConfig,
    runs: &[Box<dyn Optimizer>],
    first: usize,
    count: usize,
    sigmas: &[f64],
) -> (Vec<(Vec<f32>, WristPose)>, Vec<(usize, usize)>, usize) {
    let mut xs = Vec::new();
    let mut found = Vec::new();
    for (k, run) in runs.iter().enumerate() {
        for (x, f) in run.optima() {
            xs.push(x);
            found.push((first + k, run.evaluations(), f));
        }
    }
    let optima = xs.len();
    let log_tau = input.space.log_tau;
    let (mut decoded, mut found): (Vec<_>, Vec<_>) = decode_all(search, &xs)
        .into_iter()
        .zip(found)
        .filter(|((c, _), _)| {
            cfg.keep_unsound
                || input
                    .space
                    .log_density(&c.iter().map(|&v| v as f64).collect::<Vec<_>>())
                    >= log_tau
        })
        .unzip();
    if cfg.runs_per_grasp.max(1) > 1 {
        let values: Vec<f64> = found.iter().map(|f| f.2).collect();
        let mut best = best_distinct(&values, &decoded, sigmas, count * CLOSED_PER_GRASP);
        best.sort_unstable();
        decoded = best.iter().map(|&i| decoded[i].clone()).collect();
        found = best.iter().map(|&i| found[i]).collect();
    }
    let which = found.iter().map(|f| (f.0, f.1)).collect();
    (decoded, which, optima)
}

/// The grasps to keep from the pool: the best distinct that meet `require`; what is
/// about to be kept settles on the rig's skin and takes the hold test, and what then
/// falls short is dropped and the next chosen, until the choice stands.
fn choose(
    input: &SynthInput,
    cfg: &SynthConfig,
    extent: &Extent,
    probe: Option<&super::skin::SkinProbe>,
    scorer: &mut dyn Evaluator,
    sigmas: &[f64],
    pool: &mut Pool,
) -> Result<Vec<usize>, EvalError> {
    loop {
        let keep = select(pool, cfg.require, false, sigmas, cfg.grasps);
        let mut changed = false;
        if let Some(probe) = probe {
            let unsettled: Vec<usize> = keep.iter().copied().filter(|&i| pool.unsettled(i)).collect();
            if !unsettled.is_empty() {
                settle_on_skin(input, extent, probe, scorer, &unsettled, pool)?;
                changed = true;
            }
        }
        if let (Require::Hold, Some(test)) = (cfg.require, input.hold) {
            let untested: Vec<usize> = keep
                .iter()
                .copied()
                .filter(|&i| pool.rows[i].grasp.held.is_none())
                .collect();
            if !untested.is_empty() {
                let verdicts: Vec<bool> = untested
                    .par_iter()
                    .map(|&i| test(&pool.rows[i].grasp.posture, &pool.rows[i].grasp.wrist))
                    .collect();
                for (i, v) in untested.into_iter().zip(verdicts) {
                    pool.rows[i].grasp.held = Some(v);
                }
                changed = true;
            }
        }
        if !changed {
            return Ok(keep);
        }
    }
}

pub fn synthesize(
    input: &SynthInput,
    cfg: &SynthConfig,
    mut progress: impl FnMut(usize, usize),
) -> Result<SynthResult, EvalError> {
    let start = Instant::now();
    let search = SearchSpace::new(
        input.hand,
        input.space,
        input.approach_surface,
        input.aoi.as_ref(),
        cfg.fixed,
    );
    let mut evaluators = Evaluators::open(input, cfg.backend)?;
    let extent = crate::mesh::centre::extent(input.surface).unwrap_or(Extent {
        centre: glam::Vec3::ZERO,
        radius: 1.0,
    });
    let sigmas: Vec<f64> = input.space.pca.variances.iter().map(|v| v.sqrt()).collect();
    let mut pool = Pool {
        rows: Vec::new(),
        config: input.metric,
        rig: input.skin.is_some(),
    };
    let (mut rounds, mut evaluations, mut search_s, mut optima) = (0, 0, 0.0, 0);
    // Rounds search for `count` grasps with `count * per` runs; `first` is the next
    // run's index.
    let per = cfg.runs_per_grasp.max(1);
    let (mut first, mut count, mut runs_total) = (0, cfg.grasps, 0);
    let mut keep = Vec::new();
    // A rig's skin, grouped for reading once for the whole synthesis.
    let probe = input.skin.map(super::skin::SkinProbe::new);
    while rounds < MAX_ROUNDS {
        let t = Instant::now();
        let runs = search_round(
            &search,
            evaluators.search.as_mut(),
            cfg,
            first,
            count * per,
            evaluations,
            &mut progress,
        )?;
        search_s += t.elapsed().as_secs_f64();
        rounds += 1;
        runs_total += runs.len();
        evaluations += runs.iter().map(|r| r.evaluations()).sum::<usize>();
        let (decoded, which, found) = round_optima(input, &search, cfg, &runs, first, count, &sigmas);
        optima += found;
        close_and_score(
            input,
            &extent,
            cfg.require,
            evaluators.scorer(),
            decoded,
            which,
            &mut pool,
        )?;
        keep = choose(
            input,
            cfg,
            &extent,
            probe.as_ref(),
            evaluators.scorer(),
            &sigmas,
            &mut pool,
        )?;
        if keep.len() >= cfg.grasps {
            break;
        }
        first += count * per;
        count = next_round_runs(cfg.grasps, keep.len(), first / per);
    }
    if cfg.keep_unsound && keep.len() < cfg.grasps {
        keep = select(&pool, cfg.require, true, &sigmas, cfg.grasps);
    }
    for &i in &keep {
        let g = &mut pool.rows[i].grasp;
        if g.epsilon.is_nan() {
            g.epsilon = grasp_epsilon(input, &extent, &g.sensors);
        }
    }
    let sound_optima = pool.rows.iter().filter(|r| r.grasp.metric.is_sound()).count();
    // Known to be in force closure (a rig's grasps not settled on the skin are not
    // known to be).
    let force_closure_optima = (0..pool.rows.len())
        .filter(|&i| sound(&pool, i) && pool.rows[i].grasp.epsilon > 0.0)
        .count();
    let outside_aoi = pool.rows.iter().filter(|r| r.outside_aoi).count();
    let (search_ev, full_ev) = (&evaluators.search, &evaluators.full);
    let grasps = {
        let mut rows: Vec<Option<Candidate>> = pool.rows.into_iter().map(Some).collect();
        keep.into_iter()
            .map(|i| rows[i].take().expect("kept once").grasp)
            .collect()
    };
    Ok(SynthResult {
        grasps,
        runs: runs_total,
        rounds,
        evaluations,
        optima,
        sound_optima,
        force_closure_optima,
        outside_aoi,
        evaluator: search_ev.describe(),
        scored_on: full_ev.as_ref().map_or_else(|| search_ev.backend(), |e| e.backend()),
        scorer: full_ev.as_ref().map_or_else(|| search_ev.describe(), |e| e.describe()),
        evaluator_calls: search_ev.stats().submissions + full_ev.as_ref().map_or(0, |e| e.stats().submissions),
        evaluated_candidates: search_ev.stats().candidates + full_ev.as_ref().map_or(0, |e| e.stats().candidates),
        search_s,
        total_s: start.elapsed().as_secs_f64(),
    })
}
