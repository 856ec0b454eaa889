//! `graspforge synth`: the main job: the best distinct grasps for one object, with
//! records, scenes, thumbnails and a summary.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::Args;
use glam::Vec3;

use super::args::{MeshArgs, OutputArgs, SynthesisArgs};
use graspforge::io::write_records_atomically;
use graspforge::library::object::{
    ObjectJob, ObjectOutcome, Settings, synthesize_object, write_scenes, write_thumbnails,
};
use graspforge::mesh::AreaOfInterest;
use graspforge::optimize::params::Fixed;
use graspforge::optimize::synth::{MIN_CHOICE, Require};

#[derive(Args)]
pub struct SynthArgs {
    #[command(flatten)]
    mesh: MeshArgs,
    #[command(flatten)]
    synthesis: SynthesisArgs,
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
    /// Fix the approach: the hand approaches the surface point closest to x,y,z.
    #[arg(long, value_parser = parse_vec3)]
    approach: Option<Vec3>,
    /// Fix the palm's stand-off from the surface (metres).
    #[arg(long)]
    standoff: Option<f32>,
    /// Fix the roll about the approach direction (radians; a left hand turns the other way, so that a roll gives the mirror image of a right hand's wrist).
    #[arg(long, allow_negative_numbers = true)]
    roll: Option<f32>,
    /// Approach along the surface normal, without tilt.
    #[arg(long)]
    no_tilt: bool,
    /// The output folder (grasps.jsonl goes there).
    #[arg(short, long, default_value = "out")]
    output: PathBuf,
    #[command(flatten)]
    outputs: OutputArgs,
    /// Report progress as JSON lines on stderr (`{"progress":0.42}`, at most ten a
    /// second, then `{"progress":1.0}`) instead of a bar: for programs that run
    /// graspforge, such as the Blender add-on.
    #[arg(long)]
    progress_json: bool,
    /// Also write report/index.html: the grasps' table, thumbnails and an interactive
    /// 3D view of each scene, opened from disk in a browser.
    #[arg(long)]
    report: bool,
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
    /// Rounds of runs: another round runs while fewer grasps that meet `require` than
    /// asked for are found.
    rounds: usize,
    evaluations: usize,
    optima: usize,
    /// Optima that were sound once closed, and those of them in force closure.
    sound_optima: usize,
    force_closure_optima: usize,
    /// What a grasp had to be: sound, or sound and in force closure.
    require: &'static str,
    /// Grasps written that are sound (all of them unless --keep-unsound), and those in
    /// force closure.
    sound: usize,
    force_closure: usize,
    /// With --quality, the grasps that hold in the physics test.
    hold: Option<usize>,
    outside_aoi: usize,
    /// Which backend scored the grasps (cpu or gpu), and the evaluator in words.
    backend: &'a str,
    evaluator: &'a str,
    /// Batches sent to the evaluators (search and scoring) and their mean size.
    evaluator_calls: u64,
    candidates_per_call: f64,
    search_seconds: f64,
    seconds: f64,
    grasps_per_s: f64,
    model: String,
    grasp_type: &'a str,
    /// The hand, its side, and whether the model's postures were mirrored for it.
    hand: &'a str,
    side: graspforge::hand::Side,
    model_mirrored: bool,
    model_retargeted: bool,
    triangles: usize,
    proxy_triangles: Option<usize>,
}

pub fn run(args: SynthArgs) -> anyhow::Result<ExitCode> {
    check(&args)?;
    let (models, model_name) = args.synthesis.models()?;
    let job = ObjectJob {
        source: graspforge::library::object::Source::file_or_demo(args.mesh.mesh.clone()),
        units: args.mesh.units,
        scale: args.mesh.scale,
        grasp_type: args.grasp_type.clone(),
        aoi: args.aoi,
    };
    let fixed = Fixed {
        approach: args.approach,
        standoff: args.standoff,
        roll: args.roll,
        no_tilt: args.no_tilt,
    };
    let settings = args
        .synthesis
        .settings(&models, model_name.clone(), args.grasps, fixed)?;
    let bar = indicatif::ProgressBar::new((args.grasps * args.synthesis.budget) as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{spinner} synthesizing [{bar:30}] {pos}/{len} evaluations, {per_sec}, ETA {eta}",
        )
        .expect("a valid template")
        .progress_chars("=> "),
    );
    if args.progress_json {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let mut last = std::time::Instant::now();
    let outcome = synthesize_object(&job, &settings, |done, total| {
        bar.set_position(done as u64);
        if args.progress_json && last.elapsed().as_secs_f32() >= 0.1 {
            last = std::time::Instant::now();
            // The search's share; closing, checking and writing take the last tenth.
            let f = 0.9 * done as f64 / total.max(1) as f64;
            eprintln!("{{\"progress\":{:.3}}}", f.min(0.9));
        }
    })?;
    bar.finish_and_clear();
    super::args::print_load_report(&args.mesh.name(), &outcome.load);
    let out = args.output.join("grasps.jsonl");
    write_records_atomically(&out, &outcome.records)?;
    if !args.outputs.no_scenes {
        write_scenes(&args.output.join("scenes"), &outcome)?;
    }
    if !args.outputs.no_thumbnails {
        write_thumbnails(
            &args.output.join("thumbnails"),
            &outcome,
            graspforge::render::thumbnail::DEFAULT_SIZE,
        )?;
    }
    if args.report {
        graspforge::library::report::write_run(&args.output, &args.mesh.name())?;
    }
    if args.progress_json {
        eprintln!("{{\"progress\":1.0}}");
    }
    let summary = summary(&args, &settings, &outcome, &out, model_name.clone());
    let hand = &outcome.hand;
    if outcome.model_mirrored {
        eprintln!(
            "note: the model's {}-hand postures are mirrored for {}, a {} hand",
            hand.side.mirrored().name(),
            hand.id,
            hand.side.name()
        );
    }
    warn_shortfall(&args, &settings, &outcome);
    if args.outputs.json {
        println!("{}", serde_json::to_string(&summary)?);
        return Ok(ExitCode::SUCCESS);
    }
    println!(
        "{} grasps of {} ({} model \"{}\") in {:.2} s on {}: {} evaluations, {:.1} grasps/s; {} sound, {} in force closure",
        summary.grasps,
        args.mesh.name(),
        model_name,
        summary.grasp_type,
        summary.seconds,
        summary.evaluator,
        summary.evaluations,
        summary.grasps_per_s,
        summary.sound,
        summary.force_closure
    );
    if let Some(h) = summary.hold {
        println!("{h} of them hold in the physics test (records' \"quality\")");
    } else if settings.synth.require == Require::Hold {
        let held = outcome.result.tally(&settings.metric).held;
        println!(
            "{held} of them held in the physics hold test (--require hold; the default for fewer than {MIN_CHOICE} grasps)"
        );
    }
    print_table(&outcome);
    println!("wrote {}", summary.output);
    Ok(ExitCode::SUCCESS)
}

