//! One object's grasps: load the mesh, crop the area of interest, simplify a proxy,
//! synthesize, and turn the grasps into records. `synth` runs it once; `library` once
//! per object.

use std::path::{Path, PathBuf};

use anyhow::Context;
use rayon::prelude::*;
use sha2::{Digest, Sha256};

use crate::hand::Hand;
use crate::io::records::{GraspRecord, SCHEMA_VERSION};
use crate::mesh::{self, AreaOfInterest, LoadOptions, LoadReport, Surface, Units, proxy};
use crate::metric::MetricConfig;
use crate::optimize::synth::{SynthConfig, SynthInput, SynthResult, synthesize};
use crate::space::ModelSet;

/// Where an object's mesh comes from.
#[derive(Clone, Debug, PartialEq)]
pub enum Source {
    /// The embedded demo object.
    Demo,
    /// A mesh file.
    File(PathBuf),
    /// A mesh given in memory (the Python API's arrays), cleaned and scaled as a
    /// file's is ([`mesh::load::from_arrays`]), named in records by `name`.
    Given {
        name: String,
        mesh: std::sync::Arc<crate::mesh::Mesh>,
    },
}

impl Source {
    /// A file, or the demo object for `None`.
    pub fn file_or_demo(path: Option<PathBuf>) -> Source {
        path.map_or(Source::Demo, Source::File)
    }
}

/// What to grasp.
#[derive(Clone, Debug, PartialEq)]
pub struct ObjectJob {
    pub source: Source,
    pub units: Units,
    pub scale: f64,
    pub grasp_type: Option<String>,
    pub aoi: Option<AreaOfInterest>,
}

impl ObjectJob {
    pub fn name(&self) -> String {
        match &self.source {
            Source::Demo => mesh::DEMO_OBJECT.0.to_string(),
            Source::File(p) => p.display().to_string(),
            Source::Given { name, .. } => name.clone(),
        }
    }
}

/// Which copy of the mesh the search and closing run on (every metric figure kept is
/// measured on the full mesh whatever it is).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Proxy {
    /// A mesh of more than [`Proxy::AUTO_ABOVE`] triangles is searched on the
    /// coarsest copy that stays within [`Proxy::AUTO_DEVIATION_M`] of it, of at most
    /// [`Proxy::AUTO_TRIANGLES`]: detail finer than that costs the search time (a
    /// sensor's closest point is sought among every triangle nearly as near) and
    /// changes little of what it finds.
    Auto,
    /// The full mesh.
    Off,
    /// A copy simplified to about this many triangles, when the mesh has more.
    Triangles(usize),
}

/// What a mesh is simplified to for the search ([`Proxy::target_for`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ProxyTarget {
    /// At most about this many triangles.
    pub triangles: usize,
    /// And as few as keep meshoptimizer's deviation estimate within this (metres).
    pub deviation_m: Option<f32>,
}

impl Proxy {
    pub const AUTO_ABOVE: usize = 50_000;
    pub const AUTO_TRIANGLES: usize = 10_000;
    /// Half a millimetre: the search presses shallower by twice the deviation (an
    /// estimate), a quarter of the 2 mm within which a sensor touches.
    pub const AUTO_DEVIATION_M: f32 = 0.5e-3;

    /// What it does, in words: for `auto`, its rule with its numbers.
    pub fn policy(self) -> String {
        match self {
            Proxy::Auto => format!(
                "auto: above {} triangles, the coarsest copy within {} m, of {} at most",
                Self::AUTO_ABOVE,
                Self::AUTO_DEVIATION_M,
                Self::AUTO_TRIANGLES
            ),
            other => other.to_string(),
        }
    }

    /// The proxy for a mesh of `triangles`, if there is to be one.
    pub fn target_for(self, triangles: usize) -> Option<ProxyTarget> {
        match self {
            Proxy::Auto => (triangles > Self::AUTO_ABOVE).then_some(ProxyTarget {
                triangles: Self::AUTO_TRIANGLES,
                deviation_m: Some(Self::AUTO_DEVIATION_M),
            }),
            Proxy::Off => None,
            Proxy::Triangles(n) => Some(ProxyTarget {
                triangles: n,
                deviation_m: None,
            }),
        }
    }
}

