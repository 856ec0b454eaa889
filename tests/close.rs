//! The closing step: a hand above an object clears, approaches and closes without
//! reaching into it, and its digits end touching.

use glam::Vec3;
use graspforge::eval::cpu::evaluate;
use graspforge::hand::{Hand, POSTURE_LEN, WristPose};
use graspforge::mesh::{Mesh, Surface};
use graspforge::metric::MetricConfig;
use graspforge::optimize::close::{Start, Synergy, TOUCH_M, close};

/// A 3 cm bar 40 cm long along the hand frame's y axis, 6 cm along x from the wrist.
fn bar() -> Surface {
    bar_along(0.2, 0.0)
}

/// A 3 cm bar `2 half` long along the hand frame's y axis, centred at `y`, 6 cm along x
/// from the wrist.
fn bar_along(half: f32, y: f32) -> Surface {
    let mesh = cylinder(0.015, half, 48);
    // Swapping x and y mirrors: the triangles turn round to face out again.
    Surface::new(Mesh {
        positions: mesh
            .positions
            .iter()
            .map(|p| Vec3::new(p.y + 0.06, p.x + y, p.z))
            .collect(),
        triangles: mesh.triangles.iter().map(|t| [t[0], t[2], t[1]]).collect(),
    })
}

/// The wrist with the palm 4 cm above the bar, the hand frame's axes the world's.
fn above_the_bar(hand: &Hand) -> WristPose {
    WristPose {
        rotation: Vec3::ZERO,
        translation: Vec3::new(0.0, 0.0, 0.015 + hand.collision.palm.radius + 0.04),
    }
}

/// Closes on the object itself (no proxy) with the hand's human synergy and no model.
fn close_plain(
    s: &Surface,
    hand: &Hand,
    posture: &[f32; POSTURE_LEN],
    wrist: &WristPose,
    c: &MetricConfig,
    start: Start,
) -> ([f32; POSTURE_LEN], WristPose, graspforge::optimize::close::Closing) {
    close(s, 0.0, hand, &Synergy::human(hand), None, posture, wrist, c, start)
}

/// A closed cylinder along x, radius r, from -l to l.
fn cylinder(r: f32, l: f32, n: usize) -> Mesh {
    let mut positions = vec![Vec3::new(-l, 0.0, 0.0), Vec3::new(l, 0.0, 0.0)];
    for end in [-l, l] {
        for k in 0..n {
            let a = std::f32::consts::TAU * k as f32 / n as f32;
            positions.push(Vec3::new(end, r * a.cos(), r * a.sin()));
        }
    }
    let ring = |e: usize, k: usize| (2 + e * n + k % n) as u32;
    let mut triangles = Vec::new();
    for k in 0..n {
        triangles.push([0, ring(0, k + 1), ring(0, k)]);
        triangles.push([1, ring(1, k), ring(1, k + 1)]);
        triangles.push([ring(0, k), ring(0, k + 1), ring(1, k + 1)]);
        triangles.push([ring(0, k), ring(1, k + 1), ring(1, k)]);
    }
    Mesh { positions, triangles }
}

#[test]
fn a_flat_hand_over_a_bar_closes_around_it() {
    // A 3 cm bar along the hand frame's y axis, 4 cm below the palm: the flat hand
    // (zero posture) approaches and its fingers wrap it.
    let s = bar();
    assert!(s.topology.watertight());
    let hand = Hand::default_right();
    let c = MetricConfig::default();
    let wrist = above_the_bar(&hand);
    let flat = [0.0; POSTURE_LEN];
    let before = evaluate(&s, &hand, &flat, &wrist, &c, None);
    assert_eq!(before.metric.contacts, 0);
    let (posture, wrist2, closing) = close_plain(&s, &hand, &flat, &wrist, &c, Start::AsFound);
    // It approached about the 4 cm gap (the palm or a finger touching first).
    assert!(closing.approach_m > 0.02 && closing.approach_m < 0.045, "{closing:?}");
    assert_eq!(closing.retreat_m, 0.0);
    let after = evaluate(&s, &hand, &posture, &wrist2, &c, None);
    let m = after.metric;
    assert_eq!((m.penetrating, m.colliding), (0, 0), "{m:?}");
    assert!(m.hand_penetration_m <= c.penetration_allowance_m);
    // The four fingers wrap the bar: each touches it, and sensors of two groups do.
    assert!(closing.touching >= 4, "{closing:?}");
    assert!(m.contacts >= 3 && m.contact_groups >= 2, "{m:?}");
    // Flexion only grew, within the ranges of motion.
    assert!(closing.flexion_change_rad > 1.0);
    assert_eq!(m.joints_out_of_range, 0);
}

