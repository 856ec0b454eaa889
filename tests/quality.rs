//! The quality measures on analytic shapes: a capsule sunk a known depth into a box
//! (volume against the closed form, to within the voxels' resolution), the hand's
//! depth against its geometry, the diversity of clustered sets, and the command.

use std::f64::consts::PI;
use std::path::Path;

use glam::Vec3;
use graspforge::hand::collision::{Core, Primitive};
use graspforge::hand::{Hand, POSTURE_LEN, Posture, WristPose};
use graspforge::mesh::Surface;
use graspforge::metric::MetricConfig;
use graspforge::quality::diversity::diversity;
use graspforge::quality::volume::overlap_of;
use graspforge::quality::{Object, measure};
use serde_json::Value;

use crate::common;
use common::{bin, cuboid, shared, synth_command, tempdir};

/// A 20 cm box whose top face is at z = 0.
fn slab() -> Surface {
    let mut m = cuboid(Vec3::new(0.1, 0.1, 0.05));
    for p in &mut m.positions {
        p.z -= 0.05;
    }
    Surface::new(m)
}

/// The volume (cm^3) of a capsule of radius r and core length l lying flat, sunk d
/// into a half-space: the circular segment swept along the core, and the two end
/// caps, which make one spherical cap of height d.
fn sunk_capsule_cm3(r: f64, l: f64, d: f64) -> f64 {
    let segment = r * r * ((r - d) / r).acos() - (r - d) * (2.0 * r * d - d * d).sqrt();
    let cap = PI * d * d * (3.0 * r - d) / 3.0;
    (segment * l + cap) * 1e6
}

#[test]
fn a_capsule_sunk_into_a_box_overlaps_its_closed_form() {
    let s = slab();
    let (r, l) = (0.01f32, 0.04f32);
    for d in [0.002f32, 0.004, 0.008] {
        // Off the voxel grid's axes, so that the test is not lucky.
        let z = r - d;
        let core = Core::Segment([Vec3::new(-0.013, 0.0031, z), Vec3::new(-0.013 + l, 0.0047, z)]);
        let l = (core_len(&core)) as f64;
        let got = overlap_of(
            &s,
            &[Primitive {
                core,
                radius: r,
                anchor: 0,
            }],
        );
        let want = sunk_capsule_cm3(r as f64, l, d as f64);
        // Voxel centres decide: the count may be off by the cut face's area times up to
        // half a voxel (0.05 cm); the grid's errors largely cancel, so a tenth of a
        // voxel (0.01 cm) times the face is asked for.
        let face = 2.0 * (2.0 * r as f64 * d as f64 - (d * d) as f64).sqrt() * (l + 2.0 * r as f64) * 1e4;
        let tolerance = 0.01 * face;
        assert!(
            (got - want).abs() <= tolerance,
            "depth {d}: {got} cm^3, closed form {want} (tolerance {tolerance})"
        );
        assert!(got > 0.0);
    }
    // A capsule above the box does not overlap it.
    let above = Core::Segment([Vec3::new(0.0, 0.0, 0.011), Vec3::new(0.04, 0.0, 0.011)]);
    assert_eq!(
        overlap_of(
            &s,
            &[Primitive {
                core: above,
                radius: 0.01,
                anchor: 0
            }]
        ),
        0.0
    );
}

fn core_len(c: &Core) -> f32 {
    match c {
        Core::Segment([a, b]) => a.distance(*b),
        Core::Quad(_) => 0.0,
    }
}

