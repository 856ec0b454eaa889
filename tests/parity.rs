//! The GPU evaluator against the CPU reference on 10,000 seeded candidates per mesh,
//! on the adapter (lavapipe in CI). Fails, not skips, without an adapter (set
//! GRASPFORGE_SKIP_GPU_TESTS=1 to skip explicitly).

use crate::common;
use common::shared;

use graspforge::eval::cpu::{CpuEvaluator, collide, kinematics, score, sensors};
use graspforge::eval::throughput::{columns, random_candidates};
use graspforge::eval::{Batch, Evaluated, Evaluator, Intrinsics, Scene, gpu::GpuEvaluator};
use graspforge::gpu::GpuContext;
use graspforge::hand::Hand;
use graspforge::mesh::{self, LoadOptions, Surface};
use graspforge::metric::{MetricConfig, pair_angles};
use graspforge::space::ModelSet;
use rand::{Rng, SeedableRng};

fn context() -> Option<GpuContext> {
    common::gpu_context()
}

struct Comparison {
    ties: usize,
    compared: usize,
    angles: usize,
    /// Angles more than 1e-4 rad apart (all on short contact lines).
    beyond_1e4: usize,
    /// Sensors whose inside/outside rests on a winding number at the threshold.
    ambiguous: usize,
    /// Collision readings compared, and those found within their bound.
    collisions: usize,
    found: usize,
}

/// A batch evaluated on the GPU (a fresh context) and on the CPU, every reading kept,
/// and how many candidates the GPU handed to the CPU.
fn on_both(scene: Scene, batch: &Batch) -> (Evaluated, Evaluated, u64) {
    let mut gpu = GpuEvaluator::with_context(GpuContext::new_primary().unwrap(), scene).unwrap();
    let g = gpu.evaluate(batch, true).unwrap();
    let c = CpuEvaluator::new(scene).evaluate(batch, true).unwrap();
    (g, c, gpu.stats().cpu_rechecked)
}

