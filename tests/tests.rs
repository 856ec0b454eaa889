//! The integration tests, one crate (linked once, as ripgrep's are): a module per
//! area of the pipeline, the helpers they share in `common`. Most run the real
//! binary or read `../shared`; the GPU tests fail, not skip, without an adapter.

mod common;

mod any_hand;
mod blender;
mod blender_addon;
mod charts;
mod cli;
mod close;
mod epsilon;
mod eval;
mod export;
mod gpu;
mod hand;
mod layout;
mod library;
mod meshes;
mod metric;
mod optimize;
mod parity;
mod proximity;
mod quality;
mod render;
mod report;
mod shaders;
mod space;
mod synth;
mod train;
