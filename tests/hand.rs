//! The hand: shipped default, kinematics, mirroring, ranges, hand files, glTF import.

use crate::common;
use common::shared;

use std::f32::consts::FRAC_PI_2;
use std::path::Path;

use glam::Vec3;
use graspforge::eval::throughput::random_posture;
use graspforge::hand::gltf_hand::GltfHand;
use graspforge::hand::posture::{self, exp_map, log_map};
use graspforge::hand::{Group, Hand, POSTURE_LEN, Posture, SENSOR_COUNT, Side, WristPose};
use rand::{Rng, SeedableRng};

fn close(a: Vec3, b: Vec3, tol: f32) -> bool {
    (a - b).length() <= tol
}

#[test]
fn the_shipped_default_hand_is_the_generator_output() {
    let shipped =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/hands/default-right.json")).unwrap();
    assert_eq!(
        shipped,
        Hand::default_right().to_json(),
        "assets/hands/default-right.json is stale: regenerate it with \
         `cargo run --release -- hand --length 0.19 -o assets/hands/default-right.json`"
    );
    let hand = Hand::embedded_default();
    assert_eq!(hand, Hand::default_right());
    assert_eq!(hand.sensors.len(), SENSOR_COUNT);
    for g in Group::ALL {
        assert!(hand.sensors.iter().any(|s| s.group == g), "{g:?}");
    }
    // Every sensor is in a pair, and pairs join different groups.
    for (i, s) in hand.sensors.iter().enumerate() {
        assert!(
            hand.pairs.iter().any(|p| p.sensors.contains(&i)),
            "{} is in no pair",
            s.name
        );
    }
    for p in &hand.pairs {
        assert_ne!(hand.group_of(p.sensors[0]), hand.group_of(p.sensors[1]));
    }
    // Anthropometry: about 19 cm long, the middle finger longest, the thumb on +y.
    assert!((hand.length - 0.19).abs() < 0.005, "{}", hand.length);
    assert!(hand.tips[1].x > hand.tips[0].x && hand.tips[1].x > hand.tips[3].x && hand.tips[3].x > hand.tips[2].x);
    assert!(hand.tips[4].y > hand.tips[0].y);
    for s in &hand.sensors {
        assert!(s.radius > 0.005 && s.radius < 0.02, "{} radius {}", s.name, s.radius);
    }
}

#[test]
fn the_zero_posture_is_the_rest_pose() {
    let hand = Hand::default_right();
    let pose = hand.forward(&[0.0; POSTURE_LEN]);
    for (j, joint) in hand.joints.iter().enumerate() {
        assert_eq!(pose.positions[j], joint.rest);
        assert_eq!(pose.rotations[j], glam::Mat3::IDENTITY);
    }
    assert_eq!(pose.tips, hand.tips);
    let centers = hand.sensor_centers(&[0.0; POSTURE_LEN], &WristPose::default());
    for (c, s) in centers.iter().zip(&hand.sensors) {
        assert!(close(*c, s.rest, 1e-7), "{}", s.name);
    }
}

