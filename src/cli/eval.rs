//! `graspforge eval`: every component of the grasp metric for each grasp record on a
//! mesh, and each sensor's reading on request, on the chosen backend.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;

use super::args::{MeshArgs, MetricArgs};
use graspforge::eval::Backend;
use graspforge::eval::records::{Graded, evaluate_all, evaluation_fields};
use graspforge::io::read_records;
use graspforge::mesh::Surface;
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

pub fn run(args: EvalArgs) -> anyhow::Result<ExitCode> {
    let config = args.metric.config()?;
    let records = read_records(&args.grasps)?;
    let hands = super::args::record_hands(&records, &args.grasps)?;
    let (mesh, mesh_name) = args.mesh.load_for(&records, &args.grasps)?;
    let surface = Surface::new(mesh);
    // One evaluator per hand and grasp type (a type is scored on the pairs it uses),
    // each over all of those records.
    let label = |i: usize| {
        records[i]
            .1
            .extra
            .get("grasp_type")
            .and_then(|v| v.as_str())
            .unwrap_or("all")
    };
    let graded: Vec<Graded> = records
        .iter()
        .enumerate()
        .map(|(i, (_, r))| Graded {
            hand: &hands[&r.hand],
            grasp_type: label(i),
            posture: r.posture(),
            wrist: r.wrist,
        })
        .collect();
    let (results, described) = evaluate_all(&graded, &surface, config, args.backend)?;
    if !args.json {
        for d in described {
            eprintln!("{d}");
        }
    }

    if args.json {
        let mut out = String::new();
        for (i, ((line, record), e)) in records.iter().zip(&results).enumerate() {
            let mut v = serde_json::to_value(record)?;
            let obj = v.as_object_mut().expect("a record is an object");
            obj.insert("line".into(), (*line).into());
            obj.extend(evaluation_fields(e, &hands[&record.hand], label(i), &config)?);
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
