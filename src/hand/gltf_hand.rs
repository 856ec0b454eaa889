//! A skinned glTF hand with WebXR joint names (`wrist`, `thumb-metacarpal`,
//! `index-finger-phalanx-proximal`, ..., `pinky-finger-tip`; see the WebXR Hand Input
//! spec) as a [`Hand`]. The joints may be flat siblings, as in the WebXR generic hand:
//! the chains are rebuilt from the names, never from the node tree. Each segment
//! sensor's radius is fitted to the skin around that segment, and the skin is kept
//! for rendering.
//!
//! # The flat reference
//! A posture means the same joint angles on every hand: its zero is the **flat
//! hand**, as on the default hand and MANO's `flat_hand_mean`, not the file's rest
//! pose (the WebXR hand rests slightly curled; other rigs rest as a fist or a claw).
//! The flat hand has the file's bones and palm: each finger's three phalanges lie
//! straight along its metacarpal (from the `*-metacarpal` joint, or the wrist when
//! there is none, to the MCP joint); the thumb's metacarpal runs from its CMC joint
//! (where it is) as the default hand's does at zero, and each of its two phalanges
//! leaves the segment before it as the default hand's does at zero, in that segment's
//! anatomical frame (the default thumb's proximal phalanx bends about 10 degrees from
//! its metacarpal; its distal phalanx goes straight on). So the thumb's zero is the
//! default hand's and MANO's flat thumb on every rig, not the rig's rest. With the
//! rest as the thumb's zero, the WebXR right.glb's grasps held the thumb's CMC 14
//! degrees less opposed than the default hand's (MANO's x rotation 21.7 against
//! 35.5 degrees, mean) and lay 11.8 degrees from DexYCB's captured grasps; with the
//! flat thumb 31.4 and 10.6 (the default hand's 9.6 on the same four objects; see
//! `docs/hand.md`). Every segment is turned from rest to flat by the shortest
//! rotation, about its own joint. The hand is built on the flat skeleton (axes,
//! ranges of motion, sensors and collision geometry are the flat hand's); the skin
//! keeps its bind pose and each segment's rest-to-flat motion, so skinning is exact;
//! [`GltfHand::rest_posture`] is the file's rest pose as a posture of the flat hand.
//! A rig that rests far from flat (a fist) is straightened the same way: only the
//! bones' lengths and the palm matter, not how the rest pose bends them.

use std::path::Path;

use glam::{Mat3, Mat4, Vec3};

use super::anthropometry::HandGeometry;
use super::error::HandError;
use super::{Digit, Hand, JOINT_COUNT, Side};

/// The most vertices (and indices) a glTF hand's skin may have.
pub const MAX_SKIN_VERTICES: usize = 2_000_000;

/// WebXR names of the fingers' metacarpal joints (posture order: index, middle, pinky,
/// ring), where a finger's metacarpal bone starts.
pub const WEBXR_METACARPALS: [&str; 4] = [
    "index-finger-metacarpal",
    "middle-finger-metacarpal",
    "pinky-finger-metacarpal",
    "ring-finger-metacarpal",
];

/// WebXR names of the 15 joints (posture order) and of the 5 tips.
pub const WEBXR_JOINTS: [&str; JOINT_COUNT] = [
    "index-finger-phalanx-proximal",
    "index-finger-phalanx-intermediate",
    "index-finger-phalanx-distal",
    "middle-finger-phalanx-proximal",
    "middle-finger-phalanx-intermediate",
    "middle-finger-phalanx-distal",
    "pinky-finger-phalanx-proximal",
    "pinky-finger-phalanx-intermediate",
    "pinky-finger-phalanx-distal",
    "ring-finger-phalanx-proximal",
    "ring-finger-phalanx-intermediate",
    "ring-finger-phalanx-distal",
    "thumb-metacarpal",
    "thumb-phalanx-proximal",
    "thumb-phalanx-distal",
];
pub const WEBXR_TIPS: [&str; 5] = [
    "index-finger-tip",
    "middle-finger-tip",
    "pinky-finger-tip",
    "ring-finger-tip",
    "thumb-tip",
];