#[test]
fn known_single_joint_rotations() {
    let hand = Hand::default_right();
    let rest = hand.forward(&[0.0; POSTURE_LEN]);
    // Index MCP flexed by 90 degrees: the proximal phalanx points into the palm (-z).
    let mut p: Posture = [0.0; POSTURE_LEN];
    let axis = hand.joints[0].axes.flexion;
    p[0..3].copy_from_slice(&(axis * FRAC_PI_2).to_array());
    let pose = hand.forward(&p);
    let l1 = (hand.joints[1].rest - hand.joints[0].rest).length();
    assert!(
        close(pose.positions[1], hand.joints[0].rest + Vec3::NEG_Z * l1, 1e-6),
        "{:?}",
        pose.positions[1]
    );
    // The whole finger turns with it, rigidly.
    let tip_dist = (pose.tips[0] - pose.positions[0]).length();
    assert!((tip_dist - (hand.tips[0] - hand.joints[0].rest).length()).abs() < 1e-6);
    assert!(pose.tips[0].z < -0.08);
    // Other digits do not move.
    for j in 3..15 {
        assert_eq!(pose.positions[j], rest.positions[j]);
    }
    // PIP alone: the MCP and PIP stay, the middle phalanx turns.
    let mut p: Posture = [0.0; POSTURE_LEN];
    p[3..6].copy_from_slice(&(hand.joints[1].axes.flexion * FRAC_PI_2).to_array());
    let pose = hand.forward(&p);
    assert_eq!(pose.positions[1], hand.joints[1].rest);
    let l2 = (hand.joints[2].rest - hand.joints[1].rest).length();
    assert!(close(pose.positions[2], hand.joints[1].rest + Vec3::NEG_Z * l2, 1e-6));
    // Abduction of the middle MCP by +10 degrees turns the finger towards the thumb.
    let mut p: Posture = [0.0; POSTURE_LEN];
    p[9..12].copy_from_slice(&(hand.joints[3].axes.abduction * 10f32.to_radians()).to_array());
    let tip = hand.forward(&p).tips[1];
    assert!(tip.y > 0.01 && (tip.z).abs() < 1e-6, "{tip:?}");
    // Thumb flexion brings its tip across the palm (ulnar) and palmar.
    let mut p: Posture = [0.0; POSTURE_LEN];
    for j in 12..15 {
        p[3 * j..3 * j + 3].copy_from_slice(&(hand.joints[j].axes.flexion * 0.6).to_array());
    }
    let thumb = hand.forward(&p).tips[4];
    assert!(
        thumb.y < hand.tips[4].y - 0.02 && thumb.z < hand.tips[4].z - 0.02,
        "{thumb:?}"
    );
}

#[test]
fn exponential_maps() {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
    for _ in 0..1000 {
        let dir = Vec3::new(
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        );
        // Angles below pi, where the exponential map is unique.
        let v = dir.normalize() * rng.random_range(0.0..3.1f32);
        let r = exp_map(v);
        assert!((r.determinant() - 1.0).abs() < 1e-5);
        assert!(
            close(log_map(r), v, 2e-3 * v.length().max(1.0)),
            "{v:?} -> {:?}",
            log_map(r)
        );
        let q = glam::Mat3::from_axis_angle(v.normalize(), v.length());
        assert!((r - q).abs_diff_eq(glam::Mat3::ZERO, 1e-5));
    }
    // Continuous across the small-angle switch.
    let below = exp_map(Vec3::X * posture::SMALL_ANGLE * 0.999);
    let above = exp_map(Vec3::X * posture::SMALL_ANGLE * 1.001);
    assert!((below - above).abs_diff_eq(glam::Mat3::ZERO, 1e-6));
}

#[test]
fn a_mirrored_left_hand_mirrors_every_point() {
    let right = Hand::default_right();
    let left = right.mirrored();
    assert_eq!(left.side, Side::Left);
    assert_eq!(left.id, "default-left");
    assert_eq!(left.mirrored(), right);
    let s = |v: Vec3| Vec3::new(v.x, -v.y, v.z);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(4);
    for _ in 0..100 {
        let p = random_posture(&right, &mut rng);
        let (a, b) = (right.forward(&p), left.forward(&posture::mirror(&p)));
        for j in 0..15 {
            assert!(close(b.positions[j], s(a.positions[j]), 1e-6));
        }
        for d in 0..5 {
            assert!(close(b.tips[d], s(a.tips[d]), 1e-6));
        }
        let ca = right.sensor_centers(&p, &WristPose::default());
        let cb = left.sensor_centers(&posture::mirror(&p), &WristPose::default());
        for (x, y) in ca.iter().zip(&cb) {
            assert!(close(*y, s(*x), 1e-6));
        }
        // Ranges of motion mean the same on both sides.
        assert_eq!(right.range_excess(&p), left.range_excess(&posture::mirror(&p)));
    }
    // The left thumb is on -y and the palm still faces -z.
    assert!(left.tips[4].y < 0.0);
    let mut p: Posture = [0.0; POSTURE_LEN];
    p[0..3].copy_from_slice(&(left.joints[0].axes.flexion * 1.2).to_array());
    assert!(left.forward(&p).tips[0].z < -0.05);
}

