//! The `graspforge` command line: one file per command.

mod args;
mod bench;
mod eval;
mod experiment;
mod export;
mod hand;
mod info;
mod inspect;
mod library;
mod quality;
mod render;
mod space;
mod synth;
mod train;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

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
    /// Synthesize grasps for an object: the main job.
    Synth(synth::SynthArgs),
    /// Grasp libraries in bulk: many objects, crash-safe, resumable, shardable.
    Library(library::LibraryArgs),
    /// Join library folders (shards) into one.
    Merge(library::MergeArgs),
    /// Write glTF scenes (.glb: the object and the posed hand) of grasp records.
    Export(export::ExportArgs),
    /// Render thumbnails of grasp records and a contact sheet (on the GPU).
    Render(render::RenderArgs),
    /// Show the GPU adapter that would be used, or that the CPU fallback will be.
    Info(info::InfoArgs),
    /// Load a mesh and report its size, bounds, area and topology.
    Inspect(inspect::InspectArgs),
    /// Show a hand (skeleton, sensors, pairs), or write a hand file.
    Hand(hand::HandArgs),
    /// Evaluate grasp records on a mesh: every component of the grasp metric M.
    Eval(eval::EvalArgs),
    /// The field's quality measures of grasp records on a mesh: penetration depth and
    /// volume, contact, force closure (epsilon), diversity.
    Quality(quality::QualityArgs),
    /// Train grasp-space models (PCA + Gaussian mixture) from demonstrations.
    Train(train::TrainArgs),
    /// Draw a grasp space: the density over the PCA plane and a grid of its postures.
    Space(space::SpaceArgs),
    /// Measure candidate evaluations per second on the GPU and the CPU, side by side.
    Bench(bench::BenchArgs),
    /// Reproduce the paper's experiments (optimizers, scaling): tables and charts.
    Experiment(experiment::ExperimentArgs),
}

/// Parses the command line and runs the command. Errors come back with their chain.
pub fn run() -> anyhow::Result<ExitCode> {
    let cli = Cli::try_parse().unwrap_or_else(|e| e.exit());
    match cli.command {
        Command::Synth(args) => synth::run(args),
        Command::Library(args) => library::run(args),
        Command::Merge(args) => library::merge(args),
        Command::Export(args) => export::run(args),
        Command::Render(args) => render::run(args),
        Command::Info(args) => info::run(args),
        Command::Inspect(args) => inspect::run(args),
        Command::Hand(args) => hand::run(args),
        Command::Eval(args) => eval::run(args),
        Command::Quality(args) => quality::run(args),
        Command::Train(args) => train::run(args),
        Command::Space(args) => space::run(args),
        Command::Bench(args) => bench::run(args),
        Command::Experiment(args) => experiment::run(args),
    }
}
