//! Bulk grasp libraries: many objects, side by side, crash-safe and shardable.
//!
//! Layout of an output folder:
//! - `objects/<slug>/grasps.jsonl`: one object's records, written to a temporary file,
//!   synced and renamed into place;
//! - `objects/<slug>/scenes/grasp-NN.glb`: a glTF scene per grasp, and
//!   `objects/<slug>/thumbnails/grasp-NN.png` with `contact-sheet.png` (unless turned off);
//! - `objects/<slug>/done.json`: the completion manifest, written the same way after
//!   the records (object id, grasp count, the records' SHA-256). An object counts as
//!   done only when both exist and agree, so `kill -9` at any moment loses at most
//!   the objects in flight (one a core) and `--resume` never duplicates one;
//! - `failures.jsonl`: objects that failed in the last run, with their reason;
//! - `library.jsonl` and `postures.npy`, `wrists.npy`, `metrics.npy`: every done
//!   object's records, in object order, rewritten at the end of a run;
//! - `run.json`: the settings that decide the grasps (model and its SHA-256, hand,
//!   grasps, budget, optimizer, seed, fixed wrist parameters, proxy, metric, program
//!   version; `merge` keeps it when the shards agree);
//!   `--resume` refuses to continue with any of them different, and names it;
//! - `summary.json`.
//!
//! Shards: `--shard i/n` takes the objects whose index in the sorted object list is
//! i modulo n (i from 0), so n jobs with i = 0..n-1 cover every object exactly once;
//! `graspforge merge` joins their folders.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Context;
use sha2::{Digest, Sha256};

use super::object::{ObjectJob, Settings, Source, synthesize_object};
pub use super::summary::Summary;
use crate::io::{GraspRecord, read_records, write_atomically, write_records_atomically};
use crate::mesh::{AreaOfInterest, Units};

pub const MESH_EXTENSIONS: [&str; 5] = ["obj", "ply", "stl", "gltf", "glb"];

/// An object of a library: its id (the path as given, relative to the input) and job.
#[derive(Clone, Debug, PartialEq)]
pub struct Entry {
    pub id: String,
    pub job: ObjectJob,
}

/// A folder name for an object id: readable, and unique through a hash of the id.
pub fn slug(id: &str) -> String {
    let readable: String = id
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '.' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect();
    let hash = format!("{:x}", Sha256::digest(id.as_bytes()));
    format!("{}-{}", readable.trim_matches('_'), &hash[..8])
}

