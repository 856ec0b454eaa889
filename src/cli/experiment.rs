//! `graspforge experiment optimizers|scaling`: the paper's experiments (Fig. 5 and
//! Table 1) as Markdown and JSON tables and PNG charts.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use anyhow::Context;
use clap::{Args, Subcommand};

use graspforge::eval::Backend;
use graspforge::hand::Hand;
use graspforge::mesh::{self, LoadOptions, Surface};
use graspforge::optimize::experiment::{self, OptimizersReport, ScalingRow};
use graspforge::render::plots;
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
}

const BUNNIES: [&str; 6] = [
    "bunny_453.ply",
    "bunny_1000.ply",
    "bunny_3851.ply",
    "bunny_16301.ply",
    "bunny_69451.ply",
    "bunny_146148.ply",
];

fn write(dir: &Path, stem: &str, md: &str, json: &impl serde::Serialize, png: image::RgbImage) -> anyhow::Result<()> {
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    std::fs::write(dir.join(format!("{stem}.md")), md)?;
    std::fs::write(
        dir.join(format!("{stem}.json")),
        serde_json::to_string_pretty(json)? + "\n",
    )?;
    png.save(dir.join(format!("{stem}.png")))?;
    println!("wrote {0}/{stem}.md, {0}/{stem}.json and {0}/{stem}.png", dir.display());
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
    match args.which {
        Which::Optimizers {
            mesh,
            trials,
            budget,
            seed,
            backend,
            output,
        } => {
            if trials == 0 || budget == 0 {
                anyhow::bail!("--trials and --budget must be at least 1");
            }
            let (name, surface) = load(mesh.as_deref())?;
            let r: OptimizersReport =
                experiment::optimizers(&name, &surface, &hand, space, trials, budget, seed, backend)?;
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
                space.dims(),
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
            write(&output, "optimizers", &md, &r, plots::bar_chart(&bars, 10.0))?;
        }
        Which::Scaling {
            meshes,
            shared,
            grasps,
            budget,
            backend,
            output,
        } => {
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
                let row = experiment::scaling_row(&name, &surface, &hand, space, grasps, budget, backend)?;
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
                rows.iter()
                    .filter_map(|r| r.paper_s.map(|s| (r.triangles as f64, s)))
                    .collect(),
                rows.iter().map(|r| (r.triangles as f64, r.one_grasp_s)).collect(),
                rows.iter().map(|r| (r.triangles as f64, r.per_grasp_s)).collect(),
            ];
            write(&output, "scaling", &md, &rows, plots::loglog_chart(&series))?;
        }
    }
    Ok(ExitCode::SUCCESS)
}
