use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;
use glam::Vec3;
use sha2::{Digest, Sha256};

use super::{MeshArgs, MetricArgs};
use crate::eval::Backend;
use crate::hand::Hand;
use crate::library::GraspRecord;
use crate::library::record::SCHEMA_VERSION;
use crate::mesh::{AreaOfInterest, Surface, proxy};
use crate::optimize::OptimizerKind;
use crate::optimize::params::Fixed;
use crate::optimize::synth::{SynthConfig, SynthInput, synthesize};
use crate::space::ModelSet;

#[derive(Args)]
pub struct SynthArgs {
    #[command(flatten)]
    mesh: MeshArgs,
    /// A grasp-space model file (default: the embedded default models).
    #[arg(long)]
    model: Option<PathBuf>,
    /// Search this grasp type's model (cylindrical, tip, hook, palmar, spherical,
    /// lateral, or a label of --model); default: the general model.
    #[arg(long)]
    grasp_type: Option<String>,
    /// Only grasp inside this sphere: x,y,z,r in metres (object frame).
    #[arg(long)]
    aoi: Option<AreaOfInterest>,
    /// How many distinct grasps.
    #[arg(long, default_value_t = 10)]
    grasps: usize,
    /// Evaluations per grasp.
    #[arg(long, default_value_t = 600)]
    budget: usize,
    #[arg(long, value_enum, default_value_t = OptimizerKind::Dhc)]
    optimizer: OptimizerKind,
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[arg(long, value_enum, default_value_t = Backend::Auto)]
    backend: Backend,
    /// Search on a simplified copy of the mesh with about this many triangles; the
    /// results are re-evaluated on the full mesh.
    #[arg(long)]
    proxy_triangles: Option<usize>,
    /// The hand (default-right, default-left, or a hand file); default: the model's.
    #[arg(long)]
    hand: Option<String>,
    /// Fix the approach: the hand approaches the surface point closest to x,y,z.
    #[arg(long, value_parser = parse_vec3)]
    approach: Option<Vec3>,
    /// Fix the palm's stand-off from the surface (metres).
    #[arg(long)]
    standoff: Option<f32>,
    /// Fix the roll about the approach direction (radians).
    #[arg(long, allow_negative_numbers = true)]
    roll: Option<f32>,
    /// Approach along the surface normal, without tilt.
    #[arg(long)]
    no_tilt: bool,
    #[command(flatten)]
    metric: MetricArgs,
    /// The output folder (grasps.jsonl goes there).
    #[arg(short, long, default_value = "out")]
    output: PathBuf,
    /// Print the summary as JSON.
    #[arg(long)]
    json: bool,
}

fn parse_vec3(s: &str) -> Result<Vec3, String> {
    let v: Vec<f32> = s
        .split(',')
        .map(|p| p.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|_| format!("'{s}' is not x,y,z"))?;
    match v[..] {
        [x, y, z] if v.iter().all(|c| c.is_finite()) => Ok(Vec3::new(x, y, z)),
        _ => Err(format!("'{s}' is not three finite numbers x,y,z")),
    }
}

#[derive(serde::Serialize)]
struct Summary<'a> {
    output: String,
    grasps: usize,
    requested: usize,
    runs: usize,
    evaluations: usize,
    optima: usize,
    outside_aoi: usize,
    evaluator: &'a str,
    search_seconds: f64,
    seconds: f64,
    grasps_per_second: f64,
    model: String,
    grasp_type: &'a str,
    triangles: usize,
    proxy_triangles: Option<usize>,
}

