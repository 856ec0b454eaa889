//! glTF 2.0 binary (.glb) scenes: the object and a posed hand per grasp, in metres,
//! both as triangle meshes with normals, and the hand's sensors as empty nodes (their
//! centre the node's translation; name, group and radius in its `extras`), so that
//! other tools can check contacts. The object keeps its file's frame (glTF's +Y is up
//! in a viewer; `up_z` turns a Z-up object upright).

use std::path::Path;

use glam::Vec3;

use crate::mesh::{DisplayMesh, Mesh, vertex_normals};

#[derive(Clone)]
struct Builder {
    /// Where `bin` starts in the file's buffer (after another builder's bytes).
    base: usize,
    bin: Vec<u8>,
    views: Vec<serde_json::Value>,
    accessors: Vec<serde_json::Value>,
    meshes: Vec<serde_json::Value>,
}

impl Builder {
    fn push(&mut self, bytes: &[u8], target: u32) -> usize {
        while (self.base + self.bin.len()) % 4 != 0 {
            self.bin.push(0);
        }
        let offset = self.base + self.bin.len();
        self.bin.extend_from_slice(bytes);
        self.views
            .push(serde_json::json!({"buffer": 0, "byteOffset": offset, "byteLength": bytes.len(), "target": target}));
        self.views.len() - 1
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

    fn mesh(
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

/// The object of a set of scenes, encoded once (positions, vertex normals,
/// triangles): every scene of an object's grasps shares it.
#[derive(Clone)]
pub struct SceneObject(Builder);

impl SceneObject {
    pub fn new(object: &Mesh) -> SceneObject {
        let mut b = Builder {
            base: 0,
            bin: Vec::new(),
            views: Vec::new(),
            accessors: Vec::new(),
            meshes: Vec::new(),
        };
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
    let (json, bin) = scene(object, hands, sensors, up_z);
    container_parts(&json, &[&object.0.bin, &bin]).concat()
}

/// One scene's JSON and the bytes that follow the object's in its buffer: the
/// object's own are `object`'s, shared by every scene of it.
fn scene(
    object: &SceneObject,
    hands: &[DisplayMesh],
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
    for (k, h) in hands.iter().enumerate() {
        let m = b.mesh(&format!("hand {}", k + 1), &h.positions, &h.normals, &h.triangles, 1);
        nodes.push(serde_json::json!({"name": format!("hand {}", k + 1), "mesh": m}));
        children.push(nodes.len() - 1);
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
        // -90 degrees about x: the file's +Z becomes glTF's +Y.
        let h = std::f32::consts::FRAC_1_SQRT_2;
        root["rotation"] = serde_json::json!([-h, 0.0, 0.0, h]);
    }
    nodes.push(root);
    while (b.base + b.bin.len()) % 4 != 0 {
        b.bin.push(0);
    }
    let json = serde_json::json!({
        "asset": {"version": "2.0", "generator": format!("graspforge {}", crate::PROGRAM_VERSION)},
        "scene": 0,
        "scenes": [{"nodes": [nodes.len() - 1]}],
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
    (json, b.bin)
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
    sensors: &[SensorMark],
    up_z: bool,
) -> anyhow::Result<()> {
    // The object's bytes go to the file from the shared encoding, not copied into
    // each scene's (a fresh copy of a large object per scene cost more than writing it).
    let (json, bin) = scene(object, hands, sensors, up_z);
    let parts = container_parts(&json, &[&object.0.bin, &bin]);
    let parts: Vec<&[u8]> = parts.iter().map(|p| p.as_ref()).collect();
    super::atomic::write_parts_atomically(path, &parts)
}
