//! Options that several commands share: how to read a mesh, the metric's settings,
//! what `synth` and `library` write, and how to synthesize.

use std::collections::HashMap;
use std::path::{Path, PathBuf};

use anyhow::Context;
use clap::Args;

use graspforge::eval::Backend;
use graspforge::mesh::{LoadOptions, Units};
use graspforge::optimize::OptimizerKind;
use graspforge::optimize::synth::Require;

/// Parses one of a library enum's values (by its `FromStr`), listing them all in help
/// and in errors.
pub fn one_of<T>(all: &[T], name: fn(T) -> &'static str) -> impl clap::builder::TypedValueParser<Value = T>
where
    T: Copy + Send + Sync + 'static + std::str::FromStr<Err = String>,
{
    use clap::builder::TypedValueParser;
    clap::builder::PossibleValuesParser::new(all.iter().map(|&v| name(v))).try_map(|s| s.parse::<T>())
}

/// Loading's warnings and `--units auto`'s note on stderr, each naming the mesh.
pub fn print_load_report(name: &str, report: &graspforge::mesh::LoadReport) {
    if let Some(n) = &report.units_note {
        eprintln!("note: {name}: {n}");
    }
    for w in &report.warnings {
        eprintln!("warning: {name}: {w}");
    }
}

/// How to read a mesh file: shared by every command that reads one.
#[derive(Args, Clone, Debug)]
pub struct MeshArgs {
    /// The mesh: .obj, .ply, .stl, .gltf or .glb. Without one, the embedded demo
    /// object (a 20 cm bottle).
    pub mesh: Option<PathBuf>,
    /// The unit the file's coordinates are in.
    #[arg(long, value_parser = one_of(&Units::ALL, Units::name), default_value_t = Units::M)]
    pub units: Units,
    /// An extra uniform scale applied after the unit conversion.
    #[arg(long, default_value_t = 1.0)]
    pub scale: f64,
}

impl MeshArgs {
    pub fn options(&self) -> LoadOptions {
        LoadOptions {
            units: self.units,
            scale: self.scale,
        }
    }

    /// The name to show for the mesh.
    pub fn name(&self) -> String {
        match &self.mesh {
            Some(p) => p.display().to_string(),
            None => graspforge::mesh::DEMO_OBJECT.0.to_string(),
        }
    }

    /// Loads the mesh (or the demo object), printing load warnings to stderr.
    pub fn load(&self) -> Result<(graspforge::mesh::Mesh, graspforge::mesh::LoadReport), graspforge::mesh::MeshError> {
        let loaded = match &self.mesh {
            Some(p) => graspforge::mesh::load(p, &self.options())?,
            None => graspforge::mesh::load_demo(&self.options())?,
        };
        print_load_report(&self.name(), &loaded.1);
        Ok(loaded)
    }

    /// The object that grasp records were made on: the mesh given, or else the one
    /// their `object` field names (its path as written, or beside the records; its
    /// units and scale; its content checked against the recorded sha256). Records
    /// without `object` fall back to the demo object, as a missing mesh does elsewhere.
    /// Returns the mesh and the name to show.
    pub fn load_for(
        &self,
        records: &[(usize, graspforge::io::GraspRecord)],
        grasps: &Path,
    ) -> anyhow::Result<(graspforge::mesh::Mesh, String)> {
        if self.mesh.is_some() {
            return Ok((self.load()?.0, self.name()));
        }
        let mut named: Option<(usize, &serde_json::Value)> = None;
        for (line, r) in records {
            let Some(o) = r.extra.get("object") else { continue };
            match named {
                None => named = Some((*line, o)),
                Some((first, p))
                    if ["path", "sha256", "units", "scale"]
                        .iter()
                        .any(|k| p.get(k) != o.get(k)) =>
                {
                    anyhow::bail!(
                        "{} names more than one object (lines {first} and {line}); give the MESH to measure on",
                        grasps.display()
                    )
                }
                Some(_) => {}
            }
        }
        let Some((line, object)) = named else {
            return Ok((self.load()?.0, self.name()));
        };
        let bad = |what: &str| {
            anyhow::anyhow!(
                "{} line {line}: the record's object has no valid {what}; give the MESH",
                grasps.display()
            )
        };
        let path = object.get("path").and_then(|v| v.as_str()).ok_or_else(|| bad("path"))?;
        let units: Units = match object.get("units") {
            None => Units::M,
            Some(u) => u.as_str().and_then(|u| u.parse().ok()).ok_or_else(|| bad("units"))?,
        };
        let scale = match object.get("scale") {
            None => 1.0,
            Some(s) => s
                .as_f64()
                .filter(|s| s.is_finite() && *s > 0.0)
                .ok_or_else(|| bad("scale"))?,
        };
        let options = LoadOptions { units, scale };
        if path == graspforge::mesh::DEMO_OBJECT.0 {
            return Ok((graspforge::mesh::load_demo(&options)?.0, path.to_string()));
        }
        // Beside the records first, then as written (as a record's hand is found); the
        // first whose content is what the records were made on.
        let candidates = graspforge::hand::file::candidates(Path::new(path), grasps.parent());
        if candidates.is_empty() {
            anyhow::bail!(
                "{} line {line}: the records' object {path} is not found (beside the records, or as written); give the MESH",
                grasps.display()
            );
        }
        let want = object.get("sha256").and_then(|v| v.as_str());
        let mut found = None;
        for c in &candidates {
            let bytes = std::fs::read(c).with_context(|| format!("cannot read {}", c.display()))?;
            use sha2::Digest;
            if want.is_none_or(|w| format!("{:x}", sha2::Sha256::digest(&bytes)) == w) {
                found = Some((c.clone(), bytes));
                break;
            }
        }
        let Some((found, bytes)) = found else {
            anyhow::bail!(
                "{}: its content differs from what the records were made on (sha256 {}); give the MESH to measure on it anyway",
                candidates[0].display(),
                want.unwrap_or("")
            );
        };
        let (mesh, report) = graspforge::mesh::load_bytes(&found, &bytes, &options)?;
        print_load_report(&found.display().to_string(), &report);
        Ok((mesh, found.display().to_string()))
    }
}

/// The grasp metric's settings: shared by every command that evaluates grasps.
#[derive(Args, Clone, Debug)]
pub struct MetricArgs {
    /// Coefficient of friction: the friction cone's half-angle is atan(mu).
    #[arg(long, default_value_t = 0.5, allow_negative_numbers = true)]
    pub friction: f32,
    /// A sensor within this gap of the surface is in contact (millimetres).
    #[arg(long, default_value_t = 2.0, allow_negative_numbers = true)]
    pub contact_tolerance_mm: f32,
    /// The penalty V per penetrating pair member and per penetrating part of the hand.
    #[arg(long, default_value_t = 100.0, allow_negative_numbers = true)]
    pub penetration_penalty: f32,
    /// How far a finger pad or any part of the hand may press into the object before
    /// it penetrates (millimetres, at most 5).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub penetration_allowance_mm: f32,
}

impl MetricArgs {
    pub fn config(&self) -> anyhow::Result<graspforge::metric::MetricConfig> {
        let c = graspforge::metric::MetricConfig {
            friction: self.friction,
            contact_tolerance_m: self.contact_tolerance_mm / 1000.0,
            penetration_penalty: self.penetration_penalty,
            penetration_allowance_m: self.penetration_allowance_mm / 1000.0,
            ..Default::default()
        };
        c.validate().map_err(|e| anyhow::anyhow!("{e}"))?;
        Ok(c)
    }
}

/// What `synth` and `library` write besides records, and how they report.
#[derive(Args, Clone, Debug)]
pub struct OutputArgs {
    /// Do not write a glTF scene per grasp (scenes/grasp-NN.glb).
    #[arg(long)]
    pub no_scenes: bool,
    /// Do not render thumbnails (thumbnails/grasp-NN.png, contact-sheet.png).
    #[arg(long)]
    pub no_thumbnails: bool,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
}

/// How to synthesize: shared by `synth` and `library`.
#[derive(Args, Clone, Debug)]
pub struct SynthesisArgs {
    /// A grasp-space model file (default: the embedded default models).
    #[arg(long)]
    pub model: Option<PathBuf>,
    /// The hand (default-right, default-left, or a hand file); default: the model's.
    #[arg(long)]
    pub hand: Option<String>,
    /// Evaluations per optimizer run (the runs count those they use).
    #[arg(long, default_value_t = 600)]
    pub budget: usize,
    /// Independent optimizer runs per grasp asked for: better optima and larger
    /// evaluator batches for that many times the search; with more than one, the best
    /// distinct 8 optima per grasp are closed.
    #[arg(long, default_value_t = 1)]
    pub runs_per_grasp: usize,
    #[arg(long, value_parser = one_of(&OptimizerKind::ALL, OptimizerKind::name), default_value_t = OptimizerKind::Dhc)]
    pub optimizer: OptimizerKind,
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    #[arg(long, value_parser = one_of(&Backend::ALL, Backend::name), default_value_t = Backend::Auto)]
    pub backend: Backend,
    /// Search and close on a simplified copy of the mesh with about this many
    /// triangles (the results are re-evaluated on the full mesh); auto: a mesh of more
    /// than 50,000 triangles is searched on the coarsest copy within 0.5 mm of it
    /// (meshoptimizer's estimate), of 10,000 triangles at most; none: always the full
    /// mesh.
    #[arg(long, default_value_t = graspforge::library::object::Proxy::Auto)]
    pub proxy_triangles: graspforge::library::object::Proxy,
    /// What a grasp must be to be kept: sound (no penetration, 3 contacts from 2
    /// groups, a natural posture), or sound and in force closure (Ferrari-Canny
    /// epsilon > 0 at the hand's contacts: its sensors' and its touching capsules' and palm's; more rounds of search find them), or
    /// that and holding in the physics test (hold; about 0.1 s of CPU a grasp tested).
    /// Default: hold for a request of fewer than 32 grasps (per object), force-closure
    /// for more.
    #[arg(long, value_parser = one_of(&Require::ALL, Require::name))]
    pub require: Option<Require>,
    /// When fewer grasps than asked for meet --require, fill up with the others
    /// (ranked after those that meet it; their records say "sound" and
    /// "force_closure"), for study.
    #[arg(long)]
    pub keep_unsound: bool,
    /// Measure every grasp as the field does (penetration depth and volume, contact,
    /// epsilon, the physics hold test; see `graspforge quality`) into its record's
    /// "quality": about 0.1 s of CPU a grasp more (the hold test most of it).
    #[arg(long)]
    pub quality: bool,
    #[command(flatten)]
    pub metric: MetricArgs,
}

impl SynthesisArgs {
    /// The model set and its name for records.
    pub fn models(&self) -> anyhow::Result<(graspforge::space::ModelSet, String)> {
        Ok(match &self.model {
            Some(p) => (graspforge::space::ModelSet::load(p)?, p.display().to_string()),
            None => (graspforge::space::ModelSet::embedded_default(), "default".to_string()),
        })
    }

    /// The settings for `grasps` grasps per object.
    pub fn settings<'a>(
        &self,
        models: &'a graspforge::space::ModelSet,
        model_name: String,
        grasps: usize,
        fixed: graspforge::optimize::params::Fixed,
    ) -> anyhow::Result<graspforge::library::object::Settings<'a>> {
        let settings = graspforge::library::object::Settings {
            models,
            model_name,
            hand: self.hand.clone(),
            synth: graspforge::optimize::synth::SynthConfig {
                grasps,
                budget: self.budget,
                runs_per_grasp: self.runs_per_grasp,
                optimizer: self.optimizer,
                seed: self.seed,
                backend: self.backend,
                fixed,
                require: self.require.unwrap_or(Require::default_for(grasps)),
                keep_unsound: self.keep_unsound,
            },
            metric: self.metric.config()?,
            proxy: self.proxy_triangles,
            quality: self.quality,
        };
        settings.validate()?;
        Ok(settings)
    }
}

