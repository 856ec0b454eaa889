//! The `graspforge` command line: one file per command.

mod bench;
mod eval;
mod experiment;
mod export;
mod hand;
mod info;
mod inspect;
mod library;
mod render;
mod space;
mod synth;
mod train;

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
    /// Train grasp-space models (PCA + Gaussian mixture) from demonstrations.
    Train(train::TrainArgs),
    /// Draw a grasp space: the density over the PCA plane and a grid of its postures.
    Space(space::SpaceArgs),
    /// Measure candidate evaluations per second on the GPU and the CPU, side by side.
    Bench(bench::BenchArgs),
    /// Reproduce the paper's experiments (optimizers, scaling): tables and charts.
    Experiment(experiment::ExperimentArgs),
}

/// How to read a mesh file: shared by every command that reads one.
#[derive(Args, Clone, Debug)]
pub struct MeshArgs {
    /// The mesh: .obj, .ply, .stl, .gltf or .glb. Without one, the embedded demo
    /// object (a 20 cm bottle).
    pub mesh: Option<PathBuf>,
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

    /// The name to show for the mesh.
    pub fn name(&self) -> String {
        match &self.mesh {
            Some(p) => p.display().to_string(),
            None => crate::mesh::DEMO_OBJECT.0.to_string(),
        }
    }

    /// Loads the mesh (or the demo object), printing load warnings to stderr.
    pub fn load(&self) -> Result<(crate::mesh::Mesh, crate::mesh::LoadReport), crate::mesh::MeshError> {
        let loaded = match &self.mesh {
            Some(p) => crate::mesh::load(p, &self.options())?,
            None => crate::mesh::load_demo(&self.options())?,
        };
        for w in &loaded.1.warnings {
            eprintln!("warning: {}: {w}", self.name());
        }
        Ok(loaded)
    }
}

/// The grasp metric's settings: shared by every command that evaluates grasps.
#[derive(Args, Clone, Debug)]
pub struct MetricArgs {
    /// Coefficient of friction: the friction cone's half-angle is atan(mu).
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
    pub friction: f32,
    /// A sensor within this gap of the surface is in contact (millimetres).
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    pub contact_tolerance_mm: f32,
    /// The penalty V per penetrating pair member.
    #[arg(long, default_value_t = 100.0, allow_negative_numbers = true)]
    pub penetration_penalty: f32,
}

impl MetricArgs {
    pub fn config(&self) -> anyhow::Result<crate::metric::MetricConfig> {
        let c = crate::metric::MetricConfig {
            friction: self.friction,
            contact_tolerance_m: self.contact_tolerance_mm / 1000.0,
            penetration_penalty: self.penetration_penalty,
            ..Default::default()
        };
        c.validate().map_err(|e| anyhow::anyhow!("{e}"))?;
        Ok(c)
    }
}

/// What `synth` and `library` write besides records, and how they report.
#[derive(Args, Clone, Debug)]
pub struct OutputArgs {
    /// Do not write a glTF scene per grasp (scenes/grasp-NN.glb).
    #[arg(long)]
    pub no_scenes: bool,
    /// Do not render thumbnails (thumbnails/grasp-NN.png, contact-sheet.png).
    #[arg(long)]
    pub no_thumbnails: bool,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

/// How to synthesize: shared by `synth` and `library`.
#[derive(Args, Clone, Debug)]
pub struct SynthesisArgs {
    /// A grasp-space model file (default: the embedded default models).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// The hand (default-right, default-left, or a hand file); default: the model's.
    #[arg(long)]
    pub hand: Option<String>,
    /// Evaluations per grasp.
    #[arg(long, default_value_t = 600)]
    pub budget: usize,
    #[arg(long, value_enum, default_value_t = crate::optimize::OptimizerKind::Dhc)]
    pub optimizer: crate::optimize::OptimizerKind,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[arg(long, value_enum, default_value_t = crate::eval::Backend::Auto)]
    pub backend: crate::eval::Backend,
    /// Search on a simplified copy of the mesh with about this many triangles; the
    /// results are re-evaluated on the full mesh.
    #[arg(long)]
    pub proxy_triangles: Option<usize>,
    #[command(flatten)]
    pub metric: MetricArgs,
}

impl SynthesisArgs {
    /// The model set and its name for records.
    pub fn models(&self) -> anyhow::Result<(crate::space::ModelSet, String)> {
        Ok(match &self.model {
            Some(p) => (crate::space::ModelSet::load(p)?, p.display().to_string()),
            None => (crate::space::ModelSet::embedded_default(), "default".to_string()),
        })
    }

    /// The settings for `grasps` grasps per object.
    pub fn settings<'a>(
        &self,
        models: &'a crate::space::ModelSet,
        model_name: String,
        grasps: usize,
        fixed: crate::optimize::params::Fixed,
    ) -> anyhow::Result<crate::library::object::Settings<'a>> {
        if grasps == 0 {
            anyhow::bail!("the number of grasps must be at least 1");
        }
        if self.budget == 0 {
            anyhow::bail!("--budget must be at least 1 evaluation per grasp");
        }
        Ok(crate::library::object::Settings {
            models,
            model_name,
            hand: self.hand.clone(),
            synth: crate::optimize::synth::SynthConfig {
                grasps,
                budget: self.budget,
                optimizer: self.optimizer,
                seed: self.seed,
                backend: self.backend,
                fixed,
            },
            metric: self.metric.config()?,
            proxy_triangles: self.proxy_triangles,
        })
    }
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
        Command::Train(args) => train::run(args),
        Command::Space(args) => space::run(args),
        Command::Bench(args) => bench::run(args),
        Command::Experiment(args) => experiment::run(args),
    }
}
