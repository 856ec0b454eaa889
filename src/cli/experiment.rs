//! `graspforge experiment optimizers|scaling|quality`: the paper's experiments (Fig. 5
//! and Table 1) as Markdown and JSON tables and PNG charts, and the field's quality
//! table.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::{Args, Subcommand};

use graspforge::eval::Backend;
use graspforge::hand::Hand;
use graspforge::mesh::{self, LoadOptions, Surface};
use graspforge::optimize::experiment::{self, OptimizersReport, ScalingRow};
use graspforge::render::charts::{Chart, Spec, chart};
use graspforge::space::ModelSet;

#[derive(Args)]
pub struct ExperimentArgs {
    #[command(subcommand)]
    which: Which,
}

#[derive(Subcommand)]
enum Which {
    /// The paper's Fig. 5: DHC, SA and GA, trials of a fixed budget on one object
    /// with the hand position given; mean and standard deviation of M.
    Optimizers {
        /// The object (the paper uses the 453-triangle bunny:
        /// ../shared/meshes/stanford/bunny_453.ply); default: the demo object.
        mesh: Option<PathBuf>,
        #[arg(long, default_value_t = 100)]
        trials: usize,
        #[arg(long, default_value_t = 600)]
        budget: usize,
        #[arg(long, default_value_t = 1)]
        seed: u64,
        #[arg(long, value_parser = super::args::one_of(&Backend::ALL, Backend::name), default_value_t = Backend::Auto)]
        backend: Backend,
        #[arg(short, long, default_value = "out/experiments")]
        output: PathBuf,
    },
    /// The paper's Table 1: time per grasp as the bunny grows, beside the paper's.
    Scaling {
        /// The meshes, smallest first; default: the bunny at 453, 1,000, 3,851,
        /// 16,301, 69,451 and 146,148 triangles under --shared.
        meshes: Vec<PathBuf>,
        /// Where the shared data set is.
        #[arg(long, default_value = "../shared")]
        shared: PathBuf,
        /// Grasps per run for the per-grasp throughput.
        #[arg(long, default_value_t = 100)]
        grasps: usize,
        #[arg(long, default_value_t = 600)]
        budget: usize,
        #[arg(long, value_parser = super::args::one_of(&Backend::ALL, Backend::name), default_value_t = Backend::Auto)]
        backend: Backend,
        #[arg(short, long, default_value = "out/experiments")]
        output: PathBuf,
    },
    /// The field's quality table: per object, grasps at synth's defaults measured as
    /// `graspforge quality` measures them (penetration volume and depth, simulation
    /// displacement, contact ratio, force closure, hold, diversity).
    Quality {
        /// The objects; default: every YCB mesh and bunny_16301 under --shared.
        meshes: Vec<PathBuf>,
        #[arg(long, default_value = "../shared")]
        shared: PathBuf,
        /// Grasps per object (diversity's 20 clusters need many more than 20).
        #[arg(long, default_value_t = 100)]
        grasps: usize,
        #[arg(long, value_parser = super::args::one_of(&Backend::ALL, Backend::name), default_value_t = Backend::Auto)]
        backend: Backend,
        /// Human grasps (MANO pose CSV) to measure naturalness against; default:
        /// DexYCB's captured grasps under --shared when they are there.
        #[arg(long, value_name = "MANO.csv")]
        reference: Option<PathBuf>,
        #[arg(short, long, default_value = "out/experiments")]
        output: PathBuf,
    },
}

#[derive(serde::Serialize)]
struct QualityRow {
    object: String,
    #[serde(flatten)]
    set: graspforge::quality::set::SetQuality,
    /// Against the reference's human grasps, when there is one.
    naturalness: Option<graspforge::quality::natural::Naturalness>,
}

