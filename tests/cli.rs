//! The real binary: inspect, info, and every kind of bad input (exit 2, one line).

mod common;
use common::shared;

use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_graspforge"));
    c.env("WGPU_BACKEND", "vulkan");
    c
}

fn tempdir() -> PathBuf {
    let d = std::env::temp_dir().join(format!("graspforge-cli-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn inspect_reports_the_big_bunny() {
    let out = bin()
        .args(["inspect", "--json"])
        .arg(shared("meshes/stanford/bunny_146148.ply"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        v["triangles"].as_u64().unwrap() + v["degenerate_removed"].as_u64().unwrap(),
        146147
    );
    assert_eq!(v["watertight"], false);
    assert!(v["boundary_edges"].as_u64().unwrap() > 0);
    for key in ["vertices", "area"] {
        assert!(v[key].as_f64().unwrap() > 0.0, "{key}");
    }
    let (min, max) = (&v["bounds"]["min"], &v["bounds"]["max"]);
    for k in 0..3 {
        let size = max[k].as_f64().unwrap() - min[k].as_f64().unwrap();
        assert!(size > 0.1 && size < 0.2, "the bunny is about 15 cm: {size}");
    }
}

#[test]
fn inspect_text_and_units() {
    let out = bin()
        .args(["inspect", "--units", "mm"])
        .arg(shared("meshes/ycb/banana.obj"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("triangles    15728"), "{text}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--units"),
        "a banana read as millimetres is 0.2 mm long: {err}"
    );
}

#[test]
fn inspect_without_a_mesh_uses_the_embedded_demo() {
    let out = bin().args(["inspect", "--json"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["watertight"], true);
    assert!((v["size"][2].as_f64().unwrap() - 0.2).abs() < 1e-6, "{v}");
}

#[test]
fn info_always_answers() {
    let out = bin().args(["info", "--json"]).output().unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["adapter"].is_object() || v["fallback"] == "cpu", "{v}");
}

/// Each bad file gives exit code 2 and one line naming the file and the problem.
#[test]
fn bad_input_is_one_clear_line_and_exit_2() {
    let dir = tempdir();
    let bunny = std::fs::read(shared("meshes/stanford/bunny_453.ply")).unwrap();
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        ("empty.obj", vec![], "empty"),
        ("blank.stl", b"  \n\n".to_vec(), "empty"),
        ("nan.obj", b"v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n".to_vec(), "non-finite"),
        ("inf.ply", b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n".to_vec(), "non-finite"),
        ("index.ply", b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n".to_vec(), "vertex 7"),
        ("index.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n".to_vec(), "out of bounds"),
        ("truncated.ply", bunny[..bunny.len() * 2 / 3].to_vec(), "ends early"),
        ("truncated.stl", { let mut b = vec![0u8; 80]; b.extend(100u32.to_le_bytes()); b.extend([0u8; 50 * 40]); b }, "truncated"),
        ("garbage.ply", (0..4000u32).map(|i| (i.wrapping_mul(2654435761) >> 13) as u8).collect(), "PLY"),
        ("garbage.glb", (0..4000u32).map(|i| (i.wrapping_mul(40503) >> 7) as u8).collect(), "glTF"),
        ("garbage.stl", (0..4000u32).map(|i| (i.wrapping_mul(40503) >> 7) as u8).collect(), "STL"),
        ("garbage.obj", (0..4000u32).map(|i| (i.wrapping_mul(2654435761) >> 9) as u8).collect(), "OBJ"),
        ("words.ply", b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 zero 0\n".to_vec(), "not a number"),
        ("notris.obj", b"v 0 0 0\nv 1 0 0\n".to_vec(), "no triangles"),
        ("flat.obj", b"v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n".to_vec(), "zero area"),
        ("mesh.xyz", b"1 2 3\n".to_vec(), "unknown mesh format"),
    ];
    for (name, bytes, needle) in &cases {
        let path = dir.join(name);
        std::fs::write(&path, bytes).unwrap();
        let out = bin().arg("inspect").arg(&path).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        let lines: Vec<&str> = err.lines().filter(|l| !l.contains("XDG_RUNTIME_DIR")).collect();
        assert_eq!(lines.len(), 1, "{name}: expected one line, got {err}");
        assert!(lines[0].starts_with("error: cannot load mesh"), "{name}: {err}");
        assert!(lines[0].contains(name), "{name}: the message must name the file: {err}");
        assert!(lines[0].contains(needle), "{name}: expected '{needle}' in: {err}");
        assert!(!err.contains("panicked"), "{name}: {err}");
    }
    let missing = dir.join("missing.ply");
    let out = bin().arg("inspect").arg(&missing).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert!(err.contains("missing.ply") && err.contains("No such file"), "{err}");
    let out = bin()
        .args(["inspect", "--scale=0"])
        .arg(shared("meshes/stanford/bunny_453.ply"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("invalid scale"));
}

#[test]
fn usage_errors_exit_2() {
    let out = bin().args(["inspect", "--frobnicate"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let out = bin().args(["inspect", "x.ply", "--units", "furlong"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
}