/// A finger that finds nothing comes to rest curled as its neighbours are, never
/// straight while they wrap: a bar that ends short of the index finger.
#[test]
fn a_finger_that_touches_nothing_curls_as_its_neighbours() {
    // From y = -10 cm to 0: the index finger lies beyond its end.
    let s = bar_along(0.05, -0.05);
    let hand = Hand::default_right();
    let c = MetricConfig::default();
    let wrist = above_the_bar(&hand);
    let flat = [0.0; POSTURE_LEN];
    let (posture, wrist2, closing) = close_plain(&s, &hand, &flat, &wrist, &c, Start::AsFound);
    let m = evaluate(&s, &hand, &posture, &wrist2, &c, None).metric;
    assert_eq!((m.penetrating, m.colliding), (0, 0), "{m:?}");
    assert!(closing.touching >= 3, "{closing:?}");
    let flexion = |d: usize| -> f32 { (0..3).map(|k| hand.flexion(&posture, 3 * d + k).0).sum() };
    // The index (digit 0) misses the bar and, as found, would go back flat; the middle
    // (1) wraps it, and the index curls nearly as far (its DIP follows at its own
    // rate, so it may stop a little short of the middle's sum).
    let (index, middle) = (flexion(0), flexion(1));
    assert!(middle > 1.0, "middle {middle}");
    assert!(index >= 0.85 * middle, "index {index} middle {middle}");
}

#[test]
fn a_hand_inside_an_object_backs_out_first() {
    let s = bar();
    let hand = Hand::default_right();
    let c = MetricConfig::default();
    // The palm sunk 8 mm into the bar.
    let wrist = WristPose {
        rotation: Vec3::ZERO,
        translation: Vec3::new(0.0, 0.0, 0.015 + hand.collision.palm.radius - 0.008),
    };
    let flat = [0.0; POSTURE_LEN];
    assert!(evaluate(&s, &hand, &flat, &wrist, &c, None).metric.colliding > 0);
    let (posture, wrist2, closing) = close_plain(&s, &hand, &flat, &wrist, &c, Start::AsFound);
    assert!(closing.retreat_m >= 0.008 - TOUCH_M, "{closing:?}");
    let m = evaluate(&s, &hand, &posture, &wrist2, &c, None).metric;
    assert_eq!((m.penetrating, m.colliding), (0, 0), "{m:?}");
}

#[test]
fn open_fingers_straightens_them_before_the_approach() {
    // Fingers curled (flexion about each joint's own axis), 4 cm above the bar: opened
    // first, the four fingers straighten to a reaching hand's slight flexion (the thumb
    // beside the palm), the hand comes down and they wrap the bar from there.
    let s = bar();
    let hand = Hand::default_right();
    let c = MetricConfig::default();
    let wrist = above_the_bar(&hand);
    let mut curled = [0.0; POSTURE_LEN];
    for j in 0..12 {
        let a = hand.joints[j].axes.flexion * 0.8;
        curled[3 * j..3 * j + 3].copy_from_slice(&a.to_array());
    }
    let (_, _, as_found) = close_plain(&s, &hand, &curled, &wrist, &c, Start::AsFound);
    let (posture, opened_wrist, opened) = close_plain(&s, &hand, &curled, &wrist, &c, Start::OpenFingers);
    assert_eq!((as_found.start, opened.start), (Start::AsFound, Start::OpenFingers));
    // Every finger gave up flexion before closing again (and the thumb's MCP went to
    // its captured rest rotation, a little extended); as found, at most the one that
    // had to clear the bar did.
    assert_eq!(opened.opened, 5, "{opened:?}");
    assert!(as_found.opened <= 1, "{as_found:?}");
    let m = evaluate(&s, &hand, &posture, &opened_wrist, &c, None).metric;
    assert_eq!((m.penetrating, m.colliding), (0, 0), "{m:?}");
    // The fingers wrap the bar (their PIPs flex with the MCPs, as captured hands
    // close): every digit touches it, the pads of two groups among them.
    assert!(
        opened.touching >= 4 && m.contacts >= 2 && m.contact_groups >= 2,
        "{opened:?} {m:?}"
    );
}