/// The objects of an input: every mesh file under a folder (recursively, sorted by
/// path), or the lines of a manifest file: `path [units=mm|cm|m|in] [scale=F]
/// [type=T] [aoi=x,y,z,r]`, `#` at the start of a line or after a space starting a
/// comment, paths relative to the manifest.
pub fn entries(input: &Path, units: Units, scale: f64) -> anyhow::Result<Vec<Entry>> {
    let meta = std::fs::metadata(input).with_context(|| format!("cannot read {}", input.display()))?;
    let mut out = Vec::new();
    if meta.is_dir() {
        let mut stack = vec![input.to_path_buf()];
        let mut files = Vec::new();
        // Folders by their real path: a symbolic link back up the tree (a loop) or to
        // a folder already walked is walked once.
        let mut walked = std::collections::HashSet::new();
        while let Some(dir) = stack.pop() {
            let real = std::fs::canonicalize(&dir).with_context(|| format!("cannot read {}", dir.display()))?;
            if !walked.insert(real) {
                continue;
            }
            for e in std::fs::read_dir(&dir).with_context(|| format!("cannot list {}", dir.display()))? {
                let p = e?.path();
                if p.is_dir() {
                    stack.push(p);
                } else if p
                    .extension()
                    .and_then(|x| x.to_str())
                    .is_some_and(|x| MESH_EXTENSIONS.contains(&x.to_ascii_lowercase().as_str()))
                {
                    files.push(p);
                }
            }
        }
        files.sort();
        for p in files {
            let id = p.strip_prefix(input).unwrap_or(&p).display().to_string();
            out.push(Entry {
                id,
                job: ObjectJob {
                    source: Source::File(p),
                    units,
                    scale,
                    grasp_type: None,
                    aoi: None,
                },
            });
        }
        if out.is_empty() {
            anyhow::bail!("{} holds no meshes ({})", input.display(), MESH_EXTENSIONS.join(", "));
        }
        return Ok(out);
    }
    let text = std::fs::read_to_string(input).with_context(|| format!("cannot read manifest {}", input.display()))?;
    let base = input.parent().unwrap_or(Path::new("."));
    for (i, line) in text.lines().enumerate() {
        // A comment starts with '#' at the start of a line or after a space: a '#'
        // inside a path is part of it.
        let line = match line
            .char_indices()
            .find(|&(k, c)| c == '#' && (k == 0 || line[..k].ends_with(char::is_whitespace)))
        {
            Some((k, _)) => &line[..k],
            None => line,
        }
        .trim();
        if line.is_empty() {
            continue;
        }
        let bad = |m: String| anyhow::anyhow!("{} line {}: {m}", input.display(), i + 1);
        let mut words = line.split_whitespace();
        let path = words.next().expect("a non-empty line has a word");
        let mut job = ObjectJob {
            source: Source::File(base.join(path)),
            units,
            scale,
            grasp_type: None,
            aoi: None,
        };
        for w in words {
            let (k, v) = w
                .split_once('=')
                .ok_or_else(|| bad(format!("'{w}' is not key=value")))?;
            match k {
                "units" => job.units = v.parse::<Units>().map_err(bad)?,
                "scale" => {
                    job.scale = v
                        .parse()
                        .ok()
                        .filter(|s: &f64| s.is_finite() && *s > 0.0)
                        .ok_or_else(|| bad(format!("scale '{v}' is not a positive number")))?
                }
                "type" => job.grasp_type = Some(v.to_string()),
                "aoi" => job.aoi = Some(v.parse::<AreaOfInterest>().map_err(|e| bad(e.to_string()))?),
                _ => return Err(bad(format!("unknown key '{k}' (units, scale, type, aoi)"))),
            }
        }
        out.push(Entry {
            id: path.to_string(),
            job,
        });
    }
    if out.is_empty() {
        anyhow::bail!("manifest {} lists no objects", input.display());
    }
    Ok(out)
}

/// Parses `i/n` (0 <= i < n).
pub fn parse_shard(s: &str) -> Result<(usize, usize), String> {
    let (i, n) = s.split_once('/').ok_or_else(|| format!("a shard is i/n, not '{s}'"))?;
    let (i, n): (usize, usize) = (
        i.trim().parse().map_err(|_| format!("'{i}' is not a number"))?,
        n.trim().parse().map_err(|_| format!("'{n}' is not a number"))?,
    );
    if n == 0 || i >= n {
        return Err(format!("shard {i}/{n}: i runs from 0 to n-1"));
    }
    Ok((i, n))
}

/// The shard's objects.
pub fn shard(entries: Vec<Entry>, shard: Option<(usize, usize)>) -> Vec<Entry> {
    match shard {
        None => entries,
        Some((i, n)) => entries
            .into_iter()
            .enumerate()
            .filter(|(k, _)| k % n == i)
            .map(|(_, e)| e)
            .collect(),
    }
}

#[derive(serde::Serialize, serde::Deserialize)]
struct Done {
    id: String,
    grasps: usize,
    sha256: String,
    /// The grasps asked for, and the rounds of search run (markers of older runs
    /// have neither).
    #[serde(default)]
    asked: Option<usize>,
    #[serde(default)]
    rounds: Option<usize>,
}

/// The object's done marker, if it has one that reads.
fn marker(dir: &Path, id: &str) -> Option<Done> {
    let text = std::fs::read_to_string(dir.join("objects").join(slug(id)).join("done.json")).ok()?;
    serde_json::from_str(&text).ok()
}

/// Whether `id` is committed in the library `dir`: its records and a completion
/// marker that agrees with them.
pub fn is_done(dir: &Path, id: &str) -> bool {
    let d = dir.join("objects").join(slug(id));
    let (Ok(text), Ok(records)) = (
        std::fs::read_to_string(d.join("done.json")),
        std::fs::read(d.join("grasps.jsonl")),
    ) else {
        return false;
    };
    serde_json::from_str::<Done>(&text)
        .is_ok_and(|m| m.id == id && m.sha256 == format!("{:x}", Sha256::digest(&records)))
}

