//! The user's own rigged glTF hand, posed on the object: the hand's `.glb` as it is
//! (its nodes, names, skin, materials, everything else kept), its joint nodes turned
//! to the grasp, its root nodes placed at the grasp's wrist, the object added as a
//! mesh of its own, and an animation named after the grasp that closes the hand from
//! its rest pose to the grasp in 0.5 s (16 keyframes, rotation and translation of
//! every skin joint, linear).
//!
//! Each skin joint's global transform is the one that skinning needs: the
//! [`SkinnedMesh::joint_matrices`] of the posture (bind pose in the hand frame to the
//! posed hand in the object's frame) times the file's scene-to-hand-frame transform
//! times the joint's rest global; every other node keeps its local transform.
//! [`GltfHand::posture_of`] reads a posture back from such transforms.

use std::path::Path;

use glam::{Mat4, Vec3};
use serde_json::{Value, json};

use crate::hand::gltf_hand::{GltfHand, Rig};
use crate::hand::{Posture, WristPose};
use crate::mesh::{Mesh, vertex_normals};

use super::gltf::{KEYFRAMES, SECONDS};

#[derive(Debug, thiserror::Error)]
pub enum RigError {
    #[error("the hand file's glTF cannot be written as one .glb: {0}")]
    NotGltf(String),
    #[error("the hand file's glTF does not parse: {0}")]
    Json(#[from] serde_json::Error),
    #[error("the hand file does not match the hand read from it ({0})")]
    Mismatch(&'static str),
    #[error("the posed rig has a transform that is not finite (a joint of zero scale?)")]
    NotFinite,
}

/// The pieces of a `.glb`: its JSON and its BIN chunk (empty when it has none).
fn split_glb(bytes: &[u8]) -> Result<(Value, Vec<u8>), RigError> {
    let bad = |m: &str| RigError::NotGltf(m.to_string());
    let word = |at: usize| -> Result<u32, RigError> {
        bytes
            .get(at..at + 4)
            .map(|b| u32::from_le_bytes(b.try_into().expect("4 bytes")))
            .ok_or_else(|| bad("it ends early"))
    };
    if word(4)? != 2 {
        return Err(bad("no glTF 2 header"));
    }
    let json_len = word(12)? as usize;
    if word(16)? != 0x4E4F_534A {
        return Err(bad("the first chunk is not JSON"));
    }
    let json_bytes = bytes
        .get(20..20 + json_len)
        .ok_or_else(|| bad("the JSON chunk ends early"))?;
    let doc: Value = serde_json::from_slice(json_bytes)?;
    let at = 20 + json_len;
    let bin = if at + 8 <= bytes.len() {
        let len = word(at)? as usize;
        if word(at + 4)? != 0x004E_4942 {
            return Err(bad("the second chunk is not BIN"));
        }
        bytes
            .get(at + 8..at + 8 + len)
            .ok_or_else(|| bad("the BIN chunk ends early"))?
            .to_vec()
    } else {
        Vec::new()
    };
    Ok((doc, bin))
}

/// The bytes a `uri` of a glTF file names: a `data:` URI's (base64), or a file's
/// beside the glTF (`base`); with a data URI's media type.
fn resource(uri: &str, base: &Path) -> Result<(Vec<u8>, Option<String>), RigError> {
    if let Some(rest) = uri.strip_prefix("data:") {
        let (head, data) = rest
            .split_once(',')
            .ok_or_else(|| RigError::NotGltf("a data URI without a comma".into()))?;
        let Some(mime) = head.strip_suffix(";base64") else {
            return Err(RigError::NotGltf("a data URI that is not base64".into()));
        };
        let bytes = base64::decode(data).map_err(|e| RigError::NotGltf(format!("a data URI's base64: {e}")))?;
        return Ok((bytes, Some(mime.to_string()).filter(|m| !m.is_empty())));
    }
    // Relative references, as glTF has them (%20 and the like decoded).
    let name = percent_decoded(uri);
    if name.contains("://") || Path::new(&name).is_absolute() {
        return Err(RigError::NotGltf(format!(
            "the reference {uri} is not a file beside it"
        )));
    }
    let path = base.join(&name);
    let bytes = std::fs::read(&path).map_err(|e| RigError::NotGltf(format!("{}: {e}", path.display())))?;
    Ok((bytes, None))
}

/// A URI's `%XX` escapes decoded (others kept as they are).
fn percent_decoded(uri: &str) -> String {
    let b = uri.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |c: u8| (c as char).to_digit(16);
        match (
            b[i],
            b.get(i + 1).copied().and_then(hex),
            b.get(i + 2).copied().and_then(hex),
        ) {
            (b'%', Some(h), Some(l)) => {
                out.push((h * 16 + l) as u8);
                i += 3;
            }
            (c, _, _) => {
                out.push(c);
                i += 1;
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// A glTF hand file (`.glb`, or `.gltf` with its buffers and images beside it or in
/// data URIs) as one self-contained document and one BIN buffer: every buffer laid
/// into the one (4-byte aligned, its views moved along), every image by reference
/// embedded as a buffer view.
pub fn self_contained(bytes: &[u8], base: &Path) -> Result<(Value, Vec<u8>), RigError> {
    let (mut doc, blob) = if bytes.starts_with(b"glTF") {
        split_glb(bytes)?
    } else {
        (serde_json::from_slice(bytes)?, Vec::new())
    };
    if !doc.is_object() {
        return Err(RigError::NotGltf("its JSON is not an object".into()));
    }
    let buffers: Vec<Value> = doc
        .get("buffers")
        .and_then(Value::as_array)
        .cloned()
        .unwrap_or_default();
    let mut bin = Vec::new();
    let mut starts = Vec::with_capacity(buffers.len());
    for (i, b) in buffers.iter().enumerate() {
        let length = b.get("byteLength").and_then(Value::as_u64).unwrap_or(0) as usize;
        let data = match b.get("uri").and_then(Value::as_str) {
            Some(uri) => resource(uri, base)?.0,
            None if i == 0 => blob.clone(),
            None => return Err(RigError::NotGltf(format!("buffer {i} has no data"))),
        };
        let data = data
            .get(..length)
            .ok_or_else(|| RigError::NotGltf(format!("buffer {i} holds fewer than its {length} bytes")))?;
        while bin.len() % 4 != 0 {
            bin.push(0);
        }
        starts.push(bin.len());
        bin.extend_from_slice(data);
    }
    for v in doc
        .get_mut("bufferViews")
        .and_then(Value::as_array_mut)
        .into_iter()
        .flatten()
    {
        let Some(v) = v.as_object_mut() else {
            return Err(RigError::NotGltf("a buffer view that is not an object".into()));
        };
        let b = v.get("buffer").and_then(Value::as_u64).unwrap_or(0) as usize;
        let start = *starts
            .get(b)
            .ok_or_else(|| RigError::NotGltf(format!("a buffer view of buffer {b}, which is not there")))?;
        let offset = v.get("byteOffset").and_then(Value::as_u64).unwrap_or(0) as usize;
        v.insert("buffer".into(), json!(0));
        v.insert("byteOffset".into(), json!(start + offset));
    }
    let images: Vec<(usize, String)> = doc
        .get("images")
        .and_then(Value::as_array)
        .into_iter()
        .flatten()
        .enumerate()
        .filter_map(|(i, im)| im.get("uri").and_then(Value::as_str).map(|u| (i, u.to_string())))
        .collect();
    for (i, uri) in images {
        // An image that cannot be read (gone, remote, of no known type) keeps its
        // reference: the rig is written all the same, as the hand was read without it.
        let Ok((data, data_mime)) = resource(&uri, base) else {
            continue;
        };
        let mime = doc["images"][i]
            .get("mimeType")
            .and_then(Value::as_str)
            .map(String::from)
            .or(data_mime.filter(|m| m == "image/png" || m == "image/jpeg"))
            .or_else(|| {
                let ext = Path::new(&uri).extension()?.to_str()?.to_ascii_lowercase();
                Some(match ext.as_str() {
                    "png" => "image/png",
                    "jpg" | "jpeg" => "image/jpeg",
                    _ => return None,
                })
                .map(String::from)
            });
        let Some(mime) = mime else {
            continue;
        };
        let view = view(&mut doc, &mut bin, &data, None);
        let image = doc["images"][i]
            .as_object_mut()
            .expect("an image with a uri is an object");
        image.remove("uri");
        image.insert("bufferView".into(), json!(view));
        image.insert("mimeType".into(), json!(mime));
    }
    if u32::try_from(bin.len() + 1024).is_err() {
        return Err(RigError::NotGltf(
            "its buffers are over 4 GiB, more than a .glb holds".into(),
        ));
    }
    doc["buffers"] = json!([{"byteLength": bin.len()}]);
    Ok((doc, bin))
}

/// A node's local transform.
fn local(node: &Value) -> Mat4 {
    if let Some(m) = node.get("matrix").and_then(Value::as_array) {
        let v: Vec<f32> = m.iter().filter_map(Value::as_f64).map(|x| x as f32).collect();
        if v.len() == 16 {
            return Mat4::from_cols_slice(&v);
        }
    }
    let get = |k: &str, n: usize, d: &[f32]| -> Vec<f32> {
        node.get(k)
            .and_then(Value::as_array)
            .map(|a| a.iter().filter_map(Value::as_f64).map(|x| x as f32).collect::<Vec<_>>())
            .filter(|v| v.len() == n)
            .unwrap_or_else(|| d.to_vec())
    };
    let t = get("translation", 3, &[0.0; 3]);
    let r = get("rotation", 4, &[0.0, 0.0, 0.0, 1.0]);
    let s = get("scale", 3, &[1.0; 3]);
    Mat4::from_scale_rotation_translation(
        Vec3::from_slice(&s),
        glam::Quat::from_xyzw(r[0], r[1], r[2], r[3]).normalize(),
        Vec3::from_slice(&t),
    )
}

/// Appends bytes to the BIN chunk as a buffer view (4-byte aligned); its index.
fn view(doc: &mut Value, bin: &mut Vec<u8>, bytes: &[u8], target: Option<u32>) -> usize {
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let mut v = json!({"buffer": 0, "byteOffset": bin.len(), "byteLength": bytes.len()});
    if let Some(t) = target {
        v["target"] = json!(t);
    }
    bin.extend_from_slice(bytes);
    push(doc, "bufferViews", v)
}

fn push(doc: &mut Value, key: &str, v: Value) -> usize {
    if !doc.get(key).is_some_and(Value::is_array) {
        doc[key] = json!([]);
    }
    let a = doc[key].as_array_mut().expect("made an array");
    a.push(v);
    a.len() - 1
}

fn accessor(
    doc: &mut Value,
    bin: &mut Vec<u8>,
    floats: &[f32],
    kind: &str,
    target: Option<u32>,
    bounds: bool,
) -> usize {
    let width = match kind {
        "SCALAR" => 1,
        "VEC3" => 3,
        _ => 4,
    };
    let v = view(doc, bin, bytemuck::cast_slice(floats), target);
    let mut a = json!({"bufferView": v, "componentType": 5126, "count": floats.len() / width, "type": kind});
    if bounds {
        let (lo, hi): (Vec<f32>, Vec<f32>) = (0..width)
            .map(|k| {
                floats
                    .iter()
                    .skip(k)
                    .step_by(width)
                    .fold((f32::INFINITY, f32::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)))
            })
            .unzip();
        a["min"] = json!(lo);
        a["max"] = json!(hi);
    }
    push(doc, "accessors", a)
}

/// The file's skeleton as it came, read once: each node's parent and children, its
/// rest local transform, and which skin joint it is.
struct Rest {
    parent: Vec<Option<usize>>,
    children: Vec<Vec<usize>>,
    local: Vec<Mat4>,
    /// The skin's joints (node indices), and per node its place among them.
    skin_joints: Vec<usize>,
    joint_of: Vec<Option<usize>>,
}

impl Rest {
    fn of(doc: &Value) -> Rest {
        let nodes = doc["nodes"].as_array().map_or(&[][..], Vec::as_slice);
        let mut parent = vec![None; nodes.len()];
        let mut children = vec![Vec::new(); nodes.len()];
        for (i, n) in nodes.iter().enumerate() {
            for c in n.get("children").and_then(Value::as_array).into_iter().flatten() {
                if let Some(c) = c.as_u64().map(|c| c as usize).filter(|&c| c < nodes.len()) {
                    parent[c] = Some(i);
                    children[i].push(c);
                }
            }
        }
        let skin_joints: Vec<usize> = doc["skins"][0]["joints"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(|j| j.as_u64().map(|j| j as usize))
            .collect();
        let mut joint_of = vec![None; nodes.len()];
        for (k, &j) in skin_joints.iter().enumerate() {
            if let Some(slot) = joint_of.get_mut(j) {
                *slot = Some(k);
            }
        }
        Rest {
            parent,
            children,
            local: nodes.iter().map(local).collect(),
            skin_joints,
            joint_of,
        }
    }

    /// Every node's local transform for `posture` at `wrist`: skin joints as skinning
    /// needs them, the hand's root nodes placed, the rest as they are.
    fn posed(&self, hand: &GltfHand, posture: &Posture, wrist: &WristPose) -> Vec<Mat4> {
        let n = self.local.len();
        let matrices = hand.skin.joint_matrices(&hand.hand, posture, wrist);
        let place = Mat4::from(wrist.matrix()) * hand.to_hand_frame;
        let mut global: Vec<Option<Mat4>> = vec![None; n];
        let mut out = self.local.clone();
        // Parents before children: walk down from the roots.
        let mut stack: Vec<usize> = (0..n).filter(|&i| self.parent[i].is_none()).collect();
        while let Some(i) = stack.pop() {
            let target = match self.joint_of[i] {
                Some(k) => Some(matrices[k] * hand.to_hand_frame * hand.rest_globals[i]),
                None if self.parent[i].is_none() => Some(place * self.local[i]),
                None => None,
            };
            let up = self.parent[i].and_then(|p| global[p]).unwrap_or(Mat4::IDENTITY);
            let g = target.unwrap_or(up * self.local[i]);
            out[i] = up.inverse() * g;
            global[i] = Some(g);
            stack.extend(self.children[i].iter().copied().filter(|&c| global[c].is_none()));
        }
        out
    }
}

/// What every scene of one hand file on one object shares, read and encoded once:
/// the file's glTF and buffer, its skeleton, and the object's vertex data.
pub struct RigScene<'a> {
    hand: &'a GltfHand,
    /// The object's frame is Z-up: a root node turns the scene by -90° about x.
    up_z: bool,
    doc: Value,
    bin: Vec<u8>,
    rest: Rest,
    /// The nodes of skinned meshes.
    skinned: Vec<usize>,
    positions: Vec<f32>,
    normals: Vec<f32>,
    indices: Vec<u32>,
}

impl<'a> RigScene<'a> {
    /// Reads the rig's file (a `.gltf`'s buffers and images with it, embedded) and
    /// encodes `object`; `up_z`: the object's frame is Z-up.
    pub fn new(rig: &'a Rig, object: &Mesh, up_z: bool) -> Result<RigScene<'a>, RigError> {
        let hand = &rig.hand;
        let base = rig.path.parent().unwrap_or(Path::new("."));
        let (mut doc, bin) = self_contained(&rig.bytes, base)?;
        // The file as it came: every pose is computed from its rest transforms.
        let rest = Rest::of(&doc);
        let node_count = rest.local.len();
        if node_count != hand.rest_globals.len() || rest.skin_joints.len() != hand.skin.follows.len() {
            return Err(RigError::Mismatch("its nodes or skin joints"));
        }
        if rest.skin_joints.iter().any(|&j| j >= node_count) {
            return Err(RigError::Mismatch("a skin joint that is not a node"));
        }
        let skinned = (0..node_count)
            .filter(|&i| doc["nodes"][i].get("skin").is_some() && doc["nodes"][i].get("mesh").is_some())
            .collect();
        // The scene the posed hand is written into: the file's default one, or one of
        // its root nodes when it names none.
        let scene = doc.get("scene").and_then(Value::as_u64).unwrap_or(0) as usize;
        if !doc
            .get("scenes")
            .and_then(|s| s.get(scene))
            .is_some_and(Value::is_object)
        {
            let roots: Vec<usize> = (0..node_count).filter(|&i| rest.parent[i].is_none()).collect();
            doc["scenes"] = json!([{"nodes": roots}]);
            doc["scene"] = json!(0);
        }
        Ok(RigScene {
            hand,
            up_z,
            doc,
            bin,
            rest,
            skinned,
            positions: object.positions.iter().flat_map(|p| p.to_array()).collect(),
            normals: vertex_normals(object).iter().flat_map(|n| n.to_array()).collect(),
            indices: object.triangles.iter().flatten().copied().collect(),
        })
    }

    /// The glTF (`.glb`) of the hand posed on the object by the grasp `name`: see the
    /// module notes.
    /// Adds the object, in the object's frame (the scene's), grey, as a root of scene
    /// `scene`; for a Z-up file, one root turning the rest.
    fn add_object(&self, doc: &mut Value, bin: &mut Vec<u8>, scene: usize) {
        let skinned = &self.skinned;
        let p = accessor(doc, bin, &self.positions, "VEC3", Some(34962), true);
        let nrm = accessor(doc, bin, &self.normals, "VEC3", Some(34962), false);
        let indices = &self.indices;
        let iv = view(doc, bin, bytemuck::cast_slice(indices), Some(34963));
        let ia = push(
            doc,
            "accessors",
            json!({"bufferView": iv, "componentType": 5125, "count": indices.len(), "type": "SCALAR"}),
        );
        let material = push(
            doc,
            "materials",
            json!({"name": "object", "pbrMetallicRoughness": {"baseColorFactor": [0.7, 0.7, 0.72, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.8}}),
        );
        let mesh = push(
            doc,
            "meshes",
            json!({"name": "object", "primitives": [{"attributes": {"POSITION": p, "NORMAL": nrm}, "indices": ia, "material": material}]}),
        );
        let node = push(doc, "nodes", json!({"name": "object", "mesh": mesh}));
        if !doc["scenes"][scene]["nodes"].is_array() {
            doc["scenes"][scene]["nodes"] = json!([]);
        }
        let roots = doc["scenes"][scene]["nodes"].as_array_mut().expect("an array");
        roots.push(json!(node));
        if self.up_z {
            // One root turns the rest, -90 degrees about x (the file's +Z becomes glTF's
            // +Y); skinned meshes stay roots without transforms, placed by their joints.
            let (kept, turned): (Vec<Value>, Vec<Value>) = roots
                .drain(..)
                .partition(|r| r.as_u64().is_some_and(|i| skinned.contains(&(i as usize))));
            *roots = kept;
            let h = std::f32::consts::FRAC_1_SQRT_2;
            let up = push(
                doc,
                "nodes",
                json!({"name": "Z-up to Y-up", "rotation": [-h, 0.0, 0.0, h], "children": turned}),
            );
            doc["scenes"][scene]["nodes"]
                .as_array_mut()
                .expect("an array")
                .insert(0, json!(up));
        }
    }

    pub fn posed(&self, grasp: &Posture, wrist: &WristPose, name: &str) -> Result<Vec<u8>, RigError> {
        let (hand, rest, skinned) = (self.hand, &self.rest, &self.skinned);
        let (mut doc, mut bin) = (self.doc.clone(), self.bin.clone());
        let skin_joints = &rest.skin_joints;
        // The static pose: the grasp, on the nodes that move (the skin's joints and the
        // roots, which carry the placement).
        let posed = rest.posed(hand, grasp, wrist);
        let finite = |ms: &[Mat4]| ms.iter().all(|m| m.is_finite());
        if !finite(&posed) {
            return Err(RigError::NotFinite);
        }
        let parent = &rest.parent;
        for (i, m) in posed.iter().enumerate() {
            if skinned.contains(&i) || !(rest.joint_of[i].is_some() || parent[i].is_none()) {
                continue;
            }
            let (s, r, t) = m.to_scale_rotation_translation();
            let node = &mut doc["nodes"][i];
            if let Some(o) = node.as_object_mut() {
                o.remove("matrix");
            }
            node["translation"] = json!(t.to_array());
            node["rotation"] = json!(r.normalize().to_array());
            node["scale"] = json!(s.to_array());
        }
        // A skinned mesh's node belongs at the scene's root with no transform of its own:
        // glTF applies neither to it (skinning places it), and the validator warns of both.
        let scene = doc.get("scene").and_then(Value::as_u64).unwrap_or(0) as usize;
        for &i in skinned {
            if let Some(p) = parent[i] {
                if let Some(children) = doc["nodes"][p]["children"].as_array_mut() {
                    children.retain(|c| c.as_u64() != Some(i as u64));
                    if children.is_empty() {
                        doc["nodes"][p].as_object_mut().expect("a node").remove("children");
                    }
                }
                if let Some(roots) = doc["scenes"][scene]["nodes"].as_array_mut() {
                    roots.push(json!(i));
                }
            }
            if let Some(o) = doc["nodes"][i].as_object_mut() {
                for k in ["matrix", "translation", "rotation", "scale"] {
                    o.remove(k);
                }
            }
        }
        // The closing: from the file's rest posture to the grasp.
        let times: Vec<f32> = (0..KEYFRAMES)
            .map(|f| SECONDS * f as f32 / (KEYFRAMES - 1) as f32)
            .collect();
        let keys: Vec<Vec<Mat4>> = (0..KEYFRAMES)
            .map(|f| {
                let t = f as f32 / (KEYFRAMES - 1) as f32;
                let p: Posture = std::array::from_fn(|k| hand.rest_posture[k] + t * (grasp[k] - hand.rest_posture[k]));
                rest.posed(hand, &p, wrist)
            })
            .collect();
        if !keys.iter().all(|k| finite(k)) {
            return Err(RigError::NotFinite);
        }
        let input = accessor(&mut doc, &mut bin, &times, "SCALAR", None, true);
        let (mut samplers, mut channels) = (Vec::new(), Vec::new());
        for &n in skin_joints {
            // Each keyframe's quaternion on the same side as the one before, so that
            // tools interpolating componentwise turn the short way too.
            let mut previous = glam::Quat::IDENTITY;
            let rotations: Vec<f32> = keys
                .iter()
                .flat_map(|k| {
                    let mut q = k[n].to_scale_rotation_translation().1.normalize();
                    if q.dot(previous) < 0.0 {
                        q = -q;
                    }
                    previous = q;
                    q.to_array()
                })
                .collect();
            let translations: Vec<f32> = keys
                .iter()
                .flat_map(|k| k[n].to_scale_rotation_translation().2.to_array())
                .collect();
            for (path, values, kind) in [("rotation", rotations, "VEC4"), ("translation", translations, "VEC3")] {
                let output = accessor(&mut doc, &mut bin, &values, kind, None, false);
                samplers.push(json!({"input": input, "output": output, "interpolation": "LINEAR"}));
                channels.push(json!({"sampler": samplers.len() - 1, "target": {"node": n, "path": path}}));
            }
        }
        push(
            &mut doc,
            "animations",
            json!({"name": format!("{name} close"), "samplers": samplers, "channels": channels}),
        );
        self.add_object(&mut doc, &mut bin, scene);
        if doc["buffers"].get(0).is_none() {
            doc["buffers"] = json!([{}]);
        }
        doc["buffers"][0]["byteLength"] = json!(bin.len());
        Ok(super::gltf::container(&doc, &bin))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A `.gltf` of two buffers (a file beside it and a data URI) and two images (a
    /// file and a data URI) becomes one document over one buffer: every view moved
    /// to where its bytes now lie, every image a view with its media type.
    #[test]
    fn a_gltf_with_its_resources_beside_it_becomes_one_buffer() {
        let dir = std::env::temp_dir().join(format!("graspforge-rig-self-contained-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join("a b.bin"), [1u8, 2, 3, 4, 5, 6]).unwrap();
        std::fs::write(dir.join("skin.png"), b"\x89PNG fake").unwrap();
        let doc = json!({
            "asset": {"version": "2.0"},
            "buffers": [
                {"uri": "a%20b.bin", "byteLength": 5},
                {"uri": format!("data:application/octet-stream;base64,{}", base64::encode([9u8, 8, 7])), "byteLength": 3}
            ],
            "bufferViews": [
                {"buffer": 0, "byteOffset": 1, "byteLength": 4},
                {"buffer": 1, "byteLength": 3}
            ],
            "images": [
                {"uri": "skin.png"},
                {"uri": format!("data:image/jpeg;base64,{}", base64::encode(b"jpeg!"))}
            ]
        });
        let (out, bin) = self_contained(&serde_json::to_vec(&doc).unwrap(), &dir).unwrap();
        assert_eq!(out["buffers"], json!([{"byteLength": bin.len()}]));
        let bytes_of = |v: &Value| {
            assert_eq!(v["buffer"], 0);
            let at = v["byteOffset"].as_u64().unwrap() as usize;
            bin[at..at + v["byteLength"].as_u64().unwrap() as usize].to_vec()
        };
        assert_eq!(bytes_of(&out["bufferViews"][0]), [2, 3, 4, 5]);
        assert_eq!(bytes_of(&out["bufferViews"][1]), [9, 8, 7]);
        for (i, (data, mime)) in [(&b"\x89PNG fake"[..], "image/png"), (&b"jpeg!"[..], "image/jpeg")]
            .into_iter()
            .enumerate()
        {
            let image = &out["images"][i];
            assert!(image.get("uri").is_none());
            assert_eq!(image["mimeType"], mime);
            let view = &out["bufferViews"][image["bufferView"].as_u64().unwrap() as usize];
            assert_eq!(bytes_of(view), data);
        }
        // An image that cannot be read keeps its reference (the hand was read without it).
        let doc = json!({"asset": {"version": "2.0"}, "images": [{"uri": "gone.png"}]});
        let (out, _) = self_contained(&serde_json::to_vec(&doc).unwrap(), &dir).unwrap();
        assert_eq!(out["images"][0]["uri"], "gone.png");
        // What cannot be embedded is refused, with its reason.
        for (buffers, why) in [
            (json!([{"uri": "missing.bin", "byteLength": 1}]), "missing.bin"),
            (
                json!([{"uri": "a%20b.bin", "byteLength": 64}]),
                "fewer than its 64 bytes",
            ),
            (
                json!([{"uri": "https://example.invalid/x.bin", "byteLength": 1}]),
                "not a file beside it",
            ),
            (json!([{"uri": "/etc/passwd", "byteLength": 1}]), "not a file beside it"),
            (
                json!([{"uri": "data:application/octet-stream,abc", "byteLength": 1}]),
                "not base64",
            ),
        ] {
            let doc = json!({"asset": {"version": "2.0"}, "buffers": buffers});
            let e = self_contained(&serde_json::to_vec(&doc).unwrap(), &dir)
                .unwrap_err()
                .to_string();
            assert!(e.contains(why), "{e}");
        }
        let doc = json!({"asset": {"version": "2.0"}, "buffers": [], "bufferViews": [5]});
        let e = self_contained(&serde_json::to_vec(&doc).unwrap(), &dir)
            .unwrap_err()
            .to_string();
        assert!(e.contains("not an object"), "{e}");
        assert!(
            self_contained(b"[1, 2]", &dir)
                .unwrap_err()
                .to_string()
                .contains("not an object")
        );
        let _ = std::fs::remove_dir_all(&dir);
    }
}