/// Fits the palm's slab to the skin the palm carries (vertices whose largest weight,
/// over a half, is a joint that moves with the palm) over the slab's quadrilateral:
/// from its 5th to its 95th percentile across the palm, as the capsules are fitted
/// to their segments' skin. A rig's palm is often thicker than the default hand's and
/// not centred on its bones (the WebXR hand's reaches 27 mm to the palmar side and 15
/// mm to the back), and a slab left inside it lets the palm's skin sink into the
/// object by as much. Left as it is when fewer than 16 such vertices lie over it.
fn fit_palm(geometry: &mut HandGeometry, mesh: &SkinnedMesh) {
    let corners = geometry.palm_corners();
    // Over the quadrilateral: on the inner side of each edge (the corners run one
    // way round; which way is the sign of the first turn).
    let turn = |a: Vec3, b: Vec3, p: Vec3| (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
    let way = turn(corners[0], corners[1], corners[2]).signum();
    let over = |p: Vec3| (0..4).all(|k| way * turn(corners[k], corners[(k + 1) % 4], p) >= 0.0);
    let mut z: Vec<f32> = mesh
        .carried()
        .filter(|&(p, j)| mesh.follows.get(j).is_some_and(Option::is_none) && over(p))
        .map(|(p, _)| p.z)
        .collect();
    if z.len() < 16 {
        return;
    }
    z.sort_by(f32::total_cmp);
    let at = |q: f32| z[((z.len() - 1) as f32 * q).round() as usize];
    let (low, high) = (at(0.05), at(0.95));
    geometry.palm_mid_z = 0.5 * (low + high);
    geometry.palm_half_thickness = 0.5 * (high - low);
}

/// Each skin joint's skinning matrix at the file's rest: its global transform times
/// its inverse bind matrix (identity where the file gives none).
fn skin_at_rest(
    path: &Path,
    skin: &gltf::Skin,
    buffers: &[gltf::buffer::Data],
    global: &[Option<Mat4>],
) -> Result<Vec<Mat4>, HandError> {
    let ibms: Vec<Mat4> = match skin
        .reader(|b| buffers.get(b.index()).map(|d| &d.0[..]))
        .read_inverse_bind_matrices()
    {
        Some(m) => m.map(|m| Mat4::from_cols_array_2d(&m)).collect(),
        None => Vec::new(),
    };
    skin.joints()
        .enumerate()
        .map(|(k, j)| {
            let g = global[j.index()].ok_or_else(|| invalid(path, "a skin joint is not in the scene"))?;
            let m = g * ibms.get(k).copied().unwrap_or(Mat4::IDENTITY);
            if m.is_finite() {
                Ok(m)
            } else {
                Err(invalid(path, "a skin joint's inverse bind matrix is not finite"))
            }
        })
        .collect()
}

/// The skin of a glTF hand in the hand frame, bind pose, for rendering.
#[derive(Clone, Debug)]
pub struct SkinnedMesh {
    pub positions: Vec<Vec3>,
    pub normals: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
    /// Up to four skin joints per vertex (indices into `joint_names`) and their weights.
    pub joints: Vec<[u16; 4]>,
    pub weights: Vec<[f32; 4]>,
    pub joint_names: Vec<String>,
    /// Each skin joint's hand-frame position at bind.
    pub joint_rest: Vec<Vec3>,
    /// For each skin joint, the posture joint whose motion it follows (`None`: the
    /// wrist and the finger metacarpals, which move with the palm).
    pub follows: Vec<Option<usize>>,
    /// Each posture joint's position at bind (hand frame) and the rotation that turns
    /// its segment from bind to the flat hand (about that joint).
    pub bind_joints: [Vec3; JOINT_COUNT],
    pub bind_to_flat: [Mat3; JOINT_COUNT],
}

impl SkinnedMesh {
    /// Each vertex (bind pose) whose largest weight, over a half, is one skin joint's,
    /// and that joint.
    pub fn carried(&self) -> impl Iterator<Item = (Vec3, usize)> + '_ {
        self.positions
            .iter()
            .zip(&self.joints)
            .zip(&self.weights)
            .filter_map(|((p, js), ws)| {
                let best = (0..4).max_by(|&a, &b| ws[a].total_cmp(&ws[b])).unwrap_or(0);
                (ws[best] > 0.5).then_some((*p, js[best] as usize))
            })
    }
}

/// A glTF hand: the [`Hand`] and its skin.
#[derive(Clone, Debug)]
pub struct GltfHand {
    /// The hand, built on its flat skeleton (see the module notes).
    pub hand: Hand,
    pub skin: SkinnedMesh,
    /// The file's rest pose as a posture of the flat hand.
    pub rest_posture: crate::hand::Posture,
    /// glTF scene coordinates to the hand frame.
    pub to_hand_frame: Mat4,
    /// The nodes of the wrist and of the 15 posture joints (posture order), by index,
    /// and every node's global transform at rest (scene coordinates).
    pub wrist_node: usize,
    pub joint_nodes: [usize; JOINT_COUNT],
    pub rest_globals: Vec<Mat4>,
}

