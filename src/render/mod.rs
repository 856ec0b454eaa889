//! Pictures: thumbnails of grasps rendered on the GPU ([`thumbnail`]) and the
//! CPU-drawn plots of grasp spaces and experiments ([`plots`]).

pub mod plots;
pub mod thumbnail;