#[test]
fn a_hand_sunk_into_a_box_is_as_deep_as_its_geometry_says() {
    let s = slab();
    let object = Object::new(&s);
    let hand = Hand::default_right();
    let flat = [0.0; POSTURE_LEN];
    // Palm down (the hand frame's -z is the palm's normal), sunk by 3 mm.
    for sink in [0.0f32, 0.003] {
        let lowest = |w: &WristPose| {
            let pose = hand.forward(&flat);
            hand.collision
                .place(&pose, &w.matrix())
                .iter()
                .map(|p| {
                    let z = match p.core {
                        Core::Segment(s) => s.iter().map(|q| q.z).fold(f32::INFINITY, f32::min),
                        Core::Quad(q) => q.iter().map(|q| q.z).fold(f32::INFINITY, f32::min),
                    };
                    z - p.radius
                })
                .fold(f32::INFINITY, f32::min)
        };
        let mut wrist = WristPose {
            rotation: Vec3::ZERO,
            translation: Vec3::new(-0.05, 0.0, 0.05),
        };
        wrist.translation.z -= lowest(&wrist) + sink;
        let q = measure(&object, &hand, &flat, &wrist, &MetricConfig::default());
        assert!(
            (q.penetration_depth_m - sink).abs() < 1e-4,
            "sunk {sink}: depth {}",
            q.penetration_depth_m
        );
        assert!(q.in_contact);
        assert_eq!(q.penetration_volume_cm3 > 0.0, sink > 0.0, "{q:?}");
        // A flat hand on a flat face: all contacts face one way, no force closure.
        assert!(!q.force_closure);
    }
}

#[test]
fn diversity_counts_clusters_and_their_spread() {
    // 20 tight clusters of 5: every cluster found, entropy ln 20, small clusters.
    let points: Vec<Vec<f64>> = (0..100)
        .map(|i| {
            let c = (i / 5) as f64;
            let jitter = (i % 5) as f64 * 1e-4;
            (0..63)
                .map(|k| {
                    if k == 0 {
                        c
                    } else if k == 1 {
                        jitter
                    } else {
                        0.0
                    }
                })
                .collect()
        })
        .collect();
    let d = diversity(&points).unwrap();
    assert!((d.entropy - 20f64.ln()).abs() < 1e-9, "{d:?}");
    assert!(d.cluster_size_cm < 0.03, "{d:?}");
    // One tight cluster: entropy near 0 whatever k-means does with the rest.
    let same: Vec<Vec<f64>> = (0..50).map(|i| vec![1e-6 * i as f64; 63]).collect();
    let d = diversity(&same).unwrap();
    assert!(d.cluster_size_cm < 1e-3, "{d:?}");
    assert!(diversity(&[]).is_none());
}

/// `quality GRASPS MESH --json`, which must succeed.
fn quality_json(grasps: &std::path::Path, mesh: &std::path::Path) -> Value {
    let o = bin()
        .arg("quality")
        .arg(grasps)
        .arg(mesh)
        .arg("--json")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&o.stdout).unwrap()
}

