//! `report/index.html`: a library to look through in a browser, self-contained and
//! opened from disk (nothing fetched from a network), built with maud (markup checked
//! at compile time, every value escaped):
//!
//! - the summary: objects, grasps, failures with their reasons, the quartiles of M and
//!   of the quality measures, and charts of their distributions (`report/*.png`);
//! - a section per object: its contact sheet and a table of its grasps (thumbnail, M
//!   and its components, epsilon, the quality measures when measured), each with its
//!   scene (`.glb`), its record line and an interactive 3D view of that scene.
//!
//! The 3D views are `<model-viewer>` elements (Google's model-viewer 4.4.0, on
//! three.js, vendored in `assets/report/` with its licences and copied beside the
//! page): orbit and zoom with the mouse, and the closing played where the scene has
//! one (a glTF hand's rig). A view opens when it is scrolled to (or its button is
//! pressed) and closes again when it is far off screen, so a page of a thousand
//! grasps opens as fast as one of ten; model-viewer draws every view on one shared
//! WebGL context, under the browsers' limit of about 16. A browser does not let a
//! page opened from disk fetch the `.glb` beside it, so each scene is also written
//! as a script (`report/views/.../grasp-NN.js`, the scene's bytes in base64, a third
//! larger than the scene) that the page adds when the view opens: the report needs
//! no web server. A view's script is written again only when its scene is newer.
//!
//! Paths are relative, so the folder can be moved or served as it is.

use std::path::Path;

use maud::{DOCTYPE, Markup, PreEscaped, html};
use serde_json::Value;

use super::summary::Summary;
use crate::io::GraspRecord;
use crate::io::atomic::write_atomically;
use crate::render::charts::{Spec, chart};

const CSS: &str = "body{font-family:sans-serif;margin:2em;max-width:80em;color:#222}\
table{border-collapse:collapse;margin:1em 0}td,th{border:1px solid #ccc;padding:.3em .6em;text-align:right}\
th{background:#f3f3f3}td.l,th.l{text-align:left}img.sheet{max-width:100%;border:1px solid #ccc}\
img.thumb{width:96px;height:96px}div.stage{width:260px;height:200px;background:#f4f4f4;display:flex;\
align-items:center;justify-content:center}div.stage model-viewer{width:260px;height:200px}figure{display:inline-block;margin:.5em}pre{white-space:pre-wrap;\
word-break:break-all;font-size:.8em;text-align:left;max-width:40em}nav a{margin-right:1em}";

/// The vendored viewer (see the module notes) and its licences, copied beside the page.
const MODEL_VIEWER_FILE: &str = "model-viewer-umd.min.js";
const MODEL_VIEWER: &[u8] = include_bytes!("../../assets/report/model-viewer-umd.min.js");
const MODEL_VIEWER_LICENSE_FILE: &str = "LICENSE-model-viewer.txt";
const MODEL_VIEWER_LICENSE: &[u8] = include_bytes!("../../assets/report/LICENSE-model-viewer.txt");

/// The views: a view opens (its scene script added, the bytes made a blob URL for a
/// `<model-viewer>`) when it comes within 400 px of the screen and the switch is on,
/// or when its button is pressed, one at a time in that order; it closes (element,
/// blob and script gone) when it is farther off. `data-state` says where each is:
/// queued, loading, loaded (read), shown (read and drawn) or error.
const VIEWS_JS: &str = include_str!("../../assets/report/views.js");

/// One object's part of the report.
struct ObjectPart {
    id: String,
    slug: String,
    /// Its folder in the output, from the output's root: `objects/<slug>/`, or empty
    /// for a `synth` run's own output.
    dir: String,
    /// Line number, the line and its record.
    records: Vec<(usize, String, GraspRecord)>,
}

/// A value of a record: `path` of keys into its fields.
fn value<'a>(r: &'a GraspRecord, path: &[&str]) -> Option<&'a Value> {
    let (first, rest) = path.split_first()?;
    rest.iter().try_fold(r.extra.get(*first)?, |v, k| v.get(k))
}

fn field(r: &GraspRecord, path: &[&str]) -> Option<f64> {
    value(r, path)?.as_f64()
}

fn flag(r: &GraspRecord, path: &[&str]) -> Option<bool> {
    value(r, path)?.as_bool()
}

/// The mean of a grasp's six simulation displacements.
fn mean_displacement(r: &GraspRecord) -> Option<f64> {
    let d = r.extra.get("quality")?.get("sim_displacement_m")?.as_array()?;
    let v: Vec<f64> = d.iter().filter_map(Value::as_f64).collect();
    (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64)
}