/// The options that clap cannot check.
fn check(args: &SynthArgs) -> anyhow::Result<()> {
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
    Ok(())
}

/// What the run did, as `--json` prints it.
fn summary<'a>(
    args: &SynthArgs,
    settings: &Settings,
    outcome: &'a ObjectOutcome,
    out: &Path,
    model: String,
) -> Summary<'a> {
    let (result, hand) = (&outcome.result, &outcome.hand);
    let tally = result.tally(&settings.metric);
    Summary {
        output: out.display().to_string(),
        grasps: result.grasps.len(),
        requested: args.grasps,
        runs: result.runs,
        rounds: result.rounds,
        evaluations: result.evaluations,
        optima: result.optima,
        sound_optima: result.sound_optima,
        force_closure_optima: result.force_closure_optima,
        require: settings.synth.require.name(),
        sound: tally.sound,
        force_closure: tally.force_closure,
        hold: outcome.holding(),
        outside_aoi: result.outside_aoi,
        backend: result.backend(),
        evaluator: &result.evaluator,
        evaluator_calls: result.evaluator_calls,
        candidates_per_call: result.evaluated_candidates as f64 / result.evaluator_calls.max(1) as f64,
        search_seconds: result.search_s,
        seconds: result.total_s,
        grasps_per_s: result.grasps.len() as f64 / result.total_s,
        model,
        grasp_type: &outcome.grasp_type,
        hand: &hand.id,
        side: hand.side,
        model_mirrored: outcome.model_mirrored,
        model_retargeted: outcome.model_retargeted,
        triangles: outcome.triangles,
        proxy_triangles: outcome.proxy_triangles,
    }
}

/// A warning when fewer grasps than asked for meet the requirement.
fn warn_shortfall(args: &SynthArgs, settings: &Settings, outcome: &ObjectOutcome) {
    let result = &outcome.result;
    let met = result.meeting(settings.synth.require, &settings.metric);
    if met >= args.grasps {
        return;
    }
    eprintln!(
        "warning: {} distinct {} grasps found of the {} asked for ({} of {} optima were sound once closed, {} of them in force closure{}){}",
        met,
        match settings.synth.require {
            Require::Sound => "sound",
            Require::ForceClosure => "sound, force-closure",
            Require::Hold => "sound, force-closure, holding",
        },
        args.grasps,
        result.sound_optima,
        result.optima,
        result.force_closure_optima,
        if result.outside_aoi > 0 {
            format!("; {} had a contact outside the area of interest", result.outside_aoi)
        } else {
            String::new()
        },
        if args.synthesis.keep_unsound {
            format!("; {} that fall short kept", result.grasps.len() - met)
        } else if let Some(size) = graspforge::mesh::load::out_of_hand_scale(&outcome.mesh) {
            let [small, large] = graspforge::mesh::HAND_SCALE_M;
            format!(
                "; the object is {size:.3} m across, out of hand scale ({small} to {large} m) for a hand {} m long: read it in its unit (--units mm, cm or auto)",
                graspforge::mesh::HAND_LENGTH_M
            )
        } else {
            "; a larger --budget finds more, --keep-unsound keeps the others".to_string()
        }
    );
}

/// The grasps' metric, one row each.
fn print_table(outcome: &ObjectOutcome) {
    println!(
        "{:>4}  {:>9} {:>9} {:>8} {:>5} {:>8} {:>7} {:>6} {:>6} {:>8} {:>8}",
        "rank", "M", "distance", "angle", "pen.", "contacts", "groups", "cone", "stable", "log p", "epsilon"
    );
    for (rank, g) in outcome.result.grasps.iter().enumerate() {
        let m = &g.metric;
        println!(
            "{:>4}  {:>9.3} {:>9.3} {:>8.3} {:>5} {:>8} {:>7} {:>3}/{:<2} {:>6} {:>8.3} {:>8.4}",
            rank + 1,
            m.total,
            m.distance,
            m.angle,
            m.penetrating,
            m.contacts,
            m.contact_groups,
            m.pairs_in_cone,
            outcome.hand.pairs.len(),
            m.stable_pairs,
            m.log_density.unwrap_or(f32::NAN),
            g.epsilon
        );
    }
}