/// Every grasp of `synth` on each object, measured, one row per object and one over
/// all grasps (its diversity the mean of the objects').
fn quality_table(
    meshes: &[PathBuf],
    grasps: usize,
    backend: Backend,
    reference: Option<&graspforge::quality::natural::Reference>,
) -> anyhow::Result<(String, Vec<QualityRow>)> {
    use graspforge::library::object::{ObjectJob, Settings, synthesize_object};
    use graspforge::quality::diversity::joint_positions;
    use graspforge::quality::natural::{as_right, naturalness};
    use graspforge::quality::set::set_quality;
    use graspforge::quality::{Object, measure};
    let models = ModelSet::embedded_default();
    let settings = Settings::defaults(&models, grasps, Default::default(), backend);
    let metric = settings.metric;
    let (mut rows, mut all, mut joints_all, mut entropy, mut size) =
        (Vec::new(), Vec::new(), Vec::new(), Vec::new(), Vec::new());
    let mut postures_all = Vec::new();
    for m in meshes {
        let job = ObjectJob {
            source: graspforge::library::object::Source::File(m.clone()),
            units: mesh::Units::M,
            scale: 1.0,
            grasp_type: None,
            aoi: None,
        };
        let outcome = synthesize_object(&job, &settings, |_, _| {})?;
        let surface = Surface::new(outcome.mesh.clone());
        let object = Object::new(&surface);
        let gs = &outcome.result.grasps;
        let measured: Vec<_> = gs
            .iter()
            .map(|g| measure(&object, &outcome.hand, &g.posture, &g.wrist, &metric))
            .collect();
        let joints: Vec<Vec<f64>> = gs
            .iter()
            .map(|g| joint_positions(&outcome.hand, &g.posture, &g.wrist))
            .collect();
        let set = set_quality(&measured, &joints);
        let postures: Vec<_> = gs.iter().map(|g| as_right(&g.posture, outcome.hand.side)).collect();
        let natural = reference.map(|r| naturalness(r, &postures));
        postures_all.extend(postures);
        if let Some(d) = &set.diversity {
            entropy.push(d.entropy);
            size.push(d.cluster_size_cm);
        }
        let name = graspforge::eval::throughput::display_name(m);
        eprintln!("{name}: {} grasps, {:.0}% hold", set.grasps, 100.0 * set.hold);
        rows.push(QualityRow {
            object: name,
            set,
            naturalness: natural,
        });
        all.extend(measured);
        joints_all.extend(joints);
    }
    let mut overall = set_quality(&all, &joints_all);
    if let Some(d) = &mut overall.diversity {
        d.entropy = entropy.iter().sum::<f64>() / entropy.len().max(1) as f64;
        d.cluster_size_cm = size.iter().sum::<f64>() / size.len().max(1) as f64;
    }
    rows.push(QualityRow {
        object: "all".into(),
        set: overall,
        naturalness: reference.map(|r| naturalness(r, &postures_all)),
    });
    let mut md = String::new();
    writeln!(md, "# Quality: {grasps} grasps per object at synth's defaults")?;
    writeln!(md)?;
    writeln!(
        md,
        "Measured by `graspforge quality` (see docs/quality.md): penetration volume on 1 mm voxels and depth of the hand's drawn surface; simulation displacement, each grasp's mean over six gravity directions (rapier3d, 1 s each from where a 3 N squeeze left a 0.1 kg object), mean ± std over grasps; contact within 2 mm; force closure (Ferrari-Canny epsilon > 0, friction 0.5); hold (every direction under 2 cm); diversity, k-means with 20 clusters over the posed hands' joints (entropy in nats, cluster size in cm; the last row: the objects' mean); with a reference of human grasps, the median distance of a posture to the nearest human one (mean per-joint geodesic angle), the joint-profile error, precision and recall (3-NN balls)."
    )?;
    writeln!(md)?;
    writeln!(
        md,
        "| object | grasps | volume (cm^3) | depth (mm) | sim displacement (cm) | contact | force closure | hold | entropy | cluster size (cm) | human NN (deg) | profile (deg) | precision | recall |"
    )?;
    writeln!(md, "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")?;
    for r in &rows {
        let s = &r.set;
        let (v, d) = (
            s.penetration_volume_cm3.map_or(0.0, |x| x.mean),
            s.penetration_depth_m.map_or(0.0, |x| x.mean),
        );
        let sim = s.sim_displacement_m.map_or((0.0, 0.0), |x| (x.mean, x.std));
        let (e, c) = s.diversity.map_or((0.0, 0.0), |x| (x.entropy, x.cluster_size_cm));
        let natural = match &r.naturalness {
            Some(n) => format!(
                "{:.1} | {:.1} | {:.2} | {}",
                n.human_nn_deg_median,
                n.profile_deg,
                n.precision,
                n.recall.map_or("—".to_string(), |x| format!("{x:.2}"))
            ),
            None => "— | — | — | —".to_string(),
        };
        writeln!(
            md,
            "| {} | {} | {:.3} | {:.2} | {:.2} ± {:.2} | {:.0}% | {:.0}% | {:.0}% | {:.2} | {:.2} | {natural} |",
            r.object,
            s.grasps,
            v,
            1000.0 * d,
            100.0 * sim.0,
            100.0 * sim.1,
            100.0 * s.contact_ratio,
            100.0 * s.force_closure,
            100.0 * s.hold,
            e,
            c
        )?;
    }
    Ok((md, rows))
}

const BUNNIES: [&str; 6] = [
    "bunny_453.ply",
    "bunny_1000.ply",
    "bunny_3851.ply",
    "bunny_16301.ply",
    "bunny_69451.ply",
    "bunny_146148.ply",
];