/// The settings that decide a library's grasps (not the backend, which gives the same
/// grasps to within rounding), stored in `run.json` and checked by `--resume`.
fn run_settings(settings: &Settings) -> serde_json::Value {
    let s = &settings.synth;
    let mut v = serde_json::json!({
        "model": settings.model_name,
        "hand": settings.hand,
        "grasps": s.grasps,
        "budget": s.budget,
        "optimizer": format!("{:?}", s.optimizer),
        "seed": s.seed,
        "fixed": format!("{:?}", s.fixed),
        "require": s.require.name(),
        "keep_unsound": s.keep_unsound,
        "quality": settings.quality,
        // The automatic proxy's rule itself, so that a library begun under another
        // rule is not resumed under this one.
        "proxy_triangles": settings.proxy.policy(),
        // As text: f32 fields widened to JSON numbers may not read back bit for bit.
        "metric": format!("{:?}", settings.metric),
        // The models themselves, so that a model file edited in place is noticed.
        "models_sha256": format!("{:x}", Sha256::digest(settings.models.to_json().as_bytes())),
        "program_version": env!("CARGO_PKG_VERSION"),
    });
    // Only when not one, so that the libraries made before it resume.
    if s.runs_per_grasp != 1 {
        v["runs_per_grasp"] = s.runs_per_grasp.into();
    }
    v
}

/// Runs a library over `entries` into `out`: [`begin`], [`run_object`] for every
/// object not yet done, [`conclude`]. Objects run side by side, one a worker and as
/// many workers as rayon has threads (each object's own parallel work then runs on its
/// worker's share of them), so that a library of small objects keeps every core busy;
/// notes and the summary follow the objects' order, not the order they finish in.
pub fn run(
    entries: &[Entry],
    out: &Path,
    settings: &Settings,
    resume: bool,
    scenes: bool,
    thumbnails: bool,
) -> anyhow::Result<Summary> {
    begin(entries, out, settings, resume)?;
    let start = Instant::now();
    let mut summary = Summary {
        objects: entries.len(),
        ..Default::default()
    };
    let bar = indicatif::ProgressBar::new(entries.len() as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{spinner} library [{bar:30}] {pos}/{len} objects, {msg}, ETA {eta}")
            .expect("a valid template")
            .progress_chars("=> "),
    );
    let todo: Vec<&Entry> = entries.iter().filter(|e| !is_done(out, &e.id)).collect();
    summary.already_done = entries.len() - todo.len();
    bar.inc(summary.already_done as u64);
    let mut made = 0usize;
    side_by_side(
        &todo,
        |e| run_object(e, out, settings, scenes, thumbnails),
        |e, outcome| {
            match outcome {
                Ok(o) => {
                    summary.synthesized += 1;
                    made += o.grasps;
                    for n in &o.load_notes {
                        bar.suspend(|| eprintln!("note: {}: {n}", e.id));
                    }
                    if let Some(note) = o.shortfall_note(&e.id, settings) {
                        bar.suspend(|| eprintln!("{note}"));
                    }
                }
                Err(err) => {
                    bar.suspend(|| eprintln!("warning: {}: skipped: {err:#}", e.id));
                    summary.failed += 1;
                    summary.failures.push((e.id.clone(), format!("{err:#}")));
                }
            }
            bar.inc(1);
            bar.set_message(format!("{:.1} grasps/s", made as f64 / start.elapsed().as_secs_f64()));
        },
    );
    bar.finish_and_clear();
    summary.seconds = start.elapsed().as_secs_f64();
    summary.grasps_per_s = made as f64 / summary.seconds;
    conclude(entries, out, settings, &mut summary)?;
    Ok(summary)
}

