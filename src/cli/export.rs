//! `graspforge export`: a glTF scene (.glb) per grasp record, the object and the
//! posed hand; or (`--format bvh`) the hand's skeleton closing onto each grasp; or
//! (`--format mano`) the grasps' MANO parameters.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;

use super::args::MeshArgs;
use graspforge::hand::shape::posed_hand;
use graspforge::io::gltf::{SceneObject, SensorMark, write_glb};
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

pub fn run(args: ExportArgs) -> anyhow::Result<ExitCode> {
    let records = read_records(&args.grasps)?;
    match args.format {
        ExportFormat::Mano => return mano(&args, &records),
        ExportFormat::Bvh => return bvh(&args, &records),
        ExportFormat::Gltf => {}
    }
    let (mesh, _) = args.mesh.load_for(&records, &args.grasps)?;
    let object = SceneObject::new(&mesh);
    let hands = super::args::record_hands(&records, &args.grasps)?;
    std::fs::create_dir_all(&args.output).with_context(|| format!("cannot create {}", args.output.display()))?;
    // A glTF hand is written as its own rig (found as its records' hand is), read
    // once per hand.
    let mut rigs: std::collections::HashMap<&str, Option<graspforge::hand::gltf_hand::Rig>> = Default::default();
    for (_, r) in &records {
        rigs.entry(r.hand.as_str())
            .or_insert_with(|| super::args::record_rig(&r.hand, &args.grasps));
    }
    // Each rig read, and the object encoded, once for all its scenes.
    let scenes: std::collections::HashMap<&str, graspforge::io::rig::RigScene> = rigs
        .iter()
        .filter_map(|(&h, rig)| rig.as_ref().map(|rig| (h, rig)))
        .map(|(h, rig)| {
            graspforge::io::rig::RigScene::new(rig, &mesh, args.up_z)
                .map(|s| (h, s))
                .map_err(|e| anyhow::anyhow!("{}: {e}", rig.path.display()))
        })
        .collect::<Result<_, _>>()?;
    let mut rigged = 0;
    for (line, r) in &records {
        let path = args.output.join(format!("grasp-{line:04}.glb"));
        if let Some(scene) = scenes.get(r.hand.as_str()) {
            let glb = scene.posed(&r.posture(), &r.wrist, &format!("grasp-{line:04}"))?;
            graspforge::io::write_atomically(&path, &glb)?;
            rigged += 1;
            continue;
        }
        let h = &hands[&r.hand];
        let hand = posed_hand(h, &r.posture(), &r.wrist);
        write_glb(
            &path,
            &object,
            &[hand],
            &SensorMark::of(h, &r.posture(), &r.wrist),
            args.up_z,
        )?;
    }
    println!(
        "wrote {} scenes to {} ({rigged} of them the glTF hand's own rig, posed and animated)",
        records.len(),
        args.output.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// Frames of a BVH's closing motion: 0.5 s at 30 frames a second, both ends included.
const BVH_FRAMES: usize = 16;

/// `--format bvh`: per record, `grasp-<line>.bvh` (see [`graspforge::io::bvh`]).
fn bvh(args: &ExportArgs, records: &[(usize, graspforge::io::GraspRecord)]) -> anyhow::Result<ExitCode> {
    let hands = super::args::record_hands(records, &args.grasps)?;
    std::fs::create_dir_all(&args.output).with_context(|| format!("cannot create {}", args.output.display()))?;
    let mut rests: std::collections::HashMap<&str, graspforge::hand::Posture> = Default::default();
    for (line, r) in records {
        // From the hand's rest pose: a glTF hand's own (as its rigged scene), else flat.
        let rest = *rests.entry(r.hand.as_str()).or_insert_with(|| {
            super::args::record_rig(&r.hand, &args.grasps)
                .map_or([0.0; graspforge::hand::POSTURE_LEN], |g| g.hand.rest_posture)
        });
        let text = graspforge::io::bvh::closing_motion(&hands[&r.hand], &rest, &r.posture(), &r.wrist, BVH_FRAMES);
        graspforge::io::write_atomically(&args.output.join(format!("grasp-{line:04}.bvh")), text.as_bytes())?;
    }
    println!(
        "wrote {} BVH motions (the skeleton closing onto each grasp in 0.5 s) to {}",
        records.len(),
        args.output.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// `--format mano`: every record's MANO parameters (see [`graspforge::io::mano`]).
fn mano(args: &ExportArgs, records: &[(usize, graspforge::io::GraspRecord)]) -> anyhow::Result<ExitCode> {
    let hands = super::args::record_hands(records, &args.grasps)?;
    let mut grasps = Vec::with_capacity(records.len());
    let mut side = None;
    for (line, r) in records {
        let h = &hands[&r.hand];
        // One MANO model per side: a set is all of one side.
        let side = *side.get_or_insert(h.side);
        if h.side != side {
            anyhow::bail!(
                "{} line {line}: {} is a {} hand among {} hands, and MANO's left and right models differ: export each side's records on their own",
                args.grasps.display(),
                h.id,
                h.side.name(),
                side.name()
            );
        }
        let label = r
            .extra
            .get("grasp_type")
            .and_then(|v| v.as_str())
            .unwrap_or("")
            .to_string();
        grasps.push((
            graspforge::io::mano::ManoGrasp::of(h.side, &r.posture(), &r.wrist),
            label,
        ));
    }
    std::fs::create_dir_all(&args.output).with_context(|| format!("cannot create {}", args.output.display()))?;
    graspforge::io::mano::write(&args.output, &grasps)?;
    println!(
        "wrote the MANO parameters of {} grasps, for MANO's {} model, to {} (mano.csv, mano_global_orient.npy, mano_hand_pose.npy, mano_transl.npy)",
        grasps.len(),
        side.unwrap_or(graspforge::hand::Side::Right).name(),
        args.output.display()
    );
    Ok(ExitCode::SUCCESS)
}
