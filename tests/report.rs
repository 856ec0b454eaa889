//! The library report (`report/index.html`) of a library of the six YCB objects:
//! every local link and image resolves, and headless Chromium (Debian's `chromium`,
//! installed by `.ci/install-deps`) renders it with every image loaded and every
//! grasp's 3D view drawn (WebGL, checked by the pixels of a screenshot of each), with
//! no console error and no network request (`tests/tools/report_views.js`, on
//! playwright-core); a `synth --report` page of a rigged hand plays its closings.
//! Fails, not skips, without Chromium or Node.js (or, like every GPU test, without an
//! adapter for the thumbnails).

use crate::common;
use common::{bin, shared, tempdir};

/// The `src` and `href` values of a page.
fn references(html: &str) -> Vec<String> {
    let mut out = Vec::new();
    for key in ["src=\"", "href=\""] {
        let mut rest = html;
        while let Some(i) = rest.find(key) {
            rest = &rest[i + key.len()..];
            let end = rest.find('"').expect("attributes are quoted");
            out.push(rest[..end].to_string());
            rest = &rest[end..];
        }
    }
    out
}

#[test]
fn the_report_of_the_ycb_library_renders_with_every_image() {
    // The thumbnails are rendered on the GPU adapter (lavapipe in CI).
    if common::gpu_tests_skipped() {
        return;
    }
    let out = tempdir("report");
    let o = bin()
        .arg("library")
        .arg(shared("meshes/ycb"))
        .arg("-o")
        .arg(&out)
        .args([
            "--grasps-per-object",
            "2",
            "--budget",
            "200",
            "--require",
            "sound",
            "--quality",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = out.join("report");
    let html = std::fs::read_to_string(report.join("index.html")).unwrap();
    // A section per object, with its contact sheet; the summary's charts.
    for object in [
        "banana.obj",
        "cracker_box.stl",
        "mustard_bottle.obj",
        "power_drill.glb",
        "scissors.obj",
        "tomato_soup_can.obj",
    ] {
        assert!(html.contains(&format!(">{object}</h2>")), "no section for {object}");
    }
    assert_eq!(html.matches("contact-sheet.png").count(), 6);
    for chart in ["metric.png", "penetration-volume.png", "sim-displacement.png"] {
        assert!(html.contains(&format!("src=\"{chart}\"")), "no {chart}");
    }
    // Every local reference is a file (the anchors are in the page).
    let refs = references(&html);
    assert!(refs.iter().filter(|r| r.ends_with(".glb")).count() >= 6);
    for r in &refs {
        if let Some(anchor) = r.strip_prefix('#') {
            assert!(html.contains(&format!("id=\"{anchor}\"")), "no anchor {r}");
        } else {
            assert!(report.join(r).is_file(), "{r} is not there");
        }
    }
    // Chromium loads it: a copy with a script that counts the images loaded.
    let check = report.join("check.html");
    let counter = "<script>window.addEventListener('load',function(){var i=document.images,ok=0;\
        for(var k=0;k<i.length;k++){if(i[k].complete&&i[k].naturalWidth>0)ok++;}\
        document.title='images '+ok+' of '+i.length;});</script></head>";
    std::fs::write(&check, html.replacen("</head>", counter, 1)).unwrap();
    let profile = tempdir("chromium-profile");
    let page = std::process::Command::new("chromium")
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--virtual-time-budget=10000",
            "--dump-dom",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .arg(format!("file://{}", check.canonicalize().unwrap().display()))
        .output()
        .unwrap_or_else(|e| panic!("headless Chromium is needed (.ci/install-deps installs it): {e}"));
    let dom = String::from_utf8_lossy(&page.stdout);
    let images = html.matches("<img").count();
    assert!(
        dom.contains(&format!("<title>images {images} of {images}</title>")),
        "not every one of {images} images loaded: {}",
        dom.lines().find(|l| l.contains("<title>")).unwrap_or("no title")
    );
    // Every grasp's 3D view, scrolled to, shows its scene from disk, nothing fetched.
    let views = html.matches("<div class=\"view\"").count();
    assert_eq!(views, html.matches("<tr id=").count(), "a view per grasp");
    let r = views_in_chromium(&report.join("index.html"), &out.join("shots"), false);
    assert_views_drawn(&r, views);
}

/// Runs tests/tools/report_views.js on a report page: every 3D view scrolled to,
/// shown and screenshotted; its result.
fn views_in_chromium(page: &std::path::Path, shots: &std::path::Path, play: bool) -> serde_json::Value {
    std::fs::create_dir_all(shots).unwrap();
    let mut c = std::process::Command::new("node");
    c.arg("tests/tools/report_views.js").arg(page).arg(shots);
    if play {
        c.arg("--play");
    }
    let o = c
        .output()
        .unwrap_or_else(|e| panic!("node is needed (.ci/install-deps installs it and playwright-core): {e}"));
    common::result_line("report_views.js", &o)
}

/// The share of a screenshot's pixels that differ from the view's blank background
/// (#f4f4f4) by more than 40 in a channel: what the WebGL canvas drew.
fn drawn_share(png: &str) -> f64 {
    let img = image::open(png).unwrap().to_rgb8();
    let drawn = img
        .pixels()
        .filter(|p| p.0.iter().any(|&c| (c as i32 - 244).abs() > 40))
        .count();
    drawn as f64 / (img.width() * img.height()) as f64
}

/// Every view of a page shown and drawn, with no console error and no request
/// beyond files, blobs and data.
fn assert_views_drawn(r: &serde_json::Value, count: usize) {
    assert!(r.get("fatal").is_none(), "{r}");
    assert_eq!(r["errors"], serde_json::json!([]), "console errors: {r}");
    assert_eq!(r["network"], serde_json::json!([]), "network requests: {r}");
    let views = r["views"].as_array().unwrap();
    assert_eq!(views.len(), count, "{r}");
    for v in views {
        assert_eq!(v["state"], "shown", "{v}");
        for key in ["file", "played"] {
            if let Some(f) = v[key].as_str() {
                let share = drawn_share(f);
                assert!(
                    share > 0.03,
                    "{} {key}: only {:.1}% of it drawn",
                    v["id"],
                    100.0 * share
                );
            }
        }
    }
}

#[test]
fn a_synth_report_shows_each_grasp_in_3d_and_plays_a_rigs_closing() {
    // A rigged hand's scenes carry the closing: the report plays it.
    let dir = tempdir("synth-report");
    let shapes = common::household_shapes(&dir.join("shapes"));
    let out = dir.join("out");
    let o = bin()
        .arg("synth")
        .arg(shapes.join("mug.obj"))
        .args(["--grasps", "2", "--no-thumbnails", "--report", "--hand"])
        .arg(shared("hands/webxr-generic-hand/right.glb"))
        .arg("-o")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let html = std::fs::read_to_string(out.join("report/index.html")).unwrap();
    assert_eq!(html.matches("<div class=\"view\"").count(), 2);
    for r in references(&html) {
        assert!(out.join("report").join(&r).is_file(), "{r} is not there");
    }
    let r = views_in_chromium(&out.join("report/index.html"), &dir.join("shots"), true);
    assert_views_drawn(&r, 2);
    for v in r["views"].as_array().unwrap() {
        assert_eq!(v["closing"], true, "a rig's scene has its closing to play: {v}");
    }
}