/// Runs `work` on every item, as many at once as rayon has threads (fewer when there
/// are fewer items), each on its own thread with a pool of its share of the threads,
/// and hands each outcome to `done` on the calling thread in the items' order.
fn side_by_side<T: Sync, R: Send>(items: &[T], work: impl Fn(&T) -> R + Sync, mut done: impl FnMut(&T, R)) {
    let threads = rayon::current_num_threads().max(1);
    let workers = threads.min(items.len());
    if workers == 0 {
        return;
    }
    let next = std::sync::atomic::AtomicUsize::new(0);
    let (send, receive) = std::sync::mpsc::channel::<(usize, R)>();
    std::thread::scope(|scope| {
        for w in 0..workers {
            let send = send.clone();
            let (next, work) = (&next, &work);
            // The threads split as evenly as they go.
            let share = threads / workers + usize::from(w < threads % workers);
            scope.spawn(move || {
                let pool = rayon::ThreadPoolBuilder::new().num_threads(share).build();
                loop {
                    let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    if i >= items.len() {
                        break;
                    }
                    let r = match &pool {
                        Ok(pool) => pool.install(|| work(&items[i])),
                        Err(_) => work(&items[i]),
                    };
                    if send.send((i, r)).is_err() {
                        break;
                    }
                }
            });
        }
        drop(send);
        // Outcomes in the items' order: each waits for those before it.
        let mut waiting: Vec<Option<R>> = (0..items.len()).map(|_| None).collect();
        let mut first = 0;
        for (i, r) in receive {
            waiting[i] = Some(r);
            while first < items.len()
                && let Some(r) = waiting[first].take()
            {
                done(&items[first], r);
                first += 1;
            }
        }
    });
}

/// Readies `out` for a run over `entries`: refuses a folder that holds a library
/// unless `resume`, and a resume whose settings differ from the run it continues
/// (naming the setting); writes the run's settings (`run.json`).
pub fn begin(entries: &[Entry], out: &Path, settings: &Settings, resume: bool) -> anyhow::Result<()> {
    let any_done = entries
        .iter()
        .any(|e| out.join("objects").join(slug(&e.id)).join("done.json").exists());
    if any_done && !resume {
        anyhow::bail!(
            "{} already holds a library: add --resume to continue it, or choose another folder",
            out.display()
        );
    }
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    // What makes the grasps: a resumed run must make them as the run it continues did.
    let wanted = run_settings(settings);
    let settings_file = out.join("run.json");
    if resume && let Ok(text) = std::fs::read_to_string(&settings_file) {
        let before: serde_json::Value = serde_json::from_str(&text)
            .with_context(|| format!("{}: a broken run settings file", settings_file.display()))?;
        for (key, value) in wanted.as_object().expect("an object") {
            if before.get(key) != Some(value) {
                anyhow::bail!(
                    "--resume continues a run made with {key} = {}, and this one asks for {value}: give the same settings, or choose another folder",
                    before.get(key).map_or("nothing".to_string(), |v| v.to_string())
                );
            }
        }
    } else if any_done {
        anyhow::bail!(
            "{} holds a library without its run settings (run.json): it cannot be resumed safely; choose another folder",
            out.display()
        );
    }
    write_atomically(
        &settings_file,
        (serde_json::to_string_pretty(&wanted)? + "\n").as_bytes(),
    )
}

/// What [`run_object`] made of one object.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
pub struct ObjectDone {
    pub grasps: usize,
    /// The grasps asked for, and the rounds of search run.
    pub asked: usize,
    pub rounds: usize,
    /// Loading's warnings (an object out of hand scale) and `units=auto`'s note.
    pub load_notes: Vec<String>,
}

impl ObjectDone {
    /// The line that names a shortfall (`note: ID: 3 of 5 grasps: ...`), if any.
    pub fn shortfall_note(&self, id: &str, settings: &Settings) -> Option<String> {
        (self.grasps < self.asked).then(|| {
            format!(
                "note: {id}: {} of {} grasps: no more met --require {} in {} rounds of search (at most {})",
                self.grasps,
                self.asked,
                settings.synth.require.name(),
                self.rounds,
                crate::optimize::synth::MAX_ROUNDS
            )
        })
    }
}

