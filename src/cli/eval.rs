//! `graspforge eval`: every component of the grasp metric for each grasp record on a
//! mesh, and each sensor's reading on request, on the chosen backend.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use super::args::{MeshArgs, MetricArgs};
use graspforge::eval::{self, Backend, Batch, Intrinsics, Scene};
use graspforge::hand::Group;
use graspforge::io::read_records;
use graspforge::mesh::Surface;
use graspforge::metric::{Evaluation, pair_angles};
use graspforge::space::scoring_hand;

#[derive(Args)]
pub struct EvalArgs {
    #[command(flatten)]
    mesh: MeshArgs,
    /// The grasp records (JSON Lines, one grasp per line; see docs/records.md).
    #[arg(long, short)]
    grasps: PathBuf,
    #[command(flatten)]
    metric: MetricArgs,
    /// Where to evaluate: the GPU when one opens (auto), or insist on one.
    #[arg(long, value_parser = super::args::one_of(&Backend::ALL, Backend::name), default_value_t = Backend::Auto)]
    backend: Backend,
    /// One JSON object per grasp (the record, its metric, sensors and pairs) instead
    /// of a table.
    #[arg(long)]
    json: bool,
    /// In the table, every sensor's reading too.
    #[arg(long)]
    sensors: bool,
}

#[derive(serde::Serialize)]
struct SensorOut<'a> {
    name: &'a str,
    group: Group,
    center: [f32; 3],
    radius: f32,
    closest_point: [f32; 3],
    normal: [f32; 3],
    signed_distance: f32,
    gap: f32,
    depth: f32,
    penetrating: bool,
}

#[derive(serde::Serialize)]
struct CollisionOut {
    /// The segment's joint (its capsule runs to the next joint or the tip), or "palm".
    name: &'static str,
    radius: f32,
    found: bool,
    signed_distance: f32,
    on_core: Option<[f32; 3]>,
    on_mesh: Option<[f32; 3]>,
    gap: Option<f32>,
    depth: f32,
    penetrating: bool,
}