fn write(dir: &Path, stem: &str, md: &str, json: &impl serde::Serialize, chart: Chart) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    std::fs::write(dir.join(format!("{stem}.md")), md)?;
    std::fs::write(
        dir.join(format!("{stem}.json")),
        serde_json::to_string_pretty(json)? + "\n",
    )?;
    chart.png.save(dir.join(format!("{stem}.png")))?;
    std::fs::write(dir.join(format!("{stem}.svg")), &chart.svg)?;
    println!(
        "wrote {0}/{stem}.md, {0}/{stem}.json and the chart, {0}/{stem}.svg and {0}/{stem}.png",
        dir.display()
    );
    Ok(())
}

fn load(path: Option<&Path>) -> anyhow::Result<(String, Surface)> {
    let (m, _) = match path {
        Some(p) => mesh::load(p, &LoadOptions::default())?,
        None => mesh::load_demo(&LoadOptions::default())?,
    };
    let name = path.map_or_else(|| mesh::DEMO_OBJECT.0.to_string(), |p| p.display().to_string());
    Ok((name, Surface::new(m)))
}

pub fn run(args: ExperimentArgs) -> anyhow::Result<ExitCode> {
    let set = ModelSet::embedded_default();
    let space = set.get(None, Path::new("default"))?;
    let hand = Hand::resolve(&space.hand, None)?;
    let setup = Setup { hand: &hand, space };
    match args.which {
        Which::Optimizers {
            mesh,
            trials,
            budget,
            seed,
            backend,
            output,
        } => optimizers(&setup, mesh.as_deref(), trials, budget, seed, backend, &output)?,
        Which::Scaling {
            meshes,
            shared,
            grasps,
            budget,
            backend,
            output,
        } => scaling(&setup, meshes, &shared, grasps, budget, backend, &output)?,
        Which::Quality {
            meshes,
            shared,
            grasps,
            backend,
            reference,
            output,
        } => quality(meshes, &shared, grasps, backend, reference, &output)?,
    }
    Ok(ExitCode::SUCCESS)
}

/// The default model and its hand, which the paper's experiments use.
struct Setup<'a> {
    hand: &'a Hand,
    space: &'a graspforge::space::GraspSpace,
}

/// The paper's optimizer comparison: mean M of DHC, SA and GA after `budget`
/// evaluations, `trials` each.
fn optimizers(
    setup: &Setup,
    mesh: Option<&Path>,
    trials: usize,
    budget: usize,
    seed: u64,
    backend: Backend,
    output: &Path,
) -> anyhow::Result<()> {
    if trials == 0 || budget == 0 {
        anyhow::bail!("--trials and --budget must be at least 1");
    }
    let (name, surface) = load(mesh)?;
    let r: OptimizersReport =
        experiment::optimizers(&name, &surface, setup.hand, setup.space, trials, budget, seed, backend)?;
    let mut md = String::new();
    writeln!(
        md,
        "# Optimizers: mean grasp metric M after {budget} evaluations, {trials} trials each"
    )?;
    writeln!(md)?;
    writeln!(
        md,
        "Object: {} ({} triangles). {} parameters: {} grasp-space coordinates, two tilts and the roll of the hand; the hand position is given (approach target {:?}, stand-off {:.4} m). Evaluated on {}. Lower is better. The chart's bars are, left to right, DHC (blue), SA (orange), GA (green), with one standard deviation.",
        r.mesh,
        r.triangles,
        r.parameters,
        setup.space.dims(),
        r.approach,
        r.standoff_m,
        r.evaluator
    )?;
    writeln!(md)?;
    writeln!(md, "| optimizer | mean M | std | min | max | sound grasps |")?;
    writeln!(md, "|---|---|---|---|---|---|")?;
    for row in &r.rows {
        writeln!(
            md,
            "| {} | {:.2} | {:.2} | {:.2} | {:.2} | {} of {} |",
            row.optimizer, row.mean_m, row.std_m, row.min_m, row.max_m, row.sound, row.trials
        )?;
    }
    print!("{md}");
    let bars: Vec<(f64, f64)> = r.rows.iter().map(|row| (row.mean_m, row.std_m)).collect();
    let labels: Vec<String> = r.rows.iter().map(|row| row.optimizer.to_uppercase()).collect();
    let title = format!("Grasp metric after {budget} evaluations ({trials} trials each)");
    let spec = Spec::Bars {
        title: &title,
        x_title: "optimizer",
        y_title: "mean grasp metric M, ± 1 std (lower is better)",
        labels: &labels,
        bars: &bars,
    };
    write(&output, "optimizers", &md, &r, chart(&spec))?;
    Ok(())
}

