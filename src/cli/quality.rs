//! `graspforge quality`: the field's measures of each grasp record on a mesh (how deep
//! and how much of the hand is inside the object, contact, the Ferrari–Canny epsilon),
//! the physics hold test, and of the set (contact ratio, means and medians, the shares
//! in force closure and that hold, diversity). Conventions: [`graspforge::quality`].

use std::path::PathBuf;
use std::process::ExitCode;

use clap::Args;
use rayon::prelude::*;

use super::args::MeshArgs;
use graspforge::io::read_records;
use graspforge::mesh::Surface;
use graspforge::metric::MetricConfig;
use graspforge::quality::natural::Reference;
use graspforge::quality::set::{Measured, SetMeasures, Stat, measure_set};
use graspforge::quality::{Object, Quality};

#[derive(Args)]
pub struct QualityArgs {
    /// The grasp records (JSON Lines, one grasp per line; see docs/records.md).
    grasps: PathBuf,
    #[command(flatten)]
    mesh: MeshArgs,
    /// Coefficient of friction at the contacts.
    #[arg(long, default_value_t = 0.5)]
    friction: f32,
    /// One JSON object: every grasp's measures and the set's.
    #[arg(long)]
    json: bool,
    /// Human grasps to measure naturalness against (MANO pose CSV, the layout
    /// `train --format mano` reads): captured ones for human-likeness, e.g. DexYCB's
    /// (`../shared/data/dexycb_mano/dexycb_train_376.csv`); YCB-Affordance's are
    /// annotated in GraspIt!, a second reference of that style. Per grasp
    /// `human_nn_deg`, per set precision, recall and the joint-profile error.
    #[arg(long, value_name = "MANO.csv")]
    reference: Option<PathBuf>,
    /// Also write the hands as the physics hold test builds them (JSON, with the
    /// object beside it as FILE.object.obj, in metres), for an independent re-run
    /// (`tests/tools/check_hold.py`).
    #[arg(long, value_name = "FILE")]
    hold_scenes: Option<PathBuf>,
}

#[derive(serde::Serialize)]
struct Row {
    line: usize,
    #[serde(flatten)]
    quality: Quality,
    /// With --reference: the distance to the nearest human posture (degrees).
    #[serde(skip_serializing_if = "Option::is_none")]
    human_nn_deg: Option<f32>,
}

pub fn run(args: QualityArgs) -> anyhow::Result<ExitCode> {
    if !(args.friction.is_finite() && args.friction >= 0.0) {
        anyhow::bail!("--friction must be a finite number, 0 or more, not {}", args.friction);
    }
    let reference = args.reference.as_deref().map(Reference::load).transpose()?;
    let records = read_records(&args.grasps)?;
    let hands = super::args::record_hands(&records, &args.grasps)?;
    let skins = super::args::record_skins(&records, &args.grasps);
    let (mesh, mesh_name) = args.mesh.load_for(&records, &args.grasps)?;
    let surface = Surface::new(mesh);
    let object = Object::new(&surface);
    let config = MetricConfig {
        friction: args.friction,
        ..MetricConfig::default()
    };
    let grasps: Vec<Measured> = records
        .iter()
        .map(|(_, r)| Measured {
            hand: &hands[&r.hand],
            skin: skins.get(&r.hand),
            posture: r.posture(),
            wrist: r.wrist,
        })
        .collect();
    let SetMeasures {
        grasps: measured,
        summary,
        naturalness: natural,
    } = measure_set(&object, &grasps, &config, reference.as_ref());
    let rows: Vec<Row> = records
        .iter()
        .zip(&measured)
        .enumerate()
        .map(|(k, ((line, _), q))| Row {
            line: *line,
            quality: *q,
            human_nn_deg: natural.as_ref().map(|n| n.human_nn_deg[k]),
        })
        .collect();
    if let Some(path) = &args.hold_scenes {
        write_hold_scenes(path, &object, &records, &hands, &rows, &config)?;
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string(&serde_json::json!({"grasps": rows, "summary": summary, "naturalness": natural}))?
        );
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "{} grasps on {}: depth and volume of the hand inside the object (1 mm voxels), contact within 2 mm, Ferrari-Canny epsilon (friction {}, 8 edges), the physics hold test (worst of 6 directions, cm)",
        rows.len(),
        mesh_name,
        args.friction
    );
    println!(
        "{:>6}  {:>9} {:>12} {:>8} {:>8} {:>9} {:>6} {:>8} {:>5}",
        "line", "depth mm", "volume cm^3", "contact", "contacts", "epsilon", "closed", "worst cm", "holds"
    );
    for r in &rows {
        let q = &r.quality;
        println!(
            "{:>6}  {:>9.2} {:>12.3} {:>8} {:>8} {:>9.4} {:>6} {:>8.2} {:>5}",
            r.line,
            q.penetration_depth_m * 1000.0,
            q.penetration_volume_cm3,
            if q.in_contact { "yes" } else { "no" },
            q.contacts,
            q.epsilon,
            if q.force_closure { "yes" } else { "no" },
            100.0 * q.sim_displacement_m.iter().copied().fold(0.0, f32::max),
            if q.hold { "yes" } else { "no" }
        );
    }
    let show = |name: &str, s: &Option<Stat>, scale: f64, unit: &str| {
        if let Some(s) = s {
            println!(
                "{name:<22} mean {:.3} {unit}, median {:.3} {unit}",
                s.mean * scale,
                s.median * scale
            );
        }
    };
    println!("contact ratio          {:.1}%", 100.0 * summary.contact_ratio);
    show("penetration depth", &summary.penetration_depth_m, 1000.0, "mm");
    show("penetration volume", &summary.penetration_volume_cm3, 1.0, "cm^3");
    show("epsilon", &summary.epsilon, 1.0, "");
    println!("force closure          {:.1}%", 100.0 * summary.force_closure);
    if let Some(s) = &summary.sim_displacement_m {
        println!(
            "sim displacement       {:.2} +- {:.2} cm (mean over the 6 directions, then over grasps)",
            100.0 * s.mean,
            100.0 * s.std
        );
    }
    println!("hold                   {:.1}%", 100.0 * summary.hold);
    if let Some(n) = &natural {
        println!(
            "naturalness            nearest human grasp median {:.1} deg, joint profile {:.1} deg, precision {:.2}, recall {} (against {} human grasps)",
            n.human_nn_deg_median,
            n.profile_deg,
            n.precision,
            n.recall.map_or("-".to_string(), |r| format!("{r:.2}")),
            n.reference_postures
        );
    }
    if let Some(d) = &summary.diversity {
        println!(
            "diversity              entropy {:.3} nats ({} clusters), mean cluster size {:.2} cm",
            d.entropy, d.clusters, d.cluster_size_cm
        );
    }
    Ok(ExitCode::SUCCESS)
}

