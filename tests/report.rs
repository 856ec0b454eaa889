//! The library report (`report/index.html`) of a library of the six YCB objects:
//! every local link and image resolves, and headless Chromium (Debian's `chromium`,
//! installed by `.ci/install-deps`) renders it with every image loaded. Fails, not
//! skips, without Chromium (or, like every GPU test, without an adapter for the
//! thumbnails).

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
}
