//! The optimizers on analytic functions, the lockstep driver, distinct selection.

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
    run_lockstep::<()>(&mut runs, |xs, _| Ok(xs.iter().map(|x| f(x)).collect()), |_| {}).unwrap();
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
