//! The grasp metric M on analytic objects, its hooks, and its invariance.

use std::collections::HashMap;
use std::f32::consts::{FRAC_PI_2, FRAC_PI_4};

use glam::{Mat3, Vec3};
use graspforge::eval::cpu::{evaluate, read_sensor};
use graspforge::eval::throughput::random_candidates;
use graspforge::hand::posture::{exp_map, log_map};
use graspforge::hand::{Group, Hand, WristPose};
use graspforge::mesh::{self, Mesh, Surface};

use crate::common;
use common::cuboid;
use graspforge::metric::{CollisionReading, MetricConfig, PostureTerms, SensorReading, pair_angles, score};
use rand::SeedableRng;

/// A sphere of radius `r` from an octahedron subdivided `levels` times. Its vertices
/// at +-x, +-y, +-z have four-fold symmetric neighbourhoods, so their pseudonormals
/// are exactly radial.
fn sphere(r: f32, levels: usize) -> Mesh {
    let mut pos = vec![Vec3::X, Vec3::NEG_X, Vec3::Y, Vec3::NEG_Y, Vec3::Z, Vec3::NEG_Z];
    let mut tris: Vec<[u32; 3]> = vec![
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    for _ in 0..levels {
        let mut mid: HashMap<(u32, u32), u32> = HashMap::new();
        let mut next = Vec::new();
        let mut midpoint = |a: u32, b: u32, pos: &mut Vec<Vec3>| {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                pos.push((pos[a as usize] + pos[b as usize]).normalize());
                pos.len() as u32 - 1
            })
        };
        for [a, b, c] in tris {
            let (ab, bc, ca) = (
                midpoint(a, b, &mut pos),
                midpoint(b, c, &mut pos),
                midpoint(c, a, &mut pos),
            );
            next.extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
        }
        tris = next;
    }
    Mesh {
        positions: pos.into_iter().map(|p| p * r).collect(),
        triangles: tris,
    }
}

const R: f32 = 0.05;

fn one_pair(a: SensorReading, b: SensorReading, config: &MetricConfig) -> graspforge::metric::Metric {
    score(
        &[a, b],
        &[],
        &[Group::Thumb, Group::Fingers],
        &[[0, 1]],
        config,
        &PostureTerms::default(),
    )
}

fn sensor(s: &Surface, c: Vec3, r: f32) -> SensorReading {
    read_sensor(s, c, r, &MetricConfig::default())
}

#[test]
fn a_sphere_gives_known_gaps_angles_and_penalties() {
    let s = Surface::new(sphere(R, 5));
    assert!(s.topology.watertight());
    let c = MetricConfig::default();
    let (ra, rb, ga, gb) = (0.008, 0.01, 0.003, 0.0125);
    // Antipodal sensors: gaps as placed, the line through the centre, both angles 0.
    let a = sensor(&s, Vec3::X * (R + ra + ga), ra);
    let b = sensor(&s, Vec3::NEG_X * (R + rb + gb), rb);
    assert!(
        (a.gap - ga).abs() < 1e-6 && (b.gap - gb).abs() < 1e-6,
        "{} {}",
        a.gap,
        b.gap
    );
    assert!((a.signed_distance - (ra + ga)).abs() < 1e-6);
    assert!((a.closest_point - Vec3::X * R).length() < 1e-6);
    let m = one_pair(a, b, &c);
    assert!((m.distance - (ga + gb) * 100.0).abs() < 1e-4, "{}", m.distance);
    assert!(m.angle < 1e-3, "{}", m.angle);
    assert_eq!((m.penetration, m.penetrating, m.pairs_in_cone), (0.0, 0, 1));
    assert_eq!(m.contacts, 0);
    assert!((m.total - (m.distance + m.angle)).abs() < 1e-6);

    // Sensors at +x and +y: the line between the contacts makes 45 degrees with each normal.
    let a = sensor(&s, Vec3::X * (R + 0.001), 0.005);
    let b = sensor(&s, Vec3::Y * (R + 0.001), 0.005);
    let [aa, ab] = pair_angles(&a, &b);
    assert!(
        (aa - FRAC_PI_4).abs() < 1e-5 && (ab - FRAC_PI_4).abs() < 1e-5,
        "{aa} {ab}"
    );
    let m = one_pair(a, b, &c);
    // Touching (the spheres overlap the surface), out of the cone (atan 0.5 = 26.6 deg).
    assert_eq!(
        (m.contacts, m.contact_groups, m.pairs_in_cone, m.stable_pairs),
        (2, 2, 0, 0)
    );
    assert_eq!(m.distance, 0.0);

    // A sphere reaching 3 mm in (centre 5 mm outside, radius 8 mm) penetrates: V per
    // pair member, and the depth term; one reaching 0.5 mm in is a pad pressing, not
    // a penetration.
    let a = sensor(&s, Vec3::X * (R + 0.005), 0.008);
    let b = sensor(&s, Vec3::NEG_X * (R + 0.0075), 0.008);
    assert!(a.penetrating && !b.penetrating);
    assert!((a.depth - 0.003).abs() < 1e-6 && (b.depth - 0.0005).abs() < 1e-6);
    let m = one_pair(a, b, &c);
    assert_eq!((m.penetration, m.penetrating), (100.0, 1));
    assert!((m.depth - 100.0 * 0.3).abs() < 1e-3, "{}", m.depth);
    assert!((m.max_penetration_m - 0.003).abs() < 1e-6);
    assert!((m.total - (m.distance + m.angle + m.penetration + m.depth)).abs() < 1e-4);
    assert_eq!(m.stable_pairs, 0);
    // Both at the same contact point: the line has no direction, a right angle each.
    assert_eq!(pair_angles(&a, &a), [FRAC_PI_2; 2]);
}

