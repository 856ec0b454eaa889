//! `graspforge export` as a library call: a set of grasp records written as glTF
//! scenes (a glTF hand's own rig, posed and animated, else the capsule hand), BVH
//! motions or MANO parameters. The command line and the Python package both export
//! through [`export`]; they differ only in how they find the records' hands.

use std::collections::HashMap;
use std::path::Path;

use anyhow::Context;

use super::GraspRecord;
use super::gltf::{Closing, SceneObject, SensorMark, write_glb};
use super::write_atomically;
use crate::hand::gltf_hand::Rig;
use crate::hand::{Hand, POSTURE_LEN, Side};
use crate::mesh::Mesh;

/// What to write.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ExportFormat {
    /// A glTF scene per grasp, `grasp-<line>.glb`.
    Gltf,
    /// A BVH per grasp, `grasp-<line>.bvh`: the skeleton closing from rest in 0.5 s.
    Bvh,
    /// `mano.csv` and the `.npy` arrays, for MANO's model of the records' side.
    Mano,
}

impl ExportFormat {
    pub const ALL: [ExportFormat; 3] = [ExportFormat::Gltf, ExportFormat::Bvh, ExportFormat::Mano];

    pub fn name(self) -> &'static str {
        match self {
            ExportFormat::Gltf => "gltf",
            ExportFormat::Bvh => "bvh",
            ExportFormat::Mano => "mano",
        }
    }
}

/// The records' hands, by hand spec, and the rigs of those that are glTF files.
pub struct Hands<'a> {
    pub hands: &'a HashMap<String, Hand>,
    pub rigs: &'a HashMap<String, Rig>,
}

/// What [`export`] wrote, in a line: `wrote 3 scenes to out (3 of them the glTF
/// hand's own rig, posed and animated)`.
pub struct Exported {
    pub message: String,
}

/// Frames of a BVH's closing motion: 0.5 s at 30 frames a second, both ends included.
const BVH_FRAMES: usize = 16;

/// Writes `records` (with their line numbers) into `out` as `format`; glTF scenes
/// need the object's `mesh`, and `up_z` turns them upright (a root node, -90° about
/// x).
pub fn export(
    records: &[(usize, GraspRecord)],
    hands: &Hands<'_>,
    mesh: Option<&Mesh>,
    out: &Path,
    format: ExportFormat,
    up_z: bool,
) -> anyhow::Result<Exported> {
    match format {
        ExportFormat::Mano => return mano(records, hands, out),
        ExportFormat::Bvh => return bvh(records, hands, out),
        ExportFormat::Gltf => {}
    }
    let mesh = mesh.context("glTF scenes need the object's mesh")?;
    let object = SceneObject::new(mesh);
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    // Each rig read, and the object encoded, once for all its scenes.
    let scenes: HashMap<&str, super::rig::RigScene> = hands
        .rigs
        .iter()
        .filter(|(h, _)| records.iter().any(|(_, r)| &r.hand == *h))
        .map(|(h, rig)| {
            super::rig::RigScene::new(rig, mesh, up_z)
                .map(|s| (h.as_str(), s))
                .map_err(|e| anyhow::anyhow!("{}: {e}", rig.path.display()))
        })
        .collect::<Result<_, _>>()?;
    let mut rigged = 0;
    for (line, r) in records {
        let path = out.join(format!("grasp-{line:04}.glb"));
        if let Some(scene) = scenes.get(r.hand.as_str()) {
            let glb = scene.posed(&r.posture(), &r.wrist, &format!("grasp-{line:04}"))?;
            write_atomically(&path, &glb)?;
            rigged += 1;
            continue;
        }
        let h = &hands.hands[&r.hand];
        let (hand, closing) = Closing::of(h, &r.posture(), &r.wrist);
        write_glb(
            &path,
            &object,
            &[hand],
            Some(&closing),
            &SensorMark::of(h, &r.posture(), &r.wrist),
            up_z,
        )?;
    }
    Ok(Exported {
        message: format!(
            "wrote {} scenes to {} ({rigged} of them the glTF hand's own rig, posed and animated)",
            records.len(),
            out.display()
        ),
    })
}

/// Per record, `grasp-<line>.bvh` (see [`super::bvh`]), from the hand's rest pose: a
/// glTF hand's own (as its rigged scene), else flat.
fn bvh(records: &[(usize, GraspRecord)], hands: &Hands<'_>, out: &Path) -> anyhow::Result<Exported> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    for (line, r) in records {
        let rest = hands
            .rigs
            .get(&r.hand)
            .map_or([0.0; POSTURE_LEN], |g| g.hand.rest_posture);
        let text = super::bvh::closing_motion(&hands.hands[&r.hand], &rest, &r.posture(), &r.wrist, BVH_FRAMES);
        write_atomically(&out.join(format!("grasp-{line:04}.bvh")), text.as_bytes())?;
    }
    Ok(Exported {
        message: format!(
            "wrote {} BVH motions (the skeleton closing onto each grasp in 0.5 s) to {}",
            records.len(),
            out.display()
        ),
    })
}

/// Every record's MANO parameters (see [`super::mano`]), all of one side.
fn mano(records: &[(usize, GraspRecord)], hands: &Hands<'_>, out: &Path) -> anyhow::Result<Exported> {
    let mut grasps = Vec::with_capacity(records.len());
    let mut side: Option<Side> = None;
    for (line, r) in records {
        let h = &hands.hands[&r.hand];
        // One MANO model per side: a set is all of one side.
        let side = *side.get_or_insert(h.side);
        if h.side != side {
            anyhow::bail!(
                "line {line}: {} is a {} hand among {} hands, and MANO's left and right models differ: export each side's records on their own",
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
        grasps.push((super::mano::ManoGrasp::of(h.side, &r.posture(), &r.wrist), label));
    }
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    super::mano::write(out, &grasps)?;
    Ok(Exported {
        message: format!(
            "wrote the MANO parameters of {} grasps, for MANO's {} model, to {} (mano.csv, mano_global_orient.npy, mano_hand_pose.npy, mano_transl.npy)",
            grasps.len(),
            side.unwrap_or(Side::Right).name(),
            out.display()
        ),
    })
}