/// One object's whole work, committed: synthesis (the object's seed follows from its
/// id, not from its place in a run or shard), its scenes and thumbnails, its records
/// written atomically and then its completion marker. A failure of any of it (or, as
/// a last resort, a panic) is the object's error; nothing of it counts as done.
pub fn run_object(
    e: &Entry,
    out: &Path,
    settings: &Settings,
    scenes: bool,
    thumbnails: bool,
) -> anyhow::Result<ObjectDone> {
    let id_hash = Sha256::digest(e.id.as_bytes());
    let mut synth = settings.synth;
    synth.seed = settings.synth.seed ^ u64::from_le_bytes(id_hash[..8].try_into().expect("8 bytes"));
    let s = Settings {
        models: settings.models,
        model_name: settings.model_name.clone(),
        hand: settings.hand.clone(),
        synth,
        metric: settings.metric,
        proxy: settings.proxy,
        quality: settings.quality,
    };
    let one = || -> anyhow::Result<ObjectDone> {
        let o = synthesize_object(&e.job, &s, |_, _| {})?;
        let dir = out.join("objects").join(slug(&e.id));
        if scenes {
            super::object::write_scenes(&dir.join("scenes"), &o)?;
        }
        if thumbnails {
            super::object::write_thumbnails(&dir.join("thumbnails"), &o, crate::render::thumbnail::DEFAULT_SIZE)?;
        }
        let mut records = o.records;
        for r in &mut records {
            r.extra.insert("object_id".into(), e.id.clone().into());
            r.extra.insert("seed".into(), s.synth.seed.into());
        }
        write_records_atomically(&dir.join("grasps.jsonl"), &records)?;
        let bytes = std::fs::read(dir.join("grasps.jsonl"))?;
        let marker = Done {
            id: e.id.clone(),
            grasps: records.len(),
            sha256: format!("{:x}", Sha256::digest(&bytes)),
            asked: Some(s.synth.grasps),
            rounds: Some(o.result.rounds),
        };
        write_atomically(
            &dir.join("done.json"),
            serde_json::to_string_pretty(&marker)?.as_bytes(),
        )?;
        Ok(ObjectDone {
            grasps: records.len(),
            asked: s.synth.grasps,
            rounds: o.result.rounds,
            load_notes: o.load.messages().cloned().collect(),
        })
    };
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(one)).unwrap_or_else(|panic| {
        let why = panic
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| panic.downcast_ref::<&str>().copied())
            .unwrap_or("no message");
        Err(anyhow::anyhow!(
            "graspforge failed on it (a bug, please report it): {why}"
        ))
    })
}

/// Ends a run: `failures.jsonl` from `summary`'s failures; the library's files
/// from every done object (records, arrays); the grasps asked for and every
/// shortfall; the report and `summary.json`. `summary` comes with the run's
/// counts, failures, seconds and grasps/s.
pub fn conclude(entries: &[Entry], out: &Path, settings: &Settings, summary: &mut Summary) -> anyhow::Result<()> {
    let failures: String = summary
        .failures
        .iter()
        .map(|(id, why)| serde_json::json!({"object": id, "error": why}).to_string() + "\n")
        .collect();
    write_atomically(&out.join("failures.jsonl"), failures.as_bytes())?;
    let records = collect(out, entries.iter().map(|e| e.id.as_str()))?;
    finish(out, &records, summary)?;
    summary.asked = settings.synth.grasps * entries.len();
    summary.shortfalls = entries
        .iter()
        .filter(|e| is_done(out, &e.id))
        .filter_map(|e| marker(out, &e.id))
        .filter_map(|m| {
            let asked = m.asked.unwrap_or(settings.synth.grasps);
            (m.grasps < asked).then(|| super::summary::Shortfall {
                object: m.id,
                asked,
                made: m.grasps,
                rounds: m.rounds,
            })
        })
        .collect();
    summary.gpu_devices_opened = crate::gpu::GpuContext::devices_opened();
    write_report(out, entries.iter().map(|e| e.id.as_str()), summary)?;
    write_atomically(
        &out.join("summary.json"),
        (serde_json::to_string_pretty(&summary)? + "\n").as_bytes(),
    )
}