/// The paper's Table 1: time per grasp as the object grows.
fn scaling(
    setup: &Setup,
    meshes: Vec<PathBuf>,
    shared: &Path,
    grasps: usize,
    budget: usize,
    backend: Backend,
    output: &Path,
) -> anyhow::Result<()> {
    if grasps == 0 || budget == 0 {
        anyhow::bail!("--grasps and --budget must be at least 1");
    }
    let meshes: Vec<PathBuf> = if meshes.is_empty() {
        BUNNIES.iter().map(|b| shared.join("meshes/stanford").join(b)).collect()
    } else {
        meshes
    };
    let mut rows: Vec<ScalingRow> = Vec::new();
    for m in &meshes {
        let (name, surface) = load(Some(m))?;
        let row = experiment::scaling_row(&name, &surface, setup.hand, setup.space, grasps, budget, backend)?;
        eprintln!(
            "{}: {} triangles, one grasp {:.3} s, {:.1} grasps/s",
            name, row.triangles, row.one_grasp_s, row.grasps_per_s
        );
        rows.push(row);
    }
    let mut md = String::new();
    writeln!(
        md,
        "# Scaling: time per grasp (DHC, {budget} evaluations per grasp) as the object grows"
    )?;
    writeln!(md)?;
    writeln!(
        md,
        "The paper's Table 1 beside graspforge's: one grasp alone (set-up included), and the time per grasp of {grasps} grasps in one run (the runs share every evaluator batch). The chart is log-log: triangles against seconds per grasp; blue the paper, orange one grasp, green per grasp of {grasps}."
    )?;
    writeln!(md)?;
    writeln!(
        md,
        "| mesh | triangles | paper (s) | one grasp (s) | per grasp of {grasps} (s) | grasps/s | sound |"
    )?;
    writeln!(md, "|---|---|---|---|---|---|---|")?;
    for r in &rows {
        let paper = r.paper_s.map_or("—".to_string(), |s| format!("{s}"));
        writeln!(
            md,
            "| {} | {} | {} | {:.3} | {:.4} | {:.1} | {} of {} |",
            r.mesh, r.triangles, paper, r.one_grasp_s, r.per_grasp_s, r.grasps_per_s, r.sound, r.grasps
        )?;
    }
    print!("{md}");
    let series = vec![
        (
            "the paper (Table 1)".to_string(),
            rows.iter()
                .filter_map(|r| r.paper_s.map(|s| (r.triangles as f64, s)))
                .collect(),
        ),
        (
            "graspforge, one grasp".to_string(),
            rows.iter().map(|r| (r.triangles as f64, r.one_grasp_s)).collect(),
        ),
        (
            format!("graspforge, per grasp of {grasps}"),
            rows.iter().map(|r| (r.triangles as f64, r.per_grasp_s)).collect(),
        ),
    ];
    let title = format!("Time per grasp as the object grows (DHC, {budget} evaluations)");
    let spec = Spec::LogLog {
        title: &title,
        x_title: "object triangles",
        y_title: "seconds per grasp",
        series: &series,
    };
    write(&output, "scaling", &md, &rows, chart(&spec))?;
    Ok(())
}

/// The field's quality measures on the YCB objects (and bunny_16301), with the human
/// reference when there is one.
fn quality(
    meshes: Vec<PathBuf>,
    shared: &Path,
    grasps: usize,
    backend: Backend,
    reference: Option<PathBuf>,
    output: &Path,
) -> anyhow::Result<()> {
    if grasps == 0 {
        anyhow::bail!("--grasps must be at least 1");
    }
    let reference = match reference {
        Some(p) => Some(graspforge::quality::natural::Reference::load(&p)?),
        None => {
            let p = shared.join("data/dexycb_mano/dexycb_train_376.csv");
            p.is_file()
                .then(|| graspforge::quality::natural::Reference::load(&p))
                .transpose()?
        }
    };
    let meshes: Vec<PathBuf> = if meshes.is_empty() {
        let ycb = shared.join("meshes/ycb");
        let mut m: Vec<PathBuf> = std::fs::read_dir(&ycb)
            .with_context(|| format!("cannot read {}", ycb.display()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| {
                p.extension()
                    .is_some_and(|x| ["obj", "glb", "stl", "ply"].contains(&x.to_string_lossy().as_ref()))
            })
            .collect();
        m.sort();
        m.push(shared.join("meshes/stanford/bunny_16301.ply"));
        m
    } else {
        meshes
    };
    let (md, rows) = quality_table(&meshes, grasps, backend, reference.as_ref())?;
    print!("{md}");
    std::fs::create_dir_all(&output).with_context(|| format!("cannot create {}", output.display()))?;
    std::fs::write(output.join("quality.md"), &md)?;
    std::fs::write(output.join("quality.json"), serde_json::to_string_pretty(&rows)? + "\n")?;
    println!("wrote {0}/quality.md and {0}/quality.json", output.display());
    Ok(())
}
