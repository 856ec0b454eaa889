//! What the Python package (`python/`) calls, in plain Rust: meshes from arrays,
//! one object's synthesis from options given by name, a hand as JSON. Each is the
//! command line's own path ([`crate::library::object::synthesize_object`], the mesh
//! cleaning of [`crate::mesh::load`]), so that the same seed gives the same grasps
//! as `graspforge synth`.

use std::path::Path;
use std::sync::Arc;

use anyhow::Context;
use serde_json::{Map, Value};

use std::collections::HashMap;

use crate::eval::Backend;
use crate::eval::records::{Graded, evaluate_all, evaluation_fields};
use crate::hand::Hand;
use crate::io::GraspRecord;
use crate::library::bulk;
use crate::library::object::{ObjectJob, Proxy, Settings, Source, synthesize_object};
use crate::mesh::{self, LoadOptions, Mesh, Units};
use crate::optimize::OptimizerKind;
use crate::optimize::synth::Require;
use crate::space::ModelSet;

/// The options [`synthesize`] takes, with `synth`'s defaults: the names of its
/// command-line options with `_` for `-`.
pub const SYNTH_OPTIONS: [&str; 18] = [
    "grasps",
    "seed",
    "hand",
    "model",
    "budget",
    "runs_per_grasp",
    "optimizer",
    "backend",
    "require",
    "keep_unsound",
    "quality",
    "proxy_triangles",
    "grasp_type",
    "friction",
    "contact_tolerance_mm",
    "penetration_penalty",
    "penetration_allowance_mm",
    "name",
];

/// A mesh file, cleaned as every command reads it, and the loader's warnings.
pub fn load_mesh(path: &Path, units: &str, scale: f64) -> anyhow::Result<(Mesh, Vec<String>)> {
    let units: Units = units.parse().map_err(|e: String| anyhow::anyhow!(e))?;
    let (mesh, report) = mesh::load(path, &LoadOptions { units, scale })?;
    Ok((mesh, report.warnings))
}

/// A mesh's vertices (N x 3, metres) and faces (M x 3), flat.
pub fn mesh_arrays(mesh: &Mesh) -> (Vec<f64>, Vec<i64>) {
    (
        mesh.positions
            .iter()
            .flat_map(|p| p.to_array())
            .map(f64::from)
            .collect(),
        mesh.triangles.iter().flatten().map(|&i| i64::from(i)).collect(),
    )
}

/// A JSON object's field as `T`, or `default` when it is absent or null.
fn field<T: serde::de::DeserializeOwned>(o: &Map<String, Value>, key: &str, default: T) -> anyhow::Result<T> {
    match o.get(key) {
        None | Some(Value::Null) => Ok(default),
        Some(v) => serde_json::from_value(v.clone()).with_context(|| format!("option {key}: {v} is not of its type")),
    }
}

/// A name among `all`'s.
fn named<T: Copy>(
    o: &Map<String, Value>,
    key: &str,
    all: &[T],
    name: fn(T) -> &'static str,
    default: T,
) -> anyhow::Result<T> {
    let Some(given) = field::<Option<String>>(o, key, None)? else {
        return Ok(default);
    };
    all.iter().copied().find(|&t| name(t) == given).ok_or_else(|| {
        let names: Vec<&str> = all.iter().map(|&t| name(t)).collect();
        anyhow::anyhow!("option {key}: \"{given}\" is not one of {}", names.join(", "))
    })
}

/// The options as a JSON object, every key known (`extra`: keys besides
/// [`SYNTH_OPTIONS`], `units` and `scale`).
fn options_of(options: &str, extra: &[&str]) -> anyhow::Result<Map<String, Value>> {
    let mut known: Vec<&str> = SYNTH_OPTIONS.to_vec();
    known.extend(["units", "scale"]);
    known.extend(extra);
    checked_options(options, &known)
}

