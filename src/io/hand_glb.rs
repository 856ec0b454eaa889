//! A hand of its own (the default hand, or a hand file's) written as a rigged glTF
//! hand: a skeleton with the WebXR joint names, flat, and its collision geometry drawn
//! ([`crate::hand::shape`]) as a skin, each capsule bound wholly to its segment's joint
//! and the palm's slab to the wrist. Any tool that poses a skinned mesh (Blender, a
//! game engine, graspforge's own `--hand` for glTF hands) shows what the hand itself
//! is, at every posture: a segment's skinning matrix is its joint's rigid motion, so
//! the skin posed at a posture is the drawn hand of that posture.
//!
//! ```
//! use graspforge::hand::Hand;
//! let glb = graspforge::io::hand_glb::rigged_hand(&Hand::default_right());
//! let (doc, _, _) = gltf::import_slice(&glb).unwrap();
//! assert_eq!(doc.skins().next().unwrap().joints().count(), 21);
//! ```

use glam::{Mat4, Vec3};

use crate::hand::gltf_hand::{WEBXR_JOINTS, WEBXR_TIPS};
use crate::hand::shape::drawn_hand;
use crate::hand::{Hand, JOINT_COUNT};

/// The bytes of a `.glb` of `hand`, rigged (see the module notes). Node 0 is the
/// wrist (the hand frame); nodes 1..=15 the posture joints in posture order, named
/// as [`WEBXR_JOINTS`]; 16..=20 the tips; 21 the skinned mesh.
pub fn rigged_hand(hand: &Hand) -> Vec<u8> {
    let pose = hand.forward(&[0.0; crate::hand::POSTURE_LEN]);
    // Each digit's chain: the wrist, then its three joints, then its tip.
    let rest = |node: usize| match node {
        0 => Vec3::ZERO,
        1..=15 => pose.positions[node - 1],
        _ => pose.tips[node - 16],
    };
    let parent = |node: usize| match node {
        1..=15 if (node - 1) % 3 == 0 => 0,
        1..=15 => node - 1,
        _ => 3 * (node - 16) + 3,
    };
    let mut nodes = vec![serde_json::json!({"name": "wrist", "children": []})];
    for node in 1..=20 {
        let name = if node <= JOINT_COUNT {
            WEBXR_JOINTS[node - 1]
        } else {
            WEBXR_TIPS[node - 16]
        };
        let local = rest(node) - rest(parent(node));
        nodes.push(serde_json::json!({"name": name, "translation": local.to_array()}));
    }
    for node in 1..=20 {
        let p = parent(node);
        let children = nodes[p]
            .as_object_mut()
            .expect("a node is an object")
            .entry("children")
            .or_insert_with(|| serde_json::json!([]));
        children.as_array_mut().expect("children are a list").push(node.into());
    }
    // The palm bound to the wrist (skin joint 0), each capsule to its joint.
    let (skin, bound) = drawn_hand(hand, &pose);
    let mut bin = Vec::new();
    let mut views = Vec::new();
    let mut accessors = Vec::new();
    let mut push = |bytes: &[u8], target: Option<u32>, accessor: serde_json::Value| {
        while bin.len() % 4 != 0 {
            bin.push(0);
        }
        let mut view = serde_json::json!({"buffer": 0, "byteOffset": bin.len(), "byteLength": bytes.len()});
        if let Some(t) = target {
            view["target"] = t.into();
        }
        bin.extend_from_slice(bytes);
        views.push(view);
        let mut a = accessor;
        a["bufferView"] = (views.len() - 1).into();
        accessors.push(a);
        accessors.len() - 1
    };
    let lo = skin.positions.iter().fold(Vec3::splat(f32::INFINITY), |m, p| m.min(*p));
    let hi = skin
        .positions
        .iter()
        .fold(Vec3::splat(f32::NEG_INFINITY), |m, p| m.max(*p));
    let n = skin.positions.len();
    let flat = |v: &[Vec3]| -> Vec<f32> { v.iter().flat_map(|p| p.to_array()).collect() };
    let position = push(
        bytemuck::cast_slice(&flat(&skin.positions)),
        Some(34962),
        serde_json::json!({"componentType": 5126, "count": n, "type": "VEC3", "min": lo.to_array(), "max": hi.to_array()}),
    );
    let normal = push(
        bytemuck::cast_slice(&flat(&skin.normals)),
        Some(34962),
        serde_json::json!({"componentType": 5126, "count": n, "type": "VEC3"}),
    );
    let joints: Vec<u16> = bound.iter().flat_map(|&j| [j, 0, 0, 0]).collect();
    let joints = push(
        bytemuck::cast_slice(&joints),
        Some(34962),
        serde_json::json!({"componentType": 5123, "count": n, "type": "VEC4"}),
    );
    let weights: Vec<f32> = bound.iter().flat_map(|_| [1.0f32, 0.0, 0.0, 0.0]).collect();
    let weights = push(
        bytemuck::cast_slice(&weights),
        Some(34962),
        serde_json::json!({"componentType": 5126, "count": n, "type": "VEC4"}),
    );
    let indices: Vec<u32> = skin.triangles.iter().flatten().copied().collect();
    let indices = push(
        bytemuck::cast_slice(&indices),
        Some(34963),
        serde_json::json!({"componentType": 5125, "count": indices.len(), "type": "SCALAR"}),
    );
    // The bind pose is the flat hand: each joint's inverse bind matrix undoes its
    // rest translation (no joint turns at rest).
    let ibm: Vec<f32> = (0..=20)
        .flat_map(|node| Mat4::from_translation(-rest(node)).to_cols_array())
        .collect();
    let ibm = push(
        bytemuck::cast_slice(&ibm),
        None,
        serde_json::json!({"componentType": 5126, "count": 21, "type": "MAT4"}),
    );
    nodes.push(serde_json::json!({"name": format!("{} skin", hand.id), "mesh": 0, "skin": 0}));
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let json = serde_json::json!({
        "asset": {"version": "2.0", "generator": format!("graspforge {}", crate::PROGRAM_VERSION)},
        "scene": 0,
        "scenes": [{"name": hand.id, "nodes": [0, 21]}],
        "nodes": nodes,
        "skins": [{"name": hand.id, "joints": (0..=20).collect::<Vec<_>>(), "inverseBindMatrices": ibm, "skeleton": 0}],
        "meshes": [{"name": format!("{} skin", hand.id), "primitives": [{
            "attributes": {"POSITION": position, "NORMAL": normal, "JOINTS_0": joints, "WEIGHTS_0": weights},
            "indices": indices, "material": 0}]}],
        "materials": [{"name": "skin", "pbrMetallicRoughness": {"baseColorFactor": [0.87, 0.66, 0.53, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.6}}],
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": bin.len()}],
    });
    super::gltf::container(&json, &bin)
}
