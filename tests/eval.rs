//! `graspforge eval`, the real binary: records around the bunny, every printed number
//! recomputed independently from the printed sensor centres; bad records rejected.

use crate::common;
use common::{bin, shared, tempdir};

use std::path::Path;

use glam::Vec3;
use graspforge::eval::throughput::random_candidates;
use graspforge::hand::Hand;
use graspforge::io::GraspRecord;
use graspforge::mesh::{self, LoadOptions, Surface};
use rand::SeedableRng;
use serde_json::Value;

fn v3(v: &Value) -> Vec3 {
    Vec3::new(
        v[0].as_f64().unwrap() as f32,
        v[1].as_f64().unwrap() as f32,
        v[2].as_f64().unwrap() as f32,
    )
}

fn write_records(path: &Path, surface: &Surface, n: usize, seed: u64) {
    let hand = Hand::default_right();
    let mut rng = rand_pcg::Pcg64::seed_from_u64(seed);
    let lines: Vec<String> = random_candidates(surface, &hand, n, &mut rng)
        .iter()
        .map(|c| serde_json::to_string(&GraspRecord::new("default-right", &c.posture, c.wrist)).unwrap())
        .collect();
    std::fs::write(path, lines.join("\n") + "\n").unwrap();
}

#[test]
fn eval_on_the_bunny_is_reproduced_from_its_printed_sensors() {
    let mesh_path = shared("meshes/stanford/bunny_453.ply");
    let (m, _) = mesh::load(&mesh_path, &LoadOptions::default()).unwrap();
    let surface = Surface::new(m);
    let records = tempdir("bunny").join("grasps.jsonl");
    write_records(&records, &surface, 60, 8);
    let out = bin()
        .arg("eval")
        .arg(&mesh_path)
        .arg("--grasps")
        .arg(&records)
        .arg("--json")
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let lines: Vec<Value> = String::from_utf8(out.stdout)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    assert_eq!(lines.len(), 60);
    let (mut penetrating, mut touching) = (0, 0);
    for g in &lines {
        assert_eq!(g["hand"], "default-right");
        assert_eq!(g["posture"].as_array().unwrap().len(), 45);
        let sensors = g["sensors"].as_array().unwrap();
        assert_eq!(sensors.len(), 18);
        let mut gaps = Vec::new();
        let mut depths: Vec<f32> = Vec::new();
        let mut pen = Vec::new();
        for s in sensors {
            for key in [
                "name",
                "group",
                "center",
                "radius",
                "closest_point",
                "normal",
                "signed_distance",
            ] {
                assert!(!s[key].is_null(), "{key}");
            }
            // Independently: every triangle tried, the exact winding number.
            let c = v3(&s["center"]);
            let slow = surface.closest_point_brute_force(c);
            let sd = s["signed_distance"].as_f64().unwrap() as f32;
            assert!((sd.abs() - slow.distance).abs() <= 1e-6, "{} vs {}", sd, slow.distance);
            // The printed closest point is a closest point (where two triangles are
            // equally near, either one).
            let printed = v3(&s["closest_point"]);
            assert!(((printed - c).length() - slow.distance).abs() <= 1e-6);
            assert!(surface.closest_point_brute_force(printed).distance <= 1e-6);
            let w = surface.winding_number_exact(c);
            if (w - 0.5).abs() > 0.3 && sd.abs() > 1e-5 {
                assert_eq!(sd < 0.0, w > 0.5, "sign at {c:?}: {sd} with winding number {w}");
            }
            let r = s["radius"].as_f64().unwrap() as f32;
            gaps.push((sd - r).max(0.0));
            // Penetrating: the sphere reaches more than the 1 mm allowance in.
            let p = r - sd > 0.001;
            pen.push(p);
            depths.push(if p { r - sd } else { 0.0 });
            penetrating += p as usize;
            touching += ((sd - r).max(0.0) <= 0.002) as usize;
        }
        // M again, from the printed sensors and collision readings: gaps in cm,
        // angles in radians, V = 100 per penetrating pair member and primitive, 100
        // per cm of depth of every penetrating sensor and primitive.
        let mut total = 0.0f64;
        let mut colliding = 0;
        for k in g["collisions"].as_array().unwrap() {
            let (r, sd) = (k["radius"].as_f64().unwrap(), k["signed_distance"].as_f64().unwrap());
            if r - sd > 0.001 {
                colliding += 1;
                total += 100.0 + (r - sd) * 1e4;
            }
        }
        total += depths.iter().map(|&d| d as f64 * 1e4).sum::<f64>();
        for p in g["pairs"].as_array().unwrap() {
            let (i, j) = (p[0].as_u64().unwrap() as usize, p[1].as_u64().unwrap() as usize);
            let (ci, cj) = (v3(&sensors[i]["closest_point"]), v3(&sensors[j]["closest_point"]));
            let (ni, nj) = (v3(&sensors[i]["normal"]), v3(&sensors[j]["normal"]));
            let line = cj - ci;
            let (ai, aj) = if line.length() < 1e-6 {
                (std::f32::consts::FRAC_PI_2, std::f32::consts::FRAC_PI_2)
            } else {
                let u = line.normalize();
                (
                    (-ni).dot(u).clamp(-1.0, 1.0).acos(),
                    (-nj).dot(-u).clamp(-1.0, 1.0).acos(),
                )
            };
            total += ((gaps[i] + gaps[j]) * 100.0 + ai + aj) as f64 + 100.0 * (pen[i] as u8 + pen[j] as u8) as f64;
        }
        let metric = &g["metric"];
        total += metric["joint_limit"].as_f64().unwrap();
        let printed = metric["total"].as_f64().unwrap();
        assert!(
            (printed - total).abs() <= 1e-4 * total.max(1.0),
            "M {printed} vs {total}"
        );
        assert_eq!(
            metric["penetrating"].as_u64().unwrap() as usize,
            pen.iter().filter(|&&p| p).count()
        );
        assert_eq!(metric["colliding"].as_u64().unwrap(), colliding);
        for key in [
            "distance",
            "angle",
            "penetration",
            "max_penetration_m",
            "hand_penetration_m",
            "depth",
            "contacts",
            "pairs_in_cone",
        ] {
            assert!(metric[key].is_number(), "{key}");
        }
    }
    // The seeded records exercise both penetration and contact.
    assert!(penetrating > 0 && touching > 0, "{penetrating} {touching}");

    // The table form of the same records.
    let out = bin()
        .arg("eval")
        .arg(&mesh_path)
        .arg("-g")
        .arg(&records)
        .arg("--sensors")
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("60 grasps on") && text.contains("thumb_distal"), "{text}");
}