#[test]
fn a_box_gives_exact_terms_and_penetration_flips_at_the_surface() {
    let h = Vec3::new(0.05, 0.03, 0.02);
    let s = Surface::new(cuboid(h));
    assert!(s.topology.watertight());
    let c = MetricConfig::default();
    let r = 0.008;
    let top = sensor(&s, Vec3::new(0.01, 0.0, h.z + r + 0.004), r);
    let bottom = sensor(&s, Vec3::new(0.01, 0.0, -h.z - r - 0.001), r);
    let m = one_pair(top, bottom, &c);
    assert!((m.distance - 0.5).abs() < 1e-4, "{}", m.distance);
    assert!(m.angle < 1e-3);
    assert_eq!((m.contacts, m.pairs_in_cone, m.stable_pairs), (1, 1, 0));

    // Adjacent faces: contacts (0, 0, hz) and (hx, 0, 0).
    let a = sensor(&s, Vec3::new(0.0, 0.0, h.z + 0.01), r);
    let b = sensor(&s, Vec3::new(h.x + 0.01, 0.0, 0.0), r);
    let u = (Vec3::new(h.x, 0.0, 0.0) - Vec3::new(0.0, 0.0, h.z)).normalize();
    let [aa, ab] = pair_angles(&a, &b);
    assert!((aa - u.dot(Vec3::NEG_Z).acos()).abs() < 1e-5 && (ab - (-u).dot(Vec3::NEG_X).acos()).abs() < 1e-5);

    // Penetration flips where the sphere reaches the allowance (1 mm) into the face:
    // a centre at r - 1 mm above it; the sphere's depth is exact on either side.
    let allowance = c.penetration_allowance_m;
    for eps in [1e-5f32, 1e-4, 1e-3] {
        let deeper = sensor(&s, Vec3::new(0.01, 0.01, h.z + r - allowance - eps), r);
        let shallower = sensor(&s, Vec3::new(0.01, 0.01, h.z + r - allowance + eps), r);
        assert!(deeper.penetrating && !shallower.penetrating, "{eps}");
        assert!(
            (deeper.depth - (allowance + eps)).abs() < 2e-6,
            "{eps}: {}",
            deeper.depth
        );
    }
    // Touching without sinking: no penetration, no gap, zero depth.
    let on = sensor(&s, Vec3::new(0.01, 0.01, h.z + r), r);
    assert!(!on.penetrating && on.gap < 1e-6 && on.depth < 1e-6, "{on:?}");
    // A larger allowance admits more; a centre inside is deep whatever the allowance.
    let loose = MetricConfig {
        penetration_allowance_m: 0.004,
        ..c
    };
    assert!(!read_sensor(&s, Vec3::new(0.01, 0.01, h.z + r - 0.003), r, &loose).penetrating);
    assert!(read_sensor(&s, Vec3::ZERO, r, &loose).penetrating);
    assert!(sensor(&s, Vec3::ZERO, r).depth > h.z);
}

#[test]
fn the_feasibility_and_joint_limit_hooks() {
    let s = Surface::new(sphere(R, 3));
    let a = sensor(&s, Vec3::X * 0.06, 0.008);
    let b = sensor(&s, Vec3::NEG_X * 0.06, 0.008);
    let c = MetricConfig::default();
    let base = one_pair(a, b, &c);
    let terms = |density| PostureTerms {
        range_excess: 0.5,
        joints_out_of_range: 2,
        density,
    };
    let with_density = |d| score(&[a, b], &[], &[Group::Thumb, Group::Palm], &[[0, 1]], &c, &terms(d));
    let m = with_density(Some((-3.0, -2.0)));
    // One nat below tau: the penalty and the slope's 10 per nat.
    assert_eq!((m.feasibility, m.joint_limit, m.joints_out_of_range), (1010.0, 5.0, 2));
    assert_eq!(m.log_density, Some(-3.0));
    assert!((m.total - (base.total + 1015.0)).abs() < 1e-3);
    // The slope counts 100 nats at most; a NaN density is infeasible, never silently
    // fine, and counts as many.
    for far in [-1e9, f32::NAN] {
        let m = with_density(Some((far, -2.0)));
        assert_eq!(m.feasibility, 1000.0 + 10.0 * graspforge::metric::MAX_INFEASIBLE_EXCESS);
    }
    assert_eq!(with_density(Some((-1.0, -2.0))).feasibility, 0.0);
    assert!(
        MetricConfig {
            friction: f32::NAN,
            ..c
        }
        .validate()
        .is_err()
    );
}

