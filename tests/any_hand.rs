//! Any hand: a left hand's grasps are the mirror images of a right hand's, a model's
//! postures mean the same joint angles on every hand, and the binary says when it
//! mirrors a model.

use crate::common;
use common::{bin, shared, tempdir};

use std::path::Path;

use glam::{Mat3, Vec3};
use graspforge::eval::cpu::evaluate;
use graspforge::hand::posture::{exp_map, mirror};
use graspforge::hand::{Hand, Posture, Side};
use graspforge::mesh::{self, Mesh, Surface};
use graspforge::metric::MetricConfig;
use graspforge::optimize::params::{Fixed, SearchSpace};
use graspforge::space::ModelSet;
use rand::{Rng, SeedableRng};
use serde_json::Value;

/// The reflection y -> -y of the hand frame's x-z plane, which maps a right hand onto
/// a left one.
const S: Vec3 = Vec3::new(1.0, -1.0, 1.0);

fn reflect(m: Mat3) -> Mat3 {
    let s = Mat3::from_diagonal(S);
    s * m * s
}

/// The mirror image of a mesh: y -> -y, every triangle's winding flipped so that its
/// faces still point out.
fn mirrored(mesh: &Mesh) -> Mesh {
    Mesh {
        positions: mesh.positions.iter().map(|&p| p * S).collect(),
        triangles: mesh.triangles.iter().map(|&[a, b, c]| [a, c, b]).collect(),
    }
}

fn to_f64(c: &[f32]) -> Vec<f64> {
    c.iter().map(|&v| v as f64).collect()
}

#[test]
fn a_left_grasp_on_the_mirrored_object_is_the_mirror_image_of_the_right_grasp() {
    let right = Hand::resolve("default-right", None).unwrap();
    let left = Hand::resolve("default-left", None).unwrap();
    let set = ModelSet::embedded_default();
    let space = set.get(None, Path::new("default")).unwrap();
    let (r, l) = (space.for_hand(&right), space.for_hand(&left));
    assert_eq!(
        (space.postures.side, r.mirrored, l.mirrored),
        (Side::Right, false, true)
    );
    assert!(
        !r.retargeted && !l.retargeted,
        "the default hands' axes are the reference"
    );
    let (rspace, lspace) = (r.space, l.space);
    assert_eq!(lspace.postures.side, Side::Left);

    let config = MetricConfig::default();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(17);
    let (mut compared, mut touching) = (0, 0);
    for object in ["meshes/ycb/banana.obj", "meshes/ycb/power_drill.glb"] {
        let (mesh, _) = mesh::load(&shared(object), &Default::default()).unwrap();
        let a = Surface::new(mesh.clone());
        let b = Surface::new(mirrored(&mesh));
        for _ in 0..150 {
            let v = mesh.positions[rng.random_range(0..mesh.positions.len())];
            let fixed = |approach: Vec3| Fixed {
                approach: Some(approach),
                standoff: Some(rng_standoff(v)),
                roll: Some((v.x * 977.0).rem_euclid(std::f32::consts::TAU)),
                no_tilt: false,
            };
            let rs = SearchSpace::new(&right, &rspace, &a, None, fixed(v));
            let ls = SearchSpace::new(&left, &lspace, &b, None, fixed(v * S));
            let x: Vec<f64> = (0..rs.dims()).map(|_| rng.random::<f64>()).collect();
            let (rc, rw) = rs.decode(&x);
            let (lc, lw) = ls.decode(&x);
            assert_eq!(rc, lc, "the same grasp-space point");
            // The wrist search mirrored: the left wrist is the right one reflected.
            let (rr, lr) = (exp_map(rw.rotation), exp_map(lw.rotation));
            assert!(reflect(rr).abs_diff_eq(lr, 1e-5), "{rr:?} vs {lr:?}");
            assert!((rw.translation * S).abs_diff_eq(lw.translation, 1e-5));
            // The mirrored model gives the mirrored posture.
            let rp = rspace.pca.reproject(&to_f64(&rc));
            let lp: Posture = lspace.pca.reproject(&to_f64(&lc));
            for (p, q) in mirror(&rp).iter().zip(&lp) {
                assert!((p - q).abs() < 1e-6, "{p} vs {q}");
            }
            let density = Some((space.log_density(&to_f64(&rc)) as f32, space.log_tau as f32));
            let ea = evaluate(&a, &right, &rp, &rw, &config, density);
            let eb = evaluate(&b, &left, &lp, &lw, &config, density);
            for (p, q) in right.sensor_centers(&rp, &rw).iter().zip(left.sensor_centers(&lp, &lw)) {
                assert!((*p * S).distance(q) < 1e-5, "{p} vs {q}");
            }
            if common::near_threshold(&ea, &config) || common::near_threshold(&eb, &config) {
                continue;
            }
            let (ma, mb) = (ea.metric, eb.metric);
            assert!(
                (ma.total - mb.total).abs() <= 1e-4 * ma.total.abs().max(1e-3),
                "{object}: M {} vs {}",
                ma.total,
                mb.total
            );
            assert_eq!(
                (
                    ma.penetrating,
                    ma.colliding,
                    ma.contacts,
                    ma.contact_groups,
                    ma.pairs_in_cone
                ),
                (
                    mb.penetrating,
                    mb.colliding,
                    mb.contacts,
                    mb.contact_groups,
                    mb.pairs_in_cone
                )
            );
            assert!((ma.hand_penetration_m - mb.hand_penetration_m).abs() <= 1e-5);
            compared += 1;
            touching += (ma.contacts > 0) as usize;
        }
    }
    assert!(
        compared > 280 && touching > 50,
        "{compared} compared, {touching} touching"
    );
}