/// A measure shown in the summary: its name, unit, scale from the record's unit and
/// how to read it from a record; the file stem of its chart.
struct Measure {
    name: &'static str,
    unit: &'static str,
    stem: &'static str,
    read: fn(&GraspRecord) -> Option<f64>,
}

const MEASURES: [Measure; 5] = [
    Measure {
        name: "grasp metric M",
        unit: "",
        stem: "metric",
        read: |r| field(r, &["metric", "total"]),
    },
    Measure {
        name: "epsilon (Ferrari-Canny Q1)",
        unit: "",
        stem: "epsilon",
        read: |r| field(r, &["epsilon"]),
    },
    Measure {
        name: "penetration depth",
        unit: "mm",
        stem: "penetration-depth",
        read: |r| field(r, &["quality", "penetration_depth_m"]).map(|m| 1000.0 * m),
    },
    Measure {
        name: "penetration volume",
        unit: "cm³",
        stem: "penetration-volume",
        read: |r| field(r, &["quality", "penetration_volume_cm3"]),
    },
    Measure {
        name: "simulation displacement (mean of 6 directions)",
        unit: "cm",
        stem: "sim-displacement",
        read: |r| mean_displacement(r).map(|m| 100.0 * m),
    },
];

fn number(v: Option<f64>, digits: usize) -> String {
    match v {
        Some(x) if x.is_finite() => format!("{x:.digits$}"),
        _ => "—".into(),
    }
}

fn yes(v: Option<bool>) -> &'static str {
    match v {
        Some(true) => "yes",
        Some(false) => "no",
        None => "—",
    }
}

/// Writes `out/report/index.html` and its charts for the done objects among
/// `objects` (each its id and its folder under `out/objects/`).
pub fn write(out: &Path, objects: &[(String, String)], summary: &Summary) -> anyhow::Result<()> {
    let dir = out.join("report");
    std::fs::create_dir_all(&dir)?;
    let parts = read_parts(out, objects);
    let all: Vec<&GraspRecord> = parts.iter().flat_map(|p| p.records.iter().map(|(_, _, r)| r)).collect();
    let shown = charts(&dir, &all)?;
    let quality = all.iter().any(|r| r.extra.contains_key("quality"));
    let exists = |rel: &str| out.join(rel).is_file();
    let page = page("graspforge library report", &parts, |parts| {
        html! {
            nav {
                a href="#summary" { "Summary" }
                @for p in parts { a href={ "#" (p.slug) } { (p.id) } }
            }
            (summary_section(summary, &shown))
            @for p in parts {
                (object_section(p, quality, &exists))
            }
        }
    });
    write_page(out, &dir, &parts, page)
}

/// Writes `out/report/index.html` for a `synth` run's output folder: its grasps
/// (`grasps.jsonl`, `scenes/`, `thumbnails/`) as one object's section, named `id`.
pub fn write_run(out: &Path, id: &str) -> anyhow::Result<()> {
    let dir = out.join("report");
    std::fs::create_dir_all(&dir)?;
    let records = read_records(&out.join("grasps.jsonl")).unwrap_or_default();
    let quality = records.iter().any(|(_, _, r)| r.extra.contains_key("quality"));
    let parts = vec![ObjectPart {
        id: id.to_string(),
        slug: "grasp".to_string(),
        dir: String::new(),
        records,
    }];
    let exists = |rel: &str| out.join(rel).is_file();
    let page = page(&format!("graspforge: {id}"), &parts, |parts| {
        html! { @for p in parts { (object_section(p, quality, &exists)) } }
    });
    write_page(out, &dir, &parts, page)
}

