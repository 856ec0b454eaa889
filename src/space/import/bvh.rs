//! BVH motion capture: the hand's joints found by a name map, every Euler channel
//! order honoured, local rotations turned into exponential maps in the hand frame.
//!
//! BVH joints have no rest rotations: at rest every joint frame is aligned with the
//! file's axes, and a joint's channels rotate it in its parent's frame — the same
//! convention as a posture. The hand frame is found from the rest skeleton (wrist to
//! middle MCP, pinky MCP to index MCP; or, when the rest skeleton is the target
//! hand's own turned and scaled, as graspforge's BVH export writes it, the rotation
//! that aligns the two) and each rotation's axis is turned into it. A
//! posture joint whose BVH chain has extra joints in between (a metacarpal) takes the
//! product of their rotations. A left hand's postures are mirrored when the target
//! hand is a right one, and the other way round.
//!
//! The default name map knows the MotionBuilder/Mixamo names (`RightHand`,
//! `RightHandIndex1..3`, `RightHandThumb1..3`, ..., with or without a `mixamorig:`
//! style prefix, `Pinky` or `Little`) and the short `RightIndex1` form. Others are
//! given by a mapping file:
//! `{"format": "graspforge-bvh-mapping", "version": 1, "wrist": "RHand",
//!   "joints": {"index_mcp": "RIndex1", ...}}` naming all 15 joints.

use std::collections::BTreeMap;
use std::path::Path;

use glam::{DMat3, DVec3};
use serde::Deserialize;

use super::{Demonstrations, ImportError, ImportReport, file_error, line_error, read_text};
use crate::hand::{Hand, JOINT_COUNT, JOINT_NAMES, POSTURE_LEN, Side, posture};

