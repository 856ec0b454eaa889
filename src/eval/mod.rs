//! One interface, two implementations: [`Evaluator`] scores batches of candidate
//! grasps on the GPU ([`gpu::GpuEvaluator`], WGSL kernels) or on the CPU
//! ([`cpu::CpuEvaluator`], rayon: the reference), returning the same record per
//! candidate. [`open`] picks one by [`Backend`]; `auto` falls back to the CPU, saying
//! why.

pub mod batch;
pub mod cpu;
pub mod gpu;
pub mod open;
pub mod records;
pub mod skin;
pub mod throughput;

pub use batch::{Backend, Batch, EvalError, EvalStats, Evaluated, Evaluator, Intrinsics, Scene};
pub use open::open;