fn invalid(path: &Path, message: impl Into<String>) -> HandError {
    HandError::Invalid {
        path: path.to_path_buf(),
        message: message.into(),
    }
}

impl GltfHand {
    /// Loads a glTF hand. Its side is found from how the fingers curl at rest; pass
    /// `side` for a perfectly flat hand (the file name's "left"/"right" is tried too).
    pub fn load(path: &Path, side: Option<Side>) -> Result<GltfHand, HandError> {
        let bytes = std::fs::read(path).map_err(|source| HandError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        GltfHand::from_bytes(path, &bytes, side)
    }

    /// [`GltfHand::load`] of a file's bytes (`path` names it and finds its external
    /// buffers).
    pub fn from_bytes(path: &Path, bytes: &[u8], side: Option<Side>) -> Result<GltfHand, HandError> {
        // As the mesh loader does: a panic of the gltf crate on a hostile file is caught,
        // silently, and reported as the file's error.
        crate::mesh::caught::caught(|| {
            let gltf = gltf::Gltf::from_slice(bytes).map_err(|e| invalid(path, format!("not glTF: {e}")))?;
            let base = path.parent().unwrap_or(Path::new("."));
            let buffers = gltf::import_buffers(&gltf.document, Some(base), gltf.blob.clone())
                .map_err(|e| invalid(path, format!("glTF buffers: {e}")))?;
            build(path, &gltf.document, &buffers, side)
        })
        .unwrap_or_else(|| {
            Err(invalid(
                path,
                "a reference or accessor range that does not fit the file (the glTF reader gave up on it)",
            ))
        })
    }
}

fn build(
    path: &Path,
    doc: &gltf::Document,
    buffers: &[gltf::buffer::Data],
    side: Option<Side>,
) -> Result<GltfHand, HandError> {
    let global = scene_globals(path, doc)?;
    let sk = find_skeleton(path, doc, &global)?;
    let (wrist, joints_g, tips_g) = (sk.wrist, &sk.joints, &sk.tips);

    // The hand frame: x to the middle MCP, radial from the pinky MCP to the index MCP.
    let x = (joints_g[3] - wrist).normalize_or_zero();
    let radial = joints_g[0] - joints_g[6];
    let radial = (radial - radial.dot(x) * x).normalize_or_zero();
    if x == Vec3::ZERO || radial == Vec3::ZERO || !x.is_finite() {
        return Err(invalid(path, "the wrist and the MCP joints do not span a palm"));
    }
    // On a right hand x x radial is dorsal; resting fingers curl the other way.
    let c = x.cross(radial);
    let length = (tips_g[1] - wrist).length();
    let curl: f32 = (0..4).map(|f| (tips_g[f] - joints_g[3 * f]).dot(c)).sum::<f32>() / 4.0;
    let side = hand_side(path, side, curl, length)?;
    let z = if side == Side::Right { c } else { -c };
    let frame = Frame {
        basis: Mat3::from_cols(x, radial, z).transpose(),
        wrist,
    };
    let mut geometry = HandGeometry::anthropometric(length);
    for j in 0..JOINT_COUNT {
        geometry.joints[j] = frame.to_right(joints_g[j]);
    }
    for d in 0..5 {
        geometry.tips[d] = frame.to_right(tips_g[d]);
    }
    // The skin, and each segment's thickness fitted to the skin around it.
    let (mut mesh, skin_joints) = read_skin(path, doc, buffers, &global, &sk, frame, geometry.joints)?;
    fit_capsules(&mut geometry, &mesh, &skin_joints, &sk.joint_nodes);
    fit_palm(&mut geometry, &mesh);
    let metacarpals: Vec<Vec3> = sk.metacarpals.iter().map(|&p| frame.to_right(p)).collect();
    flatten(path, &mut geometry, &mut mesh, &metacarpals)?;
    let mut rest_posture = rest_posture_of(&mesh);
    // Back to the file's own side.
    let mut to_hand_frame = Mat4::from_mat3(frame.basis) * Mat4::from_translation(-wrist);
    if side == Side::Left {
        to_hand_frame = Mat4::from_scale(Vec3::new(1.0, -1.0, 1.0)) * to_hand_frame;
    }
    let stem = hand_stem(path);
    let right = geometry.build(
        &format!("{stem}-right"),
        &format!("Imported from the glTF hand {}", path.display()),
        &format!(
            "rest joint positions of {}; ranges of motion and sensor layout as the default hand",
            path.display()
        ),
    );
    let hand = if side == Side::Right {
        right
    } else {
        let mut left = right.mirrored();
        left.id = format!("{stem}-left");
        mirror_skin(&mut mesh);
        rest_posture = crate::hand::posture::mirror(&rest_posture);
        left
    };
    Ok(GltfHand {
        hand,
        skin: mesh,
        rest_posture,
        to_hand_frame,
        wrist_node: sk.wrist_node,
        joint_nodes: sk.joint_nodes.clone().try_into().expect("one node per posture joint"),
        rest_globals: global.iter().map(|g| g.unwrap_or(Mat4::IDENTITY)).collect(),
    })
}

/// The global transform of every node of the scene (`None`: not in it).
fn scene_globals(path: &Path, doc: &gltf::Document) -> Result<Vec<Option<Mat4>>, HandError> {
    let mut global = vec![None; doc.nodes().len()];
    let scene = doc
        .default_scene()
        .or_else(|| doc.scenes().next())
        .ok_or_else(|| invalid(path, "the file has no scene"))?;
    let mut stack: Vec<(gltf::Node, Mat4, usize)> = scene.nodes().map(|n| (n, Mat4::IDENTITY, 0)).collect();
    while let Some((node, parent, depth)) = stack.pop() {
        if depth > 64 {
            return Err(invalid(path, "the node hierarchy is deeper than 64 levels"));
        }
        // Each node has at most one parent: one reached twice is a DAG, whose walk
        // would grow without end.
        if global[node.index()].is_some() {
            return Err(invalid(
                path,
                format!(
                    "node {} is reached twice: a glTF node has at most one parent",
                    node.index()
                ),
            ));
        }
        let m = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        global[node.index()] = Some(m);
        stack.extend(node.children().map(|c| (c, m, depth + 1)));
    }
    Ok(global)
}

/// The WebXR joints of a glTF hand: their nodes and scene positions.
struct Skeleton {
    wrist_node: usize,
    /// The 15 posture joints' nodes (posture order) and the 5 tips'.
    joint_nodes: Vec<usize>,
    tip_nodes: Vec<usize>,
    /// Scene positions: the wrist, each finger's metacarpal bone's start (its
    /// metacarpal joint, or the wrist), the posture joints and the tips.
    wrist: Vec3,
    metacarpals: Vec<Vec3>,
    joints: Vec<Vec3>,
    tips: Vec<Vec3>,
}

/// Finds the WebXR joints (every missing one named at once).
fn find_skeleton(path: &Path, doc: &gltf::Document, global: &[Option<Mat4>]) -> Result<Skeleton, HandError> {
    let named = |name: &str| -> Vec<usize> {
        doc.nodes()
            .filter(|n| {
                let own = n.name().unwrap_or("").to_ascii_lowercase();
                global[n.index()].is_some()
                    && (own == name || own.ends_with(&format!("_{name}")) || own.ends_with(&format!(":{name}")))
            })
            .map(|n| n.index())
            .collect()
    };
    let find = |name: &str| -> Result<usize, HandError> {
        match named(name)[..] {
            [one] => Ok(one),
            [] => Err(invalid(
                path,
                format!("no joint named \"{name}\" (WebXR hand joint names are expected)"),
            )),
            ref hits => Err(invalid(path, format!("{} joints are named \"{name}\"", hits.len()))),
        }
    };
    let at = |i: usize| {
        global[i]
            .expect("found nodes are in the scene")
            .transform_point3(Vec3::ZERO)
    };
    // Every required joint the file lacks, named at once, so that a rig can be renamed
    // in one go.
    let required = std::iter::once("wrist")
        .chain(WEBXR_JOINTS.iter().copied())
        .chain(WEBXR_TIPS.iter().copied());
    let missing: Vec<&str> = required.filter(|n| named(n).is_empty()).collect();
    if !missing.is_empty() {
        return Err(invalid(
            path,
            format!(
                "{} of the {} required WebXR hand joints are missing: {}",
                missing.len(),
                1 + WEBXR_JOINTS.len() + WEBXR_TIPS.len(),
                missing.join(", ")
            ),
        ));
    }
    let wrist_node = find("wrist")?;
    let joint_nodes: Vec<usize> = WEBXR_JOINTS.iter().map(|n| find(n)).collect::<Result<_, _>>()?;
    let tip_nodes: Vec<usize> = WEBXR_TIPS.iter().map(|n| find(n)).collect::<Result<_, _>>()?;
    let wrist = at(wrist_node);
    // A finger's metacarpal bone starts at its metacarpal joint, or the wrist.
    let metacarpals: Vec<Vec3> = WEBXR_METACARPALS.iter().map(|n| find(n).map_or(wrist, at)).collect();
    let joints: Vec<Vec3> = joint_nodes.iter().map(|&i| at(i)).collect();
    let tips: Vec<Vec3> = tip_nodes.iter().map(|&i| at(i)).collect();
    Ok(Skeleton {
        wrist_node,
        joint_nodes,
        tip_nodes,
        wrist,
        metacarpals,
        joints,
        tips,
    })
}

/// The hand's side: how the fingers curl at rest (`curl`, against the hand's
/// `length`), which must agree with the side asked for; for a flat hand, the one
/// asked for or the file name's.
fn hand_side(path: &Path, asked: Option<Side>, curl: f32, length: f32) -> Result<Side, HandError> {
    let name_hint = path
        .file_name()
        .and_then(|n| n.to_str())
        .map(|n| n.to_ascii_lowercase())
        .and_then(|n| {
            if n.contains("left") {
                Some(Side::Left)
            } else if n.contains("right") {
                Some(Side::Right)
            } else {
                None
            }
        });
    let found = if curl < -0.01 * length {
        Some(Side::Right)
    } else if curl > 0.01 * length {
        Some(Side::Left)
    } else {
        None
    };
    Ok(match (asked, found) {
        (Some(s), Some(f)) if s != f => {
            return Err(invalid(
                path,
                format!("the fingers curl like a {f:?} hand, but {s:?} was asked for"),
            ));
        }
        (Some(s), _) | (None, Some(s)) => s,
        (None, None) => name_hint.ok_or_else(|| {
            invalid(
                path,
                "the hand is flat, so its side cannot be told: say which (right or left)",
            )
        })?,
    })
}

/// The hand frame of a right hand: for a left hand, its mirror image, so that the
/// builder sees a right hand (the result is mirrored back at the end).
#[derive(Clone, Copy)]
struct Frame {
    /// A proper rotation on a right hand, a reflection (the mirror image) on a left one.
    basis: Mat3,
    wrist: Vec3,
}

impl Frame {
    fn to_right(&self, p: Vec3) -> Vec3 {
        self.basis * (p - self.wrist)
    }
}

/// The skin of the file's skinned meshes in the hand frame (bind pose), and its
/// joints' nodes; `bind_joints` are the posture joints' positions there.
fn read_skin(
    path: &Path,
    doc: &gltf::Document,
    buffers: &[gltf::buffer::Data],
    global: &[Option<Mat4>],
    sk: &Skeleton,
    frame: Frame,
    bind_joints: [Vec3; JOINT_COUNT],
) -> Result<(SkinnedMesh, Vec<usize>), HandError> {
    let skin = doc
        .skins()
        .next()
        .ok_or_else(|| invalid(path, "the file has no skin"))?;
    let skin_joints: Vec<usize> = skin.joints().map(|j| j.index()).collect();
    let mut mesh = SkinnedMesh {
        normals: Vec::new(),
        positions: Vec::new(),
        triangles: Vec::new(),
        joints: Vec::new(),
        weights: Vec::new(),
        bind_joints,
        bind_to_flat: [Mat3::IDENTITY; JOINT_COUNT],
        joint_names: skin.joints().map(|j| j.name().unwrap_or("").to_string()).collect(),
        joint_rest: skin_joints
            .iter()
            .map(|&i| {
                frame.to_right(
                    global[i]
                        .expect("skin joints are in the scene")
                        .transform_point3(Vec3::ZERO),
                )
            })
            .collect(),
        follows: skin_joints
            .iter()
            .map(|i| {
                sk.joint_nodes
                    .iter()
                    .position(|j| j == i)
                    .or_else(|| sk.tip_nodes.iter().position(|t| t == i).map(|d| 3 * d + 2))
            })
            .collect(),
    };
    // Where the skin lies at rest is where glTF's skinning puts it: each vertex moved
    // by its joints' global transforms times their inverse bind matrices (the skinned
    // mesh node's own transform counts for nothing), as Blender and every viewer pose
    // it. A file whose raw vertices are already in the scene (the WebXR hand's) gives
    // them back; one written by Blender from an armature away from the origin keeps
    // its vertices in the mesh's own space.
    let skinning = skin_at_rest(path, &skin, buffers, global)?;
    for node in doc.nodes().filter(|n| n.skin().is_some() && n.mesh().is_some()) {
        for primitive in node.mesh().expect("filtered").primitives() {
            if primitive.mode() != gltf::mesh::Mode::Triangles {
                continue;
            }
            crate::mesh::load::check_gltf_primitive(&primitive).map_err(|e| invalid(path, e))?;
            let reader = primitive.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
            let (Some(pos), Some(joints), Some(weights)) =
                (reader.read_positions(), reader.read_joints(0), reader.read_weights(0))
            else {
                continue;
            };
            // What the accessors claim, bounded before anything is read (a skinned hand
            // has tens of thousands of vertices, not millions).
            let claimed = pos.len().max(primitive.indices().map_or(0, |a| a.count()));
            if mesh.positions.len().saturating_add(claimed) > MAX_SKIN_VERTICES {
                return Err(invalid(
                    path,
                    format!("the skin has more than {MAX_SKIN_VERTICES} vertices or indices"),
                ));
            }
            let base = mesh.positions.len() as u32;
            let joints: Vec<[u16; 4]> = joints.into_u16().collect();
            let weights: Vec<[f32; 4]> = weights.into_f32().collect();
            let at = |k: usize| -> Mat4 {
                let (j, w) = (
                    joints.get(k).copied().unwrap_or([0; 4]),
                    weights.get(k).copied().unwrap_or([0.0; 4]),
                );
                let total: f32 = w.iter().sum();
                if total <= 0.0 {
                    return skinning.first().copied().unwrap_or(Mat4::IDENTITY);
                }
                (0..4)
                    .map(|i| skinning.get(j[i] as usize).copied().unwrap_or(Mat4::IDENTITY) * (w[i] / total))
                    .fold(Mat4::ZERO, |a, b| a + b)
            };
            mesh.positions.extend(
                pos.enumerate()
                    .map(|(k, p)| frame.to_right(at(k).transform_point3(Vec3::from(p)))),
            );
            let n = mesh.positions.len() as u32 - base;
            if let Some(normals) = reader.read_normals() {
                mesh.normals.extend(
                    normals
                        .enumerate()
                        .map(|(k, v)| (frame.basis * at(k).transform_vector3(Vec3::from(v))).normalize_or_zero()),
                );
            }
            mesh.joints.extend(joints);
            mesh.weights.extend(weights);
            let indices: Vec<u32> = match reader.read_indices() {
                Some(ix) => ix.into_u32().collect(),
                None => (0..n).collect(),
            };
            if indices.iter().any(|&i| i >= n) {
                return Err(invalid(path, "a skin index lies outside its primitive"));
            }
            mesh.triangles
                .extend(indices.chunks_exact(3).map(|t| [base + t[0], base + t[1], base + t[2]]));
        }
    }
    if mesh.joints.len() != mesh.positions.len() || mesh.weights.len() != mesh.positions.len() {
        return Err(invalid(path, "the skin's JOINTS_0/WEIGHTS_0 do not match its vertices"));
    }
    if mesh.normals.len() != mesh.positions.len() {
        mesh.normals.clear();
    }
    Ok((mesh, skin_joints))
}

/// Each segment fitted to the skin its joint carries (see below); a distal segment's
/// tip moved to where its skin ends.
fn fit_capsules(geometry: &mut HandGeometry, mesh: &SkinnedMesh, skin_joints: &[usize], joint_nodes: &[usize]) {
    // Each segment fitted to the skin its joint carries (vertices whose largest weight,
    // over a half, is that joint's): its capsule (and its sensor) reaches three
    // quarters of that skin, and a distal segment's bone runs on past the rig's tip node
    // to where the fingertip's skin ends, so that its capsule need not be fat to cover
    // it. The capsules only approximate the skin (a finger's bone runs nearer its back
    // than its pad, and the thenar's bulk rides on the thumb's metacarpal): grasps are
    // settled on the skin itself before they are kept ([`crate::optimize::skin`]).
    let mut capsule_radius = [0.0f32; JOINT_COUNT];
    for j in 0..JOINT_COUNT {
        let Some(skin_id) = skin_joints.iter().position(|&i| i == joint_nodes[j]) else {
            continue;
        };
        let carried: Vec<Vec3> = mesh.carried().filter(|&(_, j)| j == skin_id).map(|(p, _)| p).collect();
        if carried.len() < 8 {
            continue;
        }
        let a = geometry.joints[j];
        let b = if j % 3 == 2 {
            geometry.tips[j / 3]
        } else {
            geometry.joints[j + 1]
        };
        let fitted = |end: Vec3| {
            let mut d: Vec<f32> = carried
                .iter()
                .map(|p| super::collision::point_segment_distance(*p, a, end))
                .collect();
            d.sort_by(f32::total_cmp);
            d[(d.len() * 3 / 4).min(d.len() - 1)]
        };
        if j % 3 == 2 {
            // The extension (in steps of half a millimetre, up to 2 cm) that makes the
            // fitted capsule thinnest.
            let dir = (b - a).normalize_or_zero();
            let (best, radius) = (0..=40)
                .map(|k| {
                    let e = 0.0005 * k as f32;
                    (e, fitted(b + dir * e))
                })
                .fold((0.0, f32::INFINITY), |m, c| if c.1 < m.1 - 1e-5 { c } else { m });
            geometry.tips[j / 3] = b + dir * best;
            capsule_radius[j] = radius;
        } else {
            capsule_radius[j] = fitted(b);
        }
        geometry.thickness[j] = 2.0 * capsule_radius[j];
    }
    geometry.capsule_radius = Some(capsule_radius);
}

/// The flat hand (see the module notes): each digit's segments turned to run on along
/// its metacarpal (the thumb's as the default hand's do at zero); each segment's
/// rest-to-flat turn into `mesh.bind_to_flat`. `metacarpals` are in the hand frame.
fn flatten(
    path: &Path,
    geometry: &mut HandGeometry,
    mesh: &mut SkinnedMesh,
    metacarpals: &[Vec3],
) -> Result<(), HandError> {
    let rest = geometry.clone();
    let reference = Hand::default_right();
    let frame = |a: &super::JointAxes| Mat3::from_cols(a.flexion, a.abduction, a.twist);
    for d in 0..5 {
        // The digit's own metacarpal (the thumb's: CMC to MCP) must have a length.
        let own = if d == 4 {
            rest.joints[13] - rest.joints[12]
        } else {
            rest.joints[3 * d] - metacarpals[d]
        };
        if own.normalize_or_zero() == Vec3::ZERO {
            return Err(invalid(
                path,
                format!("the {} digit's metacarpal has no length", Digit::ALL[d].name()),
            ));
        }
        // A finger's phalanges run along its metacarpal; the thumb's metacarpal runs
        // as the default hand's does at zero.
        let metacarpal = if d == 4 {
            (reference.joints[13].rest - reference.joints[12].rest).normalize()
        } else {
            own.normalize()
        };
        for k in 0..3 {
            let j = 3 * d + k;
            let along = if d == 4 && k > 0 {
                // Each thumb phalanx leaves the segment before it as the default
                // hand's does at zero, in that segment's anatomical frame.
                let previous = reference.joints[j - 1].axes;
                let bone = |h: &Hand, j: usize| {
                    let end = if j % 3 == 2 {
                        h.tips[j / 3]
                    } else {
                        h.joints[j + 1].rest
                    };
                    (end - h.joints[j].rest).normalize()
                };
                (frame(&geometry.axes(j - 1)) * frame(&previous).transpose() * bone(&reference, j)).normalize()
            } else {
                metacarpal
            };
            let (a, b) = (rest.joints[j], if k == 2 { rest.tips[d] } else { rest.joints[j + 1] });
            let bone = b - a;
            let turn = Mat3::from_quat(glam::Quat::from_rotation_arc(bone.normalize_or_zero(), along));
            mesh.bind_to_flat[j] = turn;
            let end = geometry.joints[j] + along * bone.length();
            if k == 2 {
                geometry.tips[d] = end;
            } else {
                geometry.joints[j + 1] = end;
            }
        }
    }
    Ok(())
}

/// The rest pose as a posture of the flat hand: segment j turns by bind_to_flat[j]^T,
/// so its joint turns by its parent segment's turn times that, in the parent's frame.
fn rest_posture_of(mesh: &SkinnedMesh) -> crate::hand::Posture {
    let mut rest_posture = [0.0f32; crate::hand::POSTURE_LEN];
    for j in 0..JOINT_COUNT {
        let parent = if j % 3 == 0 {
            Mat3::IDENTITY
        } else {
            mesh.bind_to_flat[j - 1]
        };
        let local = crate::hand::posture::log_map(parent * mesh.bind_to_flat[j].transpose());
        rest_posture[3 * j..3 * j + 3].copy_from_slice(&local.to_array());
    }
    rest_posture
}

/// The hand's id stem: "right.glb" in "webxr-generic-hand/" is "webxr-generic-hand".
fn hand_stem(path: &Path) -> String {
    let mut stem = path
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("gltf-hand")
        .to_string();
    for suffix in ["right", "left", "_r", "_l", "-r", "-l"] {
        if stem.to_ascii_lowercase().ends_with(suffix) {
            stem.truncate(stem.len() - suffix.len());
        }
    }
    let stem = stem.trim_end_matches(['-', '_', '.']);
    if stem.is_empty() {
        path.parent()
            .and_then(|p| p.file_name())
            .and_then(|s| s.to_str())
            .unwrap_or("gltf-hand")
            .to_string()
    } else {
        stem.to_string()
    }
}

/// The skin read as its right-hand mirror image, flipped back to a left hand.
fn mirror_skin(mesh: &mut SkinnedMesh) {
    for p in mesh.positions.iter_mut().chain(mesh.joint_rest.iter_mut()) {
        p.y = -p.y;
    }
    for n in &mut mesh.normals {
        n.y = -n.y;
    }
    for p in &mut mesh.bind_joints {
        p.y = -p.y;
    }
    let flip = Mat3::from_diagonal(Vec3::new(1.0, -1.0, 1.0));
    for r in &mut mesh.bind_to_flat {
        *r = flip * *r * flip;
    }
}

impl GltfHand {
    /// The posture of the hand whose nodes have the global transforms `posed` (any
    /// scene coordinates, by node index; the wrist placed anywhere): each segment's
    /// turn from rest relative to the palm's, in the hand frame, then each joint's
    /// rotation in its parent's, from the flat hand (the inverse of
    /// [`SkinnedMesh::joint_matrices`]).
    pub fn posture_of(&self, posed: &[Mat4]) -> crate::hand::Posture {
        let rot = |m: Mat4| Mat3::from_mat4(m);
        let h = rot(self.to_hand_frame);
        let palm = rot(posed[self.wrist_node]) * rot(self.rest_globals[self.wrist_node]).inverse();
        let mut out = [0.0f32; crate::hand::POSTURE_LEN];
        let mut previous = Mat3::IDENTITY;
        for j in 0..JOINT_COUNT {
            let n = self.joint_nodes[j];
            let turn = palm.inverse() * rot(posed[n]) * rot(self.rest_globals[n]).inverse();
            let r = h * turn * h.inverse() * self.skin.bind_to_flat[j].transpose();
            let parent = if j % 3 == 0 { Mat3::IDENTITY } else { previous };
            let v = crate::hand::posture::log_map(parent.transpose() * r);
            out[3 * j..3 * j + 3].copy_from_slice(&v.to_array());
            previous = r;
        }
        out
    }
}

impl SkinnedMesh {
    /// Each skin joint's matrix from the bind pose (hand frame) to the posed hand in
    /// the object's frame: a joint that follows posture joint `j` moves as the segment
    /// after `j` does, from bind to flat and then by the posture
    /// (`p_j + R_j F_j (x - bind_j)`, `F_j` = [`Self::bind_to_flat`]); the wrist and
    /// the finger metacarpals move with the palm.
    /// The skin posed by linear blend skinning (object frame): each vertex the
    /// weighted sum of its joints' matrices applied to it, the weights normalised, as
    /// glTF viewers and Blender pose it.
    pub fn pose(&self, hand: &Hand, posture: &crate::hand::Posture, wrist: &crate::hand::WristPose) -> Vec<Vec3> {
        let m = self.joint_matrices(hand, posture, wrist);
        self.positions
            .iter()
            .zip(&self.joints)
            .zip(&self.weights)
            .map(|((p, js), ws)| {
                let total: f32 = ws.iter().sum();
                let total = if total > 1e-6 { total } else { 1.0 };
                (0..4)
                    .filter(|&k| ws[k] > 0.0)
                    .map(|k| m[js[k] as usize].transform_point3(*p) * (ws[k] / total))
                    .sum()
            })
            .collect()
    }