/// The options as a JSON object whose every key is one of `known`.
fn checked_options(options: &str, known: &[&str]) -> anyhow::Result<Map<String, Value>> {
    let o: Map<String, Value> = serde_json::from_str(options).context("the options are not a JSON object")?;
    if let Some(k) = o.keys().find(|k| !known.contains(&k.as_str())) {
        anyhow::bail!("unknown option {k} (known: {})", known.join(", "));
    }
    Ok(o)
}

/// The model set the options name (`model`: a file; default: the embedded models),
/// and its name for records.
fn models_of(o: &Map<String, Value>) -> anyhow::Result<(ModelSet, String)> {
    Ok(match field::<Option<String>>(o, "model", None)? {
        Some(p) => (ModelSet::load(Path::new(&p))?, p),
        None => (ModelSet::embedded_default(), "default".to_string()),
    })
}

/// The metric's settings from the options (`synth`'s and `eval`'s defaults), checked.
fn metric_of(o: &Map<String, Value>) -> anyhow::Result<crate::metric::MetricConfig> {
    let metric = crate::metric::MetricConfig {
        friction: field(o, "friction", 0.5)?,
        contact_tolerance_m: field::<f32>(o, "contact_tolerance_mm", 2.0)? / 1000.0,
        penetration_penalty: field(o, "penetration_penalty", 100.0)?,
        penetration_allowance_m: field::<f32>(o, "penetration_allowance_mm", 1.0)? / 1000.0,
        ..Default::default()
    };
    metric.validate().map_err(|e| anyhow::anyhow!("{e}"))?;
    Ok(metric)
}

/// `synth`'s settings from the options, checked as the command line checks them.
fn settings_of<'a>(o: &Map<String, Value>, models: &'a ModelSet, model_name: String) -> anyhow::Result<Settings<'a>> {
    let proxy: Proxy = field::<Value>(o, "proxy_triangles", Value::String("auto".into())).and_then(|v| {
        let text = match v {
            Value::String(s) => s,
            other => other.to_string(),
        };
        text.parse()
            .map_err(|e: String| anyhow::anyhow!("option proxy_triangles: {e}"))
    })?;
    let metric = metric_of(o)?;
    let grasps = field(o, "grasps", 10)?;
    let settings = Settings {
        models,
        model_name,
        hand: field(o, "hand", None)?,
        synth: crate::optimize::synth::SynthConfig {
            grasps,
            budget: field(o, "budget", 600)?,
            runs_per_grasp: field(o, "runs_per_grasp", 1)?,
            optimizer: named(
                o,
                "optimizer",
                &OptimizerKind::ALL,
                OptimizerKind::name,
                OptimizerKind::Dhc,
            )?,
            seed: field(o, "seed", 1)?,
            backend: named(o, "backend", &Backend::ALL, Backend::name, Backend::Auto)?,
            fixed: Default::default(),
            require: named(o, "require", &Require::ALL, Require::name, Require::default_for(grasps))?,
            keep_unsound: field(o, "keep_unsound", false)?,
        },
        metric,
        proxy,
        quality: field(o, "quality", false)?,
    };
    settings.validate()?;
    Ok(settings)
}

/// The `units` and `scale` options.
fn units_of(o: &Map<String, Value>) -> anyhow::Result<(Units, f64)> {
    let units: Units = field::<String>(o, "units", "m".into())?
        .parse()
        .map_err(|e: String| anyhow::anyhow!(e))?;
    Ok((units, field(o, "scale", 1.0)?))
}