/// Closing with a grasp space stays inside its full density: the closed posture is
/// one the model calls natural, where closing the same grasp without the model curls
/// the fingers on past it. And the hand closes with the human coupling: MCP ahead of
/// PIP, DIP never past its share of the PIP plus its play.
#[test]
fn closing_with_a_model_stays_natural() {
    use graspforge::hand::anthropometry::DIP_PER_PIP;
    use graspforge::optimize::close::{DIP_SLACK_RAD, FINGER_RATES};
    use graspforge::space::ModelSet;
    let s = bar();
    let hand = Hand::default_right();
    let c = MetricConfig::default();
    let set = ModelSet::embedded_default();
    let space = set.get(Some("cylindrical"), std::path::Path::new("x")).unwrap();
    // The model's mean posture, as near above the bar as it is clear of it (no digit
    // opens, the wrist does not back away: clearing would start from a posture the
    // model did not choose).
    let start = space.pca.reproject(&vec![0.0; space.dims()]);
    assert!(space.is_natural(&start));
    let wrist = (0..20)
        .map(|k| WristPose {
            rotation: Vec3::ZERO,
            translation: Vec3::new(0.0, 0.0, 0.015 + hand.collision.palm.radius + 0.03 + 0.005 * k as f32),
        })
        .find(|w| {
            let (_, _, done) = close(
                &s,
                0.0,
                &hand,
                &Synergy::human(&hand),
                None,
                &start,
                w,
                &c,
                Start::AsFound,
            );
            done.opened == 0 && done.retreat_m == 0.0
        })
        .expect("a height clear of the bar");
    let synergy = Synergy::human(&hand);
    for open in [Start::AsFound, Start::OpenFingers] {
        let (natural, _, with) = close(&s, 0.0, &hand, &synergy, Some(space), &start, &wrist, &c, open);
        assert!(space.is_natural(&natural), "{open:?}: {with:?}");
        let (free, _, without) = close(&s, 0.0, &hand, &synergy, None, &start, &wrist, &c, open);
        assert!(!without.held_natural);
        for p in [&natural, &free] {
            for f in 0..4 {
                let (pip, _, _) = hand.flexion(p, 3 * f + 1);
                let (dip, _, _) = hand.flexion(p, 3 * f + 2);
                assert!(
                    dip <= pip * DIP_PER_PIP + DIP_SLACK_RAD + 1e-4,
                    "finger {f}: DIP {dip} PIP {pip}"
                );
            }
        }
    }
    // The synergy's own ratios, on the hand's flexion axes.
    for f in 0..4 {
        let rate = |k: usize| synergy.digits[f][k].dot(hand.joints[3 * f + k].axes.flexion);
        assert!((rate(0) - FINGER_RATES[0]).abs() < 1e-5);
        assert!((rate(1) - FINGER_RATES[1]).abs() < 1e-5 && (rate(2) - FINGER_RATES[2]).abs() < 1e-5);
    }
    // Flexing fingers converge: the index turns towards the little finger, the little
    // finger towards the index (abduction is positive towards the thumb).
    let abd = |f: usize| synergy.digits[f][0].dot(hand.joints[3 * f].axes.abduction);
    assert!(
        abd(0) < -0.1 && abd(2) > 0.2 && abd(1).abs() < 1e-5,
        "{} {} {}",
        abd(0),
        abd(1),
        abd(2)
    );
}