#[derive(Clone, Debug)]
struct BvhJoint {
    name: String,
    parent: Option<usize>,
    offset: DVec3,
    /// (channel kind, index into a frame's values).
    channels: Vec<(Channel, usize)>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Channel {
    Position,
    RotX,
    RotY,
    RotZ,
}

/// A parsed BVH file.
pub struct Bvh {
    joints: Vec<BvhJoint>,
    frames: Vec<Vec<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MappingFile {
    format: String,
    version: u32,
    wrist: String,
    joints: BTreeMap<String, String>,
}

/// Which BVH joint is the wrist and which is each posture joint.
#[derive(Clone, Debug)]
pub struct BvhNameMap {
    pub wrist: String,
    pub joints: [String; JOINT_COUNT],
}

impl BvhNameMap {
    pub fn load(path: &Path) -> Result<BvhNameMap, ImportError> {
        let m: MappingFile =
            serde_json::from_str(&read_text(path)?).map_err(|e| file_error(path, format!("not a BVH mapping: {e}")))?;
        if m.format != "graspforge-bvh-mapping" || m.version != 1 {
            return Err(file_error(path, "expected format \"graspforge-bvh-mapping\" version 1"));
        }
        if let Some(k) = m.joints.keys().find(|k| !JOINT_NAMES.contains(&k.as_str())) {
            return Err(file_error(
                path,
                format!("unknown hand joint \"{k}\" (joints: {})", JOINT_NAMES.join(", ")),
            ));
        }
        let joints = JOINT_NAMES.map(|n| m.joints.get(n).cloned().unwrap_or_default());
        if let Some(j) = JOINT_NAMES.iter().zip(&joints).find(|(_, b)| b.is_empty()) {
            return Err(file_error(path, format!("the mapping names no BVH joint for {}", j.0)));
        }
        Ok(BvhNameMap { wrist: m.wrist, joints })
    }
}

fn tokens(text: &str) -> Vec<(usize, &str)> {
    text.lines()
        .enumerate()
        .flat_map(|(i, l)| l.split_whitespace().map(move |t| (i + 1, t)))
        .collect()
}

/// A CHANNELS name's channel (any case).
fn channel_of(name: &str) -> Option<Channel> {
    Some(match name.to_ascii_lowercase().as_str() {
        "xposition" | "yposition" | "zposition" => Channel::Position,
        "xrotation" => Channel::RotX,
        "yrotation" => Channel::RotY,
        "zrotation" => Channel::RotZ,
        _ => return None,
    })
}

impl Bvh {
    pub fn parse(text: &str, path: &Path) -> Result<Bvh, ImportError> {
        let toks = tokens(text);
        let mut i = 0;
        let err = |line: usize, m: String| line_error(path, line, m);
        let next = |i: &mut usize| -> Result<(usize, &str), ImportError> {
            let t = toks
                .get(*i)
                .copied()
                .ok_or_else(|| file_error(path, "the file ends inside its HIERARCHY"))?;
            *i += 1;
            Ok(t)
        };
        let num = |i: &mut usize| -> Result<f64, ImportError> {
            let (line, t) = next(i)?;
            t.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| err(line, format!("\"{t}\" is not a number")))
        };
        let (line, t) = next(&mut i)?;
        if t != "HIERARCHY" {
            return Err(err(line, "a BVH file starts with HIERARCHY".into()));
        }
        let mut joints: Vec<BvhJoint> = Vec::new();
        let mut stack: Vec<Option<usize>> = Vec::new();
        let mut channel_count = 0usize;
        loop {
            let (line, t) = next(&mut i)?;
            match t {
                "ROOT" | "JOINT" => {
                    let (_, name) = next(&mut i)?;
                    let parent = stack.last().copied().flatten();
                    if t == "ROOT" && !stack.is_empty() {
                        return Err(err(line, "ROOT inside a joint".into()));
                    }
                    joints.push(BvhJoint {
                        name: name.to_string(),
                        parent,
                        offset: DVec3::ZERO,
                        channels: Vec::new(),
                    });
                    let (l2, brace) = next(&mut i)?;
                    if brace != "{" {
                        return Err(err(l2, format!("expected {{ after {t} {name}")));
                    }
                    stack.push(Some(joints.len() - 1));
                }
                "End" => {
                    next(&mut i)?; // Site
                    let (l2, brace) = next(&mut i)?;
                    if brace != "{" {
                        return Err(err(l2, "expected { after End Site".into()));
                    }
                    stack.push(None);
                }
                "OFFSET" => {
                    let v = DVec3::new(num(&mut i)?, num(&mut i)?, num(&mut i)?);
                    if let Some(Some(j)) = stack.last() {
                        joints[*j].offset = v;
                    }
                }
                "CHANNELS" => {
                    let n = num(&mut i)? as usize;
                    let Some(Some(j)) = stack.last().copied() else {
                        return Err(err(line, "CHANNELS outside a joint".into()));
                    };
                    for _ in 0..n {
                        let (l2, c) = next(&mut i)?;
                        let kind = channel_of(c).ok_or_else(|| err(l2, format!("unknown channel \"{c}\"")))?;
                        joints[j].channels.push((kind, channel_count));
                        channel_count += 1;
                    }
                }
                "}" => {
                    if stack.pop().is_none() {
                        return Err(err(line, "unbalanced }".into()));
                    }
                }
                "MOTION" => break,
                other => return Err(err(line, format!("unexpected \"{other}\" in the HIERARCHY"))),
            }
        }
        if !stack.is_empty() {
            return Err(file_error(path, "the HIERARCHY's braces are not closed"));
        }
        let (line, t) = next(&mut i)?;
        if t != "Frames:" {
            return Err(err(line, "expected \"Frames:\" after MOTION".into()));
        }
        let frames_line = toks.get(i).map_or(0, |t| t.0);
        let n = num(&mut i)?;
        if !(n >= 0.0 && n.fract() == 0.0) {
            return Err(err(frames_line, format!("\"Frames:\" must be a whole number, not {n}")));
        }
        if channel_count == 0 {
            return Err(file_error(path, "the HIERARCHY declares no CHANNELS"));
        }
        let (line, t) = next(&mut i)?;
        let (_, t2) = next(&mut i)?;
        if t != "Frame" || t2 != "Time:" {
            return Err(err(line, "expected \"Frame Time:\"".into()));
        }
        num(&mut i)?;
        // Never reserve beyond the numbers the file holds: a frame the file lacks is
        // an error when it is reached.
        let n = n as usize;
        let left = toks.len().saturating_sub(i);
        let mut frames = Vec::with_capacity(n.min(left / channel_count));
        for f in 0..n {
            let line = toks.get(i).map_or(0, |t| t.0);
            let mut values = Vec::with_capacity(channel_count);
            for _ in 0..channel_count {
                values.push(
                    num(&mut i).map_err(|_| err(line, format!("frame {f} has fewer than {channel_count} numbers")))?,
                );
            }
            frames.push(values);
        }
        Ok(Bvh { joints, frames })
    }

    fn find(&self, name: &str) -> Option<usize> {
        let strip = |n: &str| n.rsplit(':').next().unwrap_or(n).to_ascii_lowercase();
        let want = strip(name);
        self.joints.iter().position(|j| strip(&j.name) == want)
    }