/// One object's grasps, as `graspforge synth` makes them: `vertices` (metres, or
/// the `units` option's) and `faces` cleaned as a file's mesh, `options` a JSON
/// object of [`SYNTH_OPTIONS`] (any left out take `synth`'s defaults).
pub fn synthesize(vertices: &[[f64; 3]], faces: &[[i64; 3]], options: &str) -> anyhow::Result<Synthesized> {
    let o = options_of(options, &[])?;
    let name: String = field(&o, "name", "<arrays>".to_string())?;
    let (units, scale) = units_of(&o)?;
    let (mesh, report) = mesh::load::from_arrays(&name, vertices, faces, &LoadOptions { units, scale })?;
    let units = report.units;
    let warnings = report.messages().cloned().collect();
    let (models, model_name) = models_of(&o)?;
    let settings = settings_of(&o, &models, model_name)?;
    let job = ObjectJob {
        source: Source::Given {
            name,
            mesh: Arc::new(mesh),
        },
        units,
        scale,
        grasp_type: field(&o, "grasp_type", None)?,
        aoi: None,
    };
    let outcome = synthesize_object(&job, &settings, |_, _| {})?;
    let mut text = String::new();
    for r in &outcome.records {
        text.push_str(&serde_json::to_string(r)?);
        text.push('\n');
    }
    let centres = outcome
        .result
        .grasps
        .iter()
        .flat_map(|g| outcome.hand.sensor_centers(&g.posture, &g.wrist))
        .flat_map(|c| c.to_array())
        .map(f64::from)
        .collect();
    Ok(Synthesized {
        records: text,
        centres,
        warnings,
    })
}

/// What [`synthesize`] gives.
pub struct Synthesized {
    /// The records, JSON Lines.
    pub records: String,
    /// Every grasp's sensor centres (G x 18 x 3, the object's frame, flat).
    pub centres: Vec<f64>,
    /// What loading the arrays warned of (an object out of hand scale) and what
    /// `units="auto"` read them in.
    pub warnings: Vec<String>,
}

/// Grasp records from JSON Lines text (blank lines skipped), each checked; a bad
/// line is named.
fn records_of(text: &str) -> anyhow::Result<Vec<GraspRecord>> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let r = GraspRecord::parse(line).map_err(|e| anyhow::anyhow!("record {}: {e}", i + 1))?;
        out.push(r);
    }
    if out.is_empty() {
        anyhow::bail!("no grasp records given");
    }
    Ok(out)
}

/// The records' hands, each resolved once (an id, or a hand file as written).
fn hands_of(records: &[GraspRecord]) -> anyhow::Result<HashMap<String, Hand>> {
    let mut hands = HashMap::new();
    for (i, r) in records.iter().enumerate() {
        if !hands.contains_key(&r.hand) {
            let h = Hand::resolve(&r.hand, None).map_err(|e| anyhow::anyhow!("record {}: {e}", i + 1))?;
            hands.insert(r.hand.clone(), h);
        }
    }
    Ok(hands)
}

/// The mesh of `vertices` and `faces` with the `units`, `scale` and `name` options.
fn mesh_of(vertices: &[[f64; 3]], faces: &[[i64; 3]], o: &Map<String, Value>) -> anyhow::Result<Mesh> {
    let name: String = field(o, "name", "<arrays>".to_string())?;
    let (units, scale) = units_of(o)?;
    Ok(mesh::load::from_arrays(&name, vertices, faces, &LoadOptions { units, scale })?.0)
}

/// The grasp type a record was made for (`all` when it names none).
fn grasp_type(r: &GraspRecord) -> &str {
    r.extra.get("grasp_type").and_then(Value::as_str).unwrap_or("all")
}