impl std::str::FromStr for Proxy {
    type Err = String;
    fn from_str(s: &str) -> Result<Proxy, String> {
        match s {
            "auto" => Ok(Proxy::Auto),
            "none" => Ok(Proxy::Off),
            n => n
                .parse()
                .map(Proxy::Triangles)
                .map_err(|_| format!("\"{n}\" is not auto, none or a number of triangles")),
        }
    }
}

impl std::fmt::Display for Proxy {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Proxy::Auto => f.write_str("auto"),
            Proxy::Off => f.write_str("none"),
            Proxy::Triangles(n) => write!(f, "{n}"),
        }
    }
}

/// How to grasp it.
pub struct Settings<'a> {
    pub models: &'a ModelSet,
    pub model_name: String,
    /// Overrides the model's hand.
    pub hand: Option<String>,
    pub synth: SynthConfig,
    pub metric: MetricConfig,
    pub proxy: Proxy,
    /// Measure every grasp as the field does ([`crate::quality`], the physics hold
    /// test included) into its record's `quality`.
    pub quality: bool,
}

impl<'a> Settings<'a> {
    /// Refuses settings no search can run with (in the command line's words).
    pub fn validate(&self) -> anyhow::Result<()> {
        let s = &self.synth;
        if s.grasps == 0 {
            anyhow::bail!("the number of grasps must be at least 1");
        }
        if s.budget == 0 {
            anyhow::bail!("the budget (--budget) must be at least 1 evaluation per run");
        }
        if !(1..=64).contains(&s.runs_per_grasp) {
            anyhow::bail!("--runs-per-grasp must be 1 to 64, not {}", s.runs_per_grasp);
        }
        Ok(())
    }

    /// `synth`'s defaults (the embedded model's hand, DHC, budget 600, seed 1, the
    /// default metric, no proxy, no quality measures) for `grasps` grasps per object,
    /// with `require` and on `backend`.
    pub fn defaults(
        models: &'a ModelSet,
        grasps: usize,
        require: crate::optimize::synth::Require,
        backend: crate::eval::Backend,
    ) -> Settings<'a> {
        Settings {
            models,
            model_name: "default".into(),
            hand: None,
            synth: SynthConfig {
                grasps,
                budget: 600,
                runs_per_grasp: 1,
                optimizer: crate::optimize::OptimizerKind::Dhc,
                seed: 1,
                backend,
                fixed: Default::default(),
                require,
                keep_unsound: false,
            },
            metric: MetricConfig::default(),
            proxy: Proxy::Auto,
            quality: false,
        }
    }
}

pub struct ObjectOutcome {
    pub records: Vec<GraspRecord>,
    /// A glTF hand's rig: its skin for thumbnails skinned on the GPU, the file for
    /// scenes of the rig itself.
    pub rig: Option<crate::hand::gltf_hand::Rig>,
    /// The object as loaded (metres), for scenes.
    pub mesh: crate::mesh::Mesh,
    pub result: SynthResult,
    pub hand: Hand,
    /// The model's postures were mirrored for the hand (see
    /// [`crate::space::GraspSpace::for_hand`]).
    pub model_mirrored: bool,
    /// The model's joint rotations were carried onto the hand's own axes.
    pub model_retargeted: bool,
    pub grasp_type: String,
    pub triangles: usize,
    pub proxy_triangles: Option<usize>,
    /// With [`Settings::quality`], each grasp's measures (also in its record's
    /// `quality`).
    pub quality: Option<Vec<crate::quality::Quality>>,
    /// What loading the object reported: its warnings (an object out of hand scale,
    /// a missing material file) and what `--units auto` read it in.
    pub load: LoadReport,
}

impl ObjectOutcome {
    /// How many grasps hold in the physics test, when it was measured.
    pub fn holding(&self) -> Option<usize> {
        self.quality.as_ref().map(|q| q.iter().filter(|q| q.hold).count())
    }
}

