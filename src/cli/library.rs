//! `graspforge library` and `graspforge merge`: grasp libraries over folders or
//! manifests of objects, crash-safe, resumable and shardable, and joining shards.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use super::args::{OutputArgs, SynthesisArgs};
use graspforge::library::bulk::{self, Summary};
use graspforge::mesh::Units;
use graspforge::optimize::params::Fixed;

#[derive(Args)]
pub struct LibraryArgs {
    /// A folder of meshes (searched recursively) or a manifest file (one object per
    /// line: path [units=mm] [scale=F] [type=T] [aoi=x,y,z,r]).
    input: PathBuf,
    /// The library folder.
    #[arg(short, long)]
    output: PathBuf,
    #[arg(long, default_value_t = 10)]
    grasps_per_object: usize,
    /// Only the objects of shard i of n (i from 0): for cluster job arrays.
    #[arg(long, value_parser = bulk::parse_shard)]
    shard: Option<(usize, usize)>,
    /// Continue a library in OUT: objects already done are kept, the rest are made.
    #[arg(long)]
    resume: bool,
    /// Units of the folder's meshes (a manifest line may say otherwise).
    #[arg(long, value_parser = super::args::one_of(&Units::ALL, Units::name), default_value_t = Units::M)]
    units: Units,
    #[arg(long, default_value_t = 1.0)]
    scale: f64,
    #[command(flatten)]
    synthesis: SynthesisArgs,
    #[command(flatten)]
    outputs: OutputArgs,
}

#[derive(Args)]
pub struct MergeArgs {
    /// Library folders (shards) to join.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
    #[arg(short, long)]
    output: PathBuf,
    #[arg(long)]
    json: bool,
}

fn print(s: &Summary, json: bool, out: &std::path::Path) -> anyhow::Result<()> {
    if json {
        println!("{}", serde_json::to_string(s)?);
        return Ok(());
    }
    println!(
        "{}: {} objects ({} made now, {} already done, {} failed), {} grasps ({} sound, {} in force closure), {:.1} s",
        out.display(),
        s.objects,
        s.synthesized,
        s.already_done,
        s.failed,
        s.grasps,
        s.sound_grasps,
        s.force_closure_grasps,
        s.seconds
    );
    if let [lo, q1, q2, q3, hi] = s.m_quartiles[..] {
        println!("  M: min {lo:.1}, quartiles {q1:.1} / {q2:.1} / {q3:.1}, max {hi:.1}");
    }
    for (id, why) in &s.failures {
        println!("  failed: {id}: {why}");
    }
    if s.asked > 0 {
        let short: usize = s.shortfalls.iter().map(|f| f.asked - f.made).sum();
        if short == 0 && s.failed == 0 {
            println!("  every object has the {} grasps asked for", s.asked / s.objects.max(1));
        }
        for f in &s.shortfalls {
            println!(
                "  short: {}: {} of {} grasps{}",
                f.object,
                f.made,
                f.asked,
                f.rounds
                    .map_or(String::new(), |r| format!(" after {r} rounds of search"))
            );
        }
    }
    Ok(())
}

pub fn run(args: LibraryArgs) -> anyhow::Result<ExitCode> {
    if !(args.scale.is_finite() && args.scale > 0.0) {
        anyhow::bail!("--scale must be a positive number");
    }
    let (models, model_name) = args.synthesis.models()?;
    let settings = args
        .synthesis
        .settings(&models, model_name, args.grasps_per_object, Fixed::default())?;
    let entries = bulk::shard(bulk::entries(&args.input, args.units, args.scale)?, args.shard);
    let summary = bulk::run(
        &entries,
        &args.output,
        &settings,
        args.resume,
        !args.outputs.no_scenes,
        !args.outputs.no_thumbnails,
    )?;
    print(&summary, args.outputs.json, &args.output)?;
    Ok(ExitCode::SUCCESS)
}

pub fn merge(args: MergeArgs) -> anyhow::Result<ExitCode> {
    let summary = bulk::merge(&args.inputs, &args.output)?;
    print(&summary, args.json, &args.output)?;
    Ok(ExitCode::SUCCESS)
}
