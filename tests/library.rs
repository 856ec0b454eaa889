//! `graspforge library` and `merge`, the real binary: a folder with a bad mesh, shards,
//! kill -9 and resume, NumPy export.

use crate::common;
use common::{bin, shared, tempdir};

use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// A folder with three shared meshes and one that cannot be read.
fn input(name: &str) -> PathBuf {
    let d = tempdir(&format!("input-{name}"));
    for m in ["ycb/banana.obj", "ycb/tomato_soup_can.obj", "stanford/bunny_1000.ply"] {
        std::fs::copy(
            shared(&format!("meshes/{m}")),
            d.join(Path::new(m).file_name().unwrap()),
        )
        .unwrap();
    }
    std::fs::create_dir_all(d.join("more")).unwrap();
    std::fs::copy(shared("meshes/ycb/cracker_box.stl"), d.join("more/cracker_box.stl")).unwrap();
    std::fs::write(
        d.join("broken.ply"),
        "ply\nformat ascii 1.0\nelement vertex 3\nend_header\n0 0\n",
    )
    .unwrap();
    d
}

/// `library INPUT -o OUT` with the tests' settings: 3 grasps per object at a small
/// budget, and only soundness asked for (the library's workings are tested here, not
/// force closure), so that every object gives its 3.
fn library_command(input: &Path, out: &Path) -> std::process::Command {
    let mut c = bin();
    c.arg("library").arg(input).arg("-o").arg(out).args([
        "--grasps-per-object",
        "3",
        "--budget",
        "200",
        "--backend",
        "cpu",
        "--require",
        "sound",
    ]);
    c
}

fn library(input: &Path, out: &Path, extra: &[&str]) -> std::process::Output {
    library_command(input, out).arg("--json").args(extra).output().unwrap()
}

#[test]
fn a_folder_becomes_a_library_and_a_bad_mesh_is_skipped() {
    let (inp, out) = (input("whole"), tempdir("whole"));
    let o = library(&inp, &out, &[]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        (s["objects"].as_u64(), s["synthesized"].as_u64(), s["failed"].as_u64()),
        (Some(5), Some(4), Some(1))
    );
    assert_eq!(s["grasps"], 12);
    // As the records say: every one sound (--require sound), some in force closure.
    assert_eq!(s["sound_grasps"], 12);
    let closed = s["force_closure_grasps"].as_u64().unwrap();
    assert!((1..=12).contains(&closed), "{s}");
    assert!(String::from_utf8_lossy(&o.stderr).contains("broken.ply: skipped"));
    // The thumbnails of every object on one device.
    if !common::gpu_tests_skipped() {
        assert_eq!(s["gpu_devices_opened"], 1, "{s}");
    }
    let failures = std::fs::read_to_string(out.join("failures.jsonl")).unwrap();
    assert!(
        failures.contains("broken.ply") && failures.contains("PLY"),
        "{failures}"
    );
    // library.jsonl holds every record; the .npy arrays have matching shapes.
    assert_eq!(common::line_count(&out.join("library.jsonl")), 12);
    for (name, shape) in [
        ("postures.npy", "(12, 45)"),
        ("wrists.npy", "(12, 6)"),
        ("metrics.npy", "(12, 16)"),
    ] {
        let bytes = std::fs::read(out.join(name)).unwrap();
        assert_eq!(&bytes[..8], b"\x93NUMPY\x01\x00");
        let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
        assert_eq!((10 + header_len) % 64, 0);
        let header = std::str::from_utf8(&bytes[10..10 + header_len]).unwrap();
        assert!(header.contains(shape) && header.contains("'<f4'"), "{header}");
        let cols: usize = shape
            .trim_matches(|c| c == '(' || c == ')')
            .split(", ")
            .map(|v| v.parse::<usize>().unwrap())
            .product();
        assert_eq!(bytes.len(), 10 + header_len + 4 * cols);
    }
    // Running again without --resume is refused; with it nothing is redone.
    let again = library(&inp, &out, &[]);
    assert_eq!(again.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&again.stderr).contains("--resume"));
    let resumed = library(&inp, &out, &["--resume"]);
    let s: serde_json::Value = serde_json::from_slice(&resumed.stdout).unwrap();
    assert_eq!(
        (s["already_done"].as_u64(), s["synthesized"].as_u64()),
        (Some(4), Some(0))
    );
}

