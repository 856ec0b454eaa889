//! The real binary: inspect, info, and every kind of bad input (exit 2, one line).

use crate::common;
use common::{bin, shared, tempdir};

use std::path::Path;
use std::process::Command;

#[test]
fn inspect_reports_the_big_bunny() {
    let out = bin()
        .args(["inspect", "--json"])
        .arg(shared("meshes/stanford/bunny_146148.ply"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(
        v["triangles"].as_u64().unwrap() + v["degenerate_removed"].as_u64().unwrap(),
        146147
    );
    assert_eq!(v["watertight"], false);
    assert!(v["boundary_edges"].as_u64().unwrap() > 0);
    for key in ["vertices", "area"] {
        assert!(v[key].as_f64().unwrap() > 0.0, "{key}");
    }
    let (min, max) = (&v["bounds"]["min"], &v["bounds"]["max"]);
    for k in 0..3 {
        let size = max[k].as_f64().unwrap() - min[k].as_f64().unwrap();
        assert!(size > 0.1 && size < 0.2, "the bunny is about 15 cm: {size}");
    }
}

#[test]
fn inspect_text_and_units() {
    let out = bin()
        .args(["inspect", "--units", "mm"])
        .arg(shared("meshes/ycb/banana.obj"))
        .output()
        .unwrap();
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("triangles    15728"), "{text}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("--units"),
        "a banana read as millimetres is 0.2 mm long: {err}"
    );
}

#[test]
fn inspect_without_a_mesh_uses_the_embedded_demo() {
    let out = bin().args(["inspect", "--json"]).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["watertight"], true);
    assert!((v["size"][2].as_f64().unwrap() - 0.2).abs() < 1e-6, "{v}");
}

