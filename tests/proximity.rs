//! The hand's collision geometry and its queries: segment and quadrilateral distances
//! against dense sampling, the bounded BVH query against brute force on the shared
//! meshes, the drawn hand inside the colliding one, and known depths through the
//! whole evaluation.

use crate::common;
use common::{cuboid, shared};

use glam::{Vec3, Vec3A};
use graspforge::eval::cpu::evaluate;
use graspforge::hand::collision::Core;
use graspforge::hand::shape::posed_hand;
use graspforge::hand::{Hand, POSTURE_LEN, WristPose};
use graspforge::mesh::segment::{point_quad, quad_triangle, segment_segment, segment_triangle};
use graspforge::mesh::{self, LoadOptions, Surface};
use graspforge::metric::MetricConfig;
use rand::{Rng, SeedableRng};

fn v(rng: &mut impl Rng, s: f32) -> Vec3A {
    Vec3A::new(
        rng.random_range(-s..s),
        rng.random_range(-s..s),
        rng.random_range(-s..s),
    )
}

/// The smallest distance between points sampled on a segment and on a triangle: an
/// upper bound of the true distance, within the sampling step of it.
fn sampled(p: Vec3A, q: Vec3A, tri: [Vec3A; 3], n: usize) -> f32 {
    let mut best = f32::INFINITY;
    for i in 0..=n {
        let x = p + (q - p) * (i as f32 / n as f32);
        for a in 0..=n {
            for b in 0..=n - a {
                let (u, w) = (a as f32 / n as f32, b as f32 / n as f32);
                let y = tri[0] + (tri[1] - tri[0]) * u + (tri[2] - tri[0]) * w;
                best = best.min((x - y).length());
            }
        }
    }
    best
}

#[test]
fn segment_and_quad_distances_agree_with_sampling() {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(11);
    let n = 40;
    for case in 0..300 {
        let (p, q) = (v(&mut rng, 1.0), v(&mut rng, 1.0));
        let tri = [v(&mut rng, 1.0), v(&mut rng, 1.0), v(&mut rng, 1.0)];
        let (d2, on_seg, on_tri) = segment_triangle(p, q, tri[0], tri[1], tri[2]);
        let d = d2.sqrt();
        // The reported points realise the distance and lie on their shapes.
        assert!(((on_seg - on_tri).length() - d).abs() < 1e-4, "case {case}");
        let (s_on, _, _) = segment_segment(p, q, on_seg, on_seg);
        assert!(s_on < 1e-8, "case {case}: the segment point is off the segment");
        let (t2, _) = point_quad(on_tri, &[tri[0], tri[1], tri[2], tri[2]]);
        assert!(t2 < 1e-8, "case {case}: the triangle point is off the triangle");
        // Sampling can only find more; with this step it finds no more than 0.1 more.
        let s = sampled(p, q, tri, n);
        assert!(d <= s + 1e-5, "case {case}: {d} > sampled {s}");
        assert!(s - d <= 0.12, "case {case}: {d} far below sampled {s}");
    }
    // A planar convex quadrilateral against triangles: the best of its two halves.
    for case in 0..300 {
        let (c, a, b) = (v(&mut rng, 0.5), v(&mut rng, 1.0), v(&mut rng, 1.0));
        let quad = [c - a - b, c + a - b, c + a + b, c - a + b];
        let tri = [v(&mut rng, 1.0), v(&mut rng, 1.0), v(&mut rng, 1.0)];
        let (d2, on_quad, on_tri) = quad_triangle(&quad, tri[0], tri[1], tri[2]);
        let halves = [[quad[0], quad[1], quad[2]], [quad[0], quad[2], quad[3]]];
        let mut best = f32::INFINITY;
        for h in halves {
            for (e0, e1) in [(tri[0], tri[1]), (tri[1], tri[2]), (tri[2], tri[0])] {
                best = best.min(segment_triangle(e0, e1, h[0], h[1], h[2]).0);
            }
            for (e0, e1) in [(h[0], h[1]), (h[1], h[2]), (h[2], h[0])] {
                best = best.min(segment_triangle(e0, e1, tri[0], tri[1], tri[2]).0);
            }
        }
        assert!(
            (d2.sqrt() - best.sqrt()).abs() < 1e-5,
            "case {case}: {} vs {}",
            d2.sqrt(),
            best.sqrt()
        );
        assert!(((on_quad - on_tri).length_squared() - d2).abs() < 1e-5);
        assert!(point_quad(on_quad, &quad).0 < 1e-8);
    }
}

