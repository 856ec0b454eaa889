//! The Blender add-on (`blender/graspforge_blender`) as an animator uses it, in
//! Debian's Blender (`.ci/install-deps` installs it and Xvfb): the add-on installed
//! from its zip, 4 grasps of a mug synthesized with the WebXR `right.glb`,
//! graspforge's default hand, a Rigify human metarig's hand skinned to a mesh and the
//! same renamed as Mixamo names its bones; the actions, their skins against the mug
//! at their last frames, Apply and the refusals, with `blender -b`; the same with a
//! window under Xvfb, with undo and a cancelled run, which need one
//! (`tests/tools/blender_addon.py` drives both). Fails, not skips, without Blender or
//! Xvfb.

use crate::common;
use common::{shared, tempdir};
use serde_json::Value;

/// Runs tests/tools/blender_addon.py in Blender with a window under Xvfb, or with
/// `blender -b`; its result.
fn run_blender(dir: &std::path::Path, window: bool) -> Value {
    let shapes = common::household_shapes(&dir.join("shapes"));
    let zip = dir.join("graspforge_blender.zip");
    let z = std::process::Command::new("python3")
        .args(["-m", "zipfile", "-c"])
        .arg(&zip)
        .arg("graspforge_blender")
        .current_dir("blender")
        .output()
        .unwrap();
    assert!(z.status.success(), "{}", String::from_utf8_lossy(&z.stderr));
    let mut c = if window {
        let mut c = std::process::Command::new("xvfb-run");
        c.args(["-a", "-s", "-screen 0 1600x1000x24", "blender", "--factory-startup"])
            .arg("--enable-event-simulate");
        c
    } else {
        let mut c = std::process::Command::new("blender");
        c.args(["-b", "--factory-startup"]);
        c
    };
    let b = c
        .args(["--python", "tests/tools/blender_addon.py", "--"])
        .arg(&zip)
        .arg(shapes.join("mug.obj"))
        .arg(shared("hands/webxr-generic-hand/right.glb"))
        .arg(dir)
        .env("GRASPFORGE", env!("CARGO_BIN_EXE_graspforge"))
        .env("BLENDER_USER_SCRIPTS", dir.join("user-scripts"))
        .env("BLENDER_USER_CONFIG", dir.join("user-config"))
        .output()
        .unwrap_or_else(|e| panic!("xvfb-run and Blender are needed (.ci/install-deps installs them): {e}"));
    common::result_line("Blender", &b)
}

/// What both runs check: for each rig, 4 actions whose skins touch the mug at their
/// last frames, at most 2 mm inside; Apply's keys; the refusals.
fn assert_grasps_and_apply(r: &Value) {
    assert_eq!(r["errors"], serde_json::json!([]), "{r}");
    for case in ["webxr", "default", "rigify", "mixamo"] {
        let c = &r["cases"][case];
        let started = if r["window"] == true {
            "{'RUNNING_MODAL'}"
        } else {
            "{'FINISHED'}"
        };
        assert_eq!(c["started"], started, "{case}: {c}");
        // Four actions on the armature, one per grasp, and the list of them.
        assert_eq!(strings(&c["actions"]).len(), 4, "{case}: {c}");
        assert_eq!(c["results"], 4, "{case}: {c}");
        // At each action's last frame the skin touches the mug, at most 2 mm inside.
        for (k, (pen, gap)) in c["penetration_mm"]
            .as_array()
            .unwrap()
            .iter()
            .zip(c["gap_mm"].as_array().unwrap())
            .enumerate()
        {
            let (pen, gap) = (pen.as_f64().unwrap(), gap.as_f64().unwrap());
            assert!(pen <= 2.0, "{case} grasp {}: skin {pen} mm inside the mug", k + 1);
            assert!(gap <= 3.0, "{case} grasp {}: skin {gap} mm from the mug", k + 1);
        }
        // Apply keys the pose at the current frame into the armature's own action.
        assert_eq!(c["apply"], "{'FINISHED'}", "{case}: {c}");
        assert!(c["apply_keys"].as_u64().unwrap() >= 16, "{case}: {c}");
        assert!(c["apply_action"].as_str().unwrap().ends_with(" pose"), "{case}: {c}");
        assert!(c["apply_penetration_mm"].as_f64().unwrap() <= 2.0, "{case}: {c}");
        // Applied again after the prop moved: on the prop where it is now.
        assert!(c["moved_prop_penetration_mm"].as_f64().unwrap() <= 2.0, "{case}: {c}");
        assert!(c["moved_prop_gap_mm"].as_f64().unwrap() <= 3.0, "{case}: {c}");
    }
    let w = &r["cases"]["webxr"];
    assert_eq!(w["parented"], true, "{w}");
    // Refusals: one line each, from the add-on, nothing changed.
    let rejected = &w["rejected"];
    for (what, says) in [
        ("camera", "is a camera, not a mesh"),
        ("bare", "lacks 16 hand bones"),
        ("big", "m across"),
    ] {
        let line = rejected[what].as_str().unwrap().trim();
        assert!(
            line.starts_with("Error: graspforge: ") && line.contains(says),
            "{what}: {line}"
        );
        assert!(!line.contains('\n') && !line.contains("Traceback"), "{what}: {line}");
    }
    assert_eq!(rejected["unchanged"], true, "{rejected}");
}

#[test]
fn the_blender_add_on_works_in_blender_b_with_four_rigs() {
    let dir = tempdir("blender-addon-b");
    let r = run_blender(&dir, false);
    assert_eq!(r["window"], false, "{r}");
    assert_grasps_and_apply(&r);
}

fn strings(v: &Value) -> Vec<String> {
    serde_json::from_value(v.clone()).unwrap()
}

#[test]
fn the_blender_add_on_grasps_a_mug_with_four_rigs_applies_undoes_and_cancels() {
    let dir = tempdir("blender-addon");
    let r = run_blender(&dir, true);
    assert_eq!(r["window"], true, "{r}");
    assert_grasps_and_apply(&r);
    for case in ["webxr", "default", "rigify", "mixamo"] {
        let c = &r["cases"][case];
        // Undo takes the keys away (the second Apply's, then the first's), then the grasps.
        assert_eq!(c["undo_moved_keys"], 0, "{case}: {c}");
        assert_eq!(c["undo_apply_keys"], 0, "{case}: {c}");
        assert_eq!(c["undo_apply_armature"], true, "{case}: {c}");
        assert_eq!(strings(&c["undo_apply_actions"]).len(), 4, "{case}: {c}");
        assert_eq!(strings(&c["undo_synth_actions"]), Vec::<String>::new(), "{case}: {c}");
        assert_eq!(c["undo_results"], 0, "{case}: {c}");
    }
    let w = &r["cases"]["webxr"];
    // Cancelled mid-run (Esc, the progress bar moving): no action made.
    let cancel = &w["cancel"];
    assert_eq!(w["cancel_started"], "{'RUNNING_MODAL'}", "{w}");
    assert_eq!(w["running_at_esc"], true, "{w}");
    let seen = cancel["progress_seen"].as_f64().unwrap();
    assert!(seen > 0.0 && seen < 100.0, "{cancel}");
    assert_eq!(cancel["running_after"], false, "{cancel}");
    assert_eq!(strings(&cancel["actions"]), Vec::<String>::new(), "{cancel}");
    assert!(dir.join("blender-addon-panel.png").is_file());
}