#[test]
fn ranges_of_motion_flag_implausible_postures() {
    let hand = Hand::default_right();
    assert_eq!(hand.range_excess(&[0.0; POSTURE_LEN]), (0.0, 0));
    let mut rng = rand_pcg::Pcg64::seed_from_u64(9);
    for _ in 0..100 {
        assert_eq!(hand.range_excess(&random_posture(&hand, &mut rng)).1, 0);
    }
    // Index PIP bent backwards by 60 degrees: 50 degrees past its -10 degree limit.
    let mut p: Posture = [0.0; POSTURE_LEN];
    p[3..6].copy_from_slice(&(hand.joints[1].axes.flexion * -60f32.to_radians()).to_array());
    let (excess, joints) = hand.range_excess(&p);
    assert_eq!(joints, 1);
    assert!((excess - 50f32.to_radians()).abs() < 1e-4, "{excess}");
}

#[test]
fn hand_files_round_trip_and_bad_ones_are_named() {
    let left = Hand::default_right().mirrored();
    let back = Hand::from_json(&left.to_json(), Path::new("left.json")).unwrap();
    assert_eq!(back, left);

    let good = Hand::default_right().to_json();
    let cases: Vec<(String, &str)> = vec![
        (
            good.replacen("\"index_mcp\"", "\"knuckle\"", 1),
            "expected \"index_mcp\"",
        ),
        (good.replacen("\"version\": 2", "\"version\": 7", 1), "version"),
        // Collision geometry: an anchor off its capsule's axis, a palm out of order,
        // a version 2 file without it.
        (
            good.replacen("\"anchor\": \"index_proximal\"", "\"anchor\": \"index_distal\"", 1),
            "not on its axis",
        ),
        (
            good.replacen("          0.063075334,", "          0.0007,", 1),
            "not convex",
        ),
        (
            good[..good.find(",\n  \"collision\"").unwrap()].to_string() + "\n}\n",
            "needs its collision geometry",
        ),
        (
            good.replacen("\"radius_m\": 0.0133", "\"radius_m\": -0.0133", 1),
            "radius",
        ),
        (good.replacen("\"graspforge-hand\"", "\"other\"", 1), "format"),
        (
            good.replacen(
                "\"thumb_distal\",\n        \"index_distal\"",
                "\"index_middle\",\n        \"index_distal\"",
                1,
            ),
            "different groups",
        ),
        (
            good.replacen(
                "\"thumb_distal\",\n        \"index_distal\"",
                "\"thumb_nail\",\n        \"index_distal\"",
                1,
            ),
            "unknown sensor",
        ),
        (
            good.replacen("\"length_m\": 0.1881", "\"length_m\": 188.1", 1),
            "metres",
        ),
        ("{".to_string(), "not JSON"),
        (String::new(), "not JSON"),
    ];
    for (text, needle) in cases {
        assert_ne!(text, good, "the test's edit did not apply for {needle}");
        let err = Hand::from_json(&text, Path::new("bad.json")).unwrap_err().to_string();
        assert!(err.contains("bad.json") && err.contains(needle), "{needle}: {err}");
    }
    // A version 1 file (before collision geometry) still loads, its capsules and palm
    // derived from its sensors: the same as the builder's.
    let v1 =
        good[..good.find(",\n  \"collision\"").unwrap()]
            .to_string()
            .replacen("\"version\": 2", "\"version\": 1", 1)
            + "\n}\n";
    let old = Hand::from_json(&v1, Path::new("v1.json")).unwrap();
    assert_eq!(old.collision, Hand::default_right().collision);
    let err = Hand::resolve("no-such-hand", None).unwrap_err().to_string();
    assert!(err.contains("unknown hand") && err.contains("default-right"), "{err}");
    assert_eq!(Hand::resolve("default-left", None).unwrap(), left);
}