/// Compares every sensor and every record; candidates where GPU and CPU found
/// different closest features at the same distance (a tie to f32 precision, whose
/// normal is legitimately either) are counted and their angles left out.
fn compare(rel: &str, scene: &Scene, batch: &Batch, gpu: &Evaluated, cpu: &Evaluated) -> Comparison {
    let hand = scene.hand;
    let (sg, sc) = (gpu.sensors.as_ref().unwrap(), cpu.sensors.as_ref().unwrap());
    let s = hand.sensors.len();
    // Kinematics: the GPU's sensor centres against the CPU's.
    let worst = sg
        .iter()
        .zip(sc)
        .map(|(a, b)| (a.center - b.center).length())
        .fold(0f32, f32::max);
    assert!(worst <= 1e-5, "{rel}: sensor centres differ by up to {worst} m");
    // Sensors and score: the GPU against the CPU reference at the GPU's own centres, so
    // that f32 differences of sin/cos in the kinematics (about 1e-7 m) do not move a
    // query across a face/edge boundary where the feature normal jumps.
    let mut cpu_at_gpu = Evaluated {
        metrics: Vec::new(),
        sensors: Some(Vec::new()),
        collisions: Some(Vec::new()),
    };
    for i in 0..batch.len() {
        let centres: Vec<_> = sg[i * s..(i + 1) * s].iter().map(|r| r.center).collect();
        let readings = sensors(scene, &centres);
        let coords = match batch.intrinsics {
            Intrinsics::Coords(c) => {
                let d = c.len() / batch.len();
                Some(&c[i * d..(i + 1) * d])
            }
            Intrinsics::Postures(_) => None,
        };
        let posture = match batch.intrinsics {
            Intrinsics::Postures(p) => p[i],
            Intrinsics::Coords(c) => {
                let space = scene.space.unwrap();
                let d = space.dims();
                space
                    .pca
                    .reproject(&c[i * d..(i + 1) * d].iter().map(|&v| v as f64).collect::<Vec<_>>())
            }
        };
        let placed = kinematics(scene, &posture, coords, &batch.wrists[i]);
        let collisions = collide(scene, &placed.primitives, &readings);
        cpu_at_gpu
            .metrics
            .push(score(scene, &readings, &collisions, &placed.terms));
        cpu_at_gpu.sensors.as_mut().unwrap().extend(readings);
        cpu_at_gpu.collisions.as_mut().unwrap().extend(collisions);
    }
    let cpu = &cpu_at_gpu;
    let sc = cpu.sensors.as_ref().unwrap();
    let (cg, cc) = (gpu.collisions.as_ref().unwrap(), cpu.collisions.as_ref().unwrap());
    let np = graspforge::hand::collision::PRIMITIVE_COUNT;
    let mut c = Comparison {
        ties: 0,
        compared: 0,
        angles: 0,
        beyond_1e4: 0,
        ambiguous: 0,
        collisions: 0,
        found: 0,
    };
    for (i, (mg, mc)) in gpu.metrics.iter().zip(&cpu.metrics).enumerate() {
        let (rg, rc) = (&sg[i * s..(i + 1) * s], &sc[i * s..(i + 1) * s]);
        let mut tie = false;
        for k in 0..s {
            let (a, b) = (&rg[k], &rc[k]);
            // Where the winding number decides the sign (an open feature) and sits
            // within 0.05 of its 0.5 threshold, the GPU's f32 far field and the CPU's
            // f64 one may fall on either side: counted, not compared.
            if a.penetrating != b.penetrating && b.signed_distance.abs() >= 1e-6 {
                let w = scene.surface.winding_number_exact(b.center);
                assert!(
                    (w - 0.5).abs() < 0.05,
                    "{rel}: candidate {i} sensor {k}: signed distance {} (GPU) vs {} (CPU), winding number {w}",
                    a.signed_distance,
                    b.signed_distance
                );
                c.ambiguous += 1;
                tie = true;
                continue;
            }
            assert!(
                (a.signed_distance - b.signed_distance).abs() <= 1e-5,
                "{rel}: candidate {i} sensor {k}: signed distance {} (GPU) vs {} (CPU)",
                a.signed_distance,
                b.signed_distance
            );
            if (a.closest_point - b.closest_point).length() > 1e-5 || (a.normal - b.normal).length() > 1e-5 {
                tie = true;
            }
        }
        // Collision primitives: the core's signed distance within 1e-5 m, found or not
        // alike but where the mesh sits at the bound itself (to 1e-5 m).
        for k in 0..np {
            let (a, b) = (&cg[i * np + k], &cc[i * np + k]);
            let bound = scene.config.collision_bound(b.radius);
            if a.found != b.found {
                let near_bound = [a, b]
                    .iter()
                    .filter(|r| r.found)
                    .all(|r| (r.signed_distance.abs() - bound).abs() <= 1e-5);
                assert!(
                    near_bound,
                    "{rel}: candidate {i} primitive {k}: found {} (GPU) vs {} (CPU), signed distance {} vs {}",
                    a.found, b.found, a.signed_distance, b.signed_distance
                );
                tie = true;
                continue;
            }
            if a.found && (a.signed_distance - b.signed_distance).abs() > 1e-5 {
                // A side decided by a winding number at its threshold.
                let w = scene.surface.winding_number_exact(b.on_core);
                assert!(
                    a.signed_distance.abs() <= 1e-5 || (w - 0.5).abs() < 0.05,
                    "{rel}: candidate {i} primitive {k}: signed distance {} (GPU) vs {} (CPU)",
                    a.signed_distance,
                    b.signed_distance
                );
                c.ambiguous += 1;
                tie = true;
                continue;
            }
            if !a.found {
                assert!(
                    (a.signed_distance - b.signed_distance).abs() <= 1e-5,
                    "{rel}: candidate {i} primitive {k}: {} vs {}",
                    a.signed_distance,
                    b.signed_distance
                );
            }
            c.collisions += 1;
            c.found += a.found as usize;
        }
        if tie {
            c.ties += 1;
            continue;
        }
        assert_eq!(
            (mg.penetrating, mg.colliding),
            (mc.penetrating, mc.colliding),
            "{rel}: candidate {i}"
        );
        assert!(
            (mg.hand_penetration_m - mc.hand_penetration_m).abs() <= 1e-5,
            "{rel}: candidate {i}: hand penetration {} vs {}",
            mg.hand_penetration_m,
            mc.hand_penetration_m
        );
        for p in &hand.pairs {
            let [i0, j0] = p.sensors;
            let (ag, ac) = (pair_angles(&rg[i0], &rg[j0]), pair_angles(&rc[i0], &rc[j0]));
            // 1e-4 rad, plus what the two closest points' own difference (f32
            // kinematics: about 1e-7 m) turns into over a short contact line.
            let line = (rc[j0].closest_point - rc[i0].closest_point).length();
            let shift = (rg[i0].closest_point - rc[i0].closest_point).length()
                + (rg[j0].closest_point - rc[j0].closest_point).length();
            let tol = 1e-4 + if line > 1e-6 { shift / line } else { 0.0 };
            for k in 0..2 {
                let d = (ag[k] - ac[k]).abs();
                assert!(
                    d <= tol,
                    "{rel}: candidate {i}: angle {} vs {} (line {line} m)",
                    ag[k],
                    ac[k]
                );
                c.angles += 1;
                c.beyond_1e4 += (d > 1e-4) as usize;
            }
        }
        assert!(
            (mg.angle - mc.angle).abs() <= 1e-3 * mc.angle.max(1.0),
            "{rel}: candidate {i}: angle sum {} vs {}",
            mg.angle,
            mc.angle
        );
        assert!(
            (mg.total - mc.total).abs() <= 1e-4 * mc.total.abs().max(1.0),
            "{rel}: candidate {i}: M {} (GPU) vs {} (CPU)",
            mg.total,
            mc.total
        );
        assert_eq!(
            (mg.contacts, mg.pairs_in_cone),
            (mc.contacts, mc.pairs_in_cone),
            "{rel}: candidate {i}"
        );
        c.compared += 1;
    }
    c
}