/// A page: its title, the 3D views' switch, `body` and the views' script.
fn page(title: &str, parts: &[ObjectPart], body: impl Fn(&[ObjectPart]) -> Markup) -> Markup {
    html! {
        (DOCTYPE)
        html lang="en" {
            head {
                meta charset="utf-8";
                title { (title) }
                style { (PreEscaped(CSS)) }
                script src=(MODEL_VIEWER_FILE) {}
            }
            body {
                h1 { (title) }
                p.views {
                    label { input #auto3d type="checkbox" checked; " open each grasp's 3D view when it is scrolled to" }
                    " (drag to turn, scroll to zoom; model-viewer 4.4.0, "
                    a href=(MODEL_VIEWER_LICENSE_FILE) { "licences" } ")"
                }
                (body(parts))
                script { (PreEscaped(VIEWS_JS)) }
            }
        }
    }
}

/// The page, the viewer beside it and each scene's view script.
fn write_page(out: &Path, dir: &Path, parts: &[ObjectPart], page: Markup) -> anyhow::Result<()> {
    for (name, bytes) in [
        (MODEL_VIEWER_FILE, MODEL_VIEWER),
        (MODEL_VIEWER_LICENSE_FILE, MODEL_VIEWER_LICENSE),
    ] {
        let path = dir.join(name);
        if std::fs::metadata(&path).map(|m| m.len()).ok() != Some(bytes.len() as u64) {
            write_atomically(&path, bytes)?;
        }
    }
    write_views(out, dir, parts)?;
    write_atomically(&dir.join("index.html"), page.into_string().as_bytes())
}

/// Where a grasp's view script is, from the page.
fn view_path(p: &ObjectPart, rank: usize) -> String {
    if p.dir.is_empty() {
        format!("views/grasp-{rank:02}.js")
    } else {
        format!("views/{}/grasp-{rank:02}.js", p.slug)
    }
}

/// Each scene's view script (its bytes in base64, handed to `graspforgeScene`),
/// written again only when the scene is newer than it.
fn write_views(out: &Path, dir: &Path, parts: &[ObjectPart]) -> anyhow::Result<()> {
    use rayon::prelude::*;
    let jobs: Vec<(std::path::PathBuf, std::path::PathBuf, String)> = parts
        .iter()
        .flat_map(|p| {
            p.records.iter().map(move |(line_no, _, r)| {
                let rank = rank_of(*line_no, r);
                let scene = out.join(format!("{}scenes/grasp-{rank:02}.glb", p.dir));
                (scene, dir.join(view_path(p, rank)), format!("{}-{rank}", p.slug))
            })
        })
        .filter(|(scene, _, _)| scene.is_file())
        .collect();
    jobs.par_iter().try_for_each(|(scene, view, id)| -> anyhow::Result<()> {
        let modified = |p: &Path| std::fs::metadata(p).and_then(|m| m.modified()).ok();
        // Kept only when strictly newer than its scene (a scene rewritten within
        // the same clock tick is written again).
        if let (Some(v), Some(s)) = (modified(view), modified(scene))
            && v > s
        {
            return Ok(());
        }
        let bytes = std::fs::read(scene)?;
        let text = format!(
            "graspforgeScene({},\"{}\");\n",
            serde_json::to_string(id)?,
            base64::encode(&bytes)
        );
        if let Some(parent) = view.parent() {
            std::fs::create_dir_all(parent)?;
        }
        write_atomically(view, text.as_bytes())
    })
}

/// Each done object's records, numbered as its file's lines are.
fn read_parts(out: &Path, objects: &[(String, String)]) -> Vec<ObjectPart> {
    let mut parts = Vec::new();
    for (id, s) in objects {
        let s = s.clone();
        let Some(records) = read_records(&out.join("objects").join(&s).join("grasps.jsonl")) else {
            continue;
        };
        parts.push(ObjectPart {
            id: id.clone(),
            dir: format!("objects/{s}/"),
            slug: s,
            records,
        });
    }
    parts
}

/// A grasps file's records, numbered as its lines are (a blank or unreadable one
/// keeps its number); None when it cannot be read.
fn read_records(path: &Path) -> Option<Vec<(usize, String, GraspRecord)>> {
    let text = std::fs::read_to_string(path).ok()?;
    Some(
        text.lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty())
            .filter_map(|(n, l)| GraspRecord::parse(l).ok().map(|r| (n + 1, l.to_string(), r)))
            .collect(),
    )
}

/// A record's rank (its line number when it has none).
fn rank_of(line_no: usize, r: &GraspRecord) -> usize {
    field(r, &["rank"]).map_or(line_no, |x| x as usize)
}

/// The measures the records have, with their quartiles; each one's histogram written
/// beside the page.
fn charts(dir: &Path, all: &[&GraspRecord]) -> anyhow::Result<Vec<(&'static Measure, [f64; 5])>> {
    // The measures there are, their quartiles and charts.
    let mut shown = Vec::new();
    for m in &MEASURES {
        let v: Vec<f64> = all.iter().filter_map(|r| (m.read)(r)).collect();
        let Some(q) = super::summary::quartiles(v.clone()) else {
            continue;
        };
        let title = format!("{} over {} grasps", m.name, v.len());
        let x_title = if m.unit.is_empty() {
            m.name.to_string()
        } else {
            format!("{} ({})", m.name, m.unit)
        };
        let c = chart(&Spec::Histogram {
            title: &title,
            x_title: &x_title,
            values: &v,
            bins: 20,
        });
        let mut png = Vec::new();
        c.png
            .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)?;
        write_atomically(&dir.join(format!("{}.png", m.stem)), &png)?;
        shown.push((m, q));
    }
    Ok(shown)
}

