//! The Ferrari–Canny epsilon against a different method: every hyperplane through six
//! of the wrenches, kept when all of them lie on one side (brute force over subsets,
//! by Gaussian elimination), on analytic contact sets; and the quickhull's facets
//! checked for what a hull must be.

use glam::Vec3;
use graspforge::metric::epsilon::{Contact, Wrench, convex_hull, epsilon, primitive_wrenches, q1};
use rand::{Rng, SeedableRng};

/// The normal of the hyperplane through six points (unit), by elimination on the
/// 5 x 6 matrix of edges; `None` when they are affinely dependent.
fn plane_through(p: &[Wrench; 6]) -> Option<([f64; 6], f64)> {
    let mut m: Vec<[f64; 6]> = (1..6).map(|i| std::array::from_fn(|k| p[i][k] - p[0][k])).collect();
    let mut pivots = Vec::new();
    let mut row = 0;
    for col in 0..6 {
        let Some(best) = (row..5).max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs())) else {
            break;
        };
        if m[best][col].abs() < 1e-10 {
            continue;
        }
        m.swap(row, best);
        for r in 0..5 {
            if r != row {
                let f = m[r][col] / m[row][col];
                for k in 0..6 {
                    m[r][k] -= f * m[row][k];
                }
            }
        }
        pivots.push(col);
        row += 1;
        if row == 5 {
            break;
        }
    }
    if pivots.len() < 5 {
        return None;
    }
    let free = (0..6).find(|c| !pivots.contains(c))?;
    let mut n = [0.0; 6];
    n[free] = 1.0;
    for (r, &c) in pivots.iter().enumerate() {
        n[c] = -m[r][free] / m[r][c];
    }
    let l = n.iter().map(|x| x * x).sum::<f64>().sqrt();
    let n = n.map(|x| x / l);
    let d = (0..6).map(|k| n[k] * p[0][k]).sum();
    Some((n, d))
}

/// Q1 by brute force: the least offset of the supporting hyperplanes through six
/// points (0 when the origin is not strictly inside).
fn brute_q1(w: &[Wrench]) -> f64 {
    let n = w.len();
    let mut best = f64::INFINITY;
    let mut idx = [0usize, 1, 2, 3, 4, 5];
    loop {
        let pts = idx.map(|i| w[i]);
        if let Some((nrm, d)) = plane_through(&pts) {
            let side: Vec<f64> = w
                .iter()
                .map(|x| (0..6).map(|k| nrm[k] * x[k]).sum::<f64>() - d)
                .collect();
            let (lo, hi) = side.iter().fold((0.0f64, 0.0f64), |(a, b), &s| (a.min(s), b.max(s)));
            if hi <= 1e-9 {
                best = best.min(d);
            }
            if lo >= -1e-9 {
                best = best.min(-d);
            }
        }
        // Next 6-subset in lexicographic order.
        let mut i = 5;
        loop {
            if idx[i] < n - 6 + i {
                idx[i] += 1;
                for j in i + 1..6 {
                    idx[j] = idx[j - 1] + 1;
                }
                break;
            }
            if i == 0 {
                return best.max(0.0);
            }
            i -= 1;
        }
    }
}

fn on_ball(points: &[Vec3]) -> Vec<Contact> {
    points
        .iter()
        .map(|&p| Contact::new(p.normalize(), -p.normalize()))
        .collect()
}

#[test]
fn two_opposite_contacts_have_no_force_closure() {
    let pinch = on_ball(&[Vec3::X, Vec3::NEG_X]);
    let w = primitive_wrenches(&pinch, Vec3::ZERO, 1.0, 0.5, 8);
    assert_eq!(q1(&w), 0.0);
    assert_eq!(brute_q1(&w), 0.0);
    // Nor does any pair, however placed.
    let pair = on_ball(&[Vec3::new(1.0, 0.2, 0.0), Vec3::new(-1.0, 0.3, 0.4)]);
    assert_eq!(epsilon(&pair, Vec3::ZERO, 1.0, 0.5, 8), 0.0);
}