#[test]
fn the_quality_command_measures_every_grasp_and_the_set() {
    let dir = tempdir("quality");
    let mesh = shared("meshes/ycb/tomato_soup_can.obj");
    let o = synth_command(4, 300, &dir)
        .arg("--quality")
        .arg(&mesh)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v = quality_json(&dir.join("grasps.jsonl"), &mesh);
    let rows = v["grasps"].as_array().unwrap();
    let records: Vec<Value> = std::fs::read_to_string(dir.join("grasps.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(rows.len(), records.len());
    for (row, rec) in rows.iter().zip(&records) {
        // The same contacts and conventions as synthesis.
        let (a, b) = (row["epsilon"].as_f64().unwrap(), rec["epsilon"].as_f64().unwrap());
        assert!((a - b).abs() < 1e-6, "{a} vs {b}");
        assert_eq!(row["force_closure"], true);
        assert!(row["penetration_depth_m"].as_f64().unwrap() <= 0.001);
        assert_eq!(row["in_contact"], true);
        let sim = row["sim_displacement_m"].as_array().unwrap();
        assert_eq!(sim.len(), 6);
        let holds = sim.iter().all(|d| d.as_f64().unwrap() < 0.02);
        assert_eq!(row["hold"], holds);
        // synth --quality measured the same, the same way.
        let q = &rec["quality"];
        for key in [
            "penetration_depth_m",
            "penetration_volume_cm3",
            "epsilon",
            "hold",
            "sim_displacement_m",
        ] {
            assert_eq!(row[key], q[key], "{key}");
        }
    }
    assert!((0.0..=1.0).contains(&v["summary"]["hold"].as_f64().unwrap()));
    assert_eq!(v["summary"]["force_closure"], 1.0);
    assert_eq!(v["summary"]["contact_ratio"], 1.0);
    // Without a MESH, the records' own object is measured (not the demo object).
    let o = bin()
        .arg("quality")
        .arg(dir.join("grasps.jsonl"))
        .arg("--json")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(serde_json::from_slice::<Value>(&o.stdout).unwrap(), v);
    // ... and refused, in one line with exit 2, when that file has changed since.
    let changed = dir.join("changed.obj");
    let mut bytes = std::fs::read(&mesh).unwrap();
    bytes.extend_from_slice(b"\n# edited\n");
    std::fs::write(&changed, bytes).unwrap();
    let text = std::fs::read_to_string(dir.join("grasps.jsonl")).unwrap();
    let moved = dir.join("moved.jsonl");
    let quoted = |p: &std::path::Path| serde_json::to_string(&p.display().to_string()).unwrap();
    std::fs::write(&moved, text.replace(&quoted(&mesh), &quoted(&changed))).unwrap();
    let o = bin().arg("quality").arg(&moved).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.trim().lines().count() == 1 && err.contains("differs"), "{err}");
    // A bad file is one line and exit 2.
    let bad = dir.join("bad.jsonl");
    std::fs::write(&bad, "{not json\n").unwrap();
    let o = bin().arg("quality").arg(&bad).arg(&mesh).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(String::from_utf8_lossy(&o.stderr).trim().lines().count(), 1);
}

/// A hand-made hold scene around a cube of half-size `h` at the origin: two digits
/// of three upright links, one on each side along x, the first link lying along the
/// face, their surfaces `gap` from it, each hinge turning its digit towards the cube;
/// the palm and the other digits far below, keeping their posture.
fn pinch(h: f32, gap: f32) -> graspforge::quality::hold::HoldScene {
    use graspforge::quality::hold::{Digit, Hinge, HoldScene, Link, PROTOCOL, PalmSlab};
    let link_r = 0.008;
    let digit = |side: f32, squeeze: bool, far: bool| {
        let x = if far { 0.5 } else { side * (h + link_r + gap) };
        let z0 = if far { 0.5 } else { -h };
        let zs = [z0, z0 + 2.0 * h, z0 + 2.0 * h + 0.015, z0 + 2.0 * h + 0.03];
        // A positive turn about -y moves an upright link at +x towards -x.
        let axis = [0.0, -side, 0.0];
        let links = std::array::from_fn(|k| Link {
            a: [x, 0.0, zs[k]],
            b: [x, 0.0, zs[k + 1]],
            radius: link_r,
            joint: Hinge {
                centre: [x, 0.0, zs[k]],
                axis,
                min_rad: -0.3,
                max_rad: 1.5,
                torque_nm: PROTOCOL.digit_force_n * (zs[3] - zs[k]),
            },
        });
        Digit {
            name: "digit",
            squeeze,
            links,
        }
    };
    HoldScene {
        palm: PalmSlab {
            corners: [
                [0.46, 0.46, 0.5],
                [0.54, 0.46, 0.5],
                [0.54, 0.54, 0.5],
                [0.46, 0.54, 0.5],
            ],
            radius: 0.01,
        },
        digits: [
            digit(1.0, true, false),
            digit(-1.0, true, false),
            digit(1.0, false, true),
            digit(1.0, false, true),
            digit(1.0, false, true),
        ],
    }
}

/// The articulated hold test in physical terms: two digits squeezing a 100 g, 4 cm
/// cube with 3 N each hold it in all six directions under friction 0.5; without
/// friction it slides out along the faces; with a hundredth of the force they cannot
/// press hard enough; digits 8 cm away close on nothing and the cube falls freely
/// (1/2 g t^2 over the hold).
#[test]
fn squeezing_digits_hold_a_cube_by_friction_and_far_digits_let_it_fall() {
    use graspforge::quality::hold::{PROTOCOL, PhysicsObject, Protocol, hold_scene, hold_scene_with};
    let h = 0.02;
    let object = PhysicsObject::new(&cuboid(Vec3::splat(h)));
    let held = hold_scene(&object, &pinch(h, 0.0005));
    assert!(held.hold, "{held:?}");
    // Friction is what holds it along y and down: without it the cube slips out (the
    // squeeze pushes it up onto the curled tips, which then carry it upwards).
    let slippery = Protocol {
        friction: 0.0,
        ..PROTOCOL
    };
    let slid = hold_scene_with(&object, &pinch(h, 0.0005), &slippery);
    assert!(!slid.hold, "{slid:?}");
    assert!(
        slid.displacement_m[2] > PROTOCOL.pass_m && slid.displacement_m[5] > PROTOCOL.pass_m,
        "{slid:?}"
    );
    // And the force: with a hundredth of it the digits cannot press hard enough.
    let weak = Protocol {
        digit_force_n: 0.03,
        ..PROTOCOL
    };
    let weak = hold_scene_with(&object, &pinch(h, 0.0005), &weak);
    assert!(!weak.hold, "{weak:?}");
    // Digits 8 cm away (beyond their reach) curl onto nothing: the cube falls the whole way along y and
    // down (along x it lands on a digit, and upwards the curled digits catch it).
    // Run to the end (no early exit), the fall is free fall's.
    let whole = Protocol {
        rest_speed_m_s: 0.0,
        ..PROTOCOL
    };
    let far = hold_scene_with(&object, &pinch(h, 0.08), &whole);
    assert!(!far.hold, "{far:?}");
    let fall = 0.5 * PROTOCOL.gravity_m_s2 * PROTOCOL.hold_s * PROTOCOL.hold_s;
    for k in [2, 3, 5] {
        let d = far.displacement_m[k];
        assert!(
            (d - fall).abs() < 0.03 * fall,
            "direction {k}: {d} m, the fall is {fall} m"
        );
    }
    // The same input, the same numbers.
    assert_eq!(hold_scene_with(&object, &pinch(h, 0.08), &whole), far);
    // The protocol's early exits give every verdict of the whole runs: a direction
    // stops once the object has moved pass_m (failed) or rests (held, where it
    // rests); the verdict alone stops at the first direction that fails.
    let quick = hold_scene(&object, &pinch(h, 0.08));
    for k in [2, 3, 5] {
        let d = quick.displacement_m[k];
        assert!(d >= PROTOCOL.pass_m && d < 0.2 * fall, "direction {k}: {d} m");
    }
    for (scene, protocol) in [
        (pinch(h, 0.0005), PROTOCOL),
        (pinch(h, 0.0005), slippery),
        (
            pinch(h, 0.0005),
            Protocol {
                digit_force_n: 0.03,
                ..PROTOCOL
            },
        ),
        (pinch(h, 0.08), PROTOCOL),
    ] {
        let a = hold_scene_with(&object, &scene, &protocol);
        let b = hold_scene_with(
            &object,
            &scene,
            &Protocol {
                rest_speed_m_s: 0.0,
                ..protocol
            },
        );
        assert_eq!(a.hold, b.hold, "{a:?} {b:?}");
        for (x, y) in a.displacement_m.iter().zip(&b.displacement_m) {
            assert!(
                x >= &protocol.pass_m && y >= &protocol.pass_m || (x - y).abs() < 0.002,
                "{a:?} {b:?}"
            );
        }
    }
    assert!(graspforge::quality::hold::holds_scene(&object, &pinch(h, 0.0005)));
    assert!(!graspforge::quality::hold::holds_scene(&object, &pinch(h, 0.08)));
}

/// The squeeze is a grip, not a push: when one digit presses three times as hard as
/// the other, the springs of the squeeze (stiffness torque / squeeze_rad) let the
/// cube settle where the two balance, within a centimetre, and the grasp still holds;
/// a bare torque would push it until the weaker digit's joints hit their limits.
#[test]
fn an_unbalanced_squeeze_settles_instead_of_pushing_the_object_out() {
    use graspforge::quality::hold::{PROTOCOL, PhysicsObject, hold_scene};
    let h = 0.02;
    let object = PhysicsObject::new(&cuboid(Vec3::splat(h)));
    let mut scene = pinch(h, 0.0005);
    for l in &mut scene.digits[0].links {
        l.joint.torque_nm *= 3.0;
    }
    let held = hold_scene(&object, &scene);
    assert!(held.hold, "{held:?}");
    assert!(held.squeeze_displacement_m < 0.01, "{held:?}");
    assert!(PROTOCOL.squeeze_rad > 0.0);
}

/// A hand 30 cm from the object touches nothing: not in contact, and nothing holds.
#[test]
fn a_hand_30_cm_away_is_not_in_contact_and_does_not_hold() {
    let dir = tempdir("far-hand");
    let mesh = shared("meshes/ycb/tomato_soup_can.obj");
    let o = synth_command(3, 300, &dir).arg(&mesh).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let records = graspforge::io::read_records(&dir.join("grasps.jsonl")).unwrap();
    let (loaded, _) = graspforge::mesh::load::load(&mesh, &Default::default()).unwrap();
    let surface = Surface::new(loaded);
    let object = Object::new(&surface);
    let hand = Hand::embedded_default();
    let config = MetricConfig::default();
    for (_, r) in &records {
        let near = measure(&object, &hand, &r.posture(), &r.wrist, &config);
        assert!(near.in_contact, "{near:?}");
        let mut w = r.wrist;
        w.translation += Vec3::new(0.3, 0.0, 0.0);
        let far = measure(&object, &hand, &r.posture(), &w, &config);
        assert!(!far.in_contact && !far.hold && far.contacts == 0, "{far:?}");
    }
}

#[test]
fn require_hold_keeps_only_grasps_the_physics_test_holds() {
    let dir = tempdir("require-hold");
    let mesh = shared("meshes/ycb/banana.obj");
    let o = synth_command(4, 300, &dir)
        .args(["--require", "hold"])
        .arg(&mesh)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let records: Vec<Value> = std::fs::read_to_string(dir.join("grasps.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert!(!records.is_empty());
    assert!(
        records
            .iter()
            .all(|r| r["hold"] == true && r["force_closure"] == true && r["sound"] == true)
    );
    // The quality command, run apart, agrees.
    let v = quality_json(&dir.join("grasps.jsonl"), &mesh);
    assert_eq!(v["summary"]["hold"], 1.0, "{}", v["summary"]);
}

#[test]
fn the_quality_experiment_writes_its_table() {
    let dir = tempdir("experiment-quality");
    let o = bin()
        .args(["experiment", "quality", "--grasps", "3", "--backend", "cpu", "-o"])
        .arg(&dir)
        .arg(shared("meshes/ycb/tomato_soup_can.obj"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(dir.join("quality.md")).unwrap();
    assert!(
        md.contains("| tomato_soup_can.obj | 3 |") && md.contains("| all | 3 |"),
        "{md}"
    );
    let rows: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("quality.json")).unwrap()).unwrap();
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0]["force_closure"], 1.0);
    assert_eq!(rows[0]["contact_ratio"], 1.0);
    assert!(rows[0]["sim_displacement_m"]["mean"].as_f64().unwrap() >= 0.0);
}

/// A right-hand MANO CSV of ../shared (its path) and every posture in it.
fn right_hand_postures(rel: &str) -> (std::path::PathBuf, Vec<Posture>) {
    let csv = shared(rel);
    let all = graspforge::space::import::mano::read(&csv, None, graspforge::hand::Side::Right)
        .unwrap()
        .postures;
    (csv, all)
}

/// A MANO CSV's postures of the six YCB objects graspforge's tests use, and the rest.
fn six_objects_and_the_rest(csv: &Path, all: &[Posture]) -> (Vec<Posture>, Vec<Posture>) {
    let text = std::fs::read_to_string(csv).unwrap();
    let objects: Vec<String> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(1).unwrap().to_string())
        .collect();
    let six = ["banana", "mustard", "soup", "scissors", "drill", "cracker"];
    let (mine, others): (Vec<_>, Vec<_>) = all
        .iter()
        .zip(&objects)
        .partition(|(_, o)| six.iter().any(|s| o.contains(s)));
    (
        mine.into_iter().map(|(p, _)| *p).collect(),
        others.into_iter().map(|(p, _)| *p).collect(),
    )
}