pub fn synthesize_object(
    job: &ObjectJob,
    settings: &Settings,
    progress: impl FnMut(usize, usize),
) -> anyhow::Result<ObjectOutcome> {
    let space = settings
        .models
        .get(job.grasp_type.as_deref(), Path::new(&settings.model_name))?;
    let hand_spec = settings.hand.as_deref().unwrap_or(&space.hand);
    let hand = Hand::resolve(hand_spec, None)?;
    // The one rule: a model is mirrored for a hand of the other side.
    let model = space.for_hand(&hand);
    let (model_mirrored, model_retargeted) = (model.mirrored, model.retargeted);
    let space = model.space.as_ref();
    let rig = crate::hand::gltf_hand::rig_of(hand_spec);
    let (mesh, report, bytes) = load_source(job)?;
    let hash = format!("{:x}", Sha256::digest(&bytes));
    let triangles = mesh.triangles.len();
    let approach_mesh = match &job.aoi {
        Some(a) => Some(a.crop(&mesh)?.0),
        None => None,
    };
    let asked = settings.proxy.target_for(triangles);
    if asked.is_some_and(|t| t.triangles == 0) {
        anyhow::bail!("--proxy-triangles must be at least 1");
    }
    // The object's surface and the proxy's (simplified, then built) side by side.
    let (surface, proxy) = rayon::join(|| Surface::new(mesh.clone()), || build_proxy(&mesh, asked));
    let proxy = proxy?;
    let approach = approach_mesh.map(Surface::new);
    // --require hold and --quality measure on one object (its convex decomposition
    // for the physics test built once).
    let needs_hold = settings.synth.require == crate::optimize::synth::Require::Hold;
    let measured_object = (needs_hold || settings.quality).then(|| crate::quality::Object::new(&surface));
    let hold_test = |p: &crate::hand::Posture, w: &crate::hand::WristPose| {
        measured_object
            .as_ref()
            .is_some_and(|o| crate::quality::holds(o, &hand, p, w, &settings.metric))
    };
    // A grasp type is scored on the pairs it uses.
    let scoring = crate::space::scoring_hand(&hand, &space.label);
    let input = SynthInput {
        surface: &surface,
        proxy: proxy
            .as_ref()
            .map(|(surface, deviation_m)| crate::optimize::synth::Proxy {
                surface,
                deviation_m: *deviation_m,
            }),
        // Approach points are taken on the proxy when there is one (the search runs on it).
        approach_surface: approach.as_ref().or(proxy.as_ref().map(|p| &p.0)).unwrap_or(&surface),
        aoi: job.aoi,
        hand: &scoring,
        space,
        metric: settings.metric,
        hold: needs_hold.then_some(&hold_test as &crate::optimize::synth::HoldTest),
        skin: rig.as_ref().map(|r| &r.hand.skin),
    };
    let result = synthesize(&input, &settings.synth, progress)?;
    let provenance = Provenance {
        hand_spec,
        hand: &hand,
        model_mirrored,
        model_retargeted,
        grasp_type: &space.label,
        object: serde_json::json!({
            "path": job.name(),
            "sha256": hash,
            "units": report.units,
            "scale": job.scale,
            "triangles": triangles,
            "format": report.format,
        }),
        aoi: job.aoi,
    };
    let mut records = records_of(&provenance, settings, &result)?;
    let quality = match (settings.quality, &measured_object) {
        (true, Some(object)) => {
            let skin = rig.as_ref().map(|r| &r.hand.skin);
            let measured = measure(object, &hand, skin, &result, &settings.metric);
            for (r, q) in records.iter_mut().zip(&measured) {
                r.extra.insert("quality".into(), serde_json::to_value(q)?);
            }
            Some(measured)
        }
        _ => None,
    };
    Ok(ObjectOutcome {
        records,
        rig,
        mesh,
        result,
        hand,
        model_mirrored,
        model_retargeted,
        grasp_type: space.label.clone(),
        quality,
        triangles,
        proxy_triangles: proxy.as_ref().map(|p| p.0.mesh.triangles.len()),
        load: report,
    })
}