/// A command on crafted input, killed (and failed) if it runs past `limit`: its exit
/// code, stdout, stderr and its own peak resident set (bytes). Its output is read as it
/// comes, so a full pipe cannot pass for a hang.
fn run_measured(mut command: Command, limit: std::time::Duration) -> (Option<i32>, String, String, u64) {
    use std::io::Read;
    let mut child = command
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let reader = |mut r: Box<dyn Read + Send>| {
        std::thread::spawn(move || {
            let mut s = String::new();
            let _ = r.read_to_string(&mut s);
            s
        })
    };
    let out = reader(Box::new(child.stdout.take().unwrap()));
    let err = reader(Box::new(child.stderr.take().unwrap()));
    let pid = child.id() as libc::pid_t;
    let start = std::time::Instant::now();
    loop {
        // wait4 reaps this child alone and gives its own resource usage.
        let mut status = 0;
        // SAFETY: wait4 fills the status and rusage it is given.
        let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
        let done = unsafe { libc::wait4(pid, &mut status, libc::WNOHANG, &mut usage) };
        if done == pid {
            let code = libc::WIFEXITED(status).then(|| libc::WEXITSTATUS(status));
            return (
                code,
                out.join().unwrap(),
                err.join().unwrap(),
                usage.ru_maxrss as u64 * 1024,
            );
        }
        if start.elapsed() > limit {
            child.kill().unwrap();
            panic!("{command:?} ran past {limit:?}: a hang on crafted input");
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}

fn run_limited(command: Command, limit: std::time::Duration) -> (Option<i32>, String, String) {
    let (code, out, err, _) = run_measured(command, limit);
    (code, out, err)
}

/// Families of crafted input, made from small valid files of each kind the binary
/// reads: truncated at 24 points, numbers made NaN, infinite, huge or negative, JSON
/// values of the wrong type, nesting 100,000 deep. Each run ends within 5 s with
/// exit 0 (still a valid file) or 2 and one line, never 101 or a hang, and none
/// grows past 1 GiB (its own peak resident set, from wait4).
#[test]
fn families_of_crafted_input_exit_2_with_one_line() {
    let dir = tempdir("families");
    let tetra_ascii = "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n0.1 0 0\n0 0.1 0\n0 0 0.1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n";
    let mut tetra_binary = b"ply\nformat binary_little_endian 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 4\nproperty list uchar int vertex_indices\nend_header\n".to_vec();
    let v = [[0f32, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0], [0.0, 0.0, 0.1]];
    let f = [[0i32, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]];
    for p in v {
        p.iter().for_each(|x| tetra_binary.extend_from_slice(&x.to_le_bytes()));
    }
    for t in f {
        tetra_binary.push(3);
        t.iter().for_each(|i| tetra_binary.extend_from_slice(&i.to_le_bytes()));
    }
    let mut stl = vec![b' '; 80];
    stl.extend_from_slice(&4u32.to_le_bytes());
    for t in f {
        stl.extend_from_slice(&[0u8; 12]);
        for &k in &t {
            v[k as usize]
                .iter()
                .for_each(|x| stl.extend_from_slice(&x.to_le_bytes()));
        }
        stl.extend_from_slice(&[0, 0]);
    }
    let obj = "v 0 0 0\nv 0.1 0 0\nv 0 0.1 0\nv 0 0 0.1\nf 1 3 2\nf 1 2 4\nf 1 4 3\nf 2 3 4\n";
    let bvh = "HIERARCHY\nROOT RightHand\n{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\nJOINT RightHandIndex1\n{\nOFFSET 9 0 0\nCHANNELS 3 Zrotation Xrotation Yrotation\nEnd Site\n{\nOFFSET 3 0 0\n}\n}\n}\nMOTION\nFrames: 8\nFrame Time: 0.033\n0 0 0 0.1 0 0\n0 0 0 0.2 0 0\n0 0 0 0.3 0 0\n0 0 0 0.4 0 0\n0 0 0 0.5 0 0\n0 0 0 0.6 0 0\n0 0 0 0.7 0 0\n0 0 0 0.8 0 0\n";
    let csv: String = (0..3)
        .map(|r| {
            (0..45)
                .map(|k| format!("{:.2}", 0.01 * (k + r) as f64))
                .collect::<Vec<_>>()
                .join(",")
                + "\n"
        })
        .collect();
    let record = format!(
        "{{\"hand\": \"default-right\", \"posture\": [{}], \"wrist\": {{\"rotation\": [0.1, 0, 0], \"translation\": [0, 0, 0.1]}}}}\n",
        vec!["0.1"; 45].join(", ")
    );
    let hand = std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/hands/default-right.json")).unwrap();
    let model = graspforge::space::ModelSet::embedded_default().to_json();
    // (file name, bytes, the command before the file)
    let seeds: Vec<(&str, Vec<u8>, Vec<&str>)> = vec![
        ("a.ply", tetra_ascii.as_bytes().to_vec(), vec!["inspect"]),
        ("b.ply", tetra_binary, vec!["inspect"]),
        ("c.stl", stl, vec!["inspect"]),
        ("d.obj", obj.as_bytes().to_vec(), vec!["inspect"]),
        (
            "e.bvh",
            bvh.as_bytes().to_vec(),
            vec!["train", "--format", "bvh", "-o", "OUT"],
        ),
        (
            "f.csv",
            csv.into_bytes(),
            vec!["train", "--format", "exp-map", "-o", "OUT"],
        ),
        (
            "g.jsonl",
            record.into_bytes(),
            vec!["eval", "--backend", "cpu", "--grasps"],
        ),
        ("h.json", hand, vec!["hand"]),
        ("i.json", model.into_bytes(), vec!["space", "--size", "64", "-o", "OUT"]),
    ];
    let mut cases: Vec<(String, Vec<u8>, Vec<&str>)> = Vec::new();
    for (name, bytes, args) in &seeds {
        for k in 0..24 {
            let cut = bytes.len() * k / 24 + (k % 3);
            cases.push((
                format!("cut{k}-{name}"),
                bytes[..cut.min(bytes.len() - 1)].to_vec(),
                args.clone(),
            ));
        }
        if let Ok(text) = std::str::from_utf8(bytes) {
            for (tag, word) in [
                ("nan", "nan"),
                ("inf", "inf"),
                ("huge", "1e999"),
                ("big", "1e18"),
                ("neg", "-1"),
                ("text", "\"x\""),
                ("null", "null"),
            ] {
                // A number just after the header, one in the middle and one near the
                // end (so that a model's or hand's real numbers are reached, not only
                // its version).
                let body = text.find("end_header").map_or(0, |h| h + 10);
                for (place, from) in [
                    ("first", body),
                    ("middle", text.len() / 2),
                    ("late", text.len() * 9 / 10),
                ] {
                    let from = (from..=text.len())
                        .find(|&i| text.is_char_boundary(i))
                        .unwrap_or(text.len());
                    if let Some(p) = text[from..].find(|c: char| c.is_ascii_digit()).map(|p| p + from) {
                        let start = (0..=p)
                            .rev()
                            .take_while(|&i| text[i..].starts_with(|c: char| c.is_ascii_digit() || c == '.'))
                            .last()
                            .unwrap_or(p);
                        let end = p + text[p..].find(|c: char| !(c.is_ascii_digit() || c == '.')).unwrap_or(0);
                        let mutated = format!("{}{word}{}", &text[..start], &text[end..]);
                        cases.push((format!("{tag}-{place}-{name}"), mutated.into_bytes(), args.clone()));
                    }
                }
            }
        }
    }
    let deep = format!("{}{}", "[".repeat(100_000), "]".repeat(100_000));
    cases.push((
        "deep.jsonl".into(),
        deep.clone().into_bytes(),
        vec!["eval", "--backend", "cpu", "--grasps"],
    ));
    cases.push(("deep-hand.json".into(), deep.clone().into_bytes(), vec!["hand"]));
    cases.push((
        "deep-model.json".into(),
        deep.into_bytes(),
        vec!["space", "--size", "64", "-o", "OUT"],
    ));
    let (mut refused, mut largest) = (0, 0u64);
    for (name, bytes, args) in &cases {
        let path = dir.join(name);
        std::fs::write(&path, bytes).unwrap();
        let mut c = bin();
        let (before, after) = args.split_at(args.iter().position(|a| *a == "-o").unwrap_or(args.len()));
        let out = dir.join(format!("{name}.out"));
        c.args(before).arg(&path);
        c.args(
            after
                .iter()
                .map(|a| if *a == "OUT" { out.as_os_str() } else { a.as_ref() }),
        );
        let (code, _, err, rss) = run_measured(c, std::time::Duration::from_secs(5));
        assert!(rss < 1 << 30, "{name}: grew to {} MiB", rss >> 20);
        largest = largest.max(rss);
        assert!(!err.contains("panicked"), "{name}: {err}");
        match code {
            Some(0) => {}
            Some(2) => {
                refused += 1;
                // One error line, the last; train may report what it read before it.
                let errors: Vec<&str> = err.lines().filter(|l| l.starts_with("error")).collect();
                assert_eq!(errors.len(), 1, "{name}: {err}");
                assert!(err.trim_end().ends_with(errors[0]), "{name}: {err}");
            }
            other => panic!("{name}: exit {other:?}: {err}"),
        }
    }
    assert!(refused > cases.len() / 2, "{refused} of {} refused", cases.len());
    eprintln!(
        "{} crafted files, {refused} refused, largest {} MiB",
        cases.len(),
        largest >> 20
    );
}

/// Files crafted to hang, exhaust memory or panic a reader: each is refused with one
/// line and exit 2 (or read, when it is a valid file), never a hang or exit 101.
#[test]
fn crafted_files_are_refused_quickly() {
    let dir = tempdir("crafted");
    let limit = std::time::Duration::from_secs(20);
    let mut tri = Vec::new();
    for v in [[0f32, 0.0, 0.0], [0.1, 0.0, 0.0], [0.0, 0.1, 0.0]] {
        for x in v {
            tri.extend_from_slice(&x.to_le_bytes());
        }
    }
    tri.push(3);
    for i in [0i32, 1, 2] {
        tri.extend_from_slice(&i.to_le_bytes());
    }
    let ply = |extra: &str| {
        let mut b = format!(
            "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n{extra}element face 1\nproperty list uchar int vertex_indices\nend_header\n"
        )
        .into_bytes();
        b.extend_from_slice(&tri);
        b
    };
    // A tree of glTF nodes that is a DAG: each level's two nodes both have the next
    // level's two as children, 2^40 paths through 80 nodes.
    let nodes: Vec<String> = (0..80)
        .map(|i| {
            let level = i / 2;
            if level < 39 {
                format!("{{\"children\": [{}, {}]}}", 2 * level + 2, 2 * level + 3)
            } else {
                "{}".to_string()
            }
        })
        .collect();
    let dag = format!(
        "{{\"asset\": {{\"version\": \"2.0\"}}, \"scene\": 0, \"scenes\": [{{\"nodes\": [0, 1]}}], \"nodes\": [{}]}}",
        nodes.join(", ")
    );
    let bvh = |frames: &str| {
        format!(
            "HIERARCHY\nROOT RightHand\n{{\nOFFSET 0 0 0\nCHANNELS 3 Xrotation Yrotation Zrotation\nEnd Site\n{{\nOFFSET 0 1 0\n}}\n}}\nMOTION\nFrames: {frames}\nFrame Time: 0.03\n0 0 0\n"
        )
    };
    let record = |n: usize| {
        format!(
            "{{\"hand\": \"default-right\", \"posture\": [{}], \"wrist\": {{\"rotation\": [0, 0, 0], \"translation\": [0, 0, 0]}}}}\n",
            vec!["0"; n].join(", ")
        )
    };
    // Found by fuzzing (exp_map_csv): a class column named past a row's fields, and the
    // class and the sequence named as one column, once panicked.
    let wide_header: Vec<String> = (0..56).map(|k| format!("j{k}")).chain(["class".to_string()]).collect();
    let row47 = vec!["0.1"; 47].join(",");
    let past = format!("{}\n{row47}\n", wide_header.join(","));
    let same_header: Vec<String> = (0..45).map(|k| format!("j{k}")).chain(["class".to_string()]).collect();
    let same = format!("{}\n{},a\n", same_header.join(","), vec!["0.1"; 45].join(","));
    let exp_map = vec![
        "train",
        "--format",
        "exp-map",
        "--class-column",
        "class",
        "--sequence-column",
    ];
    // (file, its bytes, the command's arguments before the file, what the line says;
    // None: the file is valid and is read.)
    let cases: Vec<(&str, Vec<u8>, Vec<&str>, Option<&str>)> = vec![
        (
            "junk.ply",
            ply("element junk 1000000000000\n"),
            vec!["inspect"],
            Some("claims 1000000000000 entries without properties"),
        ),
        ("few.ply", ply("element junk 3\n"), vec!["inspect"], None),
        (
            "huge.ply",
            ply("element junk 1000000000000\nproperty uchar a\n"),
            vec!["inspect"],
            Some("ends early"),
        ),
        ("dag.gltf", dag.into_bytes(), vec!["inspect"], Some("reached twice")),
        (
            "frames.bvh",
            bvh("1e18").into_bytes(),
            vec!["train", "--format", "bvh"],
            Some("frame 1 has fewer than 3 numbers"),
        ),
        (
            "negative.bvh",
            bvh("-3").into_bytes(),
            vec!["train", "--format", "bvh"],
            Some("whole number"),
        ),
        (
            "short.jsonl",
            record(44).into_bytes(),
            vec!["eval", "--grasps"],
            Some("posture has 44 numbers"),
        ),
        (
            "past.csv",
            past.into_bytes(),
            [exp_map.clone(), vec!["1"]].concat(),
            Some("is named for the class or sequence, but the row has 47 fields"),
        ),
        (
            "same.csv",
            same.into_bytes(),
            [exp_map.clone(), vec!["class"]].concat(),
            Some("the class and the sequence are the same column"),
        ),
    ];
    for (name, bytes, args, says) in &cases {
        let path = dir.join(name);
        std::fs::write(&path, bytes).unwrap();
        let mut c = bin();
        c.args(args).arg(&path);
        if args[0] == "train" {
            c.arg("-o").arg(dir.join("model.json"));
        }
        let (code, _, err) = run_limited(c, limit);
        match says {
            None => assert_eq!(code, Some(0), "{name}: {err}"),
            Some(says) => {
                assert_eq!(code, Some(2), "{name}: {err}");
                assert_eq!(err.lines().count(), 1, "{name}: {err}");
                assert!(err.starts_with("error: ") && err.contains(says), "{name}: {err}");
            }
        }
    }
    // A proxy simplified to nothing is an error, not a panic.
    let mut c = bin();
    c.args([
        "synth",
        "--proxy-triangles",
        "1",
        "--grasps",
        "1",
        "--backend",
        "cpu",
        "-o",
    ])
    .arg(dir.join("synth"));
    let (code, _, err) = run_limited(c, limit);
    assert_eq!(code, Some(2), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("too few to stand for it"), "{err}");
}

/// Without XDG_RUNTIME_DIR the Vulkan drivers' complaints do not reach the user.
#[test]
fn no_runtime_dir_no_noise() {
    let out = bin()
        .env_remove("XDG_RUNTIME_DIR")
        .args(["info", "--json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!err.contains("XDG_RUNTIME_DIR"), "{err}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    if !common::gpu_tests_skipped() {
        assert!(
            v["adapter"].is_object(),
            "lavapipe is found without XDG_RUNTIME_DIR too: {v}"
        );
    }
}

#[test]
fn info_always_answers() {
    let out = bin().args(["info", "--json"]).output().unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // CI has lavapipe: the adapter is found and named (a machine without any Vulkan
    // driver skips GPU tests with GRASPFORGE_SKIP_GPU_TESTS=1).
    if !common::gpu_tests_skipped() {
        assert!(v["adapter"]["name"].as_str().is_some_and(|n| !n.is_empty()), "{v}");
    }
}

/// Each bad file gives exit code 2 and one line naming the file and the problem.
#[test]
fn bad_input_is_one_clear_line_and_exit_2() {
    let dir = tempdir("bad-input");
    let bunny = std::fs::read(shared("meshes/stanford/bunny_453.ply")).unwrap();
    let cases: Vec<(&str, Vec<u8>, &str)> = vec![
        ("empty.obj", vec![], "empty"),
        ("blank.stl", b"  \n\n".to_vec(), "empty"),
        ("nan.obj", b"v 0 0 0\nv 1 nan 0\nv 0 1 0\nf 1 2 3\n".to_vec(), "non-finite"),
        ("inf.ply", b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n".to_vec(), "non-finite"),
        ("index.ply", b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n".to_vec(), "vertex 7"),
        ("index.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n".to_vec(), "out of bounds"),
        ("truncated.ply", bunny[..bunny.len() * 2 / 3].to_vec(), "ends early"),
        ("truncated.stl", { let mut b = vec![0u8; 80]; b.extend(100u32.to_le_bytes()); b.extend([0u8; 50 * 40]); b }, "truncated"),
        ("garbage.ply", (0..4000u32).map(|i| (i.wrapping_mul(2654435761) >> 13) as u8).collect(), "PLY"),
        ("garbage.glb", (0..4000u32).map(|i| (i.wrapping_mul(40503) >> 7) as u8).collect(), "glTF"),
        ("garbage.stl", (0..4000u32).map(|i| (i.wrapping_mul(40503) >> 7) as u8).collect(), "STL"),
        ("garbage.obj", (0..4000u32).map(|i| (i.wrapping_mul(2654435761) >> 9) as u8).collect(), "OBJ"),
        ("words.ply", b"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 zero 0\n".to_vec(), "not a number"),
        ("notris.obj", b"v 0 0 0\nv 1 0 0\n".to_vec(), "no triangles"),
        ("flat.obj", b"v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n".to_vec(), "zero area"),
        ("mesh.xyz", b"1 2 3\n".to_vec(), "unknown mesh format"),
    ];
    for (name, bytes, needle) in &cases {
        let path = dir.join(name);
        std::fs::write(&path, bytes).unwrap();
        let out = bin().arg("inspect").arg(&path).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{name}: {err}");
        let lines: Vec<&str> = err.lines().collect();
        assert_eq!(lines.len(), 1, "{name}: expected one line, got {err}");
        assert!(lines[0].starts_with("error: cannot load mesh"), "{name}: {err}");
        assert!(lines[0].contains(name), "{name}: the message must name the file: {err}");
        assert!(lines[0].contains(needle), "{name}: expected '{needle}' in: {err}");
        assert!(!err.contains("panicked"), "{name}: {err}");
    }
    let missing = dir.join("missing.ply");
    let out = bin().arg("inspect").arg(&missing).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2));
    assert!(err.contains("missing.ply") && err.contains("No such file"), "{err}");
    let out = bin()
        .args(["inspect", "--scale=0"])
        .arg(shared("meshes/stanford/bunny_453.ply"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("invalid scale"));
}

#[test]
fn usage_errors_exit_2() {
    let out = bin().args(["inspect", "--frobnicate"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let out = bin().args(["inspect", "x.ply", "--units", "furlong"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
}

/// Found by fuzzing (gltf_hand): a skin whose WEIGHTS_0 accessor has a component type
/// glTF does not allow reached the gltf crate's `unreachable!`; the panic was caught,
/// but its message reached stderr. Now the accessor is refused first, in one line.
#[test]
fn a_gltf_accessor_of_a_forbidden_type_is_one_line() {
    let glb = edited_webxr_hand(|json| {
        let weights = json["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"]
            .as_u64()
            .unwrap() as usize;
        json["accessors"][weights]["componentType"] = 5125.into(); // UNSIGNED_INT
    });
    for err in refused_by_hand_and_inspect("forbidden-type", glb) {
        assert!(
            err.contains("Weights(0) of accessor") && err.contains("which glTF does not allow"),
            "{err}"
        );
    }
}

/// Found by fuzzing (gltf_hand, mesh_gltf): attributes naming accessors that do not
/// exist panicked inside the gltf crate's own validation; the panic is now caught
/// silently and the file refused in one line.
#[test]
fn a_gltf_file_whose_accessors_are_gone_is_one_line() {
    let glb = edited_webxr_hand(|json| json["accessors"] = serde_json::json!([]));
    for err in refused_by_hand_and_inspect("no-accessors", glb) {
        assert!(err.starts_with("error: ") && !err.contains("panicked"), "{err}");
    }
}

/// Runs `hand` and `inspect` on a GLB: each must exit 2 with one line, returned.
fn refused_by_hand_and_inspect(tag: &str, glb: Vec<u8>) -> Vec<String> {
    let path = tempdir(tag).join("hand.glb");
    std::fs::write(&path, glb).unwrap();
    ["hand", "inspect"]
        .into_iter()
        .map(|command| {
            let o = bin().arg(command).arg(&path).output().unwrap();
            let err = String::from_utf8_lossy(&o.stderr).into_owned();
            assert_eq!(o.status.code(), Some(2), "{command}: {err}");
            assert_eq!(err.lines().count(), 1, "{command}: {err}");
            err
        })
        .collect()
}

/// The WebXR hand's GLB with its JSON chunk edited.
fn edited_webxr_hand(edit: impl FnOnce(&mut serde_json::Value)) -> Vec<u8> {
    let glb = std::fs::read(shared("hands/webxr-generic-hand/right.glb")).unwrap();
    let json_len = u32::from_le_bytes(glb[12..16].try_into().unwrap()) as usize;
    let mut json: serde_json::Value = serde_json::from_slice(&glb[20..20 + json_len]).unwrap();
    edit(&mut json);
    let mut text = serde_json::to_vec(&json).unwrap();
    while text.len() % 4 != 0 {
        text.push(b' ');
    }
    let rest = &glb[20 + json_len..];
    let mut out = Vec::new();
    out.extend_from_slice(&glb[..8]);
    out.extend_from_slice(&((12 + 8 + text.len() + rest.len()) as u32).to_le_bytes());
    out.extend_from_slice(&(text.len() as u32).to_le_bytes());
    out.extend_from_slice(b"JSON");
    out.extend_from_slice(&text);
    out.extend_from_slice(rest);
    out
}

/// `bench` times the raw batches and synthesis's search on each evaluator: every path
/// counts the same evaluations (the runs are the same), and whole chains send more
/// candidates in fewer calls.
#[test]
fn bench_times_the_search_on_every_path() {
    if common::gpu_tests_skipped() {
        return;
    }
    let o = common::bin()
        .arg("bench")
        .arg(common::shared("meshes/stanford/bunny_453.ply"))
        .args([
            "--batches",
            "64",
            "--runs",
            "1",
            "--search-runs",
            "6",
            "--search-budget",
            "40",
            "--json",
        ])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let paths = v["search"]["paths"].as_array().unwrap();
    let field = |i: usize, k: &str| paths[i][k].as_f64().unwrap();
    assert_eq!(paths[0]["path"], "cpu");
    assert!(paths.len() >= 2, "{v}");
    for i in 0..paths.len() {
        assert_eq!(field(i, "evaluations"), 240.0, "{}", paths[i]);
    }
    assert_eq!(field(0, "candidates"), 240.0);
    let whole = paths.iter().position(|p| p["speculate"] == true).unwrap();
    assert!(
        field(whole, "candidates") > 240.0 && field(whole, "calls") < field(0, "calls"),
        "{v}"
    );
}