#[test]
fn gpu_matches_cpu_on_ten_thousand_candidates_per_mesh() {
    let Some(_probe) = context() else { return };
    let hand = Hand::embedded_default();
    for rel in [
        "meshes/stanford/bunny_146148.ply",
        "meshes/stanford/dragon_150000.ply",
        "meshes/ycb/banana.obj",
        "meshes/ycb/tomato_soup_can.obj",
    ] {
        let (m, _) = mesh::load(&shared(rel), &LoadOptions::default()).unwrap();
        let surface = Surface::new(m);
        let mut rng = rand_pcg::Pcg64::seed_from_u64(17);
        let cands = random_candidates(&surface, &hand, 10_000, &mut rng);
        let (postures, wrists) = columns(&cands);
        let batch = Batch::new(Intrinsics::Postures(&postures), &wrists);
        let scene = Scene {
            surface: &surface,
            hand: &hand,
            space: None,
            config: MetricConfig::default(),
        };
        let (g, c, rechecked) = on_both(scene, &batch);
        let cmp = compare(rel, &scene, &batch, &g, &c);
        eprintln!(
            "{rel}: {} candidates compared, {} ties, {} winding-ambiguous readings, {} re-checked on the CPU, {} of {} angles beyond 1e-4 rad, {} collision readings ({} found)",
            cmp.compared, cmp.ties, cmp.ambiguous, rechecked, cmp.beyond_1e4, cmp.angles, cmp.collisions, cmp.found
        );
        assert!(
            rechecked * 1000 <= cands.len() as u64,
            "{rel}: {rechecked} of {} candidates re-checked on the CPU",
            cands.len()
        );
        assert!(
            cmp.found > 1000,
            "{rel}: the collision queries found the mesh only {} times",
            cmp.found
        );
        assert!(
            cmp.beyond_1e4 * 1000 <= cmp.angles,
            "{rel}: too many angles beyond 1e-4"
        );
        assert!(
            cmp.ties * 100 <= cands.len(),
            "{rel}: {} ties in {}",
            cmp.ties,
            cands.len()
        );
        // The mix exercises penetration, collision and contact.
        assert!(
            c.metrics.iter().any(|m| m.penetrating > 0)
                && c.metrics.iter().any(|m| m.colliding > 0)
                && c.metrics.iter().any(|m| m.contacts > 0)
        );
    }
}

