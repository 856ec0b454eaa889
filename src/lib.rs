//! graspforge: natural human grasps for arbitrary 3D objects, in bulk, on any GPU —
//! or on none, through software Vulkan.
//!
//! The pipeline, one module a stage: [`mesh`] (loading, validation, BVH, exact
//! closest-point and signed-distance queries), [`hand`] (skeleton, postures, sensors),
//! [`space`] (PCA + GMM grasp spaces from demonstrations),
//! [`metric`] (the grasp metric M, CPU reference), [`library`] (grasp records),
//! [`gpu`] (device context and kernels), [`bench`] (throughput measurements) and
//! [`cli`] (the `graspforge` commands).

pub mod eval;
pub mod gpu;
pub mod hand;
pub mod io;
pub mod library;
pub mod mesh;
pub mod metric;
pub mod optimize;
pub mod render;
pub mod space;

/// The version written into every record and report.
pub const PROGRAM_VERSION: &str = env!("CARGO_PKG_VERSION");