/// Naturalness against YCB-Affordance's human grasps, held to figures computed
/// independently (tests/tools/check_natural.py, numpy): the reference against itself
/// is at 0 with precision and recall 1; the grasps of six objects against those of the
/// other 52 lie a median 4.1 degrees from a human one (precision 0.90, profile 5.6);
/// a flat hand lies 11.2 degrees from one.
#[test]
fn naturalness_against_human_grasps_matches_its_independent_figures() {
    use graspforge::quality::natural::{Reference, naturalness};
    let (csv, all) = right_hand_postures("data/ycb_affordance_mano/mano_pose_367.csv");
    let reference = Reference::load(&csv).unwrap();
    assert_eq!(reference.len(), 367);
    let itself = naturalness(&reference, &all);
    assert!(itself.human_nn_deg.iter().all(|&d| d < 1e-3));
    assert_eq!((itself.precision, itself.recall), (1.0, Some(1.0)));
    assert!(itself.profile_deg < 1e-3);
    // Held out by object.
    let (mine, others) = six_objects_and_the_rest(&csv, &all);
    assert_eq!((mine.len(), others.len()), (58, 309));
    let held_out = naturalness(&Reference::new(&others), &mine);
    assert!((held_out.human_nn_deg_median - 4.1).abs() < 0.05, "{held_out:?}");
    assert!((held_out.precision - 0.90).abs() < 0.005, "{held_out:?}");
    assert!((held_out.profile_deg - 5.6).abs() < 0.05, "{held_out:?}");
    let flat = naturalness(&reference, &[[0.0; POSTURE_LEN]]);
    assert!((flat.human_nn_deg[0] - 11.18).abs() < 0.01, "{flat:?}");
    assert_eq!(flat.recall, None);
}