/// The object's mesh (metres), what loading reported, and the bytes its hash is of.
fn load_source(job: &ObjectJob) -> anyhow::Result<(crate::mesh::Mesh, LoadReport, Vec<u8>)> {
    let options = LoadOptions {
        units: job.units,
        scale: job.scale,
    };
    Ok(match &job.source {
        Source::File(p) => {
            let (mesh, report) = mesh::load(p, &options)?;
            let bytes = std::fs::read(p).with_context(|| format!("cannot read {}", p.display()))?;
            (mesh, report, bytes)
        }
        Source::Demo => {
            let (mesh, report) = mesh::load_demo(&options)?;
            (mesh, report, mesh::DEMO_OBJECT.1.to_vec())
        }
        // Given arrays are cleaned and scaled already; they are hashed as the
        // cleaned mesh's positions and triangles.
        Source::Given { mesh: given, .. } => {
            let mesh = given.as_ref().clone();
            let mut bytes: Vec<u8> = bytemuck::cast_slice(&mesh.positions).to_vec();
            bytes.extend_from_slice(bytemuck::cast_slice(&mesh.triangles));
            // Loading's warnings were the caller's to give (`mesh::load::from_arrays`).
            let report = LoadReport {
                format: "arrays",
                units: job.units,
                input_triangles: mesh.triangles.len(),
                degenerate_removed: 0,
                duplicate_vertices_merged: 0,
                warnings: Vec::new(),
                units_note: None,
                load_seconds: 0.0,
            };
            (mesh, report, bytes)
        }
    })
}

/// The proxy to search on, when `asked` for fewer triangles than the mesh has: the
/// simplified mesh and how far it deviates.
fn build_proxy(mesh: &crate::mesh::Mesh, asked: Option<ProxyTarget>) -> anyhow::Result<Option<(Surface, f32)>> {
    let Some(target) = asked.filter(|t| t.triangles < mesh.triangles.len()) else {
        return Ok(None);
    };
    let n = target.triangles;
    let (m, r) = match target.deviation_m {
        Some(d) => proxy::simplify_within(mesh, n, d),
        None => proxy::simplify(mesh, n),
    };
    if m.triangles.len() < 4 {
        anyhow::bail!(
            "--proxy-triangles {n} simplifies this mesh to {} triangles, too few to stand for it: ask for more",
            m.triangles.len()
        );
    }
    // meshoptimizer's deviation estimate, doubled: its error is an estimate.
    Ok(Some((Surface::new(m), 2.0 * r.error_m)))
}

/// What every record of one object's synthesis says of where it came from.
struct Provenance<'a> {
    /// The hand as given (an id or a file), so that eval, render and export find it.
    hand_spec: &'a str,
    hand: &'a Hand,
    model_mirrored: bool,
    model_retargeted: bool,
    grasp_type: &'a str,
    object: serde_json::Value,
    aoi: Option<crate::mesh::AreaOfInterest>,
}

/// The grasp records of a synthesis (see docs/records.md).
fn records_of(p: &Provenance, settings: &Settings, result: &SynthResult) -> anyhow::Result<Vec<GraspRecord>> {
    let mut records = Vec::with_capacity(result.grasps.len());
    for (rank, g) in result.grasps.iter().enumerate() {
        let mut r = GraspRecord::new(p.hand_spec, &g.posture, g.wrist);
        let e = &mut r.extra;
        e.insert("hand_id".into(), p.hand.id.clone().into());
        e.insert("side".into(), serde_json::to_value(p.hand.side)?);
        e.insert("model_mirrored".into(), p.model_mirrored.into());
        e.insert("model_retargeted".into(), p.model_retargeted.into());
        e.insert("schema_version".into(), SCHEMA_VERSION.into());
        e.insert("rank".into(), (rank + 1).into());
        e.insert("metric".into(), serde_json::to_value(g.metric)?);
        e.insert("sound".into(), g.is_sound(&settings.metric).into());
        if let Some(skin) = &g.skin {
            e.insert("skin".into(), serde_json::to_value(skin)?);
        }
        e.insert(
            "penetration_allowance_m".into(),
            settings.metric.penetration_allowance_m.into(),
        );
        // What the search found; `posture` and `wrist` are the closed grasp, and the
        // metric's log_density the closed posture's.
        e.insert("intrinsic".into(), serde_json::to_value(&g.coords)?);
        e.insert("closing".into(), serde_json::to_value(g.closing)?);
        e.insert("closed_log_density".into(), g.closed_log_density.into());
        e.insert("epsilon".into(), g.epsilon.into());
        e.insert("force_closure".into(), (g.epsilon > 0.0).into());
        if let Some(h) = g.held {
            e.insert("hold".into(), h.into());
        }
        e.insert("grasp_type".into(), p.grasp_type.into());
        e.insert("model".into(), settings.model_name.clone().into());
        e.insert("optimizer".into(), settings.synth.optimizer.name().into());
        e.insert("seed".into(), settings.synth.seed.into());
        e.insert("run".into(), g.run.into());
        e.insert("evaluations".into(), g.evaluations.into());
        e.insert("scored_by".into(), result.scored_by().into());
        e.insert("object".into(), p.object.clone());
        if let Some(a) = &p.aoi {
            e.insert(
                "aoi".into(),
                serde_json::json!({"center": a.center.to_array(), "radius": a.radius}),
            );
        }
        e.insert("program_version".into(), crate::PROGRAM_VERSION.into());
        records.push(r);
    }
    Ok(records)
}

