//! `graspforge synth`, the real binary.

use crate::common;
use common::{bin, shared, synth_command, tempdir};

use std::path::Path;

use glam::Vec3;
use graspforge::hand::Hand;
use graspforge::metric::epsilon::STABLE_EPSILON;
use graspforge::optimize::synth::MIN_CHOICE;
use serde_json::Value;

fn synth(args: &[&str], out: &Path) -> Vec<Value> {
    let o = bin().arg("synth").args(args).arg("-o").arg(out).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::read_to_string(out.join("grasps.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

#[test]
fn synth_on_the_demo_is_deterministic_and_sound() {
    let (a, b) = (tempdir("det-a"), tempdir("det-b"));
    let args = ["--grasps", "6", "--budget", "600", "--seed", "7", "--backend", "cpu"];
    let ra = synth(&args, &a);
    synth(&args, &b);
    assert_eq!(
        std::fs::read(a.join("grasps.jsonl")).unwrap(),
        std::fs::read(b.join("grasps.jsonl")).unwrap()
    );
    assert_eq!(ra.len(), 6);
    let mut last = f64::NEG_INFINITY;
    let mut seen_unstable = false;
    for r in &ra {
        let m = &r["metric"];
        // Sound: nothing deeper than the allowance, 3 contacts from 2 groups, natural.
        assert_eq!(r["sound"], true);
        assert_eq!((m["penetrating"].as_u64(), m["colliding"].as_u64()), (Some(0), Some(0)));
        assert!(m["hand_penetration_m"].as_f64().unwrap() <= r["penetration_allowance_m"].as_f64().unwrap());
        assert!(m["contacts"].as_u64().unwrap() >= 3);
        assert!(m["contact_groups"].as_u64().unwrap() >= 2);
        assert_eq!(m["feasibility"], 0.0);
        assert!(m["log_density"].as_f64().unwrap().is_finite());
        assert!(r["closed_log_density"].as_f64().unwrap().is_finite());
        assert!(r["closing"]["touching"].as_u64().unwrap() >= 1);
        for key in [
            "object",
            "grasp_type",
            "intrinsic",
            "optimizer",
            "seed",
            "evaluations",
            "scored_by",
            "closing",
            "penetration_allowance_m",
            "program_version",
            "schema_version",
        ] {
            assert!(!r[key].is_null(), "{key}");
        }
        assert_eq!(r["object"]["sha256"].as_str().unwrap().len(), 64);
        assert!(r["evaluations"].as_u64().unwrap() <= 600);
        // Ranked by M within each class: the stable grasps (all but at most one here)
        // first, then the others.
        let stable = r["epsilon"].as_f64().unwrap() >= STABLE_EPSILON;
        if !stable && !seen_unstable {
            seen_unstable = true;
            last = f64::NEG_INFINITY;
        }
        assert!(!(stable && seen_unstable), "a stable grasp after an unstable one");
        let total = m["total"].as_f64().unwrap();
        assert!(total >= last);
        last = total;
    }
    let stable = ra
        .iter()
        .filter(|r| r["epsilon"].as_f64().unwrap() >= STABLE_EPSILON)
        .count();
    assert!(stable >= 5, "{stable} of 6 stable");
    // Another seed, other grasps; and the records are what eval reads.
    let c = tempdir("det-c");
    synth(
        &["--grasps", "6", "--budget", "300", "--seed", "8", "--backend", "cpu"],
        &c,
    );
    assert_ne!(
        std::fs::read(a.join("grasps.jsonl")).unwrap(),
        std::fs::read(c.join("grasps.jsonl")).unwrap()
    );
    let out = bin()
        .args(["eval", "--json", "--backend", "cpu", "--grasps"])
        .arg(a.join("grasps.jsonl"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let lines = String::from_utf8(out.stdout).unwrap();
    assert_eq!(lines.lines().count(), ra.len(), "eval answers every record");
    for (line, r) in lines.lines().zip(&ra) {
        let v: Value = serde_json::from_str(line).unwrap();
        let (x, y) = (
            v["metric"]["total"].as_f64().unwrap(),
            r["metric"]["total"].as_f64().unwrap(),
        );
        // eval has no grasp space: the same M less the (zero) feasibility term.
        assert!((x - y).abs() <= 1e-4 * y.max(1.0), "{x} vs {y}");
    }
}

/// A request for fewer grasps than `MIN_CHOICE` is chosen from at least that many in
/// force closure, the stable ones (epsilon at least `STABLE_EPSILON`) first, then the
/// others, each by M: on the demo bottle a small request is stable but for at most one
/// grasp, its stable ones first, and a larger request ranks its stable grasps before
/// the others.
#[test]
fn the_stable_grasps_lead() {
    let small = synth(
        &["--grasps", "6", "--seed", "7", "--backend", "cpu", "--no-thumbnails"],
        &tempdir("stable-small"),
    );
    assert_eq!(small.len(), 6);
    // All but at most one stable (on this seed five of the six are), the stable first.
    let stable: Vec<bool> = small
        .iter()
        .map(|r| r["epsilon"].as_f64().unwrap() >= STABLE_EPSILON)
        .collect();
    assert!(stable.iter().filter(|&&s| s).count() >= 5, "{stable:?}");
    assert!(stable.windows(2).all(|w| w[0] || !w[1]), "{stable:?}");
    let large = synth(
        &["--grasps", "40", "--seed", "7", "--backend", "cpu", "--no-thumbnails"],
        &tempdir("stable-large"),
    );
    let stable: Vec<bool> = large
        .iter()
        .map(|r| r["epsilon"].as_f64().unwrap() >= STABLE_EPSILON)
        .collect();
    assert!(stable[0], "the best grasp is stable");
    let first_unstable = stable.iter().position(|s| !s).unwrap_or(stable.len());
    assert!(first_unstable < stable.len(), "some of 40 are not stable here");
    assert!(stable[first_unstable..].iter().all(|s| !s), "{stable:?}");
    for class in [&large[..first_unstable], &large[first_unstable..]] {
        for pair in class.windows(2) {
            assert!(pair[0]["metric"]["total"].as_f64() <= pair[1]["metric"]["total"].as_f64());
        }
    }
}

/// The requirement when none is given: a request of fewer than `MIN_CHOICE` grasps
/// keeps only grasps that hold in the physics test (`--require hold`), a larger one
/// those in force closure (the search's full speed, no physics).
#[test]
fn a_small_request_holds_by_default_and_a_large_one_is_in_force_closure() {
    let small = synth(
        &["--grasps", "3", "--seed", "3", "--backend", "cpu", "--no-thumbnails"],
        &tempdir("default-small"),
    );
    assert_eq!(small.len(), 3);
    assert!(
        small.iter().all(|r| r["hold"] == true),
        "{:?}",
        small.iter().map(|r| &r["hold"]).collect::<Vec<_>>()
    );
    let large = synth(
        &[
            "--grasps",
            &MIN_CHOICE.to_string(),
            "--seed",
            "3",
            "--backend",
            "cpu",
            "--no-thumbnails",
            "--no-scenes",
        ],
        &tempdir("default-large"),
    );
    assert!(large.iter().all(|r| r["hold"].is_null() && r["force_closure"] == true));
    // Asked for, the requirement is what was asked.
    let asked = synth(
        &[
            "--grasps",
            "3",
            "--seed",
            "3",
            "--backend",
            "cpu",
            "--no-thumbnails",
            "--require",
            "force-closure",
        ],
        &tempdir("default-asked"),
    );
    assert!(asked.iter().all(|r| r["hold"].is_null()));
}

/// `--runs-per-grasp`: that many runs per grasp asked for, in the same batches (each
/// that many times larger), the best distinct optima closed; the grasps sound.
#[test]
fn several_runs_per_grasp_fill_larger_batches() {
    let run = |per: &str| {
        let dir = tempdir(&format!("per-{per}"));
        let o = bin()
            .args([
                "synth",
                // MIN_CHOICE: a smaller request would search more rounds for choice.
                "--grasps",
                "32",
                "--budget",
                "120",
                "--backend",
                "cpu",
                "--require",
                "sound",
            ])
            .args([
                "--runs-per-grasp",
                per,
                "--no-thumbnails",
                "--no-scenes",
                "--json",
                "-o",
            ])
            .arg(&dir)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v: Value = serde_json::from_slice(&o.stdout).unwrap();
        let records: Vec<Value> = std::fs::read_to_string(dir.join("grasps.jsonl"))
            .unwrap()
            .lines()
            .map(|l| serde_json::from_str(l).unwrap())
            .collect();
        (v, records)
    };
    let (one, _) = run("1");
    let (three, records) = run("3");
    assert!(three["runs"].as_u64().unwrap() >= 12, "{three}");
    let per_call = |v: &Value| v["candidates_per_call"].as_f64().unwrap();
    // Three runs a grasp fill batches three times larger; one run a grasp may take a
    // second round of twice as many runs, which halves the gap at worst.
    assert!(
        per_call(&three) >= 1.9 * per_call(&one),
        "{} vs {}",
        per_call(&three),
        per_call(&one)
    );
    assert_eq!(records.len(), 32);
    assert!(records.iter().all(|r| r["sound"] == true));
    let o = bin().args(["synth", "--runs-per-grasp", "0"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
}

/// `synth --backend gpu` (lavapipe in CI): the grasps are sound, and the CPU's
/// re-evaluation of the records gives their metrics.
#[test]
fn synth_on_the_gpu_is_sound_and_the_cpu_agrees() {
    if common::gpu_tests_skipped() {
        return;
    }
    let dir = tempdir("gpu-synth");
    let mesh = shared("meshes/stanford/bunny_3851.ply");
    let args = [
        mesh.to_str().unwrap(),
        "--grasps",
        "4",
        "--budget",
        "200",
        "--backend",
        "gpu",
        "--require",
        "sound",
        "--no-thumbnails",
        "--no-scenes",
    ];
    let records = synth(&args, &dir);
    assert_eq!(records.len(), 4);
    let out = bin()
        .args(["eval", "--json", "--backend", "cpu", "--grasps"])
        .arg(dir.join("grasps.jsonl"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let lines = String::from_utf8(out.stdout).unwrap();
    for (line, r) in lines.lines().zip(&records) {
        assert_eq!(r["sound"], true);
        assert!(
            r["scored_by"].as_str().unwrap().starts_with("gpu: "),
            "{}",
            r["scored_by"]
        );
        let v: Value = serde_json::from_str(line).unwrap();
        for key in ["total", "distance", "angle", "hand_penetration_m"] {
            let (x, y) = (v["metric"][key].as_f64().unwrap(), r["metric"][key].as_f64().unwrap());
            assert!((x - y).abs() <= 1e-4 * y.abs().max(1.0), "{key}: CPU {x}, GPU {y}");
        }
        for key in ["penetrating", "colliding", "contacts", "contact_groups"] {
            assert_eq!(v["metric"][key], r["metric"][key], "{key}");
        }
    }
}

#[test]
fn with_an_area_of_interest_every_contact_lies_inside_it() {
    let dir = tempdir("aoi");
    // The bottle's neck: a 4 cm sphere around (0, 0, 0.17).
    let records = synth(
        &[
            "--grasps",
            "4",
            "--budget",
            "400",
            "--aoi",
            "0,0,0.17,0.04",
            "--backend",
            "cpu",
            // Few grasps of the neck are in force closure at this budget.
            "--require",
            "sound",
        ],
        &dir,
    );
    assert!(!records.is_empty());
    let out = bin()
        .args(["eval", "--json", "--backend", "cpu", "--grasps"])
        .arg(dir.join("grasps.jsonl"))
        .output()
        .unwrap();
    let centre = Vec3::new(0.0, 0.0, 0.17);
    let mut contacts = 0;
    for line in String::from_utf8(out.stdout).unwrap().lines() {
        let v: Value = serde_json::from_str(line).unwrap();
        for s in v["sensors"].as_array().unwrap() {
            if s["gap"].as_f64().unwrap() <= 0.002 {
                let p = &s["closest_point"];
                let p = Vec3::new(
                    p[0].as_f64().unwrap() as f32,
                    p[1].as_f64().unwrap() as f32,
                    p[2].as_f64().unwrap() as f32,
                );
                assert!(p.distance(centre) <= 0.04 + 1e-5, "a contact at {p:?}");
                contacts += 1;
            }
        }
    }
    assert!(contacts > 0);
}

#[test]
fn a_type_model_yields_postures_of_that_type() {
    let hand = Hand::embedded_default();
    let flex = |r: &Value, j: usize| {
        let p = &r["posture"];
        let v = Vec3::new(
            p[3 * j].as_f64().unwrap() as f32,
            p[3 * j + 1].as_f64().unwrap() as f32,
            p[3 * j + 2].as_f64().unwrap() as f32,
        );
        v.dot(hand.joints[j].axes.flexion).to_degrees()
    };
    // Hook grasps bend the PIP far more than the MCP; spherical ones bend both alike.
    let hooked = |t: &str| {
        let records = synth(
            &[
                "--grasps",
                "5",
                "--budget",
                "300",
                "--grasp-type",
                t,
                "--backend",
                "cpu",
                // A hook holds against one direction: it is not in force closure.
                "--require",
                "sound",
            ],
            &tempdir(t),
        );
        assert!(records.iter().all(|r| r["grasp_type"] == t));
        records
            .iter()
            .map(|r| (0..4).map(|f| flex(r, 3 * f + 1) - flex(r, 3 * f)).sum::<f32>() / 4.0)
            .sum::<f32>()
            / records.len() as f32
    };
    let (hook, spherical) = (hooked("hook"), hooked("spherical"));
    assert!(
        hook > spherical + 20.0,
        "PIP minus MCP flexion: hook {hook}, spherical {spherical}"
    );
}

#[test]
fn synth_on_the_big_bunny_with_a_proxy() {
    let dir = tempdir("bunny");
    let mesh = shared("meshes/stanford/bunny_146148.ply");
    let records = synth(
        &[mesh.to_str().unwrap(), "--grasps", "10", "--proxy-triangles", "5000"],
        &dir,
    );
    // By default a mesh above 50,000 triangles is searched on the coarsest copy within
    // 0.5 mm of it, of 10,000 triangles at most (the bunny: about 3,300), one below on
    // itself; `none` searches the full mesh.
    for (mesh, args, proxy) in [
        ("bunny_69451.ply", &[][..], Some(3_341)),
        ("bunny_16301.ply", &[][..], None),
        ("bunny_69451.ply", &["--proxy-triangles", "none"][..], None),
    ] {
        let o = synth_command(1, 60, &tempdir("auto-proxy"))
            .arg(shared(&format!("meshes/stanford/{mesh}")))
            .args(args)
            .args(["--keep-unsound", "--json"])
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let summary: Value = serde_json::from_slice(&o.stdout).unwrap();
        // What scored it, and the batches it sent.
        assert_eq!(summary["backend"], "cpu");
        let calls = summary["evaluator_calls"].as_u64().unwrap();
        let per_call = summary["candidates_per_call"].as_f64().unwrap();
        assert!(calls > 0 && per_call >= 1.0, "{summary}");
        let got = summary["proxy_triangles"].as_u64().map(|n| n as i64);
        match proxy {
            Some(n) => assert!(got.is_some_and(|g| (g - n).abs() < 100), "{mesh} {args:?}: {got:?}"),
            None => assert_eq!(got, None, "{mesh} {args:?}"),
        }
    }
    // Records carry the full mesh and its evaluation.
    assert!(!records.is_empty());
    for r in &records {
        assert_eq!(r["object"]["triangles"], 146_147);
        assert_eq!(r["sound"], true);
        assert_eq!(
            (r["metric"]["penetrating"].as_u64(), r["metric"]["colliding"].as_u64()),
            (Some(0), Some(0))
        );
    }
}

/// Too small a search finds fewer sound grasps than asked for: the run says so and
/// writes only the sound ones in force closure; --keep-unsound fills up with the
/// others, marked.
#[test]
fn a_run_short_of_sound_grasps_says_so() {
    let dir = tempdir("short");
    let out = synth_command(40, 3, &dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("sound, force-closure grasps found of the 40 asked for"),
        "{err}"
    );
    let kept: Vec<Value> = std::fs::read_to_string(dir.join("grasps.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert!(
        kept.len() < 40 && kept.iter().all(|r| r["sound"] == true && r["force_closure"] == true),
        "{}",
        kept.len()
    );
    let all = synth(
        &["--grasps", "40", "--budget", "3", "--backend", "cpu", "--keep-unsound"],
        &tempdir("short-all"),
    );
    assert_eq!(all.len(), 40);
    // Sound grasps in force closure first, then the other sound ones, then the rest.
    let class: Vec<u8> = all
        .iter()
        .map(|r| match (r["sound"] == true, r["force_closure"] == true) {
            (true, true) => 0,
            (true, false) => 1,
            (false, _) => 2,
        })
        .collect();
    assert!(class.iter().any(|&c| c > 0), "{class:?}");
    assert!(class.windows(2).all(|w| w[0] <= w[1]), "{class:?}");
}

#[test]
fn nonsense_arguments_are_refused_clearly() {
    let dir = tempdir("bad");
    let cases: &[(&[&str], &str)] = &[
        (&["--budget", "0"], "--budget"),
        (&["--grasps", "0"], "--grasps"),
        (&["--aoi", "5,5,5,0.01"], "touches no triangle"),
        (&["--aoi", "1,2"], "x,y,z,r"),
        (&["--grasp-type", "power"], "no grasp type \"power\""),
        (&["--proxy-triangles", "0"], "--proxy-triangles"),
        (&["--proxy-triangles", "some"], "not auto, none or a number"),
        (&["--standoff", "3"], "--standoff"),
    ];
    for (args, needle) in cases {
        let o = bin().arg("synth").args(*args).arg("-o").arg(&dir).output().unwrap();
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: expected {needle:?} in {err}");
    }
}

#[test]
fn both_experiments_write_their_tables_and_charts() {
    let dir = tempdir("experiments");
    let o = bin()
        .args([
            "experiment",
            "optimizers",
            "--trials",
            "6",
            "--budget",
            "120",
            "--backend",
            "cpu",
            "-o",
        ])
        .arg(&dir)
        .arg(shared("meshes/stanford/bunny_453.ply"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(dir.join("optimizers.md")).unwrap();
    for row in ["| dhc |", "| sa |", "| ga |"] {
        assert!(md.contains(row), "{md}");
    }
    let v: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("optimizers.json")).unwrap()).unwrap();
    assert_eq!(v["parameters"], 5);
    for r in v["rows"].as_array().unwrap() {
        assert_eq!(r["trials"], 6);
        assert!(r["mean_m"].as_f64().unwrap() > 0.0 && r["std_m"].as_f64().unwrap() >= 0.0);
    }
    assert!(image::open(dir.join("optimizers.png")).is_ok());
    let svg = std::fs::read_to_string(dir.join("optimizers.svg")).unwrap();
    assert!(
        svg.contains("mean grasp metric M") && svg.contains("\nDHC\n"),
        "the chart lacks its words"
    );
    let o = bin()
        .args([
            "experiment",
            "scaling",
            "--grasps",
            "4",
            "--budget",
            "100",
            "--backend",
            "cpu",
            "-o",
        ])
        .arg(&dir)
        .arg(shared("meshes/stanford/bunny_453.ply"))
        .arg(shared("meshes/stanford/bunny_3851.ply"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows: Value = serde_json::from_str(&std::fs::read_to_string(dir.join("scaling.json")).unwrap()).unwrap();
    let rows = rows.as_array().unwrap();
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0]["paper_s"], 1.0);
    assert_eq!(rows[1]["paper_s"], 2.0);
    assert!(rows.iter().all(|r| r["one_grasp_s"].as_f64().unwrap() > 0.0));
    assert!(image::open(dir.join("scaling.png")).is_ok());
    let svg = std::fs::read_to_string(dir.join("scaling.svg")).unwrap();
    assert!(svg.contains("object triangles") && svg.contains("seconds per grasp") && svg.contains("the paper"));
}

#[test]
fn records_of_a_gltf_hand_name_it_so_that_eval_finds_it() {
    let dir = tempdir("gltf-hand");
    let glb = shared("hands/webxr-generic-hand/right.glb");
    let records = synth(
        &[
            "--grasps",
            "2",
            "--budget",
            "300",
            "--backend",
            "cpu",
            "--no-thumbnails",
            "--hand",
            glb.to_str().unwrap(),
        ],
        &dir,
    );
    assert!(
        records
            .iter()
            .all(|r| r["hand"] == glb.to_str().unwrap() && r["hand_id"] == "webxr-generic-hand-right")
    );
    let out = bin()
        .args(["eval", "--backend", "cpu", "--grasps"])
        .arg(dir.join("grasps.jsonl"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

/// A grasp type is scored on the pairs it uses: a tip pinch on the thumb's pad against
/// the fingertips only, never on the palm; `eval` scores its records the same way, so
/// it gives back the metric synth wrote.
#[test]
fn a_grasp_type_is_scored_on_its_own_pairs() {
    use graspforge::space::{GraspType, scoring_hand};
    let hand = graspforge::hand::Hand::embedded_default();
    let tip = scoring_hand(&hand, "tip");
    assert!(!tip.pairs.is_empty() && tip.pairs.iter().all(|p| p.role == "pad opposition"));
    assert!(
        tip.pairs
            .iter()
            .all(|p| p.sensors.iter().all(|&s| !hand.sensors[s].name.starts_with("palm")))
    );
    let cyl = scoring_hand(&hand, "cylindrical");
    assert!(cyl.pairs.iter().any(|p| p.role == "palm opposition") && cyl.pairs.len() < hand.pairs.len());
    assert_eq!(scoring_hand(&hand, "all").pairs.len(), hand.pairs.len());
    for t in GraspType::ALL {
        assert!(!scoring_hand(&hand, t.name()).pairs.is_empty(), "{}", t.name());
    }
    let dir = tempdir("typed-pairs");
    let records = synth(
        &[
            "--grasps",
            "2",
            "--grasp-type",
            "tip",
            "--backend",
            "cpu",
            "--no-thumbnails",
            "--no-scenes",
        ],
        &dir,
    );
    assert!(!records.is_empty());
    let out = bin()
        .args(["eval", "--backend", "cpu", "--json", "--grasps"])
        .arg(dir.join("grasps.jsonl"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for (line, r) in String::from_utf8_lossy(&out.stdout).lines().zip(&records) {
        let e: serde_json::Value = serde_json::from_str(line).unwrap();
        assert_eq!(e["pairs"].as_array().unwrap().len(), tip.pairs.len());
        let (a, b) = (
            e["metric"]["distance"].as_f64().unwrap(),
            r["metric"]["distance"].as_f64().unwrap(),
        );
        assert!((a - b).abs() < 1e-3, "{a} vs {b}");
    }
}

/// A box of 50 x 50 x 120 mm written in millimetres: every command warns that it is
/// out of hand scale and names `--units mm`; a search that finds nothing on it says
/// so rather than asking for a larger budget; `--units auto` reads it in millimetres,
/// says so, and grasps it (the records name the unit it was read in).
#[test]
fn a_file_in_millimetres_is_warned_of_and_read_by_units_auto() {
    let dir = tempdir("millimetres");
    let mesh = common::cuboid(Vec3::new(25.0, 25.0, 60.0));
    let mut obj = String::new();
    for p in &mesh.positions {
        obj.push_str(&format!("v {} {} {}\n", p.x, p.y, p.z));
    }
    for t in &mesh.triangles {
        obj.push_str(&format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1));
    }
    let file = dir.join("box_mm.obj");
    std::fs::write(&file, obj).unwrap();
    let warning = "the object is 120.0 m across read in metres (x 1), a hand 0.19 m long";
    let out = bin().arg("inspect").arg(&file).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        out.status.success() && err.contains(warning) && err.contains("pass --units mm"),
        "{err}"
    );
    let out = synth_command(4, 100, &dir.join("m")).arg(&file).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success() && err.contains(warning), "{err}");
    assert!(
        err.contains("out of hand scale") && !err.contains("a larger --budget"),
        "{err}"
    );
    let out = synth_command(4, 600, &dir.join("auto"))
        .args(["--units", "auto", "--require", "force-closure"])
        .arg(&file)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("--units auto: read in millimetres (0.120 m across"),
        "{err}"
    );
    assert!(!err.contains("out of hand scale"), "{err}");
    let text = std::fs::read_to_string(dir.join("auto/grasps.jsonl")).unwrap();
    let records: Vec<Value> = text.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(records.len(), 4, "{err}");
    assert!(records.iter().all(|r| r["object"]["units"] == "mm"), "{text}");
}
