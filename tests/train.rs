//! `graspforge train` and `graspforge space`, the real binary.

use crate::common;
use common::{bin, shared, tempdir};

use std::path::Path;

use serde_json::Value;

fn run_json(args: &[&str], extra: &[&Path]) -> Value {
    let out = bin().args(args).args(extra).arg("--json").output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

#[test]
fn train_on_the_cyberglove_recordings_prints_its_summary() {
    let dir = tempdir("glove");
    let model = dir.join("glove.json");
    let v = run_json(
        &["train", "--format", "glove", "-o"],
        &[&model, &shared("data/cyberglove_reach_to_grasp/reach_to_grasp.csv")],
    );
    assert_eq!(v["samples"], 55_069);
    assert_eq!(v["explained_variance_ratio"].as_array().unwrap().len(), 2);
    assert_eq!(v["spectrum"].as_array().unwrap().len(), 45);
    assert_eq!(v["bic"].as_array().unwrap().len(), 10);
    let k = v["k"].as_u64().unwrap();
    assert!((1..=10).contains(&k));
    // K is the minimum of the BIC table.
    let bic: Vec<f64> = v["bic"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| b.as_f64().unwrap())
        .collect();
    let best = (0..bic.len()).min_by(|&a, &b| bic[a].total_cmp(&bic[b])).unwrap();
    assert_eq!(best as u64 + 1, k);
    assert!(v["mean_log_likelihood"].as_f64().unwrap().is_finite());
    // tau is the 1st percentile of the training samples' densities: below their mean
    // log-likelihood, and not so far below that nothing is ruled out.
    let (log_tau, mean) = (
        v["tau"].as_f64().unwrap().ln(),
        v["mean_log_likelihood"].as_f64().unwrap(),
    );
    assert!(
        log_tau < mean && log_tau > mean - 20.0,
        "log tau {log_tau}, mean {mean}"
    );
    let evr: f64 = v["explained_variance_ratio"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .sum();
    assert!(evr > 0.4 && evr < 1.0, "{evr}");
    assert_eq!(v["imports"][0]["ignored_columns"].as_array().unwrap().len(), 3);
    // The model it wrote loads and draws.
    let pictures = dir.join("pictures");
    let out = bin()
        .arg("space")
        .arg(&model)
        .arg("-o")
        .arg(&pictures)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(pictures.join("density-all.png").is_file() && pictures.join("postures-all.png").is_file());
}

#[test]
fn train_on_mano_poses_makes_a_model_per_class_it_can() {
    let dir = tempdir("mano");
    let model = dir.join("mano.json");
    let v = run_json(
        &[
            "train",
            "--format",
            "mano",
            "--class-column",
            "feix_taxonomy",
            "--dims",
            "3",
            "-o",
        ],
        &[&model, &shared("data/ycb_affordance_mano/mano_pose_367.csv")],
    );
    assert_eq!(v["samples"], 367);
    assert_eq!(v["explained_variance_ratio"].as_array().unwrap().len(), 3);
    assert!(v["classes"].as_array().unwrap().len() >= 10);
    // Classes of a handful of grasps are named, not trained.
    assert!(!v["skipped_classes"].as_array().unwrap().is_empty());
}

#[test]
fn train_synthetic_reproduces_the_shipped_default_models_byte_for_byte() {
    let dir = tempdir("synthetic");
    let model = dir.join("default.json");
    let out = bin()
        .args(["train", "--format", "synthetic", "-o"])
        .arg(&model)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let shipped = std::fs::read(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/models/default.json")).unwrap();
    assert!(
        std::fs::read(&model).unwrap() == shipped,
        "the CLI's synthetic training differs from assets/models/default.json"
    );
}

#[test]
fn space_draws_every_default_model() {
    let dir = tempdir("space");
    let out = bin().arg("space").arg("-o").arg(&dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for label in ["all", "cylindrical", "tip", "hook", "palmar", "spherical", "lateral"] {
        let density = image::open(dir.join(format!("density-{label}.png"))).unwrap().to_rgb8();
        assert_eq!(density.dimensions(), (512 + 208, 512 + 96));
        let colours: std::collections::HashSet<[u8; 3]> = density.pixels().map(|p| p.0).collect();
        assert!(colours.len() > 50, "{label}: {} colours", colours.len());
        // The tau contour is drawn in white inside the plot (not only the margins).
        let inside = (100..600).flat_map(|x| (60..540).map(move |y| (x, y)));
        assert!(
            inside
                .filter(|&(x, y)| density.get_pixel(x, y).0 == [255, 255, 255])
                .count()
                > 200,
            "{label}: no contour"
        );
        // The SVG beside it names its axes and legend.
        let svg = std::fs::read_to_string(dir.join(format!("density-{label}.svg"))).unwrap();
        for text in ["grasp-space coordinate 1", "training postures", "log tau"] {
            assert!(svg.contains(text), "{label}: the SVG lacks {text:?}");
        }
        let grid = image::open(dir.join(format!("postures-{label}.png")))
            .unwrap()
            .to_rgb8();
        let inked = grid
            .pixels()
            .filter(|p| p.0 != [255, 255, 255] && p.0 != [250, 225, 228] && p.0 != [200, 200, 200])
            .count();
        assert!(inked > 5_000, "{label}: {inked} skeleton pixels");
    }
}

#[test]
fn nonsense_training_is_refused_clearly() {
    let dir = tempdir("bad");
    let bad_row = dir.join("bad.csv");
    std::fs::write(
        &bad_row,
        format!("{}\n{}\n", vec!["0.1"; 45].join(","), vec!["0.1"; 40].join(",")),
    )
    .unwrap();
    // A value past f32 (read as infinity) and one in degrees, not radians: refused
    // with the row and the joint named, not read as a posture.
    let huge = dir.join("huge.csv");
    let mut row = vec!["0.1"; 45];
    row[4] = "1e308";
    std::fs::write(&huge, format!("{}\n{}\n", vec!["0.1"; 45].join(","), row.join(","))).unwrap();
    let degrees = dir.join("degrees.csv");
    let mut row = vec!["0.1"; 45];
    row[42] = "75";
    std::fs::write(&degrees, format!("{}\n", row.join(","))).unwrap();
    let cases: Vec<(Vec<String>, &str)> = vec![
        (
            vec!["--format".into(), "exp-map".into(), bad_row.display().to_string()],
            "line 2",
        ),
        (
            vec!["--format".into(), "exp-map".into(), huge.display().to_string()],
            "line 2: joint 1 (index_pip)'s rotation is 1.000e308 rad",
        ),
        (
            vec!["--format".into(), "exp-map".into(), degrees.display().to_string()],
            "line 1: joint 14 (thumb_ip)'s rotation is 7.500e1 rad",
        ),
        (vec!["--format".into(), "exp-map".into()], "no INPUT"),
        (
            vec!["--format".into(), "synthetic".into(), "--dims".into(), "11".into()],
            "--dims",
        ),
        (
            vec!["--format".into(), "mano".into(), "/nonexistent.csv".into()],
            "cannot read",
        ),
        (
            vec![
                "--format".into(),
                "glove".into(),
                "--mapping".into(),
                "/nonexistent.json".into(),
                bad_row.display().to_string(),
            ],
            "cannot read",
        ),
    ];
    for (args, needle) in cases {
        let out = bin()
            .arg("train")
            .args(&args)
            .arg("-o")
            .arg(dir.join("m.json"))
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(needle), "{args:?}: expected {needle:?} in {err}");
    }
    // A corrupt model file.
    let corrupt = dir.join("corrupt.json");
    std::fs::write(
        &corrupt,
        "{\"format\": \"graspforge-grasp-space\", \"version\": 1, \"models\": [",
    )
    .unwrap();
    let out = bin().arg("space").arg(&corrupt).arg("-o").arg(&dir).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("corrupt.json is not a valid grasp-space model"));
}

/// MANO's left model is its right one mirrored across x (a right pose's axis-angle
/// `(x, y, z)` is the mirrored left pose's `(x, -y, -z)`): the YCB-Affordance grasps
/// mirrored so, read as left-model rows (`--side left`) and mirrored onto the right
/// default hand, train the same model as the rows themselves.
#[test]
fn train_reads_left_mano_rows_as_the_mirror_of_right_ones() {
    let dir = tempdir("mano-left");
    let text = std::fs::read_to_string(shared("data/ycb_affordance_mano/mano_pose_367.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let mirrored_columns: Vec<bool> = header
        .iter()
        .map(|h| h.starts_with('j') && (h.ends_with("_y") || h.ends_with("_z")))
        .collect();
    assert_eq!(mirrored_columns.iter().filter(|&&m| m).count(), 30);
    let mut left = header.join(",") + "\n";
    for line in lines {
        let fields: Vec<String> = line
            .split(',')
            .zip(&mirrored_columns)
            .map(|(f, &m)| {
                if m {
                    format!("{}", -f.parse::<f64>().unwrap())
                } else {
                    f.to_string()
                }
            })
            .collect();
        left += &(fields.join(",") + "\n");
    }
    std::fs::write(dir.join("left.csv"), left).unwrap();
    let right = run_json(
        &["train", "--format", "mano", "-o"],
        &[
            &dir.join("right.json"),
            &shared("data/ycb_affordance_mano/mano_pose_367.csv"),
        ],
    );
    let left = run_json(
        &["train", "--format", "mano", "--side", "left", "-o"],
        &[&dir.join("left.json"), &dir.join("left.csv")],
    );
    assert!(
        left["imports"][0]["notes"]
            .to_string()
            .contains("left-hand MANO poses mirrored onto default-right"),
        "{left}"
    );
    for key in ["samples", "k"] {
        assert_eq!(left[key], right[key], "{key}");
    }
    for key in ["log_tau", "mean_log_likelihood"] {
        let (a, b) = (left[key].as_f64().unwrap(), right[key].as_f64().unwrap());
        assert!((a - b).abs() < 1e-6 * b.abs().max(1.0), "{key}: {a} vs {b}");
    }
    let spectrum = |v: &Value| -> Vec<f64> {
        v["spectrum"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect()
    };
    for (a, b) in spectrum(&left).iter().zip(spectrum(&right)) {
        assert!((a - b).abs() < 1e-9 * b.abs().max(1e-6), "spectrum {a} vs {b}");
    }
}
