//! `cargo bench --bench quality [-- --grasps N --out FILE --shared DIR]`
//!
//! The time the quality measures take per grasp on bunny_146148, side by side in one
//! run: the object's preparation once (signed distances, the convex decomposition for
//! physics), then per grasp the geometric measures (depth, volume, contact, epsilon)
//! and the physics hold test (six directions), each the median of 3 timed passes over
//! N synthesized grasps after a warm-up. Prints a table and writes JSON (default
//! `target/bench/quality.json`).

mod common;

use std::time::Instant;

use rayon::prelude::*;

use graspforge::eval::Backend;
use graspforge::library::object::{ObjectJob, Settings, synthesize_object};
use graspforge::mesh::Units;
use graspforge::metric::MetricConfig;
use graspforge::optimize::synth::Require;
use graspforge::quality::{Object, holds, measure};
use graspforge::space::ModelSet;

#[derive(serde::Serialize)]
struct QualityReport {
    program_version: &'static str,
    mesh: String,
    triangles: usize,
    grasps: usize,
    threads: usize,
    prepare_s: f64,
    /// Per grasp, all threads: every measure, and the hold test alone.
    ms_per_grasp_all_measures: f64,
    ms_per_grasp_hold_test: f64,
    /// The hold test's share of the whole.
    hold_share: f64,
    /// The Ferrari–Canny epsilon of the sound grasps of a `--require sound` run (in
    /// force closure or not, as synthesis meets them), per grasp on one thread: with
    /// the separation test first, and by the hull alone.
    epsilon_grasps: usize,
    epsilon_force_closure_share: f64,
    epsilon_ms_per_grasp: f64,
    epsilon_ms_per_grasp_hull_only: f64,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> anyhow::Result<()> {
    let args = common::BenchArgs::parse("grasps", 20, "target/bench/quality.json")?;
    let path = args.shared.join("meshes/stanford/bunny_146148.ply");
    let models = ModelSet::embedded_default();
    let settings = Settings::defaults(&models, args.count, Require::ForceClosure, Backend::Cpu);
    let job = ObjectJob {
        source: graspforge::library::object::Source::File(path.clone()),
        units: Units::M,
        scale: 1.0,
        grasp_type: None,
        aoi: None,
    };
    let outcome = synthesize_object(&job, &settings, |_, _| {})?;
    let surface = graspforge::mesh::Surface::new(outcome.mesh.clone());
    let t = Instant::now();
    let object = Object::new(&surface);
    let prepare_s = t.elapsed().as_secs_f64();
    let grasps = &outcome.result.grasps;
    let config = MetricConfig::default();
    let all = || {
        grasps.par_iter().for_each(|g| {
            std::hint::black_box(measure(&object, &outcome.hand, &g.posture, &g.wrist, &config));
        })
    };
    let holds = || {
        grasps.par_iter().for_each(|g| {
            std::hint::black_box(holds(&object, &outcome.hand, &g.posture, &g.wrist, &config));
        })
    };
    let time = |f: &dyn Fn()| {
        f();
        median(
            (0..3)
                .map(|_| {
                    let t = Instant::now();
                    f();
                    t.elapsed().as_secs_f64() * 1000.0 / grasps.len().max(1) as f64
                })
                .collect(),
        )
    };
    let (all_ms, hold_ms) = (time(&all), time(&holds));
    // Epsilon on a mix: the sound grasps of a run that does not ask for force closure.
    let sound_settings = Settings::defaults(&models, args.count, Require::Sound, Backend::Cpu);
    let mix = synthesize_object(&job, &sound_settings, |_, _| {})?;
    let extent = graspforge::mesh::centre::extent(&surface).expect("the bunny has a centre");
    use graspforge::metric::epsilon::{CONE_EDGES, primitive_wrenches, q1, q1_of_hull, sensor_contacts};
    let wrenches: Vec<_> = mix
        .result
        .grasps
        .iter()
        .map(|g| {
            let c = sensor_contacts(&g.sensors, config.contact_tolerance_m);
            primitive_wrenches(&c, extent.centre, extent.radius, config.friction, CONE_EDGES)
        })
        .collect();
    let per = |f: fn(&[graspforge::metric::epsilon::Wrench]) -> f64| {
        median(
            (0..3)
                .map(|_| {
                    let t = Instant::now();
                    for w in &wrenches {
                        std::hint::black_box(f(w));
                    }
                    t.elapsed().as_secs_f64() * 1000.0 / wrenches.len().max(1) as f64
                })
                .collect(),
        )
    };
    let (eps_ms, hull_ms) = (per(q1), per(q1_of_hull));
    let closed = wrenches.iter().filter(|w| q1(w) > 0.0).count();
    let report = QualityReport {
        program_version: graspforge::PROGRAM_VERSION,
        mesh: graspforge::eval::throughput::display_name(&path),
        triangles: surface.mesh.triangles.len(),
        grasps: grasps.len(),
        threads: rayon::current_num_threads(),
        prepare_s,
        ms_per_grasp_all_measures: all_ms,
        ms_per_grasp_hold_test: hold_ms,
        hold_share: hold_ms / all_ms,
        epsilon_grasps: wrenches.len(),
        epsilon_force_closure_share: closed as f64 / wrenches.len().max(1) as f64,
        epsilon_ms_per_grasp: eps_ms,
        epsilon_ms_per_grasp_hull_only: hull_ms,
    };
    println!(
        "{} ({} triangles), {} grasps, {} threads: preparing the object {:.2} s; per grasp {:.1} ms for every measure, {:.1} ms of it the hold test ({:.0}%)",
        report.mesh,
        report.triangles,
        report.grasps,
        report.threads,
        report.prepare_s,
        report.ms_per_grasp_all_measures,
        report.ms_per_grasp_hold_test,
        100.0 * report.hold_share
    );
    println!(
        "epsilon of {} sound grasps ({:.0}% in force closure), one thread: {:.2} ms a grasp with the separation test first, {:.2} ms by the hull alone ({:.1}x)",
        report.epsilon_grasps,
        100.0 * report.epsilon_force_closure_share,
        report.epsilon_ms_per_grasp,
        report.epsilon_ms_per_grasp_hull_only,
        report.epsilon_ms_per_grasp_hull_only / report.epsilon_ms_per_grasp
    );
    args.write(&report)
}
