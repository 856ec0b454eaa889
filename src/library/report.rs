//! `report/index.html`: a library to look through in a browser, static and
//! self-contained (no script, nothing fetched), built with maud (markup checked at
//! compile time, every value escaped):
//!
//! - the summary: objects, grasps, failures with their reasons, the quartiles of M and
//!   of the quality measures, and charts of their distributions (`report/*.png`);
//! - a section per object: its contact sheet and a table of its grasps (thumbnail, M
//!   and its components, epsilon, the quality measures when measured), each with its
//!   scene (`.glb`) and its record line.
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
img.thumb{width:96px;height:96px}figure{display:inline-block;margin:.5em}pre{white-space:pre-wrap;\
word-break:break-all;font-size:.8em;text-align:left;max-width:40em}nav a{margin-right:1em}";

/// One object's part of the report.
struct ObjectPart {
    id: String,
    slug: String,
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
    let page: Markup = html! {
        (DOCTYPE)
        html lang="en" {
            head {
                meta charset="utf-8";
                title { "graspforge library report" }
                style { (PreEscaped(CSS)) }
            }
            body {
                h1 { "graspforge library report" }
                nav {
                    a href="#summary" { "Summary" }
                    @for p in &parts { a href={ "#" (p.slug) } { (p.id) } }
                }
                (summary_section(summary, &shown))
                @for p in &parts {
                    (object_section(p, quality, &exists))
                }
            }
        }
    };
    write_atomically(&dir.join("index.html"), page.into_string().as_bytes())
}

/// Each done object's records, numbered as its file's lines are.
fn read_parts(out: &Path, objects: &[(String, String)]) -> Vec<ObjectPart> {
    let mut parts = Vec::new();
    for (id, s) in objects {
        let s = s.clone();
        let path = out.join("objects").join(&s).join("grasps.jsonl");
        let Ok(text) = std::fs::read_to_string(&path) else {
            continue;
        };
        // Numbered as the file's lines are (a blank or unreadable one keeps its number).
        let records = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty())
            .filter_map(|(n, l)| GraspRecord::parse(l).ok().map(|r| (n + 1, l.to_string(), r)))
            .collect();
        parts.push(ObjectPart {
            id: id.clone(),
            slug: s,
            records,
        });
    }
    parts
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
            a href={ "../objects/" (p.slug) "/grasps.jsonl" } { "grasps.jsonl" } }
        @let sheet = format!("objects/{}/thumbnails/contact-sheet.png", p.slug);
        @if exists(&sheet) {
            img.sheet src={ "../" (sheet) } alt={ "contact sheet of " (p.id) };
        }
        table {
            tr {
                th { "rank" } th { "grasp" } th { "M" } th { "distance (cm)" } th { "angle (rad)" }
                th { "penetration" } th { "contacts" } th { "groups" } th { "epsilon" } th { "force closure" }
                @if quality { th { "depth (mm)" } th { "volume (cm³)" } th { "sim (cm)" } th { "holds" } }
                th { "scene" } th.l { "record" }
            }
            @for (line_no, line, r) in &p.records {
                @let rank = field(r, &["rank"]).map_or(*line_no, |x| x as usize);
                @let thumb = format!("objects/{}/thumbnails/grasp-{rank:02}.png", p.slug);
                @let scene = format!("objects/{}/scenes/grasp-{rank:02}.glb", p.slug);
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
