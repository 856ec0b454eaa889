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
    let mut b = super::gltf::Builder::default();
    let mesh = b.mesh(
        &format!("{} skin", hand.id),
        &skin.positions,
        &skin.normals,
        &skin.triangles,
        0,
    );
    b.rigid_skin(mesh, &bound);
    // The bind pose is the flat hand: each joint's inverse bind matrix undoes its
    // rest translation (no joint turns at rest).
    let ibm: Vec<f32> = (0..=20)
        .flat_map(|node| Mat4::from_translation(-rest(node)).to_cols_array())
        .collect();
    let ibm = b.accessor(
        bytemuck::cast_slice(&ibm),
        0,
        serde_json::json!({"componentType": 5126, "count": 21, "type": "MAT4"}),
    );
    nodes.push(serde_json::json!({"name": format!("{} skin", hand.id), "mesh": mesh, "skin": 0}));
    while b.bin.len() % 4 != 0 {
        b.bin.push(0);
    }
    let json = serde_json::json!({
        "asset": {"version": "2.0", "generator": format!("graspforge {}", crate::PROGRAM_VERSION)},
        "scene": 0,
        "scenes": [{"name": hand.id, "nodes": [0, 21]}],
        "nodes": nodes,
        "skins": [{"name": hand.id, "joints": (0..=20).collect::<Vec<_>>(), "inverseBindMatrices": ibm, "skeleton": 0}],
        "meshes": b.meshes,
        "materials": [{"name": "skin", "pbrMetallicRoughness": {"baseColorFactor": [0.87, 0.66, 0.53, 1.0], "metallicFactor": 0.0, "roughnessFactor": 0.6}}],
        "accessors": b.accessors,
        "bufferViews": b.views,
        "buffers": [{"byteLength": b.bin.len()}],
    });
    super::gltf::container(&json, &b.bin)
}