#[test]
fn contacts_on_one_side_have_no_force_closure() {
    let cap = on_ball(&[
        Vec3::new(0.0, 0.0, 1.0),
        Vec3::new(0.3, 0.0, 1.0),
        Vec3::new(0.0, 0.3, 1.0),
        Vec3::new(-0.3, -0.3, 1.0),
    ]);
    let w = primitive_wrenches(&cap, Vec3::ZERO, 1.0, 0.5, 8);
    assert_eq!(q1(&w), 0.0);
    assert_eq!(brute_q1(&w), 0.0);
}

#[test]
fn spread_contacts_are_in_force_closure_and_agree_with_brute_force() {
    let s = 1.0 / 3f32.sqrt();
    let tetra: Vec<Vec3> = [[1., 1., 1.], [1., -1., -1.], [-1., 1., -1.], [-1., -1., 1.]]
        .iter()
        .map(|&p| Vec3::from(p) * s)
        .collect();
    // Three around an equator, 120 degrees apart.
    let tri: Vec<Vec3> = (0..3)
        .map(|k| {
            let t = std::f32::consts::TAU * k as f32 / 3.0;
            Vec3::new(t.cos(), t.sin(), 0.0)
        })
        .collect();
    for (name, pts, edges) in [
        ("tetrahedron", &tetra, 8),
        ("three on the equator", &tri, 8),
        ("tetrahedron, 4 edges", &tetra, 4),
    ] {
        let c = on_ball(pts);
        let w = primitive_wrenches(&c, Vec3::ZERO, 1.0, 0.5, edges);
        let (hull, brute) = (q1(&w), brute_q1(&w));
        assert!(hull > 1e-3, "{name}: {hull}");
        assert!(
            (hull - brute).abs() < 1e-4,
            "{name}: quickhull {hull} vs brute force {brute}"
        );
    }
}

#[test]
fn random_contact_sets_agree_with_brute_force() {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(7);
    let mut closed = 0;
    for case in 0..40 {
        let k = rng.random_range(2..=4);
        let contacts: Vec<Contact> = (0..k)
            .map(|_| {
                let p = Vec3::new(
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                    rng.random_range(-1.0..1.0),
                );
                let n = -(p + 0.3
                    * Vec3::new(
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                        rng.random_range(-1.0..1.0),
                    ));
                Contact::new(p, n.normalize())
            })
            .collect();
        let centre = Vec3::new(0.05, -0.02, 0.01);
        let mu = rng.random_range(0.2..0.9);
        let w = primitive_wrenches(&contacts, centre, 1.3, mu, 6);
        let (hull, brute) = (q1(&w), brute_q1(&w));
        assert!(
            (hull - brute).abs() < 1e-4,
            "case {case}: quickhull {hull} vs brute force {brute}"
        );
        closed += (hull > 0.0) as usize;
    }
    // The sweep has both kinds.
    assert!((5..35).contains(&closed), "{closed} of 40 in force closure");
}

#[test]
fn hull_contains_every_point_and_each_facet_touches_six() {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
    let w: Vec<Wrench> = (0..120)
        .map(|_| std::array::from_fn(|_| rng.random_range(-1.0..1.0)))
        .collect();
    let facets = convex_hull(&w).expect("spans six dimensions").facets;
    assert!(facets.len() > 100);
    for f in &facets {
        let worst = w
            .iter()
            .map(|x| (0..6).map(|k| f.normal[k] * x[k]).sum::<f64>() - f.offset)
            .fold(f64::MIN, f64::max);
        assert!(worst < 1e-4, "a point lies {worst} outside a facet");
        for &v in &f.vertices {
            let x = &w[v as usize];
            let s: f64 = (0..6).map(|k| f.normal[k] * x[k]).sum::<f64>() - f.offset;
            assert!(s.abs() < 1e-4, "a facet's vertex is {s} off its plane");
        }
    }
    // A flat set has no hull.
    let flat: Vec<Wrench> = w.iter().map(|x| [x[0], x[1], x[2], x[3], x[4], 0.0]).collect();
    assert_eq!(
        convex_hull(&flat).err(),
        Some(graspforge::metric::epsilon::NoHull::Flat)
    );
}