pub fn run(args: SynthArgs) -> anyhow::Result<ExitCode> {
    if args.budget == 0 {
        anyhow::bail!("--budget must be at least 1 evaluation per grasp");
    }
    if args.grasps == 0 {
        anyhow::bail!("--grasps must be at least 1");
    }
    if let Some(s) = args.standoff
        && !(s.is_finite() && (0.0..=0.5).contains(&s))
    {
        anyhow::bail!("--standoff is in metres, 0 to 0.5, not {s}");
    }
    if args.roll.is_some_and(|r| !r.is_finite()) {
        anyhow::bail!("--roll must be a finite number of radians");
    }
    let metric = args.metric.config()?;
    let (set, model_name) = match &args.model {
        Some(p) => (ModelSet::load(p)?, p.display().to_string()),
        None => (ModelSet::embedded_default(), "default".to_string()),
    };
    let space = set.get(args.grasp_type.as_deref(), Path::new(&model_name))?;
    let hand = Hand::resolve(
        args.hand.as_deref().unwrap_or(&space.hand),
        args.model.as_deref().and_then(Path::parent),
    )?;
    let (mesh, report) = args.mesh.load()?;
    let bytes = match &args.mesh.mesh {
        Some(p) => std::fs::read(p).with_context(|| format!("cannot read {}", p.display()))?,
        None => crate::mesh::DEMO_OBJECT.1.to_vec(),
    };
    let hash = format!("{:x}", Sha256::digest(&bytes));
    let triangles = mesh.triangles.len();
    let approach_mesh = match &args.aoi {
        Some(a) => Some(a.crop(&mesh)?.0),
        None => None,
    };
    let proxy_mesh = match args.proxy_triangles {
        Some(0) => anyhow::bail!("--proxy-triangles must be at least 1"),
        Some(n) if n < triangles => {
            let (m, r) = proxy::simplify(&mesh, n);
            // meshoptimizer's deviation estimate, doubled: its error is an estimate.
            Some((m, 2.0 * r.error_m))
        }
        _ => None,
    };
    let surface = Surface::new(mesh);
    let approach = approach_mesh.map(Surface::new);
    let proxy = proxy_mesh.map(|(m, e)| (Surface::new(m), e));
    let input = SynthInput {
        surface: &surface,
        proxy: proxy.as_ref().map(|(s, e)| (s, *e)),
        approach_surface: approach.as_ref().unwrap_or(&surface),
        aoi: args.aoi,
        hand: &hand,
        space,
        metric,
    };
    let cfg = SynthConfig {
        grasps: args.grasps,
        budget: args.budget,
        optimizer: args.optimizer,
        seed: args.seed,
        backend: args.backend,
        fixed: Fixed {
            approach: args.approach,
            standoff: args.standoff,
            roll: args.roll,
            no_tilt: args.no_tilt,
        },
    };
    let bar = indicatif::ProgressBar::new((cfg.grasps * cfg.budget) as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} synthesizing [{bar:30}] {pos}/{len} evaluations, {per_sec}, ETA {eta}",
        )
        .expect("a valid template")
        .progress_chars("=> "),
    );
    let result = synthesize(&input, &cfg, |done, _| bar.set_position(done as u64))?;
    bar.finish_and_clear();

    let label = space.label.clone();
    let mut lines = String::new();
    for (rank, g) in result.grasps.iter().enumerate() {
        let mut r = GraspRecord::new(&hand.id, &g.posture, g.wrist);
        let e = &mut r.extra;
        e.insert("schema_version".into(), SCHEMA_VERSION.into());
        e.insert("rank".into(), (rank + 1).into());
        e.insert("metric".into(), serde_json::to_value(g.metric)?);
        e.insert("intrinsic".into(), serde_json::to_value(&g.coords)?);
        e.insert("grasp_type".into(), label.clone().into());
        e.insert("model".into(), model_name.clone().into());
        e.insert("optimizer".into(), args.optimizer.name().into());
        e.insert("seed".into(), args.seed.into());
        e.insert("run".into(), g.run.into());
        e.insert("evaluations".into(), g.evaluations.into());
        e.insert(
            "object".into(),
            serde_json::json!({
                "path": args.mesh.name(),
                "sha256": hash,
                "units": args.mesh.units,
                "scale": args.mesh.scale,
                "triangles": triangles,
                "format": report.format,
            }),
        );
        if let Some(a) = &args.aoi {
            e.insert(
                "aoi".into(),
                serde_json::json!({"center": a.center.to_array(), "radius": a.radius}),
            );
        }
        e.insert("program_version".into(), crate::PROGRAM_VERSION.into());
        lines.push_str(&serde_json::to_string(&r)?);
        lines.push('\n');
    }
    std::fs::create_dir_all(&args.output).with_context(|| format!("cannot create {}", args.output.display()))?;
    let out = args.output.join("grasps.jsonl");
    let tmp = args.output.join("grasps.jsonl.tmp");
    std::fs::write(&tmp, &lines).with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, &out).with_context(|| format!("cannot write {}", out.display()))?;

    let summary = Summary {
        output: out.display().to_string(),
        grasps: result.grasps.len(),
        requested: args.grasps,
        runs: result.runs,
        evaluations: result.evaluations,
        optima: result.optima,
        outside_aoi: result.outside_aoi,
        evaluator: &result.evaluator,
        search_seconds: result.search_s,
        seconds: result.total_s,
        grasps_per_second: result.grasps.len() as f64 / result.total_s,
        model: model_name.clone(),
        grasp_type: &label,
        triangles,
        proxy_triangles: proxy.as_ref().map(|p| p.0.mesh.triangles.len()),
    };
    if result.grasps.len() < args.grasps {
        eprintln!(
            "warning: {} distinct grasps found of the {} asked for{}",
            result.grasps.len(),
            args.grasps,
            if result.outside_aoi > 0 {
                format!(" ({} had a contact outside the area of interest)", result.outside_aoi)
            } else {
                String::new()
            }
        );
    }
    if args.json {
        println!("{}", serde_json::to_string(&summary)?);
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "{} grasps of {} ({} model \"{}\") in {:.2} s on {}: {} evaluations, {:.1} grasps/s",
        summary.grasps,
        args.mesh.name(),
        model_name,
        label,
        summary.seconds,
        summary.evaluator,
        summary.evaluations,
        summary.grasps_per_second
    );
    println!(
        "{:>4}  {:>9} {:>9} {:>8} {:>5} {:>8} {:>7} {:>6} {:>6} {:>8}",
        "rank", "M", "distance", "angle", "pen.", "contacts", "groups", "cone", "stable", "log p"
    );
    for (rank, g) in result.grasps.iter().enumerate() {
        let m = &g.metric;
        println!(
            "{:>4}  {:>9.3} {:>9.3} {:>8.3} {:>5} {:>8} {:>7} {:>3}/{:<2} {:>6} {:>8.3}",
            rank + 1,
            m.total,
            m.distance,
            m.angle,
            m.penetrating,
            m.contacts,
            m.contact_groups,
            m.pairs_in_cone,
            hand.pairs.len(),
            m.stable_pairs,
            m.log_density.unwrap_or(f32::NAN)
        );
    }
    println!("wrote {}", summary.output);
    Ok(ExitCode::SUCCESS)
}
