//! graspforge: natural human grasps for arbitrary 3D objects, in bulk, on any GPU —
//! or on none, through software Vulkan.
//!
//! The pipeline, one module a stage: [`mesh`] (loading, validation, BVH, exact
//! closest-point and signed-distance queries), [`hand`] (skeleton, postures, sensors,
//! collision geometry), [`space`] (PCA + GMM grasp spaces from demonstrations),
//! [`metric`] (the grasp metric M and force closure), [`gpu`] (device context, shaders
//! and their Rust twins), [`eval`] (batches of candidates on the GPU or the CPU),
//! [`optimize`] (search and closing), [`quality`] (the field's measures), [`io`]
//! (records, scenes, arrays), [`render`] (pictures) and [`library`] (one object's
//! grasps and bulk libraries); [`api`] is what the Python package calls. The command
//! line is the binary's, not the library's.

pub mod api;
pub mod eval;
pub mod gpu;
pub mod hand;
pub mod io;
pub mod library;
pub mod mesh;
pub mod metric;
pub mod optimize;
pub mod quality;
pub mod render;
pub mod space;

/// The version written into every record and report.
pub const PROGRAM_VERSION: &str = env!("CARGO_PKG_VERSION");
