//! Throughput measurements behind `bench/` and `graspforge bench`.
pub mod geometry;