/// A stand-off from 5 mm inside the palm's radius to 3 cm beyond it, as the search
/// takes them, picked from the vertex so that both hands get the same.
fn rng_standoff(v: Vec3) -> f32 {
    0.005 + (v.y * 7919.0).rem_euclid(1.0) * 0.035
}

/// Each digit's total flexion in a posture: the sum of the angles between consecutive
/// segments from its metacarpal to its distal segment. A finger's metacarpal is fixed
/// to the palm, and the flat hand has the proximal segment along it; the thumb's moves
/// with its CMC joint, whose turn from the flat hand counts too.
fn flexion(hand: &Hand, posture: &Posture) -> [f32; 5] {
    let pose = hand.forward(posture);
    let mut out = [0.0; 5];
    for (d, f) in out.iter_mut().enumerate() {
        let j = 3 * d;
        let mut points: Vec<Vec3> = (j..j + 3).map(|k| pose.positions[k]).collect();
        points.push(pose.tips[d]);
        let first = hand.joints[j + 1].rest - hand.joints[j].rest;
        let segments: Vec<Vec3> = points.windows(2).map(|w| w[1] - w[0]).collect();
        *f = first.angle_between(segments[0]) + segments.windows(2).map(|w| w[0].angle_between(w[1])).sum::<f32>();
        *f = f.to_degrees();
    }
    out
}

#[test]
fn a_grasp_space_point_flexes_the_default_and_the_webxr_hand_alike() {
    let set = ModelSet::embedded_default();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
    for side in ["right", "left"] {
        let default = Hand::resolve(&format!("default-{side}"), None).unwrap();
        let webxr = Hand::load(&shared(&format!("hands/webxr-generic-hand/{side}.glb"))).unwrap();
        let (mut worst, mut flexed) = ([0.0f32; 5], 0);
        for space in &set.models {
            let (a, b) = (space.for_hand(&default), space.for_hand(&webxr));
            // The WebXR bones point elsewhere than the default hand's: its joints'
            // rotations are carried onto its own axes.
            assert!(!a.retargeted && b.retargeted);
            let (mut n, mut tries) = (0, 0);
            while n < 100 {
                tries += 1;
                assert!(tries < 100_000, "{}: too few natural points drawn", space.label);
                let coords: Vec<f64> = space
                    .pca
                    .variances
                    .iter()
                    .map(|v| (2.0 * rng.random::<f64>() - 1.0) * 2.0 * v.sqrt())
                    .collect();
                if !space.is_feasible(&coords) {
                    continue;
                }
                n += 1;
                let (fa, fb) = (
                    flexion(&default, &a.space.pca.reproject(&coords)),
                    flexion(&webxr, &b.space.pca.reproject(&coords)),
                );
                for d in 0..5 {
                    worst[d] = worst[d].max((fa[d] - fb[d]).abs());
                    flexed += (fa[d] > 30.0) as usize;
                }
                // Ranges of motion are checked in the same reference.
                let (ea, eb) = (
                    default.range_excess(&a.space.pca.reproject(&coords)),
                    webxr.range_excess(&b.space.pca.reproject(&coords)),
                );
                assert!((ea.0 - eb.0).abs() < 1e-4 && ea.1 == eb.1, "{ea:?} vs {eb:?}");
            }
        }
        eprintln!("{side}: largest flexion difference per digit {worst:.2?} degrees");
        assert!(worst.iter().all(|&w| w < 10.0), "{side}: {worst:?}");
        // The postures are real grasps, not a flat hand that agrees trivially.
        assert!(flexed > 1000, "{flexed}");
        // At the zero posture both hands are flat alike.
        for (a, b) in flexion(&default, &[0.0; 45]).iter().zip(flexion(&webxr, &[0.0; 45])) {
            assert!((a - b).abs() < 0.2, "{a} vs {b}"); // f32 acos near 1
        }
    }
}