#[test]
fn the_bounded_query_equals_brute_force_on_the_shared_meshes() {
    for rel in [
        "meshes/stanford/bunny_16301.ply",
        "meshes/ycb/mustard_bottle.obj",
        "meshes/stanford/bunny_69451.ply",
    ] {
        let (m, _) = mesh::load(&shared(rel), &LoadOptions::default()).unwrap();
        let s = Surface::new(m);
        let (lo, hi) = s.mesh.bounds().unwrap();
        let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
        let (mut found, mut none) = (0, 0);
        for _ in 0..200 {
            let t = Vec3::new(rng.random(), rng.random(), rng.random());
            let centre = lo - Vec3::splat(0.04) + t * (hi - lo + Vec3::splat(0.08));
            let dir = Vec3::from(v(&mut rng, 1.0)).normalize_or(Vec3::X);
            let side = Vec3::from(v(&mut rng, 1.0)).cross(dir).normalize_or(Vec3::Y);
            let len = rng.random_range(0.005..0.05);
            let bound = rng.random_range(0.002..0.03);
            for core in [
                Core::Segment([centre - dir * len, centre + dir * len]),
                Core::Quad([
                    centre - dir * len - side * 0.6 * len,
                    centre + dir * len - side * 0.6 * len,
                    centre + dir * len + side * 0.6 * len,
                    centre - dir * len + side * 0.6 * len,
                ]),
            ] {
                let (a, b) = (s.proximity(core, bound), s.proximity_brute_force(core, bound));
                match (a, b) {
                    (Some(a), Some(b)) => {
                        assert!(
                            (a.distance - b.distance).abs() <= 1e-6,
                            "{rel}: {} vs {}",
                            a.distance,
                            b.distance
                        );
                        found += 1;
                    }
                    (None, None) => none += 1,
                    (a, b) => panic!("{rel}: BVH {a:?} against brute force {b:?}"),
                }
            }
        }
        assert!(found > 40 && none > 40, "{rel}: {found} found, {none} not");
    }
}

/// Every vertex of the drawn and exported hand lies inside its collision geometry
/// (within f32 rounding), so nothing drawn reaches deeper than the primitives say.
#[test]
fn the_drawn_hand_lies_inside_the_colliding_hand() {
    let mut rng = rand_pcg::Pcg64::seed_from_u64(2);
    for hand in [
        Hand::default_right(),
        Hand::default_right().mirrored(),
        Hand::anthropometric(0.16),
    ] {
        for _ in 0..20 {
            let mut posture = [0.0; POSTURE_LEN];
            posture.iter_mut().for_each(|p| *p = rng.random_range(-0.4..0.8));
            let wrist = WristPose {
                rotation: Vec3::new(0.3, -0.2, 1.0),
                translation: Vec3::new(0.1, 0.2, -0.3),
            };
            let drawn = posed_hand(&hand, &posture, &wrist);
            let pose = hand.forward(&posture);
            let prims = hand.collision.place(&pose, &wrist.matrix());
            for p in &drawn.positions {
                let inside = prims.iter().any(|prim| {
                    let d = match prim.core {
                        Core::Segment([a, b]) => segment_segment(a.into(), b.into(), (*p).into(), (*p).into()).0.sqrt(),
                        Core::Quad(q) => point_quad((*p).into(), &q.map(Vec3A::from)).0.sqrt(),
                    };
                    d <= prim.radius + 1e-6
                });
                assert!(inside, "{}: a drawn vertex lies outside every primitive", hand.id);
            }
        }
    }
}