/// The records of the done objects among `ids`, in that order.
fn collect<'a>(dir: &Path, ids: impl Iterator<Item = &'a str>) -> anyhow::Result<Vec<GraspRecord>> {
    let mut records = Vec::new();
    for id in ids {
        if is_done(dir, id) {
            let path = dir.join("objects").join(slug(id)).join("grasps.jsonl");
            if std::fs::metadata(&path)?.len() > 0 {
                records.extend(read_records(&path)?.into_iter().map(|(_, r)| r));
            }
        }
    }
    Ok(records)
}

/// Writes `report/index.html` for the objects `ids` ([`super::report`]).
fn write_report<'a>(out: &Path, ids: impl Iterator<Item = &'a str>, summary: &Summary) -> anyhow::Result<()> {
    let objects: Vec<(String, String)> = ids.map(|id| (id.to_string(), slug(id))).collect();
    super::report::write(out, &objects, summary)
}

/// Writes library.jsonl and the .npy arrays, and fills the quality figures.
fn finish(out: &Path, records: &[GraspRecord], summary: &mut Summary) -> anyhow::Result<()> {
    write_records_atomically(&out.join("library.jsonl"), records)?;
    crate::io::npy::export(out, records)?;
    let m: Vec<f64> = records
        .iter()
        .filter_map(|r| {
            r.extra
                .get("metric")
                .and_then(|m| m.get("total"))
                .and_then(|v| v.as_f64())
        })
        .collect();
    summary.grasps = records.len();
    // As each record says (synthesis decided it).
    let sound = |r: &&GraspRecord| r.extra.get("sound") == Some(&serde_json::Value::Bool(true));
    summary.sound_grasps = records.iter().filter(sound).count();
    summary.force_closure_grasps = records
        .iter()
        .filter(sound)
        .filter(|r| r.extra.get("force_closure") == Some(&serde_json::Value::Bool(true)))
        .count();
    // With --quality: the library's measures; diversity over the grasps whose hand
    // resolves (each hand once).
    let mut hands: std::collections::HashMap<&str, Option<crate::hand::Hand>> = Default::default();
    type Measured = (Vec<crate::quality::Quality>, Vec<Vec<f64>>);
    let (mut all, mut by_object): (Measured, std::collections::BTreeMap<String, Measured>) = Default::default();
    for r in records {
        let Some(m) = r
            .extra
            .get("quality")
            .and_then(|v| serde_json::from_value(v.clone()).ok())
        else {
            continue;
        };
        let object = r
            .extra
            .get("object")
            .and_then(|o| o.get("path"))
            .and_then(|p| p.as_str())
            .unwrap_or("unnamed")
            .to_string();
        let of_object = by_object.entry(object).or_default();
        all.0.push(m);
        of_object.0.push(m);
        let hand = hands
            .entry(r.hand.as_str())
            .or_insert_with(|| crate::hand::Hand::resolve(&r.hand, None).ok());
        if let Some(h) = hand {
            let j = crate::quality::diversity::joint_positions(h, &r.posture(), &r.wrist);
            of_object.1.push(j.clone());
            all.1.push(j);
        }
    }
    if !all.0.is_empty() {
        summary.hold_grasps = Some(all.0.iter().filter(|q| q.hold).count());
        summary.quality = Some(crate::quality::set::set_quality(&all.0, &all.1));
        summary.quality_by_object = Some(
            by_object
                .into_iter()
                .map(|(k, (q, j))| (k, crate::quality::set::set_quality(&q, &j)))
                .collect(),
        );
    }
    summary.m_quartiles = super::summary::quartiles(m).map_or_else(Vec::new, |q| q.to_vec());
    Ok(())
}