#[test]
fn the_webxr_glb_hands_import() {
    let right = GltfHand::load(&shared("hands/webxr-generic-hand/right.glb"), None).unwrap();
    let left = GltfHand::load(&shared("hands/webxr-generic-hand/left.glb"), None).unwrap();
    assert_eq!(right.hand.side, Side::Right);
    assert_eq!(left.hand.side, Side::Left);
    assert_eq!(right.hand.id, "webxr-generic-hand-right");
    for g in [&right, &left] {
        let h = &g.hand;
        assert_eq!(h.sensors.len(), SENSOR_COUNT);
        assert!(h.length > 0.15 && h.length < 0.21, "{}", h.length);
        // The skin: 2,314 triangles, weights summing to one, bones within the skin.
        assert_eq!(g.skin.triangles.len(), 2314);
        assert_eq!(g.skin.joint_names.len(), 25);
        for w in &g.skin.weights {
            assert!((w.iter().sum::<f32>() - 1.0).abs() < 1e-2);
        }
        for s in &h.sensors {
            assert!(s.radius > 0.004 && s.radius < 0.025, "{} {}", s.name, s.radius);
        }
        // Its fingers flex into the palm like the default hand's.
        let mut p: Posture = [0.0; POSTURE_LEN];
        p[0..3].copy_from_slice(&(h.joints[0].axes.flexion * 1.2).to_array());
        assert!(h.forward(&p).tips[0].z < h.tips[0].z - 0.04);
    }
    assert!(right.hand.tips[4].y > 0.0 && left.hand.tips[4].y < 0.0);
    for g in [&right, &left] {
        let h = &g.hand;
        // The zero posture is the flat hand: every finger's joints and tip on one line
        // along its metacarpal; the thumb's MCP, IP and tip on one line.
        for d in 0..5 {
            let pts: Vec<Vec3> = if d == 4 {
                vec![h.joints[12].rest, h.joints[13].rest, h.joints[14].rest, h.tips[4]]
            } else {
                (0..3).map(|k| h.joints[3 * d + k].rest).chain([h.tips[d]]).collect()
            };
            let along = (pts[pts.len() - 1] - pts[pts.len() - 3]).normalize();
            for w in pts[pts.len() - 3..].windows(2) {
                assert!(
                    (w[1] - w[0]).normalize().dot(along) > 0.99999,
                    "digit {d} is not straight"
                );
            }
        }
        // The file's rest pose is a posture of the flat hand that puts every joint and
        // tip where the file has it: the WebXR hand rests curled, by 10 to 60 degrees.
        let pose = h.forward(&g.rest_posture);
        let flex: f32 = (0..12)
            .map(|j| {
                g.rest_posture[3 * j..3 * j + 3]
                    .iter()
                    .map(|v| v * v)
                    .sum::<f32>()
                    .sqrt()
            })
            .sum();
        assert!(flex.to_degrees() > 40.0, "rest curl {} degrees", flex.to_degrees());
        for j in 0..15 {
            let bind = g.skin.bind_joints[j];
            assert!(
                close(pose.positions[j], bind, 1e-5),
                "{}: {:?} vs {bind:?}",
                h.joints[j].name,
                pose.positions[j]
            );
        }
    }
    // The two files are near mirror images of each other.
    for j in 0..15 {
        let (a, b) = (right.hand.joints[j].rest, left.hand.joints[j].rest);
        assert!(
            close(a, Vec3::new(b.x, -b.y, b.z), 0.005),
            "{}: {a:?} vs {b:?}",
            right.hand.joints[j].name
        );
    }
    // The loaded hand file form, through the common entry point.
    assert_eq!(
        Hand::load(&shared("hands/webxr-generic-hand/right.glb")).unwrap(),
        right.hand
    );
    let err = GltfHand::load(&shared("hands/webxr-generic-hand/right.glb"), Some(Side::Left)).unwrap_err();
    assert!(err.to_string().contains("curl like a Right hand"), "{err}");
    let err = GltfHand::load(&shared("meshes/ycb/power_drill.glb"), None).unwrap_err();
    assert!(
        err.to_string()
            .contains("21 of the 21 required WebXR hand joints are missing: wrist, index-finger-phalanx-proximal,"),
        "{err}"
    );
}