/// Each grasp measured as the field does, on the hand that is drawn (a rig's skin).
fn measure(
    object: &crate::quality::Object,
    hand: &Hand,
    skin: Option<&crate::hand::gltf_hand::SkinnedMesh>,
    result: &SynthResult,
    config: &crate::metric::MetricConfig,
) -> Vec<crate::quality::Quality> {
    result
        .grasps
        .par_iter()
        .map(|g| crate::quality::measure_drawn(object, hand, skin, &g.posture, &g.wrist, config))
        .collect()
}

/// Writes a .glb scene per grasp (`grasp-<rank>.glb`): the object and the posed hand;
/// for a glTF hand, its own rig posed and the closing animation ([`crate::io::rig`]).
pub fn write_scenes(dir: &Path, outcome: &ObjectOutcome) -> anyhow::Result<()> {
    if let Some(rig) = &outcome.rig {
        let scene = crate::io::rig::RigScene::new(rig, &outcome.mesh, false)?;
        return outcome.result.grasps.par_iter().enumerate().try_for_each(|(rank, g)| {
            let name = format!("grasp-{:02}", rank + 1);
            let glb = scene.posed(&g.posture, &g.wrist, &name)?;
            crate::io::write_atomically(&dir.join(format!("{name}.glb")), &glb)
        });
    }
    let object = crate::io::gltf::SceneObject::new(&outcome.mesh);
    outcome.result.grasps.par_iter().enumerate().try_for_each(|(rank, g)| {
        let (hand, closing) = crate::io::gltf::Closing::of(&outcome.hand, &g.posture, &g.wrist);
        crate::io::gltf::write_glb(
            &dir.join(format!("grasp-{:02}.glb", rank + 1)),
            &object,
            &[hand],
            Some(&closing),
            &crate::io::gltf::SensorMark::of(&outcome.hand, &g.posture, &g.wrist),
            false,
        )
    })
}

/// Renders a thumbnail per grasp (`grasp-<rank>.png`) and `contact-sheet.png` into
/// `dir`. Without a GPU adapter it says so and writes nothing: pictures are optional.
pub fn write_thumbnails(dir: &Path, outcome: &ObjectOutcome, size: u32) -> anyhow::Result<()> {
    let mut t = match crate::render::thumbnail::Thumbnailer::new(&outcome.mesh, size) {
        Ok(t) => t,
        Err(e) => {
            static SAID: std::sync::Once = std::sync::Once::new();
            SAID.call_once(|| {
                eprintln!("warning: no thumbnails: they are rendered on a GPU adapter, and none opened ({e})")
            });
            return Ok(());
        }
    };
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut images = Vec::new();
    for g in &outcome.result.grasps {
        let img = crate::render::thumbnail::grasp_thumbnail(
            &mut t,
            &outcome.hand,
            outcome.rig.as_ref().map(|r| &r.hand.skin),
            &g.posture,
            &g.wrist,
        )?;
        images.push(img);
    }
    // The GPU renders one at a time; PNG encoding goes in parallel.
    let (each, sheet) = rayon::join(
        || {
            images
                .par_iter()
                .enumerate()
                .try_for_each(|(rank, img)| img.save(dir.join(format!("grasp-{:02}.png", rank + 1))))
        },
        || crate::render::thumbnail::contact_sheet(&images, 5).save(dir.join("contact-sheet.png")),
    );
    each?;
    sheet?;
    Ok(())
}