/// Naturalness against DexYCB's captured grasps, the reference for human-likeness,
/// held to figures computed independently (tests/tools/check_natural.py, numpy): the
/// captured grasps of six YCB objects against those of the other 14 lie a median 6.07
/// degrees from one (precision 0.82, profile 1.05); a flat hand lies 17.58 degrees
/// from one.
#[test]
fn naturalness_against_captured_grasps_matches_its_independent_figures() {
    use graspforge::quality::natural::{Reference, naturalness};
    let (csv, all) = right_hand_postures("data/dexycb_mano/dexycb_train_376.csv");
    assert_eq!(all.len(), 376);
    let (mine, others) = six_objects_and_the_rest(&csv, &all);
    assert_eq!((mine.len(), others.len()), (107, 269));
    let held_out = naturalness(&Reference::new(&others), &mine);
    assert!((held_out.human_nn_deg_median - 6.07).abs() < 0.01, "{held_out:?}");
    assert!((held_out.precision - 0.822).abs() < 0.005, "{held_out:?}");
    assert!((held_out.profile_deg - 1.05).abs() < 0.01, "{held_out:?}");
    let flat = naturalness(&Reference::load(&csv).unwrap(), &[[0.0; POSTURE_LEN]]);
    assert!((flat.human_nn_deg[0] - 17.58).abs() < 0.01, "{flat:?}");
}

