//! The optimizers on analytic functions, the lockstep driver, distinct selection.

use crate::common;

use graspforge::hand::WristPose;
use graspforge::optimize::distinct::best_distinct;
use graspforge::optimize::population::run_lockstep;
use graspforge::optimize::{Optimizer, OptimizerKind};

fn sphere(x: &[f64]) -> f64 {
    x.iter().map(|v| (v - 0.3).powi(2)).sum()
}

/// Rosenbrock over [-2, 2]^2, minimum 0 at (1, 1).
fn rosenbrock(x: &[f64]) -> f64 {
    let (a, b) = (4.0 * x[0] - 2.0, 4.0 * x[1] - 2.0);
    (1.0 - a).powi(2) + 100.0 * (b - a * a).powi(2)
}

fn minimise(kind: OptimizerKind, dims: usize, budget: usize, seed: u64, f: fn(&[f64]) -> f64) -> (f64, usize) {
    let mut runs: Vec<Box<dyn Optimizer>> = vec![kind.create(dims, budget, seed)];
    run_lockstep::<()>(&mut runs, false, |xs, _| Ok(xs.iter().map(|x| f(x)).collect()), |_| {}).unwrap();
    (runs[0].optima()[0].1, runs[0].evaluations())
}

#[test]
fn every_optimizer_reaches_the_minimum_within_its_budget() {
    for kind in [OptimizerKind::Dhc, OptimizerKind::Sa, OptimizerKind::Ga] {
        for seed in 0..10 {
            let (best, used) = minimise(kind, 5, 600, seed, sphere);
            assert!(used <= 600, "{kind:?} used {used}");
            assert!(best < 1e-3, "{kind:?} seed {seed}: sphere {best}");
            let (best, _) = minimise(kind, 2, 600, seed, rosenbrock);
            assert!(best < 1.0, "{kind:?} seed {seed}: Rosenbrock {best}");
        }
    }
    // DHC, the paper's choice, gets the sphere far closer than the others' bar.
    let (best, _) = minimise(OptimizerKind::Dhc, 5, 600, 3, sphere);
    assert!(best < 1e-4, "{best}");
}

#[test]
fn runs_are_deterministic_and_lockstep_respects_every_budget() {
    let run = |seed| {
        let mut runs: Vec<Box<dyn Optimizer>> = (0..7)
            .map(|r| OptimizerKind::Dhc.create(3, 100 + 10 * r, seed + r as u64))
            .collect();
        let mut batches = Vec::new();
        run_lockstep::<()>(
            &mut runs,
            false,
            |xs, _| {
                batches.push(xs.len());
                Ok(xs.iter().map(|x| sphere(x)).collect())
            },
            |_| {},
        )
        .unwrap();
        let evals: Vec<usize> = runs.iter().map(|r| r.evaluations()).collect();
        (runs.iter().map(|r| r.optima()[0].1).collect::<Vec<_>>(), evals, batches)
    };
    let (a, evals, batches) = run(4);
    assert_eq!(evals, (0..7).map(|r| 100 + 10 * r).collect::<Vec<_>>());
    assert_eq!(batches.iter().sum::<usize>(), evals.iter().sum::<usize>());
    assert_eq!(batches[0], 7, "one round carries every run's move: {batches:?}");
    assert_eq!(run(4).0, a);
    assert_ne!(run(5).0, a);
}

/// Chains (DHC's next moves) sent whole, as to a GPU, or one move a round, as to the
/// CPU: every run takes the same steps and finds the same optima with the same
/// evaluations counted; whole chains need fewer, larger batches and evaluate more
/// points than are counted; in turn, no point is wasted.
#[test]
fn chains_whole_or_in_turn_give_the_same_runs() {
    for kind in OptimizerKind::ALL {
        let run = |speculate: bool| {
            let mut runs: Vec<Box<dyn Optimizer>> =
                (0..7).map(|r| kind.create(4, 150 + 10 * r, 11 + r as u64)).collect();
            let mut batches = Vec::new();
            run_lockstep::<()>(
                &mut runs,
                speculate,
                |xs, _| {
                    batches.push(xs.len());
                    Ok(xs.iter().map(|x| rosenbrock(x) + sphere(&x[2..])).collect())
                },
                |_| {},
            )
            .unwrap();
            let optima: Vec<_> = runs.iter().map(|r| r.optima()).collect();
            let evals: Vec<usize> = runs.iter().map(|r| r.evaluations()).collect();
            (optima, evals, batches)
        };
        let (o_turn, e_turn, b_turn) = run(false);
        let (o_whole, e_whole, b_whole) = run(true);
        assert_eq!(o_turn, o_whole, "{kind}: the same optima");
        assert_eq!(e_turn, e_whole, "{kind}: the same evaluations counted");
        assert_eq!(e_turn, (0..7).map(|r| 150 + 10 * r).collect::<Vec<_>>(), "{kind}");
        let (sent_turn, sent_whole) = (b_turn.iter().sum::<usize>(), b_whole.iter().sum::<usize>());
        assert_eq!(
            sent_turn,
            e_turn.iter().sum::<usize>(),
            "{kind}: in turn, nothing is wasted"
        );
        if kind == OptimizerKind::Dhc {
            assert!(
                b_whole.len() * 2 < b_turn.len() && sent_whole > sent_turn,
                "{kind}: {} batches of {sent_whole} points whole, {} of {sent_turn} in turn",
                b_whole.len(),
                b_turn.len()
            );
        } else {
            assert_eq!(b_turn, b_whole, "{kind} asks for no chains");
        }
    }
}