/// The hold scenes file: the protocol, the object (written beside it, metres) and per
/// grasp the hand as the hold test builds it with graspforge's verdict.
fn write_hold_scenes(
    path: &std::path::Path,
    object: &Object,
    records: &[(usize, graspforge::io::GraspRecord)],
    hands: &std::collections::HashMap<String, graspforge::hand::Hand>,
    rows: &[Row],
    config: &MetricConfig,
) -> anyhow::Result<()> {
    use graspforge::quality::hold::PROTOCOL;
    let mesh_path = path.with_extension("object.obj");
    let mut obj = String::new();
    for p in &object.surface.mesh.positions {
        obj.push_str(&format!("v {} {} {}\n", p.x, p.y, p.z));
    }
    for t in &object.surface.mesh.triangles {
        obj.push_str(&format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1));
    }
    graspforge::io::atomic::write_atomically(&mesh_path, obj.as_bytes())?;
    let grasps: Vec<serde_json::Value> = records
        .par_iter()
        .zip(rows)
        .map(|((line, r), row)| {
            let scene = graspforge::quality::hold_scene(object, &hands[&r.hand], &r.posture(), &r.wrist, config);
            let mut v = serde_json::to_value(scene).expect("a scene serializes");
            v["line"] = (*line).into();
            v["graspforge"] = serde_json::json!({
                "displacement_m": row.quality.sim_displacement_m,
                "squeeze_displacement_m": row.quality.squeeze_displacement_m,
                "hold": row.quality.hold,
            });
            v
        })
        .collect();
    let directions: Vec<[f32; 3]> = graspforge::quality::hold::DIRECTIONS.to_vec();
    let doc = serde_json::json!({
        "format": "graspforge-hold-scenes",
        "version": 1,
        "protocol": {
            "object_mass_kg": PROTOCOL.object_mass_kg,
            "friction": PROTOCOL.friction,
            "digit_force_n": PROTOCOL.digit_force_n,
            "squeeze_rad": PROTOCOL.squeeze_rad,
            "ramp_s": PROTOCOL.ramp_s,
            "link_density_kg_m3": PROTOCOL.link_density_kg_m3,
            "joint_damping_nms_per_rad": PROTOCOL.joint_damping_nms,
            "squeeze_s": PROTOCOL.squeeze_s,
            "hold_s": PROTOCOL.hold_s,
            "gravity_m_s2": PROTOCOL.gravity_m_s2,
            "directions": directions,
            "pass_m": PROTOCOL.pass_m,
            "contact_time_constant_s": PROTOCOL.contact_time_constant_s,
            "contact_damping_ratio": PROTOCOL.contact_damping_ratio,
        },
        "object": {
            "path": std::fs::canonicalize(&mesh_path)?.display().to_string(),
            "scale": 1.0,
        },
        "grasps": grasps,
    });
    graspforge::io::atomic::write_atomically(path, serde_json::to_string_pretty(&doc)?.as_bytes())?;
    Ok(())
}