pub fn run(args: EvalArgs) -> anyhow::Result<ExitCode> {
    let config = args.metric.config()?;
    let records = read_records(&args.grasps)?;
    let hands = super::args::record_hands(&records, &args.grasps)?;
    let (mesh, mesh_name) = args.mesh.load_for(&records, &args.grasps)?;
    let surface = Surface::new(mesh);
    // One evaluator per hand and grasp type (a type is scored on the pairs it uses),
    // each over all of those records.
    let mut results: Vec<Option<Evaluation>> = vec![None; records.len()];
    let label = |i: usize| {
        records[i]
            .1
            .extra
            .get("grasp_type")
            .and_then(|v| v.as_str())
            .unwrap_or("all")
    };
    let mut groups: Vec<(&String, &str)> = (0..records.len()).map(|i| (&records[i].1.hand, label(i))).collect();
    groups.sort();
    groups.dedup();
    for (id, grasp_type) in groups {
        let hand = scoring_hand(&hands[id], grasp_type);
        let hand = hand.as_ref();
        let idx: Vec<usize> = (0..records.len())
            .filter(|&i| &records[i].1.hand == id && label(i) == grasp_type)
            .collect();
        let postures: Vec<_> = idx.iter().map(|&i| records[i].1.posture()).collect();
        let wrists: Vec<_> = idx.iter().map(|&i| records[i].1.wrist).collect();
        let scene = Scene {
            surface: &surface,
            hand,
            space: None,
            config,
        };
        let mut evaluator = eval::open(args.backend, scene)?;
        let out = evaluator.evaluate(&Batch::new(Intrinsics::Postures(&postures), &wrists), true)?;
        let readings = out.sensors.expect("sensors were asked for");
        let all_collisions = out.collisions.expect("collisions come with the sensors");
        let s = hand.sensors.len();
        let np = graspforge::hand::collision::PRIMITIVE_COUNT;
        for (k, &i) in idx.iter().enumerate() {
            let sensors = readings[k * s..(k + 1) * s].to_vec();
            let angles = hand
                .pairs
                .iter()
                .map(|p| pair_angles(&sensors[p.sensors[0]], &sensors[p.sensors[1]]))
                .collect();
            results[i] = Some(Evaluation {
                sensors,
                collisions: all_collisions[k * np..(k + 1) * np].to_vec(),
                angles,
                metric: out.metrics[k],
            });
        }
        if !args.json {
            eprintln!("{id} ({grasp_type}): evaluated on {}", evaluator.describe());
        }
    }
    let results: Vec<Evaluation> = results
        .into_iter()
        .map(|r| r.expect("every record has a hand"))
        .collect();

    if args.json {
        let mut out = String::new();
        for (i, ((line, record), e)) in records.iter().zip(&results).enumerate() {
            let hand = scoring_hand(&hands[&record.hand], label(i));
            let hand = hand.as_ref();
            let mut v = serde_json::to_value(record)?;
            let obj = v.as_object_mut().expect("a record is an object");
            obj.insert("line".into(), (*line).into());
            obj.insert("metric".into(), serde_json::to_value(e.metric)?);
            let sensors: Vec<SensorOut> = e
                .sensors
                .iter()
                .zip(&hand.sensors)
                .map(|(r, s)| SensorOut {
                    name: &s.name,
                    group: s.group,
                    center: r.center.to_array(),
                    radius: r.radius,
                    closest_point: r.closest_point.to_array(),
                    normal: r.normal.to_array(),
                    signed_distance: r.signed_distance,
                    gap: r.gap,
                    depth: r.depth,
                    penetrating: r.penetrating,
                })
                .collect();
            obj.insert("sensors".into(), serde_json::to_value(sensors)?);
            let collisions: Vec<CollisionOut> = e
                .collisions
                .iter()
                .enumerate()
                .map(|(k, c)| CollisionOut {
                    name: graspforge::hand::JOINT_NAMES.get(k).copied().unwrap_or("palm"),
                    radius: c.radius,
                    found: c.found,
                    signed_distance: c.signed_distance,
                    on_core: c.found.then(|| c.on_core.to_array()),
                    on_mesh: c.found.then(|| c.on_mesh.to_array()),
                    gap: c.gap,
                    depth: c.depth,
                    penetrating: c.penetrating,
                })
                .collect();
            obj.insert("collisions".into(), serde_json::to_value(collisions)?);
            obj.insert("penetration_allowance_m".into(), config.penetration_allowance_m.into());
            let pairs: Vec<[usize; 2]> = hand.pairs.iter().map(|p| p.sensors).collect();
            obj.insert("pairs".into(), serde_json::to_value(pairs)?);
            obj.insert("angles".into(), serde_json::to_value(&e.angles)?);
            out.push_str(&serde_json::to_string(&v)?);
            out.push('\n');
        }
        print!("{out}");
        return Ok(ExitCode::SUCCESS);
    }

    println!(
        "{} grasps on {} ({} triangles); distances in cm, angles in radians, friction cone {:.1} deg",
        records.len(),
        mesh_name,
        surface.mesh.triangles.len(),
        config.cone_angle().to_degrees()
    );
    println!(
        "{:>6}  {:>9} {:>9} {:>8} {:>8} {:>7}  {:>5} {:>5} {:>8} {:>7} {:>6}  {:>5}",
        "line", "M", "distance", "angle", "penalty", "joints", "pen.", "coll.", "depth mm", "contact", "groups", "cone"
    );
    for (i, ((line, record), e)) in records.iter().zip(&results).enumerate() {
        let m = &e.metric;
        let hand = scoring_hand(&hands[&record.hand], label(i));
        let hand = hand.as_ref();
        println!(
            "{:>6}  {:>9.3} {:>9.3} {:>8.3} {:>8.1} {:>7.3}  {:>5} {:>5} {:>8.2} {:>7} {:>6}  {:>2}/{:<2}",
            line,
            m.total,
            m.distance,
            m.angle,
            m.penetration + m.depth,
            m.joint_limit,
            m.penetrating,
            m.colliding,
            m.hand_penetration_m * 1000.0,
            m.contacts,
            m.contact_groups,
            m.pairs_in_cone,
            hand.pairs.len()
        );
        if args.sensors {
            for (r, s) in e.sensors.iter().zip(&hand.sensors) {
                println!(
                    "          {:<17} {:<8} signed distance {:>8.2} mm  gap {:>7.2} mm{}",
                    s.name,
                    format!("{:?}", s.group).to_lowercase(),
                    r.signed_distance * 1000.0,
                    r.gap * 1000.0,
                    if r.penetrating { "  PENETRATES" } else { "" }
                );
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}
