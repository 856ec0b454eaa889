//! glTF scenes of grasps: they round-trip through the gltf crate and graspforge's own
//! loader, and the posed hand's surface faces outward.

use crate::common;
use common::{bin, synth_command, tempdir};

use glam::Vec3;
use graspforge::hand::shape::{capsule, posed_hand};
use graspforge::hand::{Hand, POSTURE_LEN, WristPose};
use graspforge::io::gltf::{SceneObject, glb};
use graspforge::mesh::DisplayMesh;
use graspforge::mesh::{self, LoadOptions};

/// The signed volume enclosed (positive when the faces point outward).
fn volume(m: &DisplayMesh) -> f32 {
    m.triangles
        .iter()
        .map(|t| {
            let [a, b, c] = t.map(|i| m.positions[i as usize]);
            a.dot(b.cross(c)) / 6.0
        })
        .sum()
}

#[test]
fn capsules_and_the_hand_face_outward() {
    let c = capsule(Vec3::ZERO, Vec3::new(0.05, 0.0, 0.0), 0.01, 24, 6);
    let exact = std::f32::consts::PI * 0.01f32.powi(2) * 0.05 + 4.0 / 3.0 * std::f32::consts::PI * 0.01f32.powi(3);
    assert!((volume(&c) / exact - 1.0).abs() < 0.05, "{} vs {exact}", volume(&c));
    let hand = posed_hand(&Hand::default_right(), &[0.0; POSTURE_LEN], &WristPose::default());
    assert!(volume(&hand) > 0.0);
    assert_eq!(hand.positions.len(), hand.normals.len());
}

#[test]
fn a_scene_round_trips_through_the_gltf_crate_and_the_mesh_loader() {
    for side in [graspforge::hand::Side::Right, graspforge::hand::Side::Left] {
        scene_round_trip(side);
    }
}