#[test]
fn near_duplicates_are_dropped() {
    let w = |x: f32| WristPose {
        rotation: glam::Vec3::new(0.0, 0.0, 0.1),
        translation: glam::Vec3::new(x, 0.0, 0.0),
    };
    let grasps = vec![
        (vec![0.0, 0.0], w(0.0)),
        (vec![0.01, 0.0], w(0.002)),
        (vec![0.0, 0.0], w(0.05)),
        (vec![1.0, 0.0], w(0.0)),
    ];
    let keep = best_distinct(&[1.0, 0.5, 2.0, 3.0], &grasps, &[0.5, 0.5], 10);
    assert_eq!(keep, vec![1, 2, 3]);
    assert_eq!(
        best_distinct(&[1.0, 0.5, 2.0, 3.0], &grasps, &[0.5, 0.5], 2),
        vec![1, 2]
    );
}

/// The CPU evaluator's shortcuts for bounded candidates (sensors read only as far as
/// a bound needs, collisions skipped) change no run: every optimizer takes the same
/// steps on the bunny, and finds the same optima, with bounds as without; every
/// bounded value is the exact one below its bound and at least the bound above it.
#[test]
fn bounds_change_no_run_and_bounded_values_are_lower_bounds() {
    use graspforge::eval::cpu::CpuEvaluator;
    use graspforge::eval::{Evaluator, Scene};
    use graspforge::hand::Hand;
    use graspforge::mesh::{self, Surface};
    use graspforge::metric::MetricConfig;
    use graspforge::optimize::params::{Fixed, SearchSpace};
    use graspforge::optimize::synth::evaluate_points;
    use graspforge::space::ModelSet;

    let path = common::shared("meshes/stanford/bunny_3851.ply");
    let surface = Surface::new(mesh::load(&path, &Default::default()).unwrap().0);
    let hand = Hand::default_right();
    let set = ModelSet::embedded_default();
    let space = set.get(None, std::path::Path::new("default")).unwrap();
    let search = SearchSpace::new(&hand, space, &surface, None, Fixed::default());
    let scene = Scene {
        surface: &surface,
        hand: &hand,
        space: Some(space),
        config: MetricConfig::default(),
    };
    let (mut exact_ev, mut bounded_ev) = (CpuEvaluator::new(scene), CpuEvaluator::new(scene));
    let (mut over, mut cut_short) = (0, 0);
    for kind in OptimizerKind::ALL {
        let runs = |seed: u64| -> Vec<Box<dyn Optimizer>> {
            (0..6).map(|r| kind.create(search.dims(), 250, seed + r)).collect()
        };
        let mut free = runs(7);
        run_lockstep(
            &mut free,
            false,
            |xs, _| {
                let inf = vec![f64::INFINITY; xs.len()];
                Ok::<_, graspforge::eval::EvalError>(
                    evaluate_points(&search, &mut exact_ev, xs, &inf)?
                        .iter()
                        .map(|m| m.total as f64)
                        .collect(),
                )
            },
            |_| {},
        )
        .unwrap();
        let mut bounded = runs(7);
        run_lockstep(
            &mut bounded,
            false,
            |xs, bounds| {
                let values = evaluate_points(&search, &mut bounded_ev, xs, bounds)?;
                let exact = evaluate_points(&search, &mut exact_ev, xs, &vec![f64::INFINITY; xs.len()])?;
                for ((v, e), &b) in values.iter().zip(&exact).zip(bounds) {
                    let (v, e, b) = (v.total, e.total, b as f32);
                    if e < b {
                        assert_eq!(v, e, "{kind}: a value below its bound is exact");
                    } else {
                        assert!(
                            v >= b && v <= e * (1.0 + 1e-4) + 1e-4,
                            "{kind}: {v} for {e} over bound {b}"
                        );
                        cut_short += (v < e) as usize;
                        over += 1;
                    }
                }
                Ok::<_, graspforge::eval::EvalError>(values.iter().map(|m| m.total as f64).collect())
            },
            |_| {},
        )
        .unwrap();
        for (a, b) in free.iter().zip(&bounded) {
            assert_eq!(a.optima(), b.optima(), "{kind}: the same optima with bounds");
            assert_eq!(a.evaluations(), b.evaluations());
        }
    }
    assert!(bounded_ev.stats().candidates > 0);
    // The shortcut is taken, not merely allowed.
    assert!(
        over > 500 && cut_short * 4 > over,
        "{cut_short} of {over} values over their bound were lower bounds"
    );
}
