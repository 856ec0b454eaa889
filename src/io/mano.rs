//! MANO parameters of grasps (`export --format mano`): per grasp `global_orient` (3),
//! `hand_pose` (45 numbers: MANO's joint order, which is graspforge's, axis-angle in
//! MANO's canonical frame; see [`crate::hand::mano`]) and `transl` (3), written as
//! `mano.csv` in the layout `train --format mano` reads, and as `mano_global_orient.npy`
//! (N x 3), `mano_hand_pose.npy` (N x 45) and `mano_transl.npy` (N x 3).
//!
//! - `hand_pose` is relative to the flat hand: with a MANO layer, use
//!   `flat_hand_mean=True` (smplx: `MANO(..., flat_hand_mean=True, use_pca=False)`).
//! - `global_orient` turns MANO's canonical hand into the object's frame: the grasp's
//!   wrist rotation composed with the MANO-to-hand frame rotation.
//! - `transl`: MANO rotates the posed template about its root joint `J0` and then adds
//!   `transl`, so the root joint lands at `J0 + transl`. `J0` depends on the shape and
//!   on MANO's model files, which graspforge does not ship; the files hold the wrist
//!   joint centre's position in the object's frame (metres), which is `transl` for a
//!   template whose `J0` is at the origin. With MANO, subtract your shape's `J0`
//!   (row 0 of `J_regressor @ v_shaped`): `transl = written - J0`.
//!
//! Left hands are written for MANO's left model (its own canonical frame, the right
//! one mirrored: see [`crate::hand::mano`]): smplx `MANO(..., is_rhand=False,
//! flat_hand_mean=True, use_pca=False)`, manopth `ManoLayer(side='left',
//! flat_hand_mean=True, use_pca=False)`; `transl` means the same for it (the wrist
//! joint's position; subtract the left model's own `J0`). The file does not say which
//! side its rows are of: `train --format mano --side left` reads them back.

use std::path::Path;

use glam::{DMat3, DQuat, DVec3};

use super::atomic::write_atomically;
use super::npy::npy_f32;
use crate::hand::mano::{mano_to_hand, to_mano_frame};
use crate::hand::posture::exp_map;
use crate::hand::{JOINT_COUNT, POSTURE_LEN, Posture, Side, WristPose};

/// One grasp's MANO parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct ManoGrasp {
    pub global_orient: [f64; 3],
    pub hand_pose: [f64; POSTURE_LEN],
    pub transl: [f64; 3],
}

impl ManoGrasp {
    /// The MANO parameters, for the model of `side`, of a posture and wrist pose of
    /// graspforge's hand of that side.
    pub fn of(side: Side, posture: &Posture, wrist: &WristPose) -> ManoGrasp {
        let mut hand_pose = [0.0; POSTURE_LEN];
        for j in 0..JOINT_COUNT {
            let v = [
                posture[3 * j] as f64,
                posture[3 * j + 1] as f64,
                posture[3 * j + 2] as f64,
            ];
            hand_pose[3 * j..3 * j + 3].copy_from_slice(&to_mano_frame(side, v));
        }
        let r: DMat3 = exp_map(wrist.rotation).as_dmat3() * mano_to_hand(side).as_dmat3();
        let q = DQuat::from_mat3(&r).normalize();
        let q = if q.w < 0.0 { -q } else { q };
        let (axis, angle) = q.to_axis_angle();
        let global: DVec3 = if angle.is_finite() && axis.is_finite() {
            axis * angle
        } else {
            DVec3::ZERO
        };
        ManoGrasp {
            global_orient: global.to_array(),
            hand_pose,
            transl: wrist.translation.as_dvec3().to_array(),
        }
    }
}

/// The CSV header: `global_0..2`, `j0_x .. j14_z`, `trans_x..z`, `grasp_type`.
pub fn csv_header() -> String {
    let mut cols: Vec<String> = (0..3).map(|k| format!("global_{k}")).collect();
    cols.extend((0..JOINT_COUNT).flat_map(|j| ["x", "y", "z"].map(move |a| format!("j{j}_{a}"))));
    cols.extend(["trans_x", "trans_y", "trans_z", "grasp_type"].map(String::from));
    cols.join(",")
}

/// Writes `mano.csv` and the three `.npy` arrays of `grasps` (each with its grasp
/// type, the CSV's last column) into `dir`.
pub fn write(dir: &Path, grasps: &[(ManoGrasp, String)]) -> anyhow::Result<()> {
    let mut csv = csv_header();
    csv.push('\n');
    for (g, label) in grasps {
        let numbers: Vec<String> = g
            .global_orient
            .iter()
            .chain(&g.hand_pose)
            .chain(&g.transl)
            .map(|v| format!("{v:.9}"))
            .collect();
        let label = label.replace([',', '"', '\n', '\r'], "_");
        csv.push_str(&format!("{},{label}\n", numbers.join(",")));
    }
    write_atomically(&dir.join("mano.csv"), csv.as_bytes())?;
    let n = grasps.len();
    let column = |f: &dyn Fn(&ManoGrasp) -> Vec<f64>| -> Vec<f32> {
        grasps.iter().flat_map(|(g, _)| f(g)).map(|v| v as f32).collect()
    };
    let arrays = [
        ("mano_global_orient.npy", 3, column(&|g| g.global_orient.to_vec())),
        ("mano_hand_pose.npy", POSTURE_LEN, column(&|g| g.hand_pose.to_vec())),
        ("mano_transl.npy", 3, column(&|g| g.transl.to_vec())),
    ];
    for (name, width, data) in arrays {
        write_atomically(&dir.join(name), &npy_f32(&[n, width], &data))?;
    }
    Ok(())
}