/// `graspforge eval --json` of records (JSON Lines) on a mesh: each record with its
/// metric, sensors, collisions, pairs and angles, as JSON Lines. Options: `backend`,
/// the metric's, `units`, `scale`, `name`.
pub fn evaluate(records: &str, vertices: &[[f64; 3]], faces: &[[i64; 3]], options: &str) -> anyhow::Result<String> {
    let o = options_of(options, &[])?;
    let records = records_of(records)?;
    let hands = hands_of(&records)?;
    let surface = crate::mesh::Surface::new(mesh_of(vertices, faces, &o)?);
    let config = metric_of(&o)?;
    let backend = named(&o, "backend", &Backend::ALL, Backend::name, Backend::Auto)?;
    let graded: Vec<Graded> = records
        .iter()
        .map(|r| Graded {
            hand: &hands[&r.hand],
            grasp_type: grasp_type(r),
            posture: r.posture(),
            wrist: r.wrist,
        })
        .collect();
    let (results, _) = evaluate_all(&graded, &surface, config, backend)?;
    let mut text = String::new();
    for (k, (r, e)) in records.iter().zip(&results).enumerate() {
        let mut v = serde_json::to_value(r)?;
        let obj = v.as_object_mut().expect("a record is an object");
        obj.insert("line".into(), (k + 1).into());
        obj.extend(evaluation_fields(e, &hands[&r.hand], grasp_type(r), &config)?);
        text.push_str(&serde_json::to_string(&v)?);
        text.push('\n');
    }
    Ok(text)
}

/// `graspforge quality --json` of records (JSON Lines) on a mesh: `{"grasps": [...],
/// "summary": ..., "naturalness": ...}`. Options: `friction`, `reference` (a MANO
/// pose CSV of human grasps), `units`, `scale`, `name`.
pub fn quality(records: &str, vertices: &[[f64; 3]], faces: &[[i64; 3]], options: &str) -> anyhow::Result<String> {
    let o = options_of(options, &["reference"])?;
    let records = records_of(records)?;
    let hands = hands_of(&records)?;
    let reference = field::<Option<String>>(&o, "reference", None)?
        .map(|p| crate::quality::natural::Reference::load(Path::new(&p)))
        .transpose()?;
    let rigs: HashMap<&str, crate::hand::gltf_hand::Rig> = hands
        .keys()
        .filter_map(|spec| crate::hand::gltf_hand::rig_of(spec).map(|r| (spec.as_str(), r)))
        .collect();
    let surface = crate::mesh::Surface::new(mesh_of(vertices, faces, &o)?);
    let object = crate::quality::Object::new(&surface);
    let config = crate::metric::MetricConfig {
        friction: field(&o, "friction", 0.5)?,
        ..Default::default()
    };
    config.validate().map_err(|e| anyhow::anyhow!("{e}"))?;
    let grasps: Vec<crate::quality::set::Measured> = records
        .iter()
        .map(|r| crate::quality::set::Measured {
            hand: &hands[&r.hand],
            skin: rigs.get(r.hand.as_str()).map(|rig| &rig.hand.skin),
            posture: r.posture(),
            wrist: r.wrist,
        })
        .collect();
    let m = crate::quality::set::measure_set(&object, &grasps, &config, reference.as_ref());
    let rows: Vec<Value> = m
        .grasps
        .iter()
        .enumerate()
        .map(|(k, q)| {
            let mut v = serde_json::to_value(q).expect("a quality serializes");
            v["line"] = (k + 1).into();
            if let Some(n) = &m.naturalness {
                v["human_nn_deg"] = n.human_nn_deg[k].into();
            }
            v
        })
        .collect();
    Ok(serde_json::json!({"grasps": rows, "summary": m.summary, "naturalness": m.naturalness}).to_string())
}

