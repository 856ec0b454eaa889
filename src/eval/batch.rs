//! What evaluators take and give: candidate batches, the scene they are scored in,
//! their results, counters and errors, the [`Evaluator`] interface and the
//! [`Backend`] choice.

use crate::hand::{Hand, Posture, WristPose};
use crate::mesh::Surface;
use crate::metric::{CollisionReading, Metric, MetricConfig, SensorReading};
use crate::space::GraspSpace;

/// Where candidates are evaluated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// The GPU when one opens, else the CPU (with a message saying why).
    #[default]
    Auto,
    Gpu,
    Cpu,
}

impl Backend {
    pub const ALL: [Backend; 3] = [Backend::Auto, Backend::Gpu, Backend::Cpu];

    pub fn name(self) -> &'static str {
        match self {
            Backend::Auto => "auto",
            Backend::Gpu => "gpu",
            Backend::Cpu => "cpu",
        }
    }
}

impl std::fmt::Display for Backend {
    fn fmt(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Backend {
    type Err = String;

    fn from_str(s: &str) -> Result<Backend, String> {
        Backend::ALL
            .into_iter()
            .find(|b| b.name() == s)
            .ok_or_else(|| format!("unknown backend '{s}' (expected auto, gpu or cpu)"))
    }
}

/// What the candidates' hand shapes are given as.
#[derive(Clone, Copy, Debug)]
pub enum Intrinsics<'a> {
    /// 45-number postures, one per candidate.
    Postures(&'a [Posture]),
    /// Grasp-space coordinates of the scene's space, `dims` per candidate; the GMM
    /// log-density and the feasibility penalty come with them.
    Coords(&'a [f32]),
}

/// Candidates: hand shapes and wrist poses.
#[derive(Clone, Copy, Debug)]
pub struct Batch<'a> {
    pub intrinsics: Intrinsics<'a>,
    pub wrists: &'a [WristPose],
    /// Per candidate, the value above which only "at least this" matters (see
    /// [`crate::optimize::Optimizer::bounds`]): where the parts already computed reach
    /// it, an evaluator may skip the rest (the collision queries) and return that
    /// lower bound. Ignored when readings are asked for.
    pub bounds: Option<&'a [f32]>,
}

impl<'a> Batch<'a> {
    /// A batch whose every value is wanted exactly.
    pub fn new(intrinsics: Intrinsics<'a>, wrists: &'a [WristPose]) -> Batch<'a> {
        Batch {
            intrinsics,
            wrists,
            bounds: None,
        }
    }

    /// Candidate `i`'s bound as an evaluator may use it: infinite where there is none
    /// or where readings are asked for (`want_sensors`).
    pub fn bound(&self, i: usize, want_sensors: bool) -> f32 {
        match self.bounds {
            Some(b) if !want_sensors => b[i],
            _ => f32::INFINITY,
        }
    }

    pub fn len(&self) -> usize {
        self.wrists.len()
    }
    pub fn is_empty(&self) -> bool {
        self.wrists.is_empty()
    }
}

/// What an evaluation returns, per candidate in batch order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Evaluated {
    pub metrics: Vec<Metric>,
    /// Every sensor's reading (`candidates x sensors`), when asked for.
    pub sensors: Option<Vec<SensorReading>>,
    /// Every collision primitive's reading (`candidates x` [`PRIMITIVE_COUNT`](crate::hand::collision::PRIMITIVE_COUNT)), with
    /// the sensors.
    pub collisions: Option<Vec<CollisionReading>>,
}

/// Everything an evaluator holds for one object: the mesh, the hand, optionally a
/// grasp space, and the metric's settings.
#[derive(Clone, Copy)]
pub struct Scene<'a> {
    pub surface: &'a Surface,
    pub hand: &'a Hand,
    pub space: Option<&'a GraspSpace>,
    pub config: MetricConfig,
}

#[derive(Debug, thiserror::Error)]
pub enum EvalError {
    #[error(transparent)]
    Gpu(#[from] crate::gpu::GpuError),
    #[error("{0}")]
    Unsupported(String),
    #[error("bad batch: {0}")]
    Batch(String),
}

/// Counters an evaluator keeps.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct EvalStats {
    pub candidates: u64,
    pub submissions: u64,
    /// Candidates whose GPU traversal ran out of stack or budget, re-evaluated exactly
    /// on the CPU.
    pub cpu_rechecked: u64,
    pub upload_s: f64,
    pub dispatch_s: f64,
    pub readback_s: f64,
}

pub trait Evaluator {
    /// What runs it: "gpu: <adapter> (<backend>)" or "cpu: N threads".
    fn describe(&self) -> String;
    /// Which backend it evaluates on: [`Backend::Cpu`] or [`Backend::Gpu`].
    fn backend(&self) -> Backend;
    /// Scores a batch; `sensors` asks for every sensor's reading too.
    fn evaluate(&mut self, batch: &Batch, sensors: bool) -> Result<Evaluated, EvalError>;
    fn stats(&self) -> EvalStats;
    /// Whether an optimizer's chain of moves (see
    /// [`crate::optimize::Optimizer::chained`]) costs less evaluated in one batch,
    /// the moves past its first success wasted, than in turn: a hardware GPU, whose
    /// cost is per submission; not the CPU or a software GPU (lavapipe), whose cost is
    /// per candidate.
    fn speculates(&self) -> bool {
        false
    }
}

/// Checks a batch against a scene.
pub(crate) fn check_batch(scene: &Scene, batch: &Batch) -> Result<(), EvalError> {
    match batch.intrinsics {
        Intrinsics::Postures(p) if p.len() != batch.len() => {
            return Err(EvalError::Batch(format!(
                "{} postures for {} wrist poses",
                p.len(),
                batch.len()
            )));
        }
        Intrinsics::Coords(c) => {
            let space = scene
                .space
                .ok_or_else(|| EvalError::Batch("grasp-space coordinates need a grasp space".into()))?;
            if c.len() != batch.len() * space.dims() {
                return Err(EvalError::Batch(format!(
                    "{} coordinates for {} candidates of a {}-D space",
                    c.len(),
                    batch.len(),
                    space.dims()
                )));
            }
        }
        _ => {}
    }
    if let Some(b) = batch.bounds
        && b.len() != batch.len()
    {
        return Err(EvalError::Batch(format!(
            "{} bounds for {} candidates",
            b.len(),
            batch.len()
        )));
    }
    Ok(())
}
