//! One interface, two implementations: [`Evaluator`] scores batches of candidate
//! grasps on the GPU ([`gpu::GpuEvaluator`], WGSL kernels) or on the CPU
//! ([`cpu::CpuEvaluator`], rayon: the reference), returning the same record per
//! candidate. [`open`] picks one by [`Backend`]; `auto` falls back to the CPU, saying
//! why.

pub mod cpu;
pub mod gpu;

use crate::hand::{Hand, Posture, WristPose};
use crate::mesh::Surface;
use crate::metric::{Metric, MetricConfig, SensorReading};
use crate::space::GraspSpace;

/// Where candidates are evaluated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, clap::ValueEnum, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Backend {
    /// The GPU when one opens, else the CPU (with a message saying why).
    #[default]
    Auto,
    Gpu,
    Cpu,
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
}

impl Batch<'_> {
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
    /// Scores a batch; `sensors` asks for every sensor's reading too.
    fn evaluate(&mut self, batch: &Batch, sensors: bool) -> Result<Evaluated, EvalError>;
    fn stats(&self) -> EvalStats;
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
    Ok(())
}

/// Opens an evaluator. `Auto` tries the GPU and falls back to the CPU, printing the
/// reason to stderr — also when the only adapter is a software rasterizer, which
/// evaluates slower than the CPU path (`graspforge bench` measures both); `Gpu` fails
/// when no GPU opens and uses a software one; `Cpu` never touches the GPU.
pub fn open<'a>(backend: Backend, scene: Scene<'a>) -> Result<Box<dyn Evaluator + 'a>, EvalError> {
    match backend {
        Backend::Cpu => Ok(Box::new(cpu::CpuEvaluator::new(scene))),
        Backend::Gpu => Ok(Box::new(gpu::GpuEvaluator::new(scene)?)),
        Backend::Auto => match gpu::GpuEvaluator::new(scene) {
            Ok(g) if g.is_software() => {
                static SAID: std::sync::Once = std::sync::Once::new();
                SAID.call_once(|| eprintln!(
                    "note: evaluating on the CPU: the only GPU is the software rasterizer {}, slower than the CPU path \
                     (--backend gpu uses it anyway)",
                    g.adapter()
                ));
                Ok(Box::new(cpu::CpuEvaluator::new(scene)))
            }
            Ok(g) => Ok(Box::new(Fallback {
                gpu: Some(g),
                cpu: cpu::CpuEvaluator::new(scene),
            })),
            Err(e) => {
                eprintln!("note: evaluating on the CPU: the GPU evaluator is not available ({e})");
                Ok(Box::new(cpu::CpuEvaluator::new(scene)))
            }
        },
    }
}

/// `auto` after the GPU opened: the GPU, until it fails (device lost, out of memory),
/// then the CPU for the rest of the run, saying so once.
struct Fallback<'a> {
    gpu: Option<gpu::GpuEvaluator<'a>>,
    cpu: cpu::CpuEvaluator<'a>,
}

impl Evaluator for Fallback<'_> {
    fn describe(&self) -> String {
        match &self.gpu {
            Some(g) => g.describe(),
            None => self.cpu.describe(),
        }
    }

    fn evaluate(&mut self, batch: &Batch, sensors: bool) -> Result<Evaluated, EvalError> {
        if let Some(g) = &mut self.gpu {
            match g.evaluate(batch, sensors) {
                Ok(e) => return Ok(e),
                Err(EvalError::Batch(m)) => return Err(EvalError::Batch(m)),
                Err(e) => {
                    eprintln!("warning: the GPU failed ({e}); going on on the CPU");
                    self.gpu = None;
                }
            }
        }
        self.cpu.evaluate(batch, sensors)
    }

    fn stats(&self) -> EvalStats {
        self.gpu.as_ref().map_or_else(|| self.cpu.stats(), |g| g.stats())
    }
}