#[test]
fn synth_mirrors_a_right_hand_model_for_a_left_hand_and_says_so() {
    let dir = tempdir("mirrored");
    let o = bin()
        .args(["synth", "--hand", "default-left", "--grasps", "2", "--budget", "300"])
        .args(["--backend", "cpu", "--json", "--no-scenes", "--no-thumbnails", "-o"])
        .arg(&dir)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(
        stderr.contains("note: the model's right-hand postures are mirrored for default-left, a left hand"),
        "{stderr}"
    );
    let summary: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(summary["side"], "left");
    assert_eq!(summary["model_mirrored"], true);
    let records = std::fs::read_to_string(dir.join("grasps.jsonl")).unwrap();
    let mut n = 0;
    for line in records.lines() {
        let r: Value = serde_json::from_str(line).unwrap();
        assert_eq!(
            (&r["side"], &r["model_mirrored"], &r["hand"]),
            (&"left".into(), &true.into(), &"default-left".into())
        );
        n += 1;
    }
    assert!(n >= 1);
    // A right hand gets the model as it is, and says nothing.
    let o = bin()
        .args([
            "synth",
            "--grasps",
            "1",
            "--budget",
            "200",
            "--backend",
            "cpu",
            "--json",
        ])
        .args(["--no-scenes", "--no-thumbnails", "-o"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(o.status.success());
    assert!(!String::from_utf8_lossy(&o.stderr).contains("mirrored"));
    let summary: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        (&summary["side"], &summary["model_mirrored"]),
        (&"right".into(), &false.into())
    );
}

#[test]
fn a_model_whose_postures_cannot_be_mapped_onto_a_hand_is_refused() {
    let dir = tempdir("model");
    for (field, value, says) in [
        (
            "zero",
            "rest",
            "its postures' zero is \"rest\", and only flat-referenced postures",
        ),
        (
            "joint_order",
            "smplx",
            "its postures' joint order is \"smplx\", and only MANO's",
        ),
    ] {
        let mut model: Value = serde_json::from_str(&ModelSet::embedded_default().to_json()).unwrap();
        model["models"][0]["postures"][field] = value.into();
        let path = dir.join(format!("{field}.json"));
        std::fs::write(&path, serde_json::to_string(&model).unwrap()).unwrap();
        let o = bin()
            .args(["synth", "--grasps", "1", "--backend", "cpu", "--model"])
            .arg(&path)
            .arg("-o")
            .arg(dir.join("out"))
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{stderr}");
        assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
        assert!(stderr.contains(says), "{stderr}");
    }
}

/// A model trained on a hand's postures gives them back on that hand: a WebXR hand's
/// demonstrations are held on the default hand's axes and carried back onto its own.
#[test]
fn a_model_trained_on_a_rig_gives_its_postures_back_on_that_rig() {
    use graspforge::space::{Demonstrations, TrainConfig, train};
    let webxr = Hand::load(&shared("hands/webxr-generic-hand/left.glb")).unwrap();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(9);
    let mut demos = Demonstrations::default();
    for i in 0..400 {
        let p: Posture = std::array::from_fn(|_| rng.random_range(-0.4f32..0.6));
        demos.postures.push(p);
        demos.sequence.push(i);
        demos.labels.push(String::new());
    }
    let space = train(&demos, &webxr, "all", &TrainConfig::default()).unwrap();
    assert_eq!(space.postures.side, Side::Left);
    let model = space.for_hand(&webxr);
    assert!(model.retargeted && !model.mirrored);
    for k in 0..45 {
        let mean = demos.postures.iter().map(|p| p[k] as f64).sum::<f64>() / 400.0;
        assert!(
            (model.space.pca.mean[k] - mean).abs() < 1e-5,
            "{k}: {} vs {mean}",
            model.space.pca.mean[k]
        );
    }
    // Held on the default hand's axes, the numbers differ from the rig's.
    let differs = (0..45).any(|k| (space.pca.mean[k] - model.space.pca.mean[k]).abs() > 1e-3);
    assert!(differs, "the rig's axes are not the default hand's");
}

/// Model files from before models recorded their postures' frame: a left hand's model
/// stays left; a glTF hand's, rest-referenced then, is refused.
#[test]
fn older_model_files_keep_their_side_or_are_refused() {
    let dir = tempdir("older");
    let mut model: Value = serde_json::from_str(&ModelSet::embedded_default().to_json()).unwrap();
    for m in model["models"].as_array_mut().unwrap() {
        m.as_object_mut().unwrap().remove("postures");
        m["hand"] = "default-left".into();
    }
    let path = dir.join("left.json");
    std::fs::write(&path, serde_json::to_string(&model).unwrap()).unwrap();
    let set = ModelSet::load(&path).unwrap();
    assert!(set.models.iter().all(|m| m.postures.side == Side::Left));
    model["models"][0]["hand"] = "hands/right.glb".into();
    std::fs::write(&path, serde_json::to_string(&model).unwrap()).unwrap();
    let err = ModelSet::load(&path).unwrap_err().to_string();
    assert!(
        err.contains("before postures were flat-referenced: train it again"),
        "{err}"
    );
}