/// `quality --reference` adds each grasp's distance to the nearest human grasp and the
/// set's naturalness; a bad reference is one line and exit 2.
#[test]
fn the_quality_command_measures_naturalness_against_a_reference() {
    let dir = tempdir("quality-reference");
    let mesh = shared("meshes/ycb/tomato_soup_can.obj");
    let o = synth_command(4, 300, &dir).arg(&mesh).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = shared("data/dexycb_mano/dexycb_train_376.csv");
    let o = bin()
        .arg("quality")
        .arg(dir.join("grasps.jsonl"))
        .arg("--reference")
        .arg(&csv)
        .arg("--json")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: Value = serde_json::from_slice(&o.stdout).unwrap();
    let reference = graspforge::quality::natural::Reference::load(&csv).unwrap();
    let records = graspforge::io::read_records(&dir.join("grasps.jsonl")).unwrap();
    let rows = v["grasps"].as_array().unwrap();
    for (row, (_, r)) in rows.iter().zip(&records) {
        let d = row["human_nn_deg"].as_f64().unwrap();
        assert!((d - reference.nearest_deg(&r.posture()) as f64).abs() < 1e-4, "{d}");
    }
    let n = &v["naturalness"];
    assert_eq!(n["postures"], rows.len());
    assert!((0.0..=1.0).contains(&n["precision"].as_f64().unwrap()));
    assert!(n["profile_deg"].as_f64().unwrap() > 0.0);
    let bad = dir.join("bad.csv");
    std::fs::write(&bad, "global_0,j0_x\n1,2\n").unwrap();
    let o = bin()
        .arg("quality")
        .arg(dir.join("grasps.jsonl"))
        .arg("--reference")
        .arg(&bad)
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    assert_eq!(String::from_utf8_lossy(&o.stderr).trim().lines().count(), 1);
}
