//! `graspforge export`: a glTF scene (.glb) per grasp record, the object and the
//! posed hand; or (`--format bvh`) the hand's skeleton closing onto each grasp; or
//! (`--format mano`) the grasps' MANO parameters.

use std::path::PathBuf;
use std::process::ExitCode;

use std::collections::HashMap;

use clap::Args;

use super::args::MeshArgs;
use graspforge::hand::gltf_hand::Rig;
use graspforge::io::export::{ExportFormat as Format, Hands, export};
use graspforge::io::read_records;

#[derive(Args)]
pub struct ExportArgs {
    /// The grasp records (JSON Lines).
    grasps: PathBuf,
    #[command(flatten)]
    mesh: MeshArgs,
    /// The folder for the .glb scenes (one per grasp: grasp-<line>.glb).
    #[arg(short, long)]
    output: PathBuf,
    /// The object's file is Z-up: turn the scene so that it stands up in glTF (Y-up):
    /// a root node turns the object and the hand (a glTF hand's rig too) by -90° about x.
    #[arg(long)]
    up_z: bool,
    /// What to write: a glTF scene per grasp, a BVH per grasp (the hand's skeleton
    /// closing from rest to the grasp in 0.5 s), or the grasps' MANO parameters
    /// (mano.csv and .npy arrays, for MANO's model of the records' side).
    #[arg(long, value_enum, default_value_t = ExportFormat::Gltf)]
    format: ExportFormat,
}

#[derive(Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ExportFormat {
    Gltf,
    Bvh,
    Mano,
}

impl From<ExportFormat> for Format {
    fn from(f: ExportFormat) -> Format {
        match f {
            ExportFormat::Gltf => Format::Gltf,
            ExportFormat::Bvh => Format::Bvh,
            ExportFormat::Mano => Format::Mano,
        }
    }
}

pub fn run(args: ExportArgs) -> anyhow::Result<ExitCode> {
    let records = read_records(&args.grasps)?;
    let hands = super::args::record_hands(&records, &args.grasps)?;
    // A glTF hand is written as its own rig (found as its records' hand is), read
    // once per hand.
    let rigs: HashMap<String, Rig> = hands
        .keys()
        .filter_map(|spec| super::args::record_rig(spec, &args.grasps).map(|r| (spec.clone(), r)))
        .collect();
    let mesh = match args.format {
        ExportFormat::Gltf => Some(args.mesh.load_for(&records, &args.grasps)?.0),
        _ => None,
    };
    let done = export(
        &records,
        &Hands {
            hands: &hands,
            rigs: &rigs,
        },
        mesh.as_ref(),
        &args.output,
        args.format.into(),
        args.up_z,
    )
    .map_err(|e| anyhow::anyhow!("{}: {e:#}", args.grasps.display()))?;
    println!("{}", done.message);
    Ok(ExitCode::SUCCESS)
}