/// The summary: counts, failures, quartiles and the measures' charts.
fn summary_section(summary: &Summary, shown: &[(&Measure, [f64; 5])]) -> Markup {
    html! {
        h2 id="summary" { "Summary" }
        table {
            tr { th.l { "objects" } td { (summary.objects) } }
            tr { th.l { "made in this run" } td { (summary.synthesized) } }
            tr { th.l { "already done" } td { (summary.already_done) } }
            tr { th.l { "failed" } td { (summary.failed) } }
            tr { th.l { "grasps" } td { (summary.grasps) } }
            tr { th.l { "sound" } td { (summary.sound_grasps) } }
            tr { th.l { "in force closure" } td { (summary.force_closure_grasps) } }
            @if let Some(h) = summary.hold_grasps { tr { th.l { "hold in the physics test" } td { (h) } } }
        }
        @if !summary.failures.is_empty() {
            h3 { "Failures" }
            table {
                tr { th.l { "object" } th.l { "why" } }
                @for (id, why) in &summary.failures { tr { td.l { (id) } td.l { (why) } } }
            }
        }
        h3 { "Quartiles" }
        table {
            tr { th.l { "measure" } th { "min" } th { "25%" } th { "median" } th { "75%" } th { "max" } }
            @for (m, q) in shown {
                tr {
                    td.l { (m.name) @if !m.unit.is_empty() { " (" (m.unit) ")" } }
                    @for v in q { td { (number(Some(*v), 3)) } }
                }
            }
        }
        @for (m, _) in shown {
            figure {
                img src={ (m.stem) ".png" } alt={ "distribution of " (m.name) } width="480";
            }
        }
    }
}

/// One object's section: its contact sheet and a row per grasp.
fn object_section(p: &ObjectPart, quality: bool, exists: &dyn Fn(&str) -> bool) -> Markup {
    html! {
        h2 id=(p.slug) { (p.id) }
        p { (p.records.len()) " grasps; records in "
            a href={ "../" (p.dir) "grasps.jsonl" } { "grasps.jsonl" } }
        @let sheet = format!("{}thumbnails/contact-sheet.png", p.dir);
        @if exists(&sheet) {
            img.sheet src={ "../" (sheet) } alt={ "contact sheet of " (p.id) };
        }
        table {
            tr {
                th { "rank" } th { "grasp" } th { "M" } th { "distance (cm)" } th { "angle (rad)" }
                th { "penetration" } th { "contacts" } th { "groups" } th { "epsilon" } th { "force closure" }
                @if quality { th { "depth (mm)" } th { "volume (cm³)" } th { "sim (cm)" } th { "holds" } }
                th { "scene" } th { "3D" } th.l { "record" }
            }
            @for (line_no, line, r) in &p.records {
                @let rank = rank_of(*line_no, r);
                @let thumb = format!("{}thumbnails/grasp-{rank:02}.png", p.dir);
                @let scene = format!("{}scenes/grasp-{rank:02}.glb", p.dir);
                tr id={ (p.slug) "-" (rank) } {
                    td { (rank) }
                    td { @if exists(&thumb) { img.thumb src={ "../" (thumb) } alt={ "grasp " (rank) " of " (p.id) }; } }
                    td { (number(field(r, &["metric", "total"]), 2)) }
                    td { (number(field(r, &["metric", "distance"]), 2)) }
                    td { (number(field(r, &["metric", "angle"]), 2)) }
                    td { (number(field(r, &["metric", "penetration"]), 1)) }
                    td { (number(field(r, &["metric", "contacts"]), 0)) }
                    td { (number(field(r, &["metric", "contact_groups"]), 0)) }
                    td { (number(field(r, &["epsilon"]), 4)) }
                    td { (yes(flag(r, &["force_closure"]))) }
                    @if quality {
                        td { (number(field(r, &["quality", "penetration_depth_m"]).map(|m| 1000.0 * m), 2)) }
                        td { (number(field(r, &["quality", "penetration_volume_cm3"]), 3)) }
                        td { (number(mean_displacement(r).map(|m| 100.0 * m), 2)) }
                        td { (yes(flag(r, &["quality", "hold"]))) }
                    }
                    td { @if exists(&scene) { a href={ "../" (scene) } { "grasp-" (format!("{rank:02}")) ".glb" } } @else { "—" } }
                    td {
                        @if exists(&scene) {
                            div.view data-scene=(view_path(p, rank)) data-id={ (p.slug) "-" (rank) } {
                                div.stage { button.open type="button" { "3D" } }
                                button.play type="button" hidden { "play the closing" }
                            }
                        } @else { "—" }
                    }
                    td.l {
                        details {
                            summary { "line " (line_no) }
                            pre { (line) }
                        }
                    }
                }
            }
        }
    }
}