#[test]
fn m_is_unchanged_by_one_rigid_motion_of_object_and_hand() {
    let (bottle, _) = mesh::load_demo(&Default::default()).unwrap();
    let hand = Hand::default_right();
    let c = MetricConfig::default();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(21);
    let rot = exp_map(Vec3::new(0.4, -1.1, 2.0));
    let shift = Vec3::new(0.3, -0.2, 1.5);
    let moved = Mesh {
        positions: bottle.positions.iter().map(|&p| rot * p + shift).collect(),
        triangles: bottle.triangles.clone(),
    };
    let (a, b) = (Surface::new(bottle), Surface::new(moved));
    let cands = random_candidates(&a, &hand, 300, &mut rng);
    let mut compared = 0;
    for cand in &cands {
        let w = &cand.wrist;
        let r: Mat3 = rot * exp_map(w.rotation);
        let moved_wrist = WristPose {
            rotation: log_map(r),
            translation: rot * w.translation + shift,
        };
        let ea = evaluate(&a, &hand, &cand.posture, w, &c, None);
        let eb = evaluate(&b, &hand, &cand.posture, &moved_wrist, &c, None);
        // Skip the rare grasp with a sensor within 10 um of a threshold.
        if common::near_threshold(&ea, &c) || common::near_threshold(&eb, &c) {
            continue;
        }
        let (ma, mb) = (ea.metric, eb.metric);
        assert!(
            (ma.total - mb.total).abs() <= 1e-3 * ma.total.max(1.0),
            "{} vs {}",
            ma.total,
            mb.total
        );
        assert!((ma.distance - mb.distance).abs() <= 1e-3 * ma.distance.max(1.0));
        assert_eq!(
            (ma.penetrating, ma.colliding, ma.contacts, ma.contact_groups),
            (mb.penetrating, mb.colliding, mb.contacts, mb.contact_groups)
        );
        assert!((ma.hand_penetration_m - mb.hand_penetration_m).abs() <= 1e-5);
        compared += 1;
    }
    assert!(compared > 250, "{compared}");
}

/// The collision terms: V per penetrating primitive, the depth term, the hand's
/// deepest point, and soundness.
#[test]
fn collision_readings_enter_the_metric() {
    let c = MetricConfig::default();
    let s = Surface::new(sphere(R, 3));
    let far = sensor(&s, Vec3::X * 0.07, 0.008);
    let touching = |p: Vec3| sensor(&s, p * (R + 0.0085), 0.008);
    let capsule = |sd: f32| CollisionReading::new(0.01, true, sd, Vec3::ZERO, Vec3::ZERO, &c);
    // A capsule of radius 10 mm whose core is 7 mm from the surface reaches 3 mm in.
    let deep = capsule(0.007);
    assert!(deep.penetrating && (deep.depth - 0.003).abs() < 1e-6);
    let shallow = capsule(0.0095);
    assert!(!shallow.penetrating && (shallow.depth - 0.0005).abs() < 1e-6);
    let groups = [Group::Thumb, Group::Fingers, Group::Palm, Group::Fingers];
    let pairs = [[0, 1], [1, 2], [0, 2]];
    let readings = [touching(Vec3::X), touching(Vec3::NEG_X), touching(Vec3::Y), far];
    let base = score(&readings, &[shallow], &groups, &pairs, &c, &PostureTerms::default());
    assert_eq!((base.colliding, base.penetration, base.depth), (0, 0.0, 0.0));
    assert!((base.hand_penetration_m - 0.0005).abs() < 1e-6);
    assert!(base.is_sound(), "{base:?}");
    let m = score(
        &readings,
        &[shallow, deep],
        &groups,
        &pairs,
        &c,
        &PostureTerms::default(),
    );
    assert_eq!((m.colliding, m.penetration), (1, 100.0));
    assert!((m.depth - 30.0).abs() < 1e-3, "{}", m.depth);
    assert!((m.hand_penetration_m - 0.003).abs() < 1e-6);
    assert!((m.total - base.total - 130.0).abs() < 1e-3);
    assert!(!m.is_sound());
    // Two contacts, or contacts of one group, are not enough.
    let two = score(
        &readings[..2],
        &[],
        &groups[..2],
        &[[0, 1]],
        &c,
        &PostureTerms::default(),
    );
    assert_eq!((two.contacts, two.contact_groups), (2, 2));
    assert!(!two.is_sound());
    let one_group = score(
        &readings,
        &[],
        &[Group::Fingers; 4],
        &pairs,
        &c,
        &PostureTerms::default(),
    );
    assert_eq!((one_group.contacts, one_group.contact_groups), (3, 1));
    assert!(!one_group.is_sound());
    // The allowance is bounded.
    assert!(
        MetricConfig {
            penetration_allowance_m: 0.02,
            ..c
        }
        .validate()
        .is_err()
    );
}