#[test]
fn eval_without_a_mesh_uses_the_demo_bottle_and_reads_hand_files() {
    let dir = tempdir("demo");
    let (m, _) = mesh::load_demo(&LoadOptions::default()).unwrap();
    let surface = Surface::new(m);
    let records = dir.join("grasps.jsonl");
    write_records(&records, &surface, 3, 2);
    // The same records with the hand given as a file beside them.
    std::fs::write(dir.join("my-hand.json"), Hand::default_right().to_json()).unwrap();
    let text = std::fs::read_to_string(&records)
        .unwrap()
        .replace("\"default-right\"", "\"my-hand.json\"");
    let by_file = dir.join("by-file.jsonl");
    std::fs::write(&by_file, text).unwrap();
    let run = |p: &Path| {
        let out = bin().arg("eval").arg("--grasps").arg(p).arg("--json").output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        String::from_utf8(out.stdout).unwrap()
    };
    let (a, b) = (run(&records), run(&by_file));
    let metrics = |s: &str| {
        s.lines()
            .map(|l| serde_json::from_str::<Value>(l).unwrap()["metric"].clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(metrics(&a), metrics(&b));
}

#[test]
fn malformed_records_are_rejected_naming_the_line() {
    let dir = tempdir("bad");
    let good = serde_json::to_string(&GraspRecord::new("default-right", &[0.1; 45], Default::default())).unwrap();
    let short = good.replacen("[0.1,", "[", 1);
    let nan = good.replacen("0.1", "NaN", 1);
    let unknown = good.replace("default-right", "robotiq-3f");
    let cases: Vec<(&str, String, &[&str])> = vec![
        ("short", format!("{good}\n{short}\n"), &["line 2", "44 numbers", "45"]),
        ("nan", format!("{good}\n\n{nan}\n"), &["line 3", "NaN"]),
        (
            "unknown",
            format!("{good}\n{unknown}\n"),
            &["line 2", "unknown hand \"robotiq-3f\""],
        ),
        (
            "notjson",
            format!("{good}\n{{\"hand\": \n"),
            &["line 2", "not a grasp record"],
        ),
        (
            "nowrist",
            format!("{{\"hand\": \"default-right\", \"posture\": {:?}}}\n", [0.0; 45]),
            &["line 1", "wrist"],
        ),
        ("empty", "\n\n".to_string(), &["no grasp records"]),
    ];
    for (name, text, needles) in cases {
        let p = dir.join(format!("{name}.jsonl"));
        std::fs::write(&p, text).unwrap();
        let out = bin().arg("eval").arg("--grasps").arg(&p).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        assert!(out.stdout.is_empty(), "{name}");
        for n in needles {
            assert!(err.contains(n), "{name}: expected {n:?} in: {err}");
        }
        assert!(!err.contains("panicked"), "{name}: {err}");
    }
    let out = bin()
        .args(["eval", "--grasps", "/nonexistent/grasps.jsonl"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot read grasp records"));
    let out = bin()
        .args(["eval", "--friction", "-1", "--grasps"])
        .arg(dir.join("short.jsonl"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("friction"));
}

#[test]
fn backends_agree_and_auto_falls_back_with_a_message() {
    let dir = tempdir("backend");
    let (m, _) = mesh::load_demo(&LoadOptions::default()).unwrap();
    let records = dir.join("g.jsonl");
    write_records(&records, &Surface::new(m), 20, 4);
    let run = |backend: &str, no_gpu: bool| {
        let mut c = bin();
        c.args(["eval", "--json", "--backend", backend, "--grasps"])
            .arg(&records);
        if no_gpu {
            c.env("VK_ICD_FILENAMES", "/nonexistent/icd.json");
        }
        c.output().unwrap()
    };
    let metrics = |o: &std::process::Output| {
        String::from_utf8_lossy(&o.stdout)
            .lines()
            .map(|l| {
                serde_json::from_str::<Value>(l).unwrap()["metric"]["total"]
                    .as_f64()
                    .unwrap()
            })
            .collect::<Vec<_>>()
    };
    let cpu = run("cpu", false);
    assert!(cpu.status.success());
    if !common::gpu_tests_skipped() {
        let gpu = run("gpu", false);
        assert!(gpu.status.success(), "{}", String::from_utf8_lossy(&gpu.stderr));
        for (a, b) in metrics(&gpu).iter().zip(metrics(&cpu)) {
            assert!((a - b).abs() <= 1e-4 * b.max(1.0), "{a} vs {b}");
        }
    }
    // No adapter: auto says why and goes on on the CPU; gpu refuses.
    let auto = run("auto", true);
    assert!(auto.status.success(), "{}", String::from_utf8_lossy(&auto.stderr));
    assert!(
        String::from_utf8_lossy(&auto.stderr).contains("evaluating on the CPU"),
        "{}",
        String::from_utf8_lossy(&auto.stderr)
    );
    assert_eq!(metrics(&auto), metrics(&cpu));
    let gpu = run("gpu", true);
    assert_eq!(gpu.status.code(), Some(2));
    assert!(
        String::from_utf8_lossy(&gpu.stderr).contains("no GPU adapter"),
        "{}",
        String::from_utf8_lossy(&gpu.stderr)
    );
}