#[test]
fn the_separation_shortcut_never_changes_q1() {
    // Realistic grasps: 3 to 12 contacts on a sphere, 8-edge cones, some with every
    // normal on one side (separated), some around the ball (in force closure), some
    // nearly balanced; the shortcut's 0 must be the hull's, and it must fire.
    let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
    let (mut shortcut, mut closed) = (0, 0);
    for case in 0..300 {
        let k = rng.random_range(3..=12);
        let spread: f32 = rng.random_range(0.2..3.2);
        let contacts: Vec<Contact> = (0..k)
            .map(|_| {
                let (a, b): (f32, f32) = (rng.random_range(0.0..spread), rng.random_range(0.0..6.283));
                let p = Vec3::new(a.sin() * b.cos(), a.sin() * b.sin(), a.cos());
                Contact::new(p, -p)
            })
            .collect();
        let w = primitive_wrenches(&contacts, Vec3::ZERO, 1.0, 0.5, 8);
        let (fast, hull) = (q1(&w), graspforge::metric::epsilon::q1_of_hull(&w));
        assert_eq!(fast, hull, "case {case}");
        if graspforge::metric::epsilon::separated(&w) {
            shortcut += 1;
            assert_eq!(hull, 0.0, "case {case}: separated, yet the hull has Q1 {hull}");
        }
        closed += (hull > 0.0) as usize;
    }
    assert!(
        shortcut > 50 && closed > 50,
        "{shortcut} separated, {closed} in force closure of 300"
    );
}

/// The hand's contacts: a flat hand lowered palm first onto a box's top face touches
/// it with its palm and phalanges (beyond its sensors), every contact on the face and
/// pushing down into it, none the same as another; 30 cm above it, none.
#[test]
fn the_hands_contacts_are_its_touching_parts_and_none_far_away() {
    use graspforge::hand::{Hand, WristPose};
    use graspforge::mesh::Surface;
    use graspforge::metric::MetricConfig;
    use graspforge::metric::epsilon::{SAME_CONTACT_COS, SAME_CONTACT_M, grasp_contacts, sensor_contacts};

    let surface = Surface::new(crate::common::cuboid(Vec3::new(0.15, 0.15, 0.05)));
    let hand = Hand::default_right();
    let config = MetricConfig::default();
    let posture = [0.0; 45];
    let (palm, facing) = hand.palm();
    let at = |height: f32| WristPose::facing(palm, facing, Vec3::new(0.0, 0.0, 0.05 + height), Vec3::NEG_Z, 0.0);
    let contacts = |wrist: &WristPose| {
        let e = graspforge::eval::cpu::evaluate(&surface, &hand, &posture, wrist, &config, None);
        let sensors = sensor_contacts(&e.sensors, config.contact_tolerance_m);
        (
            sensors.len(),
            grasp_contacts(&e.sensors, &surface, &hand, &posture, wrist, config.contact_tolerance_m),
        )
    };
    assert!(contacts(&at(0.3)).1.is_empty(), "a hand 30 cm away touches nothing");
    // Lower the hand until its lowest part is within the tolerance.
    let mut height = 0.05;
    while contacts(&at(height)).1.is_empty() {
        height -= 0.0002;
        assert!(height > -0.01, "the hand never touched the face");
    }
    let (sensors, all) = contacts(&at(height - 0.0015));
    assert!(
        all.len() > sensors,
        "{} contacts, {sensors} of them sensors'",
        all.len()
    );
    for (i, c) in all.iter().enumerate() {
        assert!(
            (c.point.z - 0.05).abs() < 1e-4,
            "contact {i} at {} is not on the top face",
            c.point
        );
        assert!(
            c.normal.dot(Vec3::NEG_Z) > 0.98,
            "contact {i} pushes along {}",
            c.normal
        );
        for d in &all[..i] {
            assert!(
                d.point.distance(c.point) >= SAME_CONTACT_M || d.normal.dot(c.normal) <= SAME_CONTACT_COS,
                "contact {i} repeats an earlier one"
            );
        }
    }
}
