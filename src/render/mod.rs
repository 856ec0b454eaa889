//! Pictures. For now the CPU-drawn plots of the grasp space; the GPU thumbnail
//! renderer joins it.

pub mod plots;