/// A scene of the default hand of `side` read back: the object's and the hand's
/// vertices and triangles, and the mesh loader's reading of the whole scene.
fn scene_round_trip(side: graspforge::hand::Side) {
    let (bottle, _) = mesh::load_demo(&LoadOptions::default()).unwrap();
    let default = Hand::resolve(&format!("default-{}", side.name()), None).unwrap();
    let hand = posed_hand(
        &default,
        &[0.1; POSTURE_LEN],
        &WristPose {
            rotation: Vec3::new(0.0, 1.0, 0.0),
            translation: Vec3::new(0.1, 0.0, 0.1),
        },
    );
    assert!(volume(&hand) > 0.0, "the {} hand's faces point inward", side.name());
    let bytes = glb(&SceneObject::new(&bottle), std::slice::from_ref(&hand), &[], true);
    let g = gltf::Gltf::from_slice(&bytes).unwrap();
    let buffers = gltf::import_buffers(&g.document, None, g.blob.clone()).unwrap();
    let meshes: Vec<_> = g.document.meshes().collect();
    assert_eq!(meshes.len(), 2);
    let count = |m: &gltf::Mesh| {
        let p = m.primitives().next().unwrap();
        let r = p.reader(|b| Some(&buffers[b.index()].0[..]));
        (
            r.read_positions().unwrap().count(),
            r.read_indices().unwrap().into_u32().count() / 3,
        )
    };
    assert_eq!(count(&meshes[0]), (bottle.positions.len(), bottle.triangles.len()));
    assert_eq!(count(&meshes[1]), (hand.positions.len(), hand.triangles.len()));
    // graspforge reads its own scene back: the object and the hand, turned Y-up.
    let dir = std::env::temp_dir().join(format!("graspforge-export-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("scene.glb");
    std::fs::write(&path, &bytes).unwrap();
    let (back, _) = mesh::load(&path, &LoadOptions::default()).unwrap();
    let (lo, hi) = back.bounds().unwrap();
    assert!(hi.y - lo.y > 0.19, "the 20 cm bottle stands along +y: {lo:?} {hi:?}");
    assert!(back.triangles.len() >= bottle.triangles.len());
}

#[test]
fn export_writes_a_scene_per_record() {
    let dir = tempdir("cli");
    let out = bin()
        .args(["synth", "--grasps", "3", "--budget", "600", "--backend", "cpu", "-o"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(out.status.success());
    for k in 1..=3 {
        assert!(dir.join(format!("scenes/grasp-{k:02}.glb")).is_file());
    }
    let out = bin()
        .arg("export")
        .arg(dir.join("grasps.jsonl"))
        .arg("-o")
        .arg(dir.join("exported"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(std::fs::read_dir(dir.join("exported")).unwrap().count(), 3);
    let out = bin()
        .arg("export")
        .arg(dir.join("grasps.jsonl"))
        .args(["--up-z", "-o"])
        .arg(dir.join("up-z"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    // The default hand's scenes carry its closing: a skin and an animation, clean by
    // the Khronos validator; posed by skinning at rest, the skin is the mesh itself
    // (what a tool that ignores skins reads), and --up-z turns both alike.
    for k in 1..=3 {
        let scene = dir.join(format!("scenes/grasp-{k:02}.glb"));
        let exported = dir.join(format!("exported/grasp-{k:04}.glb"));
        let turned = dir.join(format!("up-z/grasp-{k:04}.glb"));
        let up = glam::Quat::from_rotation_x(-std::f32::consts::FRAC_PI_2);
        for (path, turn) in [
            (&scene, glam::Quat::IDENTITY),
            (&exported, glam::Quat::IDENTITY),
            (&turned, up),
        ] {
            assert_validator_clean(path);
            let (skin, _) = skinned_scene(path);
            let raw = raw_hand(path);
            let (flat, _) = skinned_scene(&scene);
            assert_eq!(skin.len(), raw.len());
            for ((s, r), f) in skin.iter().zip(&raw).zip(&flat) {
                assert!(
                    (*s - *r).length() < 1e-5,
                    "{}: skin at rest {s} against mesh {r}",
                    path.display()
                );
                assert!(
                    (*s - turn * *f).length() < 1e-5,
                    "{}: {s} against {f} turned",
                    path.display()
                );
            }
        }
    }
}

/// The positions of a scene's `hand 1` mesh, as written (no skinning).
fn raw_hand(path: &std::path::Path) -> Vec<Vec3> {
    let (doc, buffers, _) = gltf::import(path).unwrap();
    let node = doc.nodes().find(|n| n.name() == Some("hand 1")).expect("a hand 1 node");
    let prim = node.mesh().unwrap().primitives().next().unwrap();
    let reader = prim.reader(|b| Some(&buffers[b.index()].0[..]));
    reader.read_positions().unwrap().map(Vec3::from).collect()
}

/// Every hand's grasps leave as BVH and as MANO and come back: for the default right
/// hand, its mirror image and the WebXR right and left hands,
/// - `export --format bvh`: every frame a posture on the line from the hand's rest
///   pose to the grasp, the last one the grasp's posture within 1e-5 rad;
/// - `export --format mano` (MANO's model of the hand's side) read back by
///   `train --format mano --side ...`'s importer: every joint within 1e-5 rad, the
///   labels kept, global_orient and transl giving back the wrist;
/// - the MANO arrays loaded as smplx loads them (tests/tools/check_mano.py, numpy:
///   float32, (N, 3), (N, 45), (N, 3), MANO's joint order) and posed by MANO's own
///   kinematic chain on graspforge's skeleton put every joint where graspforge's
///   forward kinematics does, with MANO's canonical layout (fingers along -x for the
///   right model and +x for the left, thumb +z, palm -y).
#[test]
fn every_hand_round_trips_through_bvh_and_mano() {
    use graspforge::hand::mano::mano_to_hand;
    use graspforge::hand::posture::{exp_map, log_map};
    let angle = |a: &[f32], b: &[f32]| {
        log_map(exp_map(Vec3::from_slice(a)).transpose() * exp_map(Vec3::from_slice(b))).length()
    };
    for hand in ["default-right", "default-left", "right.glb", "left.glb"] {
        let dir = tempdir(&format!("round-trip-{hand}"));
        let spec = if hand.ends_with(".glb") {
            common::shared(&format!("hands/webxr-generic-hand/{hand}"))
                .display()
                .to_string()
        } else {
            hand.to_string()
        };
        let out = synth_command(3, 150, &dir)
            .args(["--require", "sound", "--keep-unsound", "--hand", &spec])
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let records = graspforge::io::read_records(&dir.join("grasps.jsonl")).unwrap();
        assert_eq!(records.len(), 3);
        let h = Hand::resolve(&spec, None).unwrap();
        for format in ["bvh", "mano"] {
            let out = bin()
                .args(["export", "--format", format, "-o"])
                .arg(dir.join(format))
                .arg(dir.join("grasps.jsonl"))
                .output()
                .unwrap();
            assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        }
        // BVH: the motion starts from the hand's rest pose: a glTF hand's own, else flat.
        let rest = if hand.ends_with(".glb") {
            graspforge::hand::gltf_hand::GltfHand::load(std::path::Path::new(&spec), None)
                .unwrap()
                .rest_posture
        } else {
            [0.0; POSTURE_LEN]
        };
        for (line, r) in &records {
            let path = dir.join(format!("bvh/grasp-{line:04}.bvh"));
            let frames = graspforge::space::import::bvh::read(&path, None, &h).unwrap().postures;
            assert_eq!(frames.len(), 16, "{hand}");
            let want = r.posture();
            for (f, got) in frames.iter().enumerate() {
                let t = f as f32 / 15.0;
                for j in 0..15 {
                    let between: Vec<f32> = (0..3)
                        .map(|k| rest[3 * j + k] + (want[3 * j + k] - rest[3 * j + k]) * t)
                        .collect();
                    let a = angle(&got[3 * j..3 * j + 3], &between);
                    assert!(a < 1e-5, "{hand} line {line} frame {f} joint {j}: {a} rad");
                }
            }
        }
        // MANO, read back as rows of the hand's side.
        let imported =
            graspforge::space::import::mano::read(&dir.join("mano/mano.csv"), Some("grasp_type"), h.side).unwrap();
        assert_eq!(imported.postures.len(), records.len());
        let text = std::fs::read_to_string(dir.join("mano/mano.csv")).unwrap();
        for (k, (((_, r), p), row)) in records
            .iter()
            .zip(&imported.postures)
            .zip(text.lines().skip(1))
            .enumerate()
        {
            for j in 0..15 {
                let a = angle(&r.posture()[3 * j..3 * j + 3], &p[3 * j..3 * j + 3]);
                assert!(a < 1e-5, "{hand} grasp {k} joint {j}: {a} rad");
            }
            assert_eq!(Some(imported.labels[k].as_str()), r.extra["grasp_type"].as_str());
            let v: Vec<f64> = row.split(',').take(51).map(|x| x.parse().unwrap()).collect();
            let global = Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32);
            // MANO's canonical hand turned by global_orient is the hand frame turned by the wrist.
            let wrist = exp_map(r.wrist.rotation);
            assert!((exp_map(global) - wrist * mano_to_hand(h.side)).abs_diff_eq(glam::Mat3::ZERO, 1e-5));
            let transl = Vec3::new(v[48] as f32, v[49] as f32, v[50] as f32);
            assert!(transl.distance(r.wrist.translation) < 1e-6);
        }
        // graspforge's skeleton, for the MANO check: rest joints in the hand frame and
        // every grasp's posed joints in the object's frame.
        let posed: Vec<Vec<[f32; 3]>> = records
            .iter()
            .map(|(_, r)| {
                let pose = h.forward(&r.posture());
                let m = r.wrist.matrix();
                pose.positions
                    .iter()
                    .map(|&p| m.transform_point3(p).to_array())
                    .collect()
            })
            .collect();
        let skeleton = serde_json::json!({
            "side": h.side.name(),
            "rest_joints": h.joints.iter().map(|j| j.rest.to_array()).collect::<Vec<_>>(),
            "posed_joints": posed,
        });
        std::fs::write(dir.join("skeleton.json"), skeleton.to_string()).unwrap();
        let check = common::python_with_numpy()
            .arg("tests/tools/check_mano.py")
            .arg(dir.join("mano"))
            .arg(dir.join("skeleton.json"))
            .output()
            .unwrap();
        // The check's figures (worst joint distance), for the record.
        eprintln!("{hand}: {}", String::from_utf8_lossy(&check.stdout).trim());
        assert!(
            check.status.success(),
            "{hand}: {}{}",
            String::from_utf8_lossy(&check.stdout),
            String::from_utf8_lossy(&check.stderr)
        );
    }
}

/// A MANO file set is of one model: records mixing left and right hands are refused
/// in one line, nothing written.
#[test]
fn mano_export_refuses_a_set_of_both_sides() {
    let dir = tempdir("mano-both");
    let out = synth_command(1, 300, &dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let records = graspforge::io::read_records(&dir.join("grasps.jsonl")).unwrap();
    let mut left = records[0].1.clone();
    left.hand = "default-left".into();
    let text =
        std::fs::read_to_string(dir.join("grasps.jsonl")).unwrap() + &serde_json::to_string(&left).unwrap() + "\n";
    std::fs::write(dir.join("both.jsonl"), text).unwrap();
    let out = bin()
        .args(["export", "--format", "mano", "-o"])
        .arg(dir.join("mano"))
        .arg(dir.join("both.jsonl"))
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert_eq!(err.trim().lines().count(), 1, "{err}");
    assert!(err.contains("is a left hand among right hands"), "{err}");
    assert!(!dir.join("mano").exists());
}

/// A grasp with a glTF hand is written as that hand's own rig: validator-clean (the
/// Khronos glTF validator, installed by .ci/install-deps), with its skin, skeleton
/// and a closing animation; the animation's last keyframe read back through
/// graspforge's glTF hand reader gives the grasp's posture within 1e-4 rad, its first
/// the hand's rest posture, and the wrist node stands where the grasp puts the wrist.
#[test]
fn a_gltf_hand_is_exported_as_its_own_rig_posed_and_animated() {
    use graspforge::hand::gltf_hand::GltfHand;
    use graspforge::hand::posture::exp_map;
    for side in ["right", "left"] {
        let file = common::shared(&format!("hands/webxr-generic-hand/{side}.glb"));
        let dir = tempdir(&format!("rig-{side}"));
        let out = bin()
            .arg("synth")
            .args([
                "--grasps",
                "2",
                "--budget",
                "150",
                "--backend",
                "cpu",
                "--no-thumbnails",
            ])
            .args(["--require", "sound", "--keep-unsound", "--hand"])
            .arg(&file)
            .arg("-o")
            .arg(&dir)
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let records = graspforge::io::read_records(&dir.join("grasps.jsonl")).unwrap();
        let hand = GltfHand::load(&file, None).unwrap();
        for (rank, (_, r)) in records.iter().enumerate() {
            let scene = dir.join(format!("scenes/grasp-{:02}.glb", rank + 1));
            assert_validator_clean(&scene);
            // Back through the reader: node globals at a keyframe.
            let (doc, buffers, _) = gltf::import(&scene).unwrap();
            let animation = doc.animations().next().unwrap();
            assert_eq!(animation.name(), Some(format!("grasp-{:02} close", rank + 1).as_str()));
            let mut locals: Vec<[Option<glam::Mat4>; 2]> = vec![[None; 2]; doc.nodes().len()];
            let mut keyed: Vec<([Vec<glam::Quat>; 1], [Vec<Vec3>; 1])> = vec![Default::default(); doc.nodes().len()];
            for c in animation.channels() {
                let n = c.target().node().index();
                let reader = c.reader(|b| Some(&buffers[b.index()]));
                match reader.read_outputs().unwrap() {
                    gltf::animation::util::ReadOutputs::Rotations(q) => {
                        keyed[n].0[0] = q.into_f32().map(glam::Quat::from_array).collect()
                    }
                    gltf::animation::util::ReadOutputs::Translations(t) => {
                        keyed[n].1[0] = t.map(Vec3::from_array).collect()
                    }
                    _ => {}
                }
            }
            for node in doc.nodes() {
                let (t, q, s) = node.transform().decomposed();
                let i = node.index();
                for (k, key) in [0usize, 15].into_iter().enumerate() {
                    let q = keyed[i].0[0].get(key).copied().unwrap_or(glam::Quat::from_array(q));
                    let t = keyed[i].1[0].get(key).copied().unwrap_or(Vec3::from_array(t));
                    locals[i][k] = Some(glam::Mat4::from_scale_rotation_translation(Vec3::from_array(s), q, t));
                }
            }
            let mut parent = vec![None; doc.nodes().len()];
            for node in doc.nodes() {
                for c in node.children() {
                    parent[c.index()] = Some(node.index());
                }
            }
            let global = |i: usize, k: usize| {
                let mut m = locals[i][k].unwrap();
                let mut p = parent[i];
                while let Some(j) = p {
                    m = locals[j][k].unwrap() * m;
                    p = parent[j];
                }
                m
            };
            for (k, want) in [(0, hand.rest_posture), (1, r.posture())] {
                let globals: Vec<glam::Mat4> = (0..doc.nodes().len()).map(|i| global(i, k)).collect();
                let got = hand.posture_of(&globals);
                for j in 0..15 {
                    let a = exp_map(Vec3::from_slice(&got[3 * j..3 * j + 3]));
                    let b = exp_map(Vec3::from_slice(&want[3 * j..3 * j + 3]));
                    let angle = graspforge::hand::posture::log_map(a.transpose() * b).length();
                    assert!(angle < 1e-4, "{side} grasp {rank} keyframe {k} joint {j}: {angle} rad");
                }
                let wrist = globals[hand.wrist_node].transform_point3(Vec3::ZERO);
                assert!(
                    (wrist - r.wrist.translation).length() < 1e-5,
                    "{side} keyframe {k}: the wrist is at {wrist}, not {}; node {} {:?}",
                    r.wrist.translation,
                    hand.wrist_node,
                    doc.nodes().nth(hand.wrist_node).unwrap().name()
                );
            }
        }
    }
}

/// The node globals of a glTF document's default scene, by node index.
fn node_globals(doc: &gltf::Document) -> Vec<glam::Mat4> {
    let mut out = vec![glam::Mat4::IDENTITY; doc.nodes().len()];
    let scene = doc.default_scene().or_else(|| doc.scenes().next()).unwrap();
    let mut stack: Vec<(gltf::Node, glam::Mat4)> = scene.nodes().map(|n| (n, glam::Mat4::IDENTITY)).collect();
    while let Some((n, parent)) = stack.pop() {
        let m = parent * glam::Mat4::from_cols_array_2d(&n.transform().matrix());
        out[n.index()] = m;
        stack.extend(n.children().map(|c| (c, m)));
    }
    out
}

/// A rig scene as a user sees it: its skin posed by linear blend skinning from the
/// file alone (every joint's global transform times its inverse bind matrix, weights
/// normalised, as Blender poses it) and its object, both where the scene puts them.
fn skinned_scene(path: &std::path::Path) -> (Vec<Vec3>, Option<graspforge::mesh::Mesh>) {
    let (doc, buffers, _) = gltf::import(path).unwrap();
    let globals = node_globals(&doc);
    let mut object = None;
    let mut skin_points = Vec::new();
    for node in doc.nodes() {
        let Some(mesh) = node.mesh() else { continue };
        for prim in mesh.primitives() {
            let reader = prim.reader(|b| Some(&buffers[b.index()].0[..]));
            let positions: Vec<glam::Vec3> = reader.read_positions().unwrap().map(glam::Vec3::from).collect();
            match node.skin() {
                Some(skin) => {
                    let ibm: Vec<glam::Mat4> = skin
                        .reader(|b| Some(&buffers[b.index()].0[..]))
                        .read_inverse_bind_matrices()
                        .unwrap()
                        .map(|m| glam::Mat4::from_cols_array_2d(&m))
                        .collect();
                    let joints: Vec<glam::Mat4> =
                        skin.joints().zip(&ibm).map(|(n, b)| globals[n.index()] * *b).collect();
                    let js: Vec<[u16; 4]> = reader.read_joints(0).unwrap().into_u16().collect();
                    let ws: Vec<[f32; 4]> = reader.read_weights(0).unwrap().into_f32().collect();
                    for ((p, j), w) in positions.iter().zip(&js).zip(&ws) {
                        let total: f32 = w.iter().sum();
                        let v: glam::Vec3 = (0..4)
                            .map(|k| joints[j[k] as usize].transform_point3(*p) * (w[k] / total))
                            .sum();
                        skin_points.push(v);
                    }
                }
                None if node.name() == Some("object") => {
                    let m = globals[node.index()];
                    let tris: Vec<[u32; 3]> = reader
                        .read_indices()
                        .unwrap()
                        .into_u32()
                        .collect::<Vec<_>>()
                        .chunks(3)
                        .map(|t| [t[0], t[1], t[2]])
                        .collect();
                    object = Some(graspforge::mesh::Mesh {
                        positions: positions.iter().map(|p| m.transform_point3(*p)).collect(),
                        triangles: tris,
                    });
                }
                None => {}
            }
        }
    }
    (skin_points, object)
}

/// A rig scene validates clean with the Khronos glTF validator (.ci/install-deps
/// installs it): 0 errors, 0 warnings, a skin and one animation.
fn assert_validator_clean(scene: &std::path::Path) {
    let v = std::process::Command::new("node")
        .arg("tests/tools/validate_gltf.js")
        .arg(scene)
        .output()
        .unwrap_or_else(|e| panic!("Node.js runs the glTF validator (.ci/install-deps): {e}"));
    assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stderr));
    let report: serde_json::Value = serde_json::from_slice(&v.stdout).unwrap();
    assert_eq!(
        (report["numErrors"].as_u64(), report["numWarnings"].as_u64()),
        (Some(0), Some(0)),
        "{}: {report}",
        scene.display()
    );
    assert_eq!(report["info"]["animationCount"], 1);
    assert_eq!(report["info"]["hasSkins"], true);
}

/// `export --up-z` of a rig's grasps, the rig given as a `.gltf` with its buffer
/// beside it: the scenes hold the user's own rig (its skinned mesh, skeleton and the
/// closing animation, validator-clean, the buffer embedded), and the skin posed by
/// skinning, and the object, are the Y-up scene's turned by -90° about x (to 0.1 mm).
#[test]
fn a_gltf_hand_exported_z_up_keeps_its_rig_turned() {
    let dir = tempdir("rig-up-z");
    let hand = common::gltf_copy_of(&common::shared("hands/webxr-generic-hand/left.glb"), &dir.join("hand"));
    let out = synth_command(2, 150, &dir)
        .args(["--require", "sound", "--keep-unsound", "--hand"])
        .arg(&hand)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for (folder, up_z) in [("y-up", false), ("z-up", true)] {
        let mut export = bin();
        export
            .args(["export", "-o"])
            .arg(dir.join(folder))
            .arg(dir.join("grasps.jsonl"));
        if up_z {
            export.arg("--up-z");
        }
        let out = export.output().unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        assert!(text.contains("(2 of them the glTF hand's own rig"), "{text}");
    }
    let turn = glam::Mat3::from_rotation_x(-std::f32::consts::FRAC_PI_2);
    for line in 1..=2 {
        let name = format!("grasp-{line:04}.glb");
        assert_validator_clean(&dir.join("z-up").join(&name));
        let (y_skin, y_object) = skinned_scene(&dir.join("y-up").join(&name));
        let (z_skin, z_object) = skinned_scene(&dir.join("z-up").join(&name));
        assert!(y_skin.len() > 1000 && y_skin.len() == z_skin.len());
        let worst = y_skin
            .iter()
            .zip(&z_skin)
            .map(|(y, z)| (turn * *y - *z).length())
            .fold(0.0f32, f32::max);
        eprintln!(
            "grasp {line}: the Z-up skin is {:.5} mm from the turned Y-up skin at most",
            worst * 1000.0
        );
        assert!(
            worst < 1e-4,
            "grasp {line}: the Z-up skin is {:.3} mm from the turned Y-up skin",
            worst * 1000.0
        );
        let (y_object, z_object) = (y_object.unwrap(), z_object.unwrap());
        let worst = y_object
            .positions
            .iter()
            .zip(&z_object.positions)
            .map(|(y, z)| (turn * *y - *z).length())
            .fold(0.0f32, f32::max);
        assert!(worst < 1e-4, "grasp {line}: the object is {worst} m off");
        // Turned, not mirrored or moved: the skin keeps its place on the object.
        let up = glam::Vec3::Y;
        assert!(z_skin.iter().zip(&y_skin).all(|(z, y)| (z.dot(up) - y.z).abs() < 1e-4));
    }
}

/// What a user sees of a rig scene: the skin posed by linear blend skinning from the
/// file alone (every joint's global transform times its inverse bind matrix, weights
/// normalised, as Blender poses it), against the scene's own object. A rig's skin does
/// not sink into the object beyond 2 mm; and each segment's collision capsule holds
/// at least three quarters of the skin its joint carries, so a hand whose capsules are
/// shrunk back inside the skin fails here.
#[test]
fn a_rig_scene_posed_by_skinning_keeps_its_skin_out_of_the_object() {
    use graspforge::hand::gltf_hand::GltfHand;
    let file = common::shared("hands/webxr-generic-hand/right.glb");
    let rig = GltfHand::load(&file, None).unwrap();
    for j in 0..15 {
        let skin_id = rig.skin.follows.iter().position(|f| *f == Some(j)).unwrap();
        let pose = rig.hand.forward(&rig.rest_posture);
        let [a, b] = graspforge::hand::collision::segment_of(&pose, j);
        let to_bind = |p: glam::Vec3| p; // the skin is stored in the hand frame at bind, as the rest pose
        let carried: Vec<glam::Vec3> = rig
            .skin
            .positions
            .iter()
            .zip(&rig.skin.joints)
            .zip(&rig.skin.weights)
            .filter(|((_, js), ws)| {
                let best = (0..4).max_by(|&p, &q| ws[p].total_cmp(&ws[q])).unwrap();
                js[best] as usize == skin_id && ws[best] > 0.5
            })
            .map(|((p, _), _)| to_bind(*p))
            .collect();
        let r = rig.hand.collision.capsules[j].radius;
        let inside = carried
            .iter()
            .filter(|p| {
                let ab = b - a;
                let t = ((**p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
                (**p - (a + t * ab)).length() <= r + 1e-4
            })
            .count();
        assert!(
            inside as f64 >= 0.74 * carried.len() as f64,
            "segment {j}: {inside} of {} skin vertices inside its capsule",
            carried.len()
        );
    }
    let dir = tempdir("rig-skin");
    let out = bin()
        .args([
            "synth",
            "--grasps",
            "3",
            "--backend",
            "cpu",
            "--no-thumbnails",
            "--hand",
        ])
        .arg(&file)
        .arg("-o")
        .arg(&dir)
        .arg(common::shared("meshes/ycb/tomato_soup_can.obj"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let records = graspforge::io::read_records(&dir.join("grasps.jsonl")).unwrap();
    assert!(!records.is_empty());
    for (rank, (_, r)) in records.iter().enumerate() {
        assert_eq!(r.extra["sound"], true);
        let (skin_points, object) = skinned_scene(&dir.join(format!("scenes/grasp-{:02}.glb", rank + 1)));
        let surface = graspforge::mesh::Surface::new(object.expect("the scene holds the object"));
        assert!(skin_points.len() > 1000);
        let depth = skin_points
            .iter()
            .map(|&p| -surface.signed_distance(p).distance)
            .fold(0.0f32, f32::max);
        assert!(
            depth <= 0.002,
            "grasp {}: the skin sinks {:.1} mm in",
            rank + 1,
            depth * 1000.0
        );
        let near = skin_points
            .iter()
            .filter(|&&p| surface.signed_distance(p).distance.abs() <= 0.002)
            .count();
        assert!(near >= 3, "grasp {}: the skin touches at {near} points", rank + 1);
    }
}