    fn names(&self) -> String {
        self.joints
            .iter()
            .map(|j| j.name.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// The default name map for one side, if the file has all its joints.
    fn default_map(&self, side: Side) -> Option<BvhNameMap> {
        let s = if side == Side::Right { "Right" } else { "Left" };
        let fingers = [
            ("Index", "Index"),
            ("Middle", "Middle"),
            ("Pinky", "Little"),
            ("Ring", "Ring"),
            ("Thumb", "Thumb"),
        ];
        let wrist = format!("{s}Hand");
        self.find(&wrist)?;
        let mut joints: [String; JOINT_COUNT] = Default::default();
        for (d, (a, b)) in fingers.iter().enumerate() {
            for k in 0..3 {
                let candidates = [
                    format!("{s}Hand{a}{}", k + 1),
                    format!("{s}Hand{b}{}", k + 1),
                    format!("{s}{a}{}", k + 1),
                    format!("{s}{b}{}", k + 1),
                ];
                joints[3 * d + k] = candidates.into_iter().find(|c| self.find(c).is_some())?;
            }
        }
        Some(BvhNameMap { wrist, joints })
    }

    fn rest_position(&self, j: usize) -> DVec3 {
        let mut p = DVec3::ZERO;
        let mut k = Some(j);
        while let Some(i) = k {
            p += self.joints[i].offset;
            k = self.joints[i].parent;
        }
        p
    }

    fn local_rotation(&self, j: usize, frame: &[f64]) -> DMat3 {
        let mut r = DMat3::IDENTITY;
        for &(kind, idx) in &self.joints[j].channels {
            let a = frame[idx].to_radians();
            r *= match kind {
                Channel::RotX => DMat3::from_rotation_x(a),
                Channel::RotY => DMat3::from_rotation_y(a),
                Channel::RotZ => DMat3::from_rotation_z(a),
                Channel::Position => DMat3::IDENTITY,
            };
        }
        r
    }
}

/// The rotation `R` with `file ≈ s R own + t` (Umeyama's least squares, without
/// reflection), when that fits every point to 1e-5 of the skeleton's size: the two are
/// one skeleton. `None` when they are not.
fn aligning_rotation(own: &[DVec3], file: &[DVec3]) -> Option<DMat3> {
    let n = own.len() as f64;
    let (po, pf) = (
        own.iter().copied().sum::<DVec3>() / n,
        file.iter().copied().sum::<DVec3>() / n,
    );
    let spread_own: f64 = own.iter().map(|p| (*p - po).length_squared()).sum();
    let spread_file: f64 = file.iter().map(|p| (*p - pf).length_squared()).sum();
    if spread_own <= 0.0 || spread_file <= 0.0 {
        return None;
    }
    let mut c = nalgebra::Matrix3::<f64>::zeros();
    for (a, b) in own.iter().zip(file) {
        let (a, b) = (*a - po, *b - pf);
        c += nalgebra::Vector3::new(b.x, b.y, b.z) * nalgebra::Vector3::new(a.x, a.y, a.z).transpose();
    }
    let svd = c.svd(true, true);
    let (u, vt) = (svd.u?, svd.v_t?);
    let d = if (u * vt).determinant() < 0.0 { -1.0 } else { 1.0 };
    let r = u * nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, 1.0, d)) * vt;
    let scale = (svd.singular_values[0] + svd.singular_values[1] + d * svd.singular_values[2]) / spread_own;
    let r = DMat3::from_cols_array(&[
        r[(0, 0)],
        r[(1, 0)],
        r[(2, 0)],
        r[(0, 1)],
        r[(1, 1)],
        r[(2, 1)],
        r[(0, 2)],
        r[(1, 2)],
        r[(2, 2)],
    ]);
    let residual: f64 = own
        .iter()
        .zip(file)
        .map(|(a, b)| (*b - pf - scale * (r * (*a - po))).length_squared())
        .sum();
    (residual <= 1e-10 * spread_file).then_some(r)
}

/// Each posture joint's chain: BVH joints from just below its posture parent (or the
/// wrist) down to itself (`ids`: the posture joints' BVH joints).
fn chains_of(bvh: &Bvh, ids: &[usize], wrist: usize, path: &Path) -> Result<Vec<Vec<usize>>, ImportError> {
    let mut chains: Vec<Vec<usize>> = Vec::with_capacity(JOINT_COUNT);
    for j in 0..JOINT_COUNT {
        let stop = crate::hand::parent(j).map_or(wrist, |p| ids[p]);
        let mut chain = Vec::new();
        let mut k = Some(ids[j]);
        while let Some(i) = k {
            if i == stop {
                break;
            }
            chain.push(i);
            k = bvh.joints[i].parent;
        }
        if k.is_none() {
            return Err(file_error(
                path,
                format!(
                    "{} ({}) does not hang below {}",
                    bvh.joints[ids[j]].name, JOINT_NAMES[j], bvh.joints[stop].name
                ),
            ));
        }
        chain.reverse();
        chains.push(chain);
    }
    Ok(chains)
}

/// Reads a BVH file's hand as postures of `hand`.
pub fn read(path: &Path, map: Option<&BvhNameMap>, hand: &Hand) -> Result<Demonstrations, ImportError> {
    let bvh = Bvh::parse(&read_text(path)?, path)?;
    let (map, side) = match map {
        Some(m) => {
            let side = if m.wrist.to_ascii_lowercase().contains("left") {
                Side::Left
            } else {
                Side::Right
            };
            (m.clone(), side)
        }
        None => match (bvh.default_map(Side::Right), bvh.default_map(Side::Left)) {
            (Some(m), _) if hand.side == Side::Right || bvh.default_map(Side::Left).is_none() => (m, Side::Right),
            (_, Some(m)) => (m, Side::Left),
            _ => {
                return Err(file_error(
                    path,
                    format!(
                        "no hand found under the default joint names (RightHand, RightHandIndex1, ...); give a mapping file (joints in the file: {})",
                        bvh.names()
                    ),
                ));
            }
        },
    };
    let lookup = |name: &str, what: &str| {
        bvh.find(name).ok_or_else(|| {
            file_error(
                path,
                format!(
                    "the BVH has no joint \"{name}\" (mapped to {what}); its joints: {}",
                    bvh.names()
                ),
            )
        })
    };
    let wrist = lookup(&map.wrist, "the wrist")?;
    let ids: Vec<usize> = (0..JOINT_COUNT)
        .map(|j| lookup(&map.joints[j], JOINT_NAMES[j]))
        .collect::<Result<_, _>>()?;
    let chains = chains_of(&bvh, &ids, wrist, path)?;
    // The hand frame of the rest skeleton.
    let w = bvh.rest_position(wrist);
    let x = (bvh.rest_position(ids[3]) - w).normalize_or_zero();
    let radial = bvh.rest_position(ids[0]) - bvh.rest_position(ids[6]);
    let radial = (radial - radial.dot(x) * x).normalize_or_zero();
    if x == DVec3::ZERO || radial == DVec3::ZERO {
        return Err(file_error(
            path,
            "the rest skeleton's wrist and MCP joints do not span a palm",
        ));
    }
    let (y, z) = match side {
        Side::Right => (radial, x.cross(radial)),
        Side::Left => (-radial, -x.cross(radial)),
    };
    let mut to_hand = DMat3::from_cols(x, y, z).transpose();
    // A rest skeleton that is the target hand's own, turned and scaled (as graspforge's
    // BVH export writes it), gives the hand frame exactly: the rotation that aligns
    // the two. (A palm's arch puts the MCP rule's frame a few degrees off the hand's.)
    if side == hand.side {
        let file: Vec<DVec3> = std::iter::once(w)
            .chain(ids.iter().map(|&i| bvh.rest_position(i)))
            .collect();
        let own: Vec<DVec3> = std::iter::once(DVec3::ZERO)
            .chain(hand.joints.iter().map(|j| j.rest.as_dvec3()))
            .collect();
        if let Some(r) = aligning_rotation(&own, &file) {
            to_hand = r.transpose();
        }
    }

    let mut report = ImportReport::new(path, "bvh");
    let mut out = Demonstrations::default();
    for frame in &bvh.frames {
        report.rows_read += 1;
        let mut p = [0f32; POSTURE_LEN];
        for j in 0..JOINT_COUNT {
            let r = chains[j]
                .iter()
                .fold(DMat3::IDENTITY, |acc, &i| acc * bvh.local_rotation(i, frame));
            let v = to_hand * posture::log_map(r.as_mat3()).as_dvec3();
            p[3 * j..3 * j + 3].copy_from_slice(&v.as_vec3().to_array());
        }
        if side != hand.side {
            p = posture::mirror(&p);
        }
        out.postures.push(p);
        out.sequence.push(0);
        out.labels.push(String::new());
        report.rows_kept += 1;
    }
    report.sequences = 1;
    report
        .notes
        .push(format!("{} hand, joints {}", side.name(), map.joints.join(", ")));
    out.reports.push(report);
    Ok(out)
}