/// `graspforge train` of demonstration files: the model set (JSON, as a model file
/// holds it) and the summary (JSON, as `train --json` prints it less `output`).
/// Options: `format` (exp-map, glove, bvh, mano, synthetic), `mapping`,
/// `class_column`, `labels`, `sequence_column`, `side` (MANO rows' side), `dims`,
/// `max_k`, `seed`, `restarts`, `tau_percentile`, `hand`.
pub fn train(inputs: &[String], options: &str) -> anyhow::Result<(String, String)> {
    use crate::space::training::{DemoFormat, TrainRequest};
    const KNOWN: [&str; 12] = [
        "format",
        "mapping",
        "class_column",
        "labels",
        "sequence_column",
        "side",
        "dims",
        "max_k",
        "seed",
        "restarts",
        "tau_percentile",
        "hand",
    ];
    let o = checked_options(options, &KNOWN)?;
    let side = field::<String>(&o, "side", "right".into())?;
    let side = crate::hand::Side::ALL
        .into_iter()
        .find(|s| s.name() == side)
        .ok_or_else(|| anyhow::anyhow!("option side: \"{side}\" is not right or left"))?;
    let request = TrainRequest {
        inputs: inputs.iter().map(std::path::PathBuf::from).collect(),
        format: named(&o, "format", &DemoFormat::ALL, DemoFormat::name, DemoFormat::ExpMap)?,
        mapping: field::<Option<String>>(&o, "mapping", None)?.map(Into::into),
        class_column: field(&o, "class_column", None)?,
        labels: field(&o, "labels", Vec::new())?,
        sequence_column: field(&o, "sequence_column", None)?,
        mano_side: side,
        config: crate::space::TrainConfig {
            dims: field(&o, "dims", 2)?,
            max_k: field(&o, "max_k", 10)?,
            seed: field(&o, "seed", crate::space::synthetic::DEFAULT_SEED)?,
            em: crate::space::EmConfig {
                restarts: field(&o, "restarts", 3)?,
                ..Default::default()
            },
            tau: crate::space::TauRule::Percentile {
                percentile: field(&o, "tau_percentile", 1.0)?,
            },
        },
    };
    let hand = Hand::resolve(&field::<String>(&o, "hand", "default-right".into())?, None)?;
    let (set, summary) = crate::space::training::train(&request, &hand)?;
    Ok((set.to_json(), serde_json::to_string(&summary)?))
}

/// `graspforge export` of records (JSON Lines) into `out`: options `format` (gltf,
/// bvh, mano) and `up_z`; glTF scenes need the object (`vertices`, `faces`). The
/// line the command prints.
pub fn export(
    records: &str,
    out: &str,
    object: Option<(&[[f64; 3]], &[[i64; 3]])>,
    options: &str,
) -> anyhow::Result<String> {
    use crate::io::export::{ExportFormat, Hands};
    let o = checked_options(options, &["format", "up_z", "units", "scale", "name"])?;
    let records = records_of(records)?;
    let hands = hands_of(&records)?;
    let rigs: HashMap<String, crate::hand::gltf_hand::Rig> = hands
        .keys()
        .filter_map(|spec| crate::hand::gltf_hand::rig_of(spec).map(|r| (spec.clone(), r)))
        .collect();
    let mesh = object.map(|(v, f)| mesh_of(v, f, &o)).transpose()?;
    let lines: Vec<(usize, GraspRecord)> = records.into_iter().enumerate().map(|(i, r)| (i + 1, r)).collect();
    let done = crate::io::export::export(
        &lines,
        &Hands {
            hands: &hands,
            rigs: &rigs,
        },
        mesh.as_ref(),
        Path::new(out),
        named(&o, "format", &ExportFormat::ALL, ExportFormat::name, ExportFormat::Gltf)?,
        field(&o, "up_z", false)?,
    )?;
    Ok(done.message)
}

/// The options of a library besides synth's: write scenes, thumbnails.
const LIBRARY_OPTIONS: [&str; 2] = ["scenes", "thumbnails"];

/// A library's objects (a folder or a manifest, as `graspforge library` reads it).
fn library_entries(input: &str, o: &Map<String, Value>) -> anyhow::Result<Vec<bulk::Entry>> {
    let (units, scale) = units_of(o)?;
    bulk::entries(Path::new(input), units, scale)
}

/// Readies a library run (`graspforge library`'s checks, `run.json`): its objects
/// as JSON, `{"entries": [{"id": ..., "done": bool}]}`.
pub fn library_begin(input: &str, out: &str, options: &str, resume: bool) -> anyhow::Result<String> {
    let o = options_of(options, &LIBRARY_OPTIONS)?;
    let entries = library_entries(input, &o)?;
    let (models, model_name) = models_of(&o)?;
    let settings = settings_of(&o, &models, model_name)?;
    let out = Path::new(out);
    bulk::begin(&entries, out, &settings, resume)?;
    let list: Vec<Value> = entries
        .iter()
        .map(|e| serde_json::json!({"id": e.id, "done": bulk::is_done(out, &e.id)}))
        .collect();
    Ok(serde_json::json!({ "entries": list }).to_string())
}

