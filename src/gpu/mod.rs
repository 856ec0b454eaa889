//! The GPU side: one device context shared by compute and rendering, the embedded
//! WGSL sources, and the kernels that run on it.

pub mod bindings;
pub mod context;
pub mod point_triangle_distance;
pub mod shaders;
pub mod structs;

pub use context::{AdapterReport, GpuContext, GpuError};