/// Evaluators (the proxy's, the object's) and thumbnails of every object on the GPU:
/// one device for the whole run.
#[test]
fn one_gpu_device_serves_every_object() {
    if common::gpu_tests_skipped() {
        return;
    }
    let inp = tempdir("input-one-device");
    for m in ["ycb/banana.obj", "stanford/bunny_1000.ply"] {
        std::fs::copy(
            shared(&format!("meshes/{m}")),
            inp.join(Path::new(m).file_name().unwrap()),
        )
        .unwrap();
    }
    let out = tempdir("one-device");
    let o = bin()
        .arg("library")
        .arg(&inp)
        .arg("-o")
        .arg(&out)
        .args([
            "--grasps-per-object",
            "1",
            "--budget",
            "60",
            "--backend",
            "gpu",
            "--require",
            "sound",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        (s["synthesized"].as_u64(), s["gpu_devices_opened"].as_u64()),
        (Some(2), Some(1)),
        "{s}"
    );
}

#[test]
fn with_quality_the_summary_and_the_arrays_carry_the_measures() {
    let (inp, out) = (input("quality"), tempdir("quality-out"));
    let o = library(&inp, &out, &["--quality", "--no-scenes", "--no-thumbnails"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let q = &s["quality"];
    assert_eq!(q["grasps"], 12, "{s}");
    assert_eq!(q["contact_ratio"], 1.0);
    let holds = s["hold_grasps"].as_u64().unwrap();
    assert!((q["hold"].as_f64().unwrap() - holds as f64 / 12.0).abs() < 1e-9);
    assert!(q["penetration_volume_cm3"]["median"].as_f64().is_some() && q["diversity"]["entropy"].as_f64().is_some());
    // Per object too: every object's grasps, adding up to the library's.
    let per = s["quality_by_object"].as_object().unwrap();
    let made = s["objects"].as_u64().unwrap() - s["failed"].as_u64().unwrap();
    assert_eq!(per.len() as u64, made, "{s}");
    let counted: u64 = per.values().map(|o| o["grasps"].as_u64().unwrap()).sum();
    assert_eq!(counted, 12);
    let held: f64 = per
        .values()
        .map(|o| o["hold"].as_f64().unwrap() * o["grasps"].as_f64().unwrap())
        .sum();
    assert!((held - holds as f64).abs() < 1e-9);
    // metrics.npy's last column is hold, 1 or 0, as the records say.
    let bytes = std::fs::read(out.join("metrics.npy")).unwrap();
    let header_len = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let values: Vec<f32> = bytes[10 + header_len..]
        .chunks(4)
        .map(|b| f32::from_le_bytes(b.try_into().unwrap()))
        .collect();
    let hold_column: Vec<f32> = values.chunks(16).map(|row| row[15]).collect();
    assert_eq!(hold_column.iter().filter(|&&h| h == 1.0).count() as u64, holds);
    assert!(hold_column.iter().all(|&h| h == 0.0 || h == 1.0));
}

#[test]
fn shards_cover_every_object_once_and_merge_into_the_same_library() {
    let inp = input("shards");
    let whole = tempdir("reference");
    assert!(library(&inp, &whole, &[]).status.success());
    let shards: Vec<PathBuf> = (0..3).map(|i| tempdir(&format!("shard{i}"))).collect();
    let mut objects = 0;
    for (i, s) in shards.iter().enumerate() {
        let o = library(&inp, s, &["--shard", &format!("{i}/3")]);
        assert!(o.status.success());
        let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
        objects += v["objects"].as_u64().unwrap();
    }
    assert_eq!(objects, 5, "every object in exactly one shard");
    let merged = tempdir("merged");
    let o = bin()
        .arg("merge")
        .args(&shards)
        .arg("-o")
        .arg(&merged)
        .arg("--json")
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let count = |p: &Path| common::line_count(&p.join("library.jsonl"));
    assert_eq!(count(&merged), count(&whole));
    // The same objects' records, byte for byte: seeds follow the object, not the shard.
    let sorted = |p: &Path| {
        let mut l: Vec<String> = std::fs::read_to_string(p.join("library.jsonl"))
            .unwrap()
            .lines()
            .map(String::from)
            .collect();
        l.sort();
        l
    };
    assert_eq!(sorted(&merged), sorted(&whole));
    // Scenes and thumbnails come along with the records.
    for d in std::fs::read_dir(merged.join("objects")).unwrap() {
        let d = d.unwrap().path();
        assert!(d.join("scenes/grasp-01.glb").is_file(), "{}", d.display());
        assert!(d.join("thumbnails/contact-sheet.png").is_file(), "{}", d.display());
    }
    assert!(
        bin()
            .args(["library", "x", "-o", "y", "--shard", "3/3"])
            .output()
            .unwrap()
            .status
            .code()
            == Some(2)
    );
}

#[test]
fn kill_nine_then_resume_loses_and_duplicates_nothing() {
    let inp = input("kill");
    let reference = tempdir("uninterrupted");
    assert!(library(&inp, &reference, &[]).status.success());
    let out = tempdir("killed");
    let mut child = library_command(&inp, &out).spawn().unwrap();
    // Kill it as soon as the first object is committed.
    let start = Instant::now();
    loop {
        let done = std::fs::read_dir(out.join("objects"))
            .map(|d| {
                d.filter_map(|e| e.ok())
                    .filter(|e| e.path().join("done.json").exists())
                    .count()
            })
            .unwrap_or(0);
        if done >= 1 || start.elapsed() > Duration::from_secs(60) {
            break;
        }
        std::thread::sleep(Duration::from_millis(5));
    }
    // SIGKILL on Unix: no chance to clean up.
    child.kill().unwrap();
    let _ = child.wait();
    let done_at_kill = std::fs::read_dir(out.join("objects"))
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.path().join("done.json").exists())
        .count();
    assert!(
        (1..4).contains(&done_at_kill),
        "the kill should land mid-run: {done_at_kill} of 4 objects done"
    );
    let o = library(&inp, &out, &["--resume"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        std::fs::read(out.join("library.jsonl")).unwrap(),
        std::fs::read(reference.join("library.jsonl")).unwrap(),
        "the resumed library differs from the uninterrupted one"
    );
}

/// A folder with a symbolic link loop and a path holding '#', an object whose output
/// cannot be written, and a resume with other settings.
#[test]
fn a_library_survives_loops_unwritable_outputs_and_refuses_a_changed_resume() {
    let inp = tempdir("survive-input");
    std::fs::create_dir_all(inp.join("set#1")).unwrap();
    std::fs::copy(shared("meshes/ycb/banana.obj"), inp.join("set#1/banana.obj")).unwrap();
    std::fs::copy(shared("meshes/stanford/bunny_1000.ply"), inp.join("bunny_1000.ply")).unwrap();
    std::os::unix::fs::symlink(&inp, inp.join("set#1/loop")).unwrap();
    // The loop is walked once: two objects, not a walk without end.
    let first = tempdir("survive-first");
    let o = library(&inp, &first, &["--no-thumbnails"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        (v["objects"].as_u64(), v["synthesized"].as_u64()),
        (Some(2), Some(2)),
        "{v}"
    );
    // An object whose scenes folder cannot be made fails alone, logged.
    let slugs: Vec<String> = std::fs::read_dir(first.join("objects"))
        .unwrap()
        .map(|d| d.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let banana = slugs.iter().find(|s| s.contains("banana")).unwrap();
    let out = tempdir("survive-out");
    std::fs::create_dir_all(out.join("objects").join(banana)).unwrap();
    std::fs::write(
        out.join("objects").join(banana).join("scenes"),
        "a file where a folder goes",
    )
    .unwrap();
    let o = library(&inp, &out, &["--no-thumbnails"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        (v["synthesized"].as_u64(), v["failed"].as_u64()),
        (Some(1), Some(1)),
        "{v}"
    );
    let failures = std::fs::read_to_string(out.join("failures.jsonl")).unwrap();
    assert!(
        failures.contains("set#1/banana.obj") && failures.contains("scenes"),
        "{failures}"
    );
    assert_eq!(common::line_count(&out.join("library.jsonl")), 3);
    // A manifest path may hold '#'; a comment starts after a space.
    let manifest = inp.join("objects.txt");
    std::fs::write(&manifest, "# the banana\nset#1/banana.obj units=m # metres\n").unwrap();
    let m = tempdir("survive-manifest");
    let o = library(&manifest, &m, &["--no-scenes", "--no-thumbnails"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    // --resume with another seed is refused, naming it; with the same settings it
    // goes on.
    let o = library(&inp, &first, &["--no-thumbnails", "--resume", "--seed", "12345"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("seed = ") && err.contains("asks for 12345"), "{err}");
    assert!(library(&inp, &first, &["--no-thumbnails", "--resume"]).status.success());
}

/// The acceptance's folder in one run: a corrupt mesh, a mesh whose proxy simplifies
/// to nothing, a symbolic link loop and an object whose output folder cannot be
/// written. The run finishes, logs each failure and writes everything else.
#[test]
fn one_run_over_every_kind_of_failure_finishes() {
    let inp = tempdir("every-failure");
    std::fs::copy(shared("meshes/ycb/banana.obj"), inp.join("banana.obj")).unwrap();
    std::fs::write(
        inp.join("broken.ply"),
        "ply\nformat ascii 1.0\nelement vertex 3\nend_header\n0 0\n",
    )
    .unwrap();
    // Single triangles are not simplified (a proxy is only made of larger meshes).
    for name in ["tri_a.obj", "tri_b.obj"] {
        std::fs::write(inp.join(name), "v 0 0 0\nv 0.05 0 0\nv 0 0.05 0\nf 1 2 3\n").unwrap();
    }
    std::os::unix::fs::symlink(&inp, inp.join("loop")).unwrap();
    // Learn the slugs, then put a file where tri_b's output folder goes.
    let probe = tempdir("every-failure-probe");
    library(
        &inp,
        &probe,
        &["--no-thumbnails", "--no-scenes", "--proxy-triangles", "1"],
    );
    let slug = std::fs::read_dir(probe.join("objects"))
        .unwrap()
        .map(|d| d.unwrap().file_name().to_string_lossy().into_owned())
        .find(|s| s.contains("tri_b"))
        .unwrap();
    let out = tempdir("every-failure-out");
    std::fs::create_dir_all(out.join("objects")).unwrap();
    std::fs::write(out.join("objects").join(&slug), "not a folder").unwrap();
    let o = library(&inp, &out, &["--no-thumbnails", "--proxy-triangles", "1"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(
        (v["objects"].as_u64(), v["synthesized"].as_u64(), v["failed"].as_u64()),
        (Some(4), Some(1), Some(3)),
        "{v}"
    );
    let failures = std::fs::read_to_string(out.join("failures.jsonl")).unwrap();
    for (object, why) in [
        ("banana.obj", "too few to stand for it"),
        ("broken.ply", "PLY"),
        ("tri_b.obj", "cannot"),
    ] {
        assert!(
            failures.lines().any(|l| l.contains(object) && l.contains(why)),
            "{object}: {failures}"
        );
    }
    assert!(!err.contains("panicked"), "{err}");
    let done = std::fs::read_dir(out.join("objects"))
        .unwrap()
        .filter(|d| d.as_ref().unwrap().path().join("done.json").is_file())
        .count();
    // The summary and the library's files are written too.
    assert!(out.join("summary.json").is_file() && out.join("library.jsonl").is_file());
    assert_eq!(done, 1, "tri_a is written");
}

/// The count asked for: an object that gets fewer grasps than asked (here: force
/// closure asked of a search of 5 evaluations a run) is named with its count, in the
/// summary and on screen, and every object the summary does not name has them all.
#[test]
fn every_shortfall_is_named_in_the_summary_and_on_screen() {
    let dir = tempdir("shortfall");
    let out = dir.join("lib");
    let o = bin()
        .arg("library")
        .arg(shared("meshes/ycb"))
        .arg("-o")
        .arg(&out)
        .args(["--grasps-per-object", "4", "--budget", "5", "--backend", "cpu"])
        .args(["--require", "force-closure", "--no-scenes", "--no-thumbnails"])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let (stdout, stderr) = (String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["asked"], 4 * 6);
    let shortfalls = summary["shortfalls"].as_array().unwrap();
    assert!(
        !shortfalls.is_empty(),
        "a 5-evaluation search finds every grasp: {summary}"
    );
    let mut named = std::collections::BTreeMap::new();
    for f in shortfalls {
        let id = f["object"].as_str().unwrap();
        named.insert(id.to_string(), f["made"].as_u64().unwrap());
        assert_eq!(f["asked"], 4);
        assert!(f["made"].as_u64().unwrap() < 4 && f["rounds"].as_u64().unwrap() >= 1);
        assert!(
            stdout.contains(&format!("short: {id}: {} of 4 grasps after", f["made"])),
            "{stdout}"
        );
        assert!(
            stderr.contains(&format!("note: {id}: {} of 4 grasps", f["made"])),
            "{stderr}"
        );
    }
    let mut total = 0;
    for entry in std::fs::read_dir(out.join("objects")).unwrap() {
        let d = entry.unwrap().path();
        let done: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(d.join("done.json")).unwrap()).unwrap();
        let made = common::line_count(&d.join("grasps.jsonl")) as u64;
        total += made;
        assert_eq!(done["grasps"].as_u64(), Some(made));
        match named.get(done["id"].as_str().unwrap()) {
            Some(&m) => assert_eq!(m, made),
            None => assert_eq!(made, 4, "{} has {made} of 4 and is not named", done["id"]),
        }
    }
    assert_eq!(summary["grasps"].as_u64(), Some(total));
}
