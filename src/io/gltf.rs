//! glTF 2.0 binary (.glb) scenes: the object and a posed hand per grasp, in metres,
//! both as triangle meshes with normals, and the hand's sensors as empty nodes (their
//! centre the node's translation; name, group and radius in its `extras`), so that
//! other tools can check contacts. The object keeps its file's frame (glTF's +Y is up
//! in a viewer; `up_z` turns a Z-up object upright).

use std::path::Path;

use glam::Vec3;

use crate::mesh::{DisplayMesh, Mesh, vertex_normals};

/// A glTF file's binary buffer, buffer views, accessors and meshes as they are
/// added (also [`super::hand_glb`]'s).
#[derive(Clone, Default)]
pub(crate) struct Builder {
    /// Where `bin` starts in the file's buffer (after another builder's bytes).
    base: usize,
    pub(crate) bin: Vec<u8>,
    pub(crate) views: Vec<serde_json::Value>,
    pub(crate) accessors: Vec<serde_json::Value>,
    pub(crate) meshes: Vec<serde_json::Value>,
}

impl Builder {
    /// Binds mesh `mesh`'s vertices wholly, each to one joint (`part`, a skin joint
    /// index per vertex): its JOINTS_0 and WEIGHTS_0.
    pub(crate) fn rigid_skin(&mut self, mesh: usize, part: &[u16]) {
        let n = part.len();
        let joints: Vec<u16> = part.iter().flat_map(|&j| [j, 0, 0, 0]).collect();
        let joints = self.accessor(
            bytemuck::cast_slice(&joints),
            34962,
            serde_json::json!({"componentType": 5123, "count": n, "type": "VEC4"}),
        );
        let weights: Vec<f32> = part.iter().flat_map(|_| [1.0f32, 0.0, 0.0, 0.0]).collect();
        let weights = self.accessor(
            bytemuck::cast_slice(&weights),
            34962,
            serde_json::json!({"componentType": 5126, "count": n, "type": "VEC4"}),
        );
        let attributes = &mut self.meshes[mesh]["primitives"][0]["attributes"];
        attributes["JOINTS_0"] = joints.into();
        attributes["WEIGHTS_0"] = weights.into();
    }

    fn push(&mut self, bytes: &[u8], target: u32) -> usize {
        while (self.base + self.bin.len()) % 4 != 0 {
            self.bin.push(0);
        }
        let offset = self.base + self.bin.len();
        self.bin.extend_from_slice(bytes);
        let mut view = serde_json::json!({"buffer": 0, "byteOffset": offset, "byteLength": bytes.len()});
        if target != 0 {
            view["target"] = target.into();
        }
        self.views.push(view);
        self.views.len() - 1
    }

    /// An accessor of `bytes` (`target` 0: none, as animation data and inverse bind
    /// matrices have) described by `accessor` (component type, count, type, ...).
    pub(crate) fn accessor(&mut self, bytes: &[u8], target: u32, mut accessor: serde_json::Value) -> usize {
        accessor["bufferView"] = self.push(bytes, target).into();
        self.accessors.push(accessor);
        self.accessors.len() - 1
    }

    fn vec3s(&mut self, v: &[Vec3], with_bounds: bool) -> usize {
        let flat: Vec<f32> = v.iter().flat_map(|p| p.to_array()).collect();
        let view = self.push(bytemuck::cast_slice(&flat), 34962);
        let mut a = serde_json::json!({"bufferView": view, "componentType": 5126, "count": v.len(), "type": "VEC3"});
        if with_bounds {
            let lo = v.iter().fold(Vec3::splat(f32::INFINITY), |m, p| m.min(*p));
            let hi = v.iter().fold(Vec3::splat(f32::NEG_INFINITY), |m, p| m.max(*p));
            a["min"] = serde_json::json!(lo.to_array());
            a["max"] = serde_json::json!(hi.to_array());
        }
        self.accessors.push(a);
        self.accessors.len() - 1
    }

    pub(crate) fn mesh(
        &mut self,
        name: &str,
        positions: &[Vec3],
        normals: &[Vec3],
        triangles: &[[u32; 3]],
        material: usize,
    ) -> usize {
        let p = self.vec3s(positions, true);
        let n = self.vec3s(normals, false);
        let flat: Vec<u32> = triangles.iter().flatten().copied().collect();
        let view = self.push(bytemuck::cast_slice(&flat), 34963);
        self.accessors.push(
            serde_json::json!({"bufferView": view, "componentType": 5125, "count": flat.len(), "type": "SCALAR"}),
        );
        let i = self.accessors.len() - 1;
        self.meshes.push(serde_json::json!({
            "name": name,
            "primitives": [{"attributes": {"POSITION": p, "NORMAL": n}, "indices": i, "material": material}]
        }));
        self.meshes.len() - 1
    }
}