#[test]
fn gpu_matches_cpu_in_the_grasp_space() {
    let Some(ctx) = context() else { return };
    let hand = Hand::embedded_default();
    let set = ModelSet::embedded_default();
    let space = set.get(Some("cylindrical"), std::path::Path::new("default")).unwrap();
    let (m, _) = mesh::load_demo(&LoadOptions::default()).unwrap();
    let surface = Surface::new(m);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(3);
    let cands = random_candidates(&surface, &hand, 5_000, &mut rng);
    let wrists: Vec<_> = cands.iter().map(|c| c.wrist).collect();
    let sd: Vec<f32> = space.pca.variances.iter().map(|v| v.sqrt() as f32).collect();
    let coords: Vec<f32> = (0..cands.len() * space.dims())
        .map(|i| rng.random_range(-2.5..2.5f32) * sd[i % space.dims()])
        .collect();
    let batch = Batch::new(Intrinsics::Coords(&coords), &wrists);
    let scene = Scene {
        surface: &surface,
        hand: &hand,
        space: Some(space),
        config: MetricConfig::default(),
    };
    let g = GpuEvaluator::with_context(ctx, scene)
        .unwrap()
        .evaluate(&batch, true)
        .unwrap();
    let c = CpuEvaluator::new(scene).evaluate(&batch, true).unwrap();
    let (mut feasible, mut infeasible) = (0, 0);
    for (mg, mc) in g.metrics.iter().zip(&c.metrics) {
        let (lg, lc) = (mg.log_density.unwrap(), mc.log_density.unwrap());
        assert!((lg - lc).abs() <= 1e-3 * lc.abs().max(1.0), "log-density {lg} vs {lc}");
        if (lc - space.log_tau as f32).abs() > 1e-3 {
            // The slope carries the log-densities' own difference.
            let slope = scene.config.feasibility_slope * (lg - lc).abs();
            assert!(
                (mg.feasibility - mc.feasibility).abs() <= slope + 1e-4 * mc.feasibility.abs(),
                "feasibility {} vs {}",
                mg.feasibility,
                mc.feasibility
            );
        }
        if mc.feasibility == 0.0 {
            feasible += 1
        } else {
            infeasible += 1
        }
    }
    assert!(
        feasible > 100 && infeasible > 100,
        "{feasible} feasible, {infeasible} infeasible"
    );
    let cmp = compare("bottle (grasp space)", &scene, &batch, &g, &c);
    assert!(cmp.ties * 100 <= cands.len());
}