/// One object of a library, made and committed (`{"id", "grasps", "asked",
/// "rounds", "note"}`, the note naming a shortfall as `graspforge library` does), or `{"id", "already_done": true}` when it is committed already.
pub fn library_object(input: &str, out: &str, options: &str, id: &str) -> anyhow::Result<String> {
    let o = options_of(options, &LIBRARY_OPTIONS)?;
    let out = Path::new(out);
    if bulk::is_done(out, id) {
        return Ok(serde_json::json!({"id": id, "already_done": true}).to_string());
    }
    let entries = library_entries(input, &o)?;
    let entry = entries
        .iter()
        .find(|e| e.id == id)
        .with_context(|| format!("{input} has no object {id}"))?;
    let (models, model_name) = models_of(&o)?;
    let settings = settings_of(&o, &models, model_name)?;
    let done = bulk::run_object(
        entry,
        out,
        &settings,
        field(&o, "scenes", true)?,
        field(&o, "thumbnails", false)?,
    )?;
    let mut v = serde_json::to_value(&done)?;
    v["id"] = id.into();
    v["note"] = done.shortfall_note(id, &settings).into();
    Ok(v.to_string())
}

/// Ends a library run: `tally` is the run's `{"synthesized", "already_done",
/// "failed", "failures": [[id, why]], "made", "seconds"}`; the summary as JSON.
pub fn library_finish(input: &str, out: &str, options: &str, tally: &str) -> anyhow::Result<String> {
    let o = options_of(options, &LIBRARY_OPTIONS)?;
    let entries = library_entries(input, &o)?;
    let (models, model_name) = models_of(&o)?;
    let settings = settings_of(&o, &models, model_name)?;
    let t: Map<String, Value> = serde_json::from_str(tally).context("the tally is not a JSON object")?;
    let seconds: f64 = field(&t, "seconds", 0.0)?;
    let mut summary = bulk::Summary {
        objects: entries.len(),
        synthesized: field(&t, "synthesized", 0)?,
        already_done: field(&t, "already_done", 0)?,
        failed: field(&t, "failed", 0)?,
        failures: field(&t, "failures", Vec::new())?,
        seconds,
        grasps_per_s: field::<f64>(&t, "made", 0.0)? / seconds.max(1e-9),
        ..Default::default()
    };
    bulk::conclude(&entries, Path::new(out), &settings, &mut summary)?;
    Ok(serde_json::to_string(&summary)?)
}

/// Whether a library holds an object, committed.
pub fn library_is_done(out: &str, id: &str) -> bool {
    bulk::is_done(Path::new(out), id)
}

/// A hand (an id such as `default-right`, or a hand file) as JSON: its id, side,
/// length (metres), joints (name, rest position in the hand frame) and sensors
/// (name, group, joint, rest position, radius).
pub fn hand_json(spec: &str) -> anyhow::Result<String> {
    let h = Hand::resolve(spec, None)?;
    let joints: Vec<Value> = h
        .joints
        .iter()
        .map(|j| serde_json::json!({"name": j.name, "rest": j.rest.to_array()}))
        .collect();
    let sensors: Vec<Value> = h
        .sensors
        .iter()
        .map(|s| {
            serde_json::json!({
                "name": s.name, "group": format!("{:?}", s.group).to_lowercase(),
                "joint": s.joint, "rest": s.rest.to_array(), "radius": s.radius,
            })
        })
        .collect();
    Ok(serde_json::json!({
        "id": h.id, "side": h.side.name(), "length": h.length, "joints": joints, "sensors": sensors,
    })
    .to_string())
}