    pub fn joint_matrices(
        &self,
        hand: &Hand,
        posture: &crate::hand::Posture,
        wrist: &crate::hand::WristPose,
    ) -> Vec<Mat4> {
        let pose = hand.forward(posture);
        let w = Mat4::from(wrist.matrix());
        self.follows
            .iter()
            .map(|f| match f {
                Some(j) => {
                    let m = Mat4::from_translation(pose.positions[*j])
                        * Mat4::from_mat3(pose.rotations[*j] * self.bind_to_flat[*j])
                        * Mat4::from_translation(-self.bind_joints[*j]);
                    w * m
                }
                None => w,
            })
            .collect()
    }
}

/// A hand given as a glTF file: its bytes (for exports of the rig itself), where it
/// is (a `.gltf`'s buffers and images are found beside it) and the hand read from
/// them.
pub struct Rig {
    pub bytes: Vec<u8>,
    pub path: std::path::PathBuf,
    pub hand: GltfHand,
}

/// The rig of a hand given as a glTF file, if it is one.
pub fn rig_of(spec: &str) -> Option<Rig> {
    let ext = Path::new(spec).extension()?.to_str()?.to_ascii_lowercase();
    if ext != "glb" && ext != "gltf" {
        return None;
    }
    // Read once: the hand and the bytes a rigged scene is written from are one file.
    let bytes = std::fs::read(spec).ok()?;
    let hand = GltfHand::from_bytes(Path::new(spec), &bytes, None).ok()?;
    Some(Rig {
        bytes,
        path: Path::new(spec).to_path_buf(),
        hand,
    })
}
