//! Grasp synthesis: optimizers over a box-bounded, normalised parameter space
//! ([`params::SearchSpace`]: grasp-space coordinates and the wrist pose), advanced in
//! lockstep so that every evaluator submission carries the candidates of every run
//! ([`population`]), and the best distinct grasps picked from what they found
//! ([`distinct`]). [`synth`] ties it together for the `synth` command.

pub mod anneal;
pub mod close;
pub mod dhc;
pub mod distinct;
pub mod experiment;
pub mod genetic;
pub mod kind;
pub mod optimizer;
pub mod params;
pub mod population;
pub mod skin;
pub mod synth;
pub mod throughput;

pub use kind::OptimizerKind;
pub use optimizer::Optimizer;
