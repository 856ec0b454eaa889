//! The `graspforge` command line: one file per command.

mod info;
mod inspect;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand};

use crate::mesh::{LoadOptions, Units};

#[derive(Parser)]
#[command(
    name = "graspforge",
    version,
    about = "Natural human grasps for arbitrary 3D objects, on any GPU or none"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Show the GPU adapter that would be used, or that the CPU fallback will be.
    Info(info::InfoArgs),
    /// Load a mesh and report its size, bounds, area and topology.
    Inspect(inspect::InspectArgs),
}

/// How to read a mesh file: shared by every command that reads one.
#[derive(Args, Clone, Debug)]
pub struct MeshArgs {
    /// The mesh: .obj, .ply, .stl, .gltf or .glb.
    pub mesh: PathBuf,
    /// The unit the file's coordinates are in.
    #[arg(long, value_enum, default_value_t = Units::M)]
    pub units: Units,
    /// An extra uniform scale applied after the unit conversion.
    #[arg(long, default_value_t = 1.0)]
    pub scale: f64,
}

impl MeshArgs {
    pub fn options(&self) -> LoadOptions {
        LoadOptions {
            units: self.units,
            scale: self.scale,
        }
    }
}

/// Parses the command line and runs the command. Errors come back with their chain.
pub fn run() -> anyhow::Result<ExitCode> {
    let cli = Cli::try_parse().unwrap_or_else(|e| e.exit());
    match cli.command {
        Command::Info(args) => info::run(args),
        Command::Inspect(args) => inspect::run(args),
    }
}

/// Prints load warnings to stderr, one line each.
pub(crate) fn print_warnings(path: &std::path::Path, warnings: &[String]) {
    for w in warnings {
        eprintln!("warning: {}: {w}", path.display());
    }
}