/// An icosphere of `levels` subdivisions about the origin, radius `r`, faces outward.
fn icosphere(levels: usize, r: f32) -> mesh::Mesh {
    use glam::Vec3;
    let t = (1.0 + 5f32.sqrt()) / 2.0;
    let mut positions: Vec<Vec3> = [
        (-1.0, t, 0.0),
        (1.0, t, 0.0),
        (-1.0, -t, 0.0),
        (1.0, -t, 0.0),
        (0.0, -1.0, t),
        (0.0, 1.0, t),
        (0.0, -1.0, -t),
        (0.0, 1.0, -t),
        (t, 0.0, -1.0),
        (t, 0.0, 1.0),
        (-t, 0.0, -1.0),
        (-t, 0.0, 1.0),
    ]
    .iter()
    .map(|&(x, y, z)| Vec3::new(x, y, z).normalize())
    .collect();
    let mut triangles: Vec<[u32; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..levels {
        let mut mid = std::collections::HashMap::new();
        let mut next = Vec::with_capacity(triangles.len() * 4);
        for [a, b, c] in triangles {
            let mut m = |i: u32, j: u32| {
                *mid.entry((i.min(j), i.max(j))).or_insert_with(|| {
                    positions.push((positions[i as usize] + positions[j as usize]).normalize());
                    positions.len() as u32 - 1
                })
            };
            let (ab, bc, ca) = (m(a, b), m(b, c), m(c, a));
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        triangles = next;
    }
    mesh::Mesh {
        positions: positions.into_iter().map(|p| p * r).collect(),
        triangles,
    }
}

/// Mesa 22.3 cuts loops silently after 65,535 trips counted per vector of 8 lanes,
/// over every loop of an invocation. Hands at the centre of a large, finely divided
/// sphere are nearly equidistant from every triangle, so each sensor's traversal
/// visits most of the tree, each lane in its own order. The traversal is one flat loop
/// (at most one node and one triangle a trip) under a budget that keeps an
/// invocation's loops under the cap: on 20,480 triangles every reading is computed on
/// the GPU; on 81,920 the traversals run past the budget and are flagged and
/// re-checked on the CPU. Every reading is the CPU's, never cut short. (With one node
/// or one triangle a trip, 20,480 triangles already ran past the budget.)
#[test]
fn long_traversals_are_exact_or_flagged_never_cut() {
    use glam::Vec3;
    let Some(_probe) = context() else { return };
    let hand = Hand::embedded_default();
    for (levels, flagged) in [(5, false), (6, true)] {
        let surface = Surface::new(icosphere(levels, 10.0));
        let mut rng = rand_pcg::Pcg64::seed_from_u64(5);
        let n = 64;
        let postures: Vec<_> = (0..n)
            .map(|_| graspforge::eval::throughput::random_posture(&hand, &mut rng))
            .collect();
        let mut v = |r: f32| {
            Vec3::new(
                rng.random_range(-r..r),
                rng.random_range(-r..r),
                rng.random_range(-r..r),
            )
        };
        let wrists: Vec<_> = (0..n)
            .map(|_| graspforge::hand::WristPose {
                rotation: v(3.0),
                translation: v(0.02),
            })
            .collect();
        let batch = Batch::new(Intrinsics::Postures(&postures), &wrists);
        let scene = Scene {
            surface: &surface,
            hand: &hand,
            space: None,
            config: MetricConfig::default(),
        };
        let (g, c, rechecked) = on_both(scene, &batch);
        let (sg, sc) = (g.sensors.unwrap(), c.sensors.unwrap());
        let worst = sg
            .iter()
            .zip(&sc)
            .map(|(a, b)| (a.signed_distance - b.signed_distance).abs())
            .fold(0.0, f32::max);
        eprintln!(
            "{} sensors on a {}-triangle sphere: worst distance difference {worst:.2e} m, {rechecked} of {n} candidates re-checked on the CPU",
            sg.len(),
            surface.mesh.triangles.len(),
        );
        // Distances near 10 m: f32 rounding is about 1e-6 of them; a cut traversal
        // misses by centimetres.
        assert!(worst < 1e-4, "a reading {worst} m off the CPU's");
        assert_eq!(rechecked > 0, flagged, "{levels} levels: {rechecked} re-checked");
    }
}

/// The GPU's bounded candidates (collision queries skipped where the sensor part of M
/// already reaches the bound, as on the CPU): a value below its bound is the exact
/// one, bit for bit; one at or above it is at least the bound and at most the exact
/// value; and the shortcut is taken.
#[test]
fn gpu_bounded_values_are_exact_below_and_lower_bounds_above() {
    let Some(ctx) = context() else { return };
    let hand = Hand::embedded_default();
    let (m, _) = mesh::load(&shared("meshes/stanford/bunny_3851.ply"), &LoadOptions::default()).unwrap();
    let surface = Surface::new(m);
    let mut rng = rand_pcg::Pcg64::seed_from_u64(23);
    let cands = random_candidates(&surface, &hand, 2_000, &mut rng);
    let (postures, wrists) = columns(&cands);
    let scene = Scene {
        surface: &surface,
        hand: &hand,
        space: None,
        config: MetricConfig::default(),
    };
    let mut gpu = GpuEvaluator::with_context(ctx, scene).unwrap();
    let exact = gpu
        .evaluate(&Batch::new(Intrinsics::Postures(&postures), &wrists), false)
        .unwrap();
    // Bounds from half to one and a half times the exact values.
    let bounds: Vec<f32> = exact
        .metrics
        .iter()
        .map(|m| m.total * rng.random_range(0.5..1.5f32))
        .collect();
    let bounded = gpu
        .evaluate(
            &Batch {
                bounds: Some(&bounds),
                ..Batch::new(Intrinsics::Postures(&postures), &wrists)
            },
            false,
        )
        .unwrap();
    let (mut over, mut skipped) = (0, 0);
    for ((v, e), &b) in bounded.metrics.iter().zip(&exact.metrics).zip(&bounds) {
        if e.total < b {
            assert_eq!(v, e, "a value below its bound is exact");
        } else {
            assert!(
                v.total >= b && v.total <= e.total,
                "{} for {} over bound {b}",
                v.total,
                e.total
            );
            over += 1;
            skipped += (v.colliding < e.colliding) as usize;
        }
    }
    eprintln!(
        "{over} of {} candidates over their bounds, {skipped} with collisions left out",
        bounds.len()
    );
    assert!(over > 100 && skipped > 10, "{over} over, {skipped} skipped");
}

/// Synthesis's search on the GPU with DHC's chains sent whole (as on a hardware GPU)
/// and one move a round: the same runs, optima and evaluations counted, in fewer and
/// larger batches.
#[test]
fn gpu_search_with_whole_chains_is_the_search_in_turn() {
    use graspforge::optimize::params::{Fixed, SearchSpace};
    use graspforge::optimize::population::run_lockstep;
    use graspforge::optimize::synth::{evaluate_points, run_seed};
    use graspforge::optimize::{Optimizer, OptimizerKind};

    let Some(ctx) = context() else { return };
    let hand = Hand::embedded_default();
    let set = ModelSet::embedded_default();
    let space = set.get(None, std::path::Path::new("default")).unwrap();
    let (m, _) = mesh::load(&shared("meshes/stanford/bunny_3851.ply"), &LoadOptions::default()).unwrap();
    let surface = Surface::new(m);
    let search = SearchSpace::new(&hand, space, &surface, None, Fixed::default());
    let scene = Scene {
        surface: &surface,
        hand: &hand,
        space: Some(space),
        config: MetricConfig::default(),
    };
    let mut gpu = GpuEvaluator::with_context(ctx, scene).unwrap();
    let mut search_with = |speculate: bool| {
        let mut runs: Vec<Box<dyn Optimizer>> = (0..16)
            .map(|r| OptimizerKind::Dhc.create(search.dims(), 120, run_seed(9, r)))
            .collect();
        let before = gpu.stats();
        run_lockstep(
            &mut runs,
            speculate,
            |xs, bounds| {
                Ok::<_, graspforge::eval::EvalError>(
                    evaluate_points(&search, &mut gpu, xs, bounds)?
                        .iter()
                        .map(|m| m.total as f64)
                        .collect(),
                )
            },
            |_| {},
        )
        .unwrap();
        let after = gpu.stats();
        let optima: Vec<_> = runs.iter().map(|r| r.optima()).collect();
        let evals: Vec<usize> = runs.iter().map(|r| r.evaluations()).collect();
        (
            optima,
            evals,
            after.submissions - before.submissions,
            after.candidates - before.candidates,
        )
    };
    let (o_turn, e_turn, calls_turn, cands_turn) = search_with(false);
    let (o_whole, e_whole, calls_whole, cands_whole) = search_with(true);
    eprintln!(
        "in turn: {calls_turn} calls, {cands_turn} candidates; whole chains: {calls_whole} calls, {cands_whole} candidates"
    );
    assert_eq!(e_turn, e_whole);
    assert_eq!(o_turn, o_whole);
    assert_eq!(cands_turn, e_turn.iter().sum::<usize>() as u64);
    assert!(calls_whole * 3 < calls_turn && cands_whole > cands_turn);
}