/// A flat hand lowered palm-first onto a box's top face: the palm's slab reaches
/// exactly as deep as it is lowered, penetrates once that passes the allowance, and
/// the reported depth of the hand is the slab's, on the CPU path end to end.
#[test]
fn a_palm_sunk_a_known_depth_reports_that_depth() {
    let top = 0.05;
    let s = Surface::new(cuboid(Vec3::new(0.3, 0.3, top)));
    let hand = Hand::default_right();
    let c = MetricConfig::default();
    let palm = hand.collision.palm;
    // The hand frame's palm faces -z; with no rotation the palm's lowest point is the
    // quadrilateral's plane (z = 0 in the hand frame) minus the palm's radius.
    for sink in [0.0005f32, 0.0015, 0.004, 0.009] {
        let wrist = WristPose {
            rotation: Vec3::ZERO,
            translation: Vec3::new(0.0, 0.0, top + palm.radius - sink),
        };
        let e = evaluate(&s, &hand, &[0.0; POSTURE_LEN], &wrist, &c, None);
        let p = e.collisions.last().unwrap();
        assert!(p.found, "sunk {sink}");
        assert!((p.depth - sink).abs() < 1e-5, "sunk {sink}: palm depth {}", p.depth);
        assert_eq!(p.penetrating, sink > c.penetration_allowance_m, "sunk {sink}");
        // The flat fingers hang at their rest height, the thumb lower: the deepest
        // point of the hand is the thumb's or the palm's.
        assert!(e.metric.hand_penetration_m >= sink - 1e-5);
    }
    // Lifted clear: nothing found within the bound, nothing penetrating, depth 0.
    let wrist = WristPose {
        rotation: Vec3::ZERO,
        translation: Vec3::new(0.0, 0.0, top + palm.radius + 0.05),
    };
    let e = evaluate(&s, &hand, &[0.0; POSTURE_LEN], &wrist, &c, None);
    assert!(e.collisions.iter().all(|k| !k.found && k.depth == 0.0));
    assert_eq!((e.metric.colliding, e.metric.hand_penetration_m), (0, 0.0));
}

/// A capsule sunk a known depth into a box face, through its sensor's side and the
/// bounded query: the depth within 1e-5 m, penetration from the allowance on.
#[test]
fn a_finger_sunk_a_known_depth_reports_that_depth() {
    let s = Surface::new(cuboid(Vec3::new(0.2, 0.2, 0.02)));
    let hand = Hand::default_right();
    let c = MetricConfig::default();
    // Turn the hand palm-down, index finger straight along +x above the top face, and
    // lower it until the index proximal capsule's lowest point is `sink` inside.
    let pose = hand.forward(&[0.0; POSTURE_LEN]);
    let cap = hand.collision.capsules[0];
    let [a, b] = graspforge::hand::collision::segment_of(&pose, 0);
    for sink in [0.0003f32, 0.002, 0.006] {
        // The flat hand's index proximal core is level in the hand frame (z = 0 at its
        // joint); put the lowest of its ends `radius - sink` above the face.
        let low = a.z.min(b.z);
        let wrist = WristPose {
            rotation: Vec3::ZERO,
            translation: Vec3::new(-0.15, 0.0, 0.02 + cap.radius - sink - low),
        };
        let e = evaluate(&s, &hand, &[0.0; POSTURE_LEN], &wrist, &c, None);
        let k = e.collisions[0];
        assert!((k.depth - sink).abs() < 1e-5, "sunk {sink}: {}", k.depth);
        assert_eq!(k.penetrating, sink > c.penetration_allowance_m);
    }
}
