//! The rigged scenes in a real client: Blender's own glTF importer (Debian's
//! `blender`, headless, installed by `.ci/install-deps`) finds the object, the hand's
//! armature and skinned mesh, and the closing action, and the animated hand ends
//! nearer the object than it starts. The scene is the hardest one to write: the rig
//! given as a `.gltf` with its buffer beside it, exported `--up-z`. Fails, not skips,
//! without Blender.

use crate::common;
use common::{bin, shared, tempdir};

#[test]
fn blender_imports_a_rigged_scene_with_its_armature_and_closing_action() {
    let dir = tempdir("blender");
    let out = bin()
        .arg("synth")
        .arg(shared("meshes/ycb/mustard_bottle.obj"))
        .args([
            "--grasps",
            "1",
            "--budget",
            "200",
            "--backend",
            "cpu",
            "--no-thumbnails",
        ])
        .args(["--require", "sound", "--keep-unsound", "--no-scenes", "--hand"])
        .arg(common::gltf_copy_of(
            &shared("hands/webxr-generic-hand/right.glb"),
            &dir.join("hand"),
        ))
        .arg("-o")
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let out = bin()
        .args(["export", "--up-z", "-o"])
        .arg(dir.join("z-up"))
        .arg(dir.join("grasps.jsonl"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let b = std::process::Command::new("blender")
        .args([
            "-b",
            "--factory-startup",
            "--python",
            "tests/tools/blender_import.py",
            "--",
        ])
        .arg(dir.join("z-up/grasp-0001.glb"))
        .output()
        .unwrap_or_else(|e| panic!("Blender is needed (.ci/install-deps installs it): {e}"));
    let r = common::result_line("Blender", &b);
    let objects: Vec<(String, String)> = serde_json::from_value(r["objects"].clone()).unwrap();
    let has = |name: &str, kind: &str| objects.iter().any(|(n, k)| n == name && k == kind);
    assert!(has("object", "MESH"), "{r}");
    assert!(objects.iter().any(|(_, k)| k == "ARMATURE"), "{r}");
    assert!(has("r_handMeshNode", "MESH"), "the hand's own skinned mesh: {r}");
    let actions: Vec<String> = serde_json::from_value(r["actions"].clone()).unwrap();
    assert!(actions.iter().any(|a| a.starts_with("grasp-0001 close")), "{r}");
    assert_eq!(r["animated"], true, "{r}");
    let frames = r["frames"].as_array().unwrap();
    let gap = |f: &serde_json::Value| r["gap_mm"][f.to_string()].as_array().unwrap().clone();
    let (start, end) = (gap(&frames[0]), gap(&frames[1]));
    // Closing brings the hand onto the object: nearer on average, touching at the end.
    assert!(end[1].as_f64().unwrap() < start[1].as_f64().unwrap() - 1.0, "{r}");
    assert!(end[0].as_f64().unwrap() < 3.0, "{r}");
}