/// A hand's sensor in a scene: where it is (object frame), its size and group.
#[derive(Clone, Debug, PartialEq)]
pub struct SensorMark {
    pub name: String,
    pub group: crate::hand::Group,
    pub center: Vec3,
    pub radius: f32,
}

impl SensorMark {
    /// The sensors of a posed hand.
    pub fn of(
        hand: &crate::hand::Hand,
        posture: &crate::hand::Posture,
        wrist: &crate::hand::WristPose,
    ) -> Vec<SensorMark> {
        hand.sensors
            .iter()
            .zip(hand.sensor_centers(posture, wrist))
            .map(|(s, c)| SensorMark {
                name: s.name.clone(),
                group: s.group,
                center: c,
                radius: s.radius,
            })
            .collect()
    }
}

/// Keyframes of a scene's closing animation (the default hand's and a rig's), and
/// its length in seconds.
pub const KEYFRAMES: usize = 16;
pub const SECONDS: f32 = 0.5;

/// A hand's closing in a scene: the drawn hand skinned to its parts (0 the palm, j + 1
/// joint j's segment), each part's placement in the object's frame at each key, from
/// the flat hand (zero posture) to the grasp in [`SECONDS`], the wrist
/// still. The last key is the grasp: the parts' nodes rest there and each inverse
/// bind matrix undoes it, so the skin at rest is the drawn posed hand itself, vertex
/// for vertex, and a viewer that plays the animation closes the hand onto the grasp.
pub struct Closing {
    pub part: Vec<u16>,
    pub names: Vec<String>,
    pub keys: Vec<Vec<glam::Mat4>>,
}

impl Closing {
    /// The posed hand (object frame) and its closing.
    pub fn of(
        hand: &crate::hand::Hand,
        posture: &crate::hand::Posture,
        wrist: &crate::hand::WristPose,
    ) -> (DisplayMesh, Closing) {
        use glam::Mat4;
        let w = Mat4::from(wrist.matrix());
        let (mut mesh, part) = crate::hand::shape::drawn_hand(hand, &hand.forward(posture));
        for p in &mut mesh.positions {
            *p = w.transform_point3(*p);
        }
        for n in &mut mesh.normals {
            *n = w.transform_vector3(*n).normalize_or_zero();
        }
        let n = KEYFRAMES;
        let keys =
            (0..n)
                .map(|k| {
                    let t = k as f32 / (n - 1) as f32;
                    let p: crate::hand::Posture = std::array::from_fn(|i| t * posture[i]);
                    let pose = hand.forward(&p);
                    std::iter::once(w)
                        .chain((0..crate::hand::JOINT_COUNT).map(|j| {
                            w * Mat4::from_translation(pose.positions[j]) * Mat4::from_mat3(pose.rotations[j])
                        }))
                        .collect()
                })
                .collect();
        let names = std::iter::once("palm".to_string())
            .chain(hand.joints.iter().map(|j| j.name.to_string()))
            .collect();
        (mesh, Closing { part, names, keys })
    }
}

/// The object of a set of scenes, encoded once (positions, vertex normals,
/// triangles): every scene of an object's grasps shares it.
#[derive(Clone)]
pub struct SceneObject(Builder);

impl SceneObject {
    pub fn new(object: &Mesh) -> SceneObject {
        let mut b = Builder::default();
        b.mesh(
            "object",
            &object.positions,
            &vertex_normals(object),
            &object.triangles,
            0,
        );
        SceneObject(b)
    }
}

/// The .glb bytes of one scene: the object, the hands and their sensors.
pub fn glb(object: &SceneObject, hands: &[DisplayMesh], sensors: &[SensorMark], up_z: bool) -> Vec<u8> {
    let (json, bin) = scene(object, hands, None, sensors, up_z);
    container_parts(&json, &[&object.0.bin, &bin]).concat()
}

