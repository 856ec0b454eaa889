//! glTF scenes of grasps: they round-trip through the gltf crate and graspforge's own
//! loader, and the posed hand's surface faces outward.

mod common;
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
    let (bottle, _) = mesh::load_demo(&LoadOptions::default()).unwrap();
    let hand = posed_hand(
        &Hand::default_right(),
        &[0.1; POSTURE_LEN],
        &WristPose {
            rotation: Vec3::new(0.0, 1.0, 0.0),
            translation: Vec3::new(0.1, 0.0, 0.1),
        },
    );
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
}

/// `export --format mano` writes what the MANO importer reads back to the same
/// postures, and global_orient and transl give back the wrist.
#[test]
fn mano_export_round_trips_through_the_importer() {
    use graspforge::hand::mano::mano_to_hand;
    use graspforge::hand::posture::exp_map;
    let dir = tempdir("mano");
    let out = synth_command(4, 200, &dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let out = bin()
        .args(["export", "--format", "mano", "-o"])
        .arg(dir.join("mano"))
        .arg(dir.join("grasps.jsonl"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let records = graspforge::io::read_records(&dir.join("grasps.jsonl")).unwrap();
    let imported = graspforge::space::import::mano::read(&dir.join("mano/mano.csv"), Some("grasp_type")).unwrap();
    assert_eq!(imported.postures.len(), records.len());
    let text = std::fs::read_to_string(dir.join("mano/mano.csv")).unwrap();
    for (((_, r), p), row) in records.iter().zip(&imported.postures).zip(text.lines().skip(1)) {
        for (a, b) in r.posture().iter().zip(p) {
            assert!((a - b).abs() < 1e-6, "{a} vs {b}");
        }
        assert_eq!(Some(imported.labels[0].as_str()), r.extra["grasp_type"].as_str());
        let v: Vec<f64> = row.split(',').take(51).map(|x| x.parse().unwrap()).collect();
        let global = Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32);
        // MANO's canonical hand turned by global_orient is the hand frame turned by the wrist.
        let wrist = exp_map(r.wrist.rotation);
        assert!((exp_map(global) - wrist * mano_to_hand()).abs_diff_eq(glam::Mat3::ZERO, 1e-5));
        let transl = Vec3::new(v[48] as f32, v[49] as f32, v[50] as f32);
        assert!(transl.distance(r.wrist.translation) < 1e-6);
    }
    for (name, width) in [
        ("mano_global_orient.npy", 3),
        ("mano_hand_pose.npy", 45),
        ("mano_transl.npy", 3),
    ] {
        let bytes = std::fs::read(dir.join("mano").join(name)).unwrap();
        let header = String::from_utf8_lossy(&bytes[10..128]);
        assert!(
            header.contains(&format!("({}, {width})", records.len())),
            "{name}: {header}"
        );
    }
    // A left hand is refused, one line.
    let left = dir.join("left.jsonl");
    std::fs::write(&left, text_of_left(&records)).unwrap();
    let out = bin()
        .args(["export", "--format", "mano", "-o"])
        .arg(dir.join("mano-left"))
        .arg(&left)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("is a left hand, and MANO export is for right hands"),
        "{err}"
    );
}

fn text_of_left(records: &[(usize, graspforge::io::GraspRecord)]) -> String {
    let mut r = records[0].1.clone();
    r.hand = "default-left".into();
    serde_json::to_string(&r).unwrap() + "\n"
}

/// `export --format bvh` writes what the BVH importer reads back: every frame a
/// posture on the line from the hand's rest pose to the grasp, the last one the grasp's posture
/// within 1e-5 rad, for the default right hand, its mirror image and the WebXR hand.
#[test]
fn bvh_export_round_trips_through_the_importer() {
    use graspforge::hand::posture::exp_map;
    for hand in ["default-right", "default-left", "webxr"] {
        let dir = tempdir(&format!("bvh-{hand}"));
        let mut synth = synth_command(3, 150, &dir);
        synth.args(["--require", "sound", "--keep-unsound"]);
        let spec = if hand == "webxr" {
            common::shared("hands/webxr-generic-hand/right.glb")
                .display()
                .to_string()
        } else {
            hand.to_string()
        };
        synth.args(["--hand", &spec]);
        let out = synth.output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let out = bin()
            .args(["export", "--format", "bvh", "-o"])
            .arg(dir.join("bvh"))
            .arg(dir.join("grasps.jsonl"))
            .output()
            .unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let records = graspforge::io::read_records(&dir.join("grasps.jsonl")).unwrap();
        assert_eq!(records.len(), 3);
        let h = Hand::resolve(&spec, None).unwrap();
        // The motion starts from the hand's rest pose: a glTF hand's own, else flat.
        let rest = if hand == "webxr" {
            graspforge::hand::gltf_hand::GltfHand::load(std::path::Path::new(&spec), None)
                .unwrap()
                .rest_posture
        } else {
            [0.0; POSTURE_LEN]
        };
        for (line, r) in &records {
            let path = dir.join(format!("bvh/grasp-{line:04}.bvh"));
            let imported = graspforge::space::import::bvh::read(&path, None, &h).unwrap();
            let frames = &imported.postures;
            assert_eq!(frames.len(), 16, "{hand}");
            let want = r.posture();
            for (f, got) in frames.iter().enumerate() {
                let t = f as f32 / 15.0;
                for j in 0..15 {
                    let a = exp_map(Vec3::from_slice(&got[3 * j..3 * j + 3]));
                    let (r0, r1) = (
                        Vec3::from_slice(&rest[3 * j..3 * j + 3]),
                        Vec3::from_slice(&want[3 * j..3 * j + 3]),
                    );
                    let b = exp_map(r0 + (r1 - r0) * t);
                    // The angle between the two rotations.
                    let angle = graspforge::hand::posture::log_map(a.transpose() * b).length();
                    assert!(angle < 1e-5, "{hand} line {line} frame {f} joint {j}: {angle} rad");
                }
            }
        }
    }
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
            let v = std::process::Command::new("node")
                .arg("tests/tools/validate_gltf.js")
                .arg(&scene)
                .output()
                .unwrap_or_else(|e| panic!("Node.js runs the glTF validator (.ci/install-deps): {e}"));
            assert!(v.status.success(), "{}", String::from_utf8_lossy(&v.stderr));
            let report: serde_json::Value = serde_json::from_slice(&v.stdout).unwrap();
            assert_eq!(
                (report["numErrors"].as_u64(), report["numWarnings"].as_u64()),
                (Some(0), Some(0)),
                "{report}"
            );
            assert_eq!(report["info"]["animationCount"], 1);
            assert_eq!(report["info"]["hasSkins"], true);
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