/// The rig of a record's hand when it is a glTF file, found as its hand is (beside the
/// records, then as written).
pub fn record_rig(spec: &str, grasps: &Path) -> Option<graspforge::hand::gltf_hand::Rig> {
    graspforge::hand::file::candidates(Path::new(spec), grasps.parent())
        .iter()
        .find_map(|p| graspforge::hand::gltf_hand::rig_of(&p.display().to_string()))
}

/// The skins of the records' rigged hands (glTF hands), by hand spec, each read once
/// (found as [`record_rig`] finds them; a hand that cannot be read is named by
/// [`record_hands`]).
pub fn record_skins(
    records: &[(usize, graspforge::io::GraspRecord)],
    grasps: &Path,
) -> HashMap<String, graspforge::hand::gltf_hand::SkinnedMesh> {
    let mut skins = HashMap::new();
    for (_, r) in records {
        if !skins.contains_key(&r.hand)
            && let Some(rig) = record_rig(&r.hand, grasps)
        {
            skins.insert(r.hand.clone(), rig.hand.skin);
        }
    }
    skins
}

/// The hand of every record, by its spec (an id, or a file found beside the records):
/// each resolved once. A hand that cannot be resolved names its record's line.
pub fn record_hands(
    records: &[(usize, graspforge::io::GraspRecord)],
    grasps: &Path,
) -> anyhow::Result<HashMap<String, graspforge::hand::Hand>> {
    let base = grasps.parent();
    let mut hands = HashMap::new();
    for (line, r) in records {
        if !hands.contains_key(&r.hand) {
            let hand = graspforge::hand::Hand::resolve(&r.hand, base)
                .map_err(|e| anyhow::anyhow!("{} line {line}: {e}", grasps.display()))?;
            hands.insert(r.hand.clone(), hand);
        }
    }
    Ok(hands)
}

/// A hand's side on the command line.
#[derive(Clone, Copy, clap::ValueEnum)]
pub enum SideArg {
    Right,
    Left,
}

impl From<SideArg> for graspforge::hand::Side {
    fn from(s: SideArg) -> Self {
        match s {
            SideArg::Right => graspforge::hand::Side::Right,
            SideArg::Left => graspforge::hand::Side::Left,
        }
    }
}