/// A rig's skin read point by point, by brute force, as [`SkinProbe`] documents it:
/// the deepest point, the points in contact, their groups, each digit's nearest gap.
fn skin_by_every_point(
    g: &GltfHand,
    posture: &Posture,
    wrist: &WristPose,
    surface: &graspforge::mesh::Surface,
    config: &graspforge::metric::MetricConfig,
) -> (f32, usize, u32, [f32; 5]) {
    use graspforge::eval::skin::REACH_M;
    let skin = &g.skin;
    let mut points = skin.pose(&g.hand, posture, wrist);
    let owner: Vec<Option<usize>> = skin
        .joints
        .iter()
        .zip(&skin.weights)
        .map(|(js, ws)| {
            let best = (0..4).max_by(|&p, &q| ws[p].total_cmp(&ws[q])).unwrap();
            skin.follows[js[best] as usize].map(|j| j / 3)
        })
        .collect();
    let mut owners = owner.clone();
    for t in &skin.triangles {
        points.push(t.iter().map(|&v| points[v as usize]).sum::<Vec3>() / 3.0);
        owners.push(owner[t[0] as usize]);
    }
    let (mut depth, mut contacts, mut groups, mut gaps) = (0.0f32, 0, [false; 3], [REACH_M; 5]);
    for (p, o) in points.iter().zip(&owners) {
        let Some(sd) = surface.signed_distance_within(*p, REACH_M) else {
            continue;
        };
        let s = sd.distance;
        depth = depth.max(-s);
        if let Some(d) = o {
            gaps[*d] = gaps[*d].min(s.max(0.0));
        }
        if s.abs() <= config.contact_tolerance_m && !config.penetrates(-s) {
            contacts += 1;
            groups[match o {
                Some(4) => 0,
                Some(_) => 1,
                None => 2,
            }] = true;
        }
    }
    (depth, contacts, groups.iter().filter(|&&g| g).count() as u32, gaps)
}

#[test]
fn the_skin_probe_reads_what_every_point_reads_and_a_moved_digit_alone_reads_the_same() {
    use graspforge::eval::skin::{SkinProbe, TOUCH_M};
    use graspforge::mesh::Surface;
    use graspforge::metric::MetricConfig;
    let config = MetricConfig::default();
    let near = config.contact_tolerance_m.max(TOUCH_M);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(26);
    let (mut touching, mut inside) = (0, 0);
    for side in ["right", "left"] {
        let g = GltfHand::load(&shared(&format!("hands/webxr-generic-hand/{side}.glb")), None).unwrap();
        let probe = SkinProbe::new(&g.skin);
        for case in 0..20 {
            let posture = random_posture(&g.hand, &mut rng);
            let wrist = WristPose {
                rotation: Vec3::ZERO,
                translation: Vec3::ZERO,
            };
            // A box somewhere about the hand: through it, touching it, or beside it.
            let posed = g.skin.pose(&g.hand, &posture, &wrist);
            let mean = posed.iter().sum::<Vec3>() / posed.len() as f32;
            let half = Vec3::new(
                rng.random_range(0.01..0.04),
                rng.random_range(0.01..0.04),
                rng.random_range(0.01..0.04),
            );
            let offset = Vec3::new(
                rng.random_range(-0.05..0.05),
                rng.random_range(-0.05..0.05),
                rng.random_range(-0.06..0.0),
            );
            let mut mesh = common::cuboid(half);
            for p in &mut mesh.positions {
                *p += mean + offset;
            }
            let surface = Surface::new(mesh);
            let (depth, contacts, groups, gaps) = skin_by_every_point(&g, &posture, &wrist, &surface, &config);
            let all = probe.touch(&surface, &g.hand, &posture, &wrist, &config, None);
            let (r, _) = probe.reading(&all);
            assert!(
                (r.depth_m - depth).abs() < 1e-6,
                "{side} {case}: depth {} against {depth}",
                r.depth_m
            );
            assert_eq!((r.contacts, r.groups), (contacts, groups), "{side} {case}");
            for d in 0..5 {
                if gaps[d] <= near {
                    assert!(
                        (r.digit_gap[d] - gaps[d]).abs() < 1e-6,
                        "{side} {case} digit {d}: {} {}",
                        r.digit_gap[d],
                        gaps[d]
                    );
                } else {
                    assert!(
                        r.digit_gap[d] > near && r.digit_gap[d] <= gaps[d] + 1e-6,
                        "{side} {case} digit {d}"
                    );
                }
            }
            touching += (contacts > 0) as usize;
            inside += (depth > config.penetration_allowance_m) as usize;
            // One digit moved: re-reading only the skin it moves reads as a full reading.
            let d = rng.random_range(0..5);
            let mut moved = posture;
            for k in 0..3 {
                for a in 0..3 {
                    moved[9 * d + 3 * k + a] += rng.random_range(-0.2..0.2);
                }
            }
            let full = probe.reading(&probe.touch(&surface, &g.hand, &moved, &wrist, &config, None));
            let part = probe.reading(&probe.touch(&surface, &g.hand, &moved, &wrist, &config, Some((&all, d))));
            assert_eq!(
                (full.0.depth_m, full.0.contacts, full.0.groups),
                (part.0.depth_m, part.0.contacts, part.0.groups),
                "{side} {case}"
            );
            assert_eq!(full.1, part.1, "{side} {case}: the same contacts");
            for k in 0..5 {
                assert!(
                    full.0.digit_gap[k] == part.0.digit_gap[k] || full.0.digit_gap[k].min(part.0.digit_gap[k]) > near
                );
            }
        }
    }
    // The cases cover skin in contact and skin deep inside.
    assert!(touching >= 8 && inside >= 4, "touching {touching}, inside {inside}");
}