/// One scene's JSON and the bytes that follow the object's in its buffer: the
/// object's own are `object`'s, shared by every scene of it.
fn scene(
    object: &SceneObject,
    hands: &[DisplayMesh],
    closing: Option<&Closing>,
    sensors: &[SensorMark],
    up_z: bool,
) -> (serde_json::Value, Vec<u8>) {
    let mut b = Builder {
        base: object.0.bin.len(),
        bin: Vec::new(),
        views: object.0.views.clone(),
        accessors: object.0.accessors.clone(),
        meshes: object.0.meshes.clone(),
    };
    let object_mesh = 0;
    let mut children = vec![0usize];
    let mut nodes = vec![serde_json::json!({"name": "object", "mesh": object_mesh})];
    let mut roots = Vec::new();
    let mut extra = serde_json::Map::new();
    // -90 degrees about x: the file's +Z becomes glTF's +Y.
    let h = std::f32::consts::FRAC_1_SQRT_2;
    let up = glam::Mat4::from_quat(if up_z {
        glam::Quat::from_xyzw(-h, 0.0, 0.0, h)
    } else {
        glam::Quat::IDENTITY
    });
    for (k, hand) in hands.iter().enumerate() {
        let name = format!("hand {}", k + 1);
        match closing.filter(|_| k == 0) {
            // A skinned mesh's node stays at the scene's root, out of the turn the
            // root node gives the rest: its mesh is turned itself, so that read with
            // or without its skin it is where the grasp is.
            Some(c) => {
                let turn =
                    |v: &[Vec3], f: fn(&glam::Mat4, Vec3) -> Vec3| v.iter().map(|p| f(&up, *p)).collect::<Vec<_>>();
                let positions = turn(&hand.positions, glam::Mat4::transform_point3);
                let normals = turn(&hand.normals, glam::Mat4::transform_vector3);
                let m = b.mesh(&name, &positions, &normals, &hand.triangles, 1);
                nodes.push(serde_json::json!({"name": name, "mesh": m}));
                roots.push(nodes.len() - 1);
                let mesh_node = nodes.len() - 1;
                extra = animate(&mut b, &mut nodes, &mut children, mesh_node, c, &up);
            }
            None => {
                let m = b.mesh(&name, &hand.positions, &hand.normals, &hand.triangles, 1);
                nodes.push(serde_json::json!({"name": name, "mesh": m}));
                children.push(nodes.len() - 1);
            }
        }
    }
    for s in sensors {
        nodes.push(serde_json::json!({
            "name": format!("sensor {}", s.name),
            "translation": s.center.to_array(),
            "extras": {"graspforge_sensor": {"name": s.name, "group": s.group, "radius_m": s.radius}},
        }));
        children.push(nodes.len() - 1);
    }
    let mut root = serde_json::json!({"name": "grasp", "children": children});
    if up_z {
        root["rotation"] = serde_json::json!([-h, 0.0, 0.0, h]);
    }
    nodes.push(root);
    roots.insert(0, nodes.len() - 1);
    while (b.base + b.bin.len()) % 4 != 0 {
        b.bin.push(0);
    }
    let mut json = serde_json::json!({
        "asset": {"version": "2.0", "generator": format!("graspforge {}", crate::PROGRAM_VERSION)},
        "scene": 0,
        "scenes": [{"nodes": roots}],
        "nodes": nodes,
        "meshes": b.meshes,
        "materials": [
            {"name": "object", "pbrMetallicRoughness": {"baseColorFactor": [0.72, 0.72, 0.75, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.7}},
            {"name": "skin", "pbrMetallicRoughness": {"baseColorFactor": [0.87, 0.66, 0.53, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.6}}
        ],
        "accessors": b.accessors,
        "bufferViews": b.views,
        "buffers": [{"byteLength": b.base + b.bin.len()}],
    });
    json.as_object_mut().expect("an object").extend(extra);
    (json, b.bin)
}

/// Skins the hand mesh of node `mesh_node` to a node per part (added to `nodes`
/// under the scene's root, `children`) and animates them over `c`'s keys; the
/// document's `skins` and `animations`.
fn animate(
    b: &mut Builder,
    nodes: &mut Vec<serde_json::Value>,
    children: &mut Vec<usize>,
    mesh_node: usize,
    c: &Closing,
    up: &glam::Mat4,
) -> serde_json::Map<String, serde_json::Value> {
    let mesh = nodes[mesh_node]["mesh"].as_u64().expect("a mesh") as usize;
    b.rigid_skin(mesh, &c.part);
    let grasp = c.keys.last().expect("a closing has keys");
    let first = nodes.len();
    for (name, m) in c.names.iter().zip(grasp) {
        let (_, r, t) = m.to_scale_rotation_translation();
        nodes.push(serde_json::json!({"name": format!("hand 1 {name}"), "rotation": r.normalize().to_array(), "translation": t.to_array()}));
        children.push(nodes.len() - 1);
    }
    let parts = c.names.len();
    nodes[mesh_node]["skin"] = 0.into();
    // Each undoes its part's place at the grasp under the root's turn (the mesh is
    // turned already); an affine inverse: the last row exactly (0, 0, 0, 1).
    let ibm: Vec<f32> = grasp
        .iter()
        .flat_map(|m| glam::Mat4::from(glam::Affine3A::from_mat4(*up * *m).inverse()).to_cols_array())
        .collect();
    let ibm = b.accessor(
        bytemuck::cast_slice(&ibm),
        0,
        serde_json::json!({"componentType": 5126, "count": parts, "type": "MAT4"}),
    );
    let last = c.keys.len() - 1;
    let times: Vec<f32> = (0..c.keys.len())
        .map(|k| SECONDS * k as f32 / last.max(1) as f32)
        .collect();
    let input = b.accessor(
        bytemuck::cast_slice(&times),
        0,
        serde_json::json!({"componentType": 5126, "count": times.len(), "type": "SCALAR", "min": [0.0], "max": [SECONDS]}),
    );
    let (mut samplers, mut channels) = (Vec::new(), Vec::new());
    for s in 0..parts {
        let mut previous = glam::Quat::IDENTITY;
        let (mut rotations, mut translations) = (Vec::new(), Vec::new());
        for key in &c.keys {
            let (_, mut q, t) = key[s].to_scale_rotation_translation();
            q = q.normalize();
            // Each key's quaternion on the side of the one before: the short way round.
            if q.dot(previous) < 0.0 {
                q = -q;
            }
            previous = q;
            rotations.extend(q.to_array());
            translations.extend(t.to_array());
        }
        for (path, data, kind) in [("rotation", rotations, "VEC4"), ("translation", translations, "VEC3")] {
            let output = b.accessor(
                bytemuck::cast_slice(&data),
                0,
                serde_json::json!({"componentType": 5126, "count": c.keys.len(), "type": kind}),
            );
            samplers.push(serde_json::json!({"input": input, "output": output, "interpolation": "LINEAR"}));
            channels
                .push(serde_json::json!({"sampler": samplers.len() - 1, "target": {"node": first + s, "path": path}}));
        }
    }
    let mut extra = serde_json::Map::new();
    extra.insert(
        "skins".into(),
        // Said for viewers (the report's): without its skin, the mesh is the grasp.
        serde_json::json!([{"name": "hand 1", "joints": (first..first + parts).collect::<Vec<_>>(), "inverseBindMatrices": ibm,
            "extras": {"graspforge_rest_is_the_grasp": true}}]),
    );
    extra.insert(
        "animations".into(),
        serde_json::json!([{"name": "hand 1 close", "samplers": samplers, "channels": channels}]),
    );
    extra
}

/// A binary glTF file: the header, the JSON chunk (padded with spaces) and the BIN
/// chunk (padded with zeros).
pub(crate) fn container(json: &serde_json::Value, bin: &[u8]) -> Vec<u8> {
    container_parts(json, &[bin]).concat()
}

/// [`container`] as the parts to write in turn: everything up to the BIN chunk's
/// data, `bin`'s parts themselves (not copied), and the padding.
fn container_parts<'a>(json: &serde_json::Value, bin: &[&'a [u8]]) -> Vec<std::borrow::Cow<'a, [u8]>> {
    use std::borrow::Cow;
    let mut text = serde_json::to_vec(json).expect("a JSON value serializes");
    while text.len() % 4 != 0 {
        text.push(b' ');
    }
    let bin_len: usize = bin.iter().map(|b| b.len()).sum();
    let pad = (4 - bin_len % 4) % 4;
    let total = 12 + 8 + text.len() + 8 + bin_len + pad;
    let mut head = Vec::with_capacity(28 + text.len());
    head.extend_from_slice(b"glTF");
    head.extend_from_slice(&2u32.to_le_bytes());
    head.extend_from_slice(&(total as u32).to_le_bytes());
    head.extend_from_slice(&(text.len() as u32).to_le_bytes());
    head.extend_from_slice(b"JSON");
    head.extend_from_slice(&text);
    head.extend_from_slice(&((bin_len + pad) as u32).to_le_bytes());
    head.extend_from_slice(b"BIN\0");
    let mut parts = vec![Cow::Owned(head)];
    parts.extend(bin.iter().map(|b| Cow::Borrowed(*b)));
    parts.push(Cow::Owned(vec![0u8; pad]));
    parts
}

/// Writes a .glb atomically.
pub fn write_glb(
    path: &Path,
    object: &SceneObject,
    hands: &[DisplayMesh],
    closing: Option<&Closing>,
    sensors: &[SensorMark],
    up_z: bool,
) -> anyhow::Result<()> {
    // The object's bytes go to the file from the shared encoding, not copied into
    // each scene's (a fresh copy of a large object per scene cost more than writing it).
    let (json, bin) = scene(object, hands, closing, sensors, up_z);
    let parts = container_parts(&json, &[&object.0.bin, &bin]);
    let parts: Vec<&[u8]> = parts.iter().map(|p| p.as_ref()).collect();
    super::atomic::write_parts_atomically(path, &parts)
}
