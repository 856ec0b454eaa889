//! Choosing an evaluator: [`open`] by [`Backend`], with `auto` falling back to the
//! CPU (saying why), and handing over to the CPU when the GPU fails mid-run.

use super::batch::{Backend, Batch, EvalError, EvalStats, Evaluated, Evaluator, Scene};
use super::{cpu, gpu};

/// Opens an evaluator. `Auto` tries the GPU and falls back to the CPU, printing the
/// reason to stderr — also when the only adapter is a software rasterizer, which
/// evaluates slower than the CPU path (`graspforge bench` measures both); `Gpu` fails
/// when no GPU opens and uses a software one; `Cpu` never touches the GPU.
pub fn open<'a>(backend: Backend, scene: Scene<'a>) -> Result<Box<dyn Evaluator + 'a>, EvalError> {
    match backend {
        Backend::Cpu => Ok(Box::new(cpu::CpuEvaluator::new(scene))),
        Backend::Gpu => Ok(Box::new(gpu::GpuEvaluator::new(scene)?)),
        // The adapter is looked at before anything is uploaded or compiled: a
        // software rasterizer is passed over at the cost of opening a device.
        Backend::Auto => match crate::gpu::GpuContext::shared() {
            Ok(ctx) if ctx.is_software() => {
                static SAID: std::sync::Once = std::sync::Once::new();
                SAID.call_once(|| {
                    eprintln!(
                        "note: evaluating on the CPU: the only GPU is the software rasterizer {} ({:?}), slower than the \
                         CPU path (--backend gpu uses it anyway)",
                        ctx.info.name, ctx.info.backend
                    )
                });
                Ok(Box::new(cpu::CpuEvaluator::new(scene)))
            }
            Ok(ctx) => match gpu::GpuEvaluator::with_context(ctx, scene) {
                Ok(g) => Ok(Box::new(Fallback {
                    gpu: Some(g),
                    cpu: cpu::CpuEvaluator::new(scene),
                })),
                Err(e) => {
                    eprintln!("note: evaluating on the CPU: the GPU evaluator is not available ({e})");
                    Ok(Box::new(cpu::CpuEvaluator::new(scene)))
                }
            },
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
    fn backend(&self) -> Backend {
        match &self.gpu {
            Some(g) => g.backend(),
            None => self.cpu.backend(),
        }
    }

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

    fn speculates(&self) -> bool {
        self.gpu.as_ref().is_some_and(|g| g.speculates())
    }

    fn stats(&self) -> EvalStats {
        self.gpu.as_ref().map_or_else(|| self.cpu.stats(), |g| g.stats())
    }
}