/// A rig's palm slab is fitted to the skin its palm carries: the WebXR hand's palm is
/// thicker than the default hand's and lies mostly on the palmar side of its bones, so
/// a slab about the bones (as the default hand's) leaves the palm's skin 14 mm out.
#[test]
fn a_rigs_palm_slab_holds_the_skin_its_palm_carries() {
    for side in ["right", "left"] {
        let g = GltfHand::load(&shared(&format!("hands/webxr-generic-hand/{side}.glb")), None).unwrap();
        let palm = g.hand.collision.palm;
        let c = palm.corners;
        let mid = c[0].z;
        assert!(
            c.iter().all(|p| (p.z - mid).abs() < 1e-6),
            "{side}: a flat quadrilateral"
        );
        let wrist = WristPose {
            rotation: Vec3::ZERO,
            translation: Vec3::ZERO,
        };
        let posed = g.skin.pose(&g.hand, &[0.0; POSTURE_LEN], &wrist);
        let turn = |a: Vec3, b: Vec3, p: Vec3| (b.x - a.x) * (p.y - a.y) - (b.y - a.y) * (p.x - a.x);
        let way = turn(c[0], c[1], c[2]).signum();
        let over = |p: Vec3| (0..4).all(|k| way * turn(c[k], c[(k + 1) % 4], p) >= 0.0);
        let z: Vec<f32> = posed
            .iter()
            .enumerate()
            .filter(|&(i, p)| {
                let (js, ws) = (g.skin.joints[i], g.skin.weights[i]);
                let best = (0..4).max_by(|&a, &b| ws[a].total_cmp(&ws[b])).unwrap();
                g.skin.follows[js[best] as usize].is_none() && ws[best] > 0.5 && over(*p)
            })
            .map(|(_, p)| p.z)
            .collect();
        assert!(z.len() > 50, "{side}: {} palm vertices over the slab", z.len());
        let within = z.iter().filter(|&&z| (z - mid).abs() <= palm.radius + 0.001).count();
        let share = within as f32 / z.len() as f32;
        println!(
            "{side}: palm slab at z = {:.1} mm, {:.1} mm thick; {within} of {} palm vertices over it within 1 mm of it",
            mid * 1e3,
            2e3 * palm.radius,
            z.len()
        );
        assert!(
            share >= 0.85,
            "{side}: only {:.0}% of the palm's skin within the slab",
            100.0 * share
        );
    }
}

#[test]
fn the_rigged_default_hand_reads_back_as_the_default_hand() {
    // `graspforge hand default-right -o hand.glb`: a WebXR-named rig whose skin is the
    // hand's collision geometry; read as a glTF hand it is the default hand again (its
    // frame refitted to the joints by the loader: within 4 mm, about a degree).
    let dir = common::tempdir("rigged-default");
    for (id, side) in [("default-right", "right"), ("default-left", "left")] {
        let path = dir.join(format!("{id}.glb"));
        let out = common::bin().args(["hand", id, "-o"]).arg(&path).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let rig = GltfHand::load(&path, None).unwrap();
        let default = Hand::resolve(id, None).unwrap();
        assert_eq!(rig.hand.side.name(), side);
        for (a, b) in rig.hand.joints.iter().zip(&default.joints) {
            let d = (a.rest - b.rest).length();
            assert!(
                d < 0.004,
                "{id} {}: {:.1} mm from the default hand's",
                a.name,
                1000.0 * d
            );
        }
        for (a, b) in rig.hand.sensors.iter().zip(&default.sensors) {
            let d = (a.radius - b.radius).abs();
            assert!(d < 0.0015, "{id} sensor {}: radius {:.1} mm off", a.name, 1000.0 * d);
        }
    }
}