/// Joins shard folders into one library in `out`: every done object once (the same
/// object done in two shards must be byte-identical), in id order, with its scenes
/// and thumbnails.
pub fn merge(inputs: &[PathBuf], out: &Path) -> anyhow::Result<Summary> {
    let mut objects: std::collections::BTreeMap<String, (PathBuf, Vec<u8>)> = Default::default();
    for input in inputs {
        let dir = input.join("objects");
        let list = std::fs::read_dir(&dir)
            .with_context(|| format!("{} is not a library folder (no objects/)", input.display()))?;
        for e in list {
            let d = e?.path();
            let Ok(text) = std::fs::read_to_string(d.join("done.json")) else {
                continue;
            };
            let marker: Done = serde_json::from_str(&text)
                .with_context(|| format!("{}: a broken completion manifest", d.display()))?;
            if !is_done(input, &marker.id) {
                continue;
            }
            let bytes = std::fs::read(d.join("grasps.jsonl"))?;
            if let Some((other, old)) = objects.get(&marker.id)
                && *old != bytes
            {
                anyhow::bail!(
                    "object {} is in {} and {} with different records",
                    marker.id,
                    other.display(),
                    input.display()
                );
            }
            objects.insert(marker.id, (input.clone(), bytes));
        }
    }
    for (id, (input, bytes)) in &objects {
        let d = out.join("objects").join(slug(id));
        // Scenes and thumbnails come along, each file whole or absent.
        let from = input.join("objects").join(slug(id));
        for sub in ["scenes", "thumbnails"] {
            let Ok(list) = std::fs::read_dir(from.join(sub)) else {
                continue;
            };
            for f in list {
                let f = f?.path();
                if f.is_file() && !f.file_name().is_some_and(|n| n.to_string_lossy().starts_with('.')) {
                    let to = d.join(sub).join(f.file_name().expect("a file has a name"));
                    if std::fs::canonicalize(&f).ok() != std::fs::canonicalize(&to).ok() {
                        let data = std::fs::read(&f).with_context(|| format!("cannot read {}", f.display()))?;
                        write_atomically(&to, &data)?;
                    }
                }
            }
        }
        write_atomically(&d.join("grasps.jsonl"), bytes)?;
        // What was asked of the object and how long it was searched, as the shard says.
        let shard = marker(input, id);
        let marker = Done {
            id: id.clone(),
            grasps: bytes.iter().filter(|&&b| b == b'\n').count(),
            sha256: format!("{:x}", Sha256::digest(bytes)),
            asked: shard.as_ref().and_then(|m| m.asked),
            rounds: shard.as_ref().and_then(|m| m.rounds),
        };
        write_atomically(&d.join("done.json"), serde_json::to_string_pretty(&marker)?.as_bytes())?;
    }
    // The shards' run settings, when they agree, so that the merged library can be
    // resumed like any other.
    let settings: Vec<Option<String>> = inputs
        .iter()
        .map(|i| std::fs::read_to_string(i.join("run.json")).ok())
        .collect();
    if let Some(Some(first)) = settings.first()
        && settings.iter().all(|s| s.as_ref() == Some(first))
    {
        write_atomically(&out.join("run.json"), first.as_bytes())?;
    }
    let records = collect(out, objects.keys().map(String::as_str))?;
    let mut summary = Summary {
        objects: objects.len(),
        ..Default::default()
    };
    finish(out, &records, &mut summary)?;
    write_report(out, objects.keys().map(String::as_str), &summary)?;
    write_atomically(
        &out.join("summary.json"),
        (serde_json::to_string_pretty(&summary)? + "\n").as_bytes(),
    )?;
    Ok(summary)
}

#[cfg(test)]
mod tests {
    use super::side_by_side;

    #[test]
    fn side_by_side_hands_every_outcome_back_once_in_order() {
        // Items that finish out of order (the later ones sooner), on pools of every
        // size from one thread to more threads than items.
        let items: Vec<u64> = (0..9).collect();
        for threads in [1, 2, 3, 16] {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            let mut seen = Vec::new();
            pool.install(|| {
                side_by_side(
                    &items,
                    |&i| {
                        std::thread::sleep(std::time::Duration::from_millis(2 * (9 - i)));
                        // Each item's own parallel work runs on its worker's pool.
                        (i, rayon::current_num_threads())
                    },
                    |&i, (j, share)| seen.push((i, j, share)),
                );
            });
            assert_eq!(
                seen.iter().map(|s| (s.0, s.1)).collect::<Vec<_>>(),
                items.iter().map(|&i| (i, i)).collect::<Vec<_>>(),
                "{threads} threads"
            );
            assert!(
                seen.iter().all(|s| s.2 >= 1 && s.2 <= threads.max(1)),
                "{threads} threads: {seen:?}"
            );
        }
        let mut none = 0;
        side_by_side(&[] as &[u64], |_| (), |_, _| none += 1);
        assert_eq!(none, 0);
    }
}
