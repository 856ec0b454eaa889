//! Helpers shared by the integration tests.

use std::path::{Path, PathBuf};
use std::process::Command;

use glam::Vec3;
use graspforge::mesh::Mesh;

/// A file of the shared data set: `../shared` beside the repository, or the folder
/// named by `GRASPFORGE_SHARED`.
pub fn shared(rel: &str) -> PathBuf {
    let root = std::env::var_os("GRASPFORGE_SHARED")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared"));
    assert!(
        root.join("README.md").is_file(),
        "the tests read the shared data set, expected at {} (set GRASPFORGE_SHARED to its folder)",
        root.display()
    );
    root.join(rel)
}

/// The real binary, on Vulkan (lavapipe in CI) unless the caller says otherwise.
pub fn bin() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_graspforge"));
    c.env("WGPU_BACKEND", "vulkan");
    c
}

/// A fresh, empty folder for one test: the test file's name, this process and `tag`.
pub fn tempdir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!(
        "graspforge-{}-{}-{tag}",
        env!("CARGO_CRATE_NAME"),
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The GPU tests' adapter (lavapipe in CI). The one skip rule: a machine without
/// any Vulkan driver may set `GRASPFORGE_SKIP_GPU_TESTS=1` (CI never does); without
/// it a missing adapter FAILS the test.
pub fn gpu_tests_skipped() -> bool {
    let skip = std::env::var("GRASPFORGE_SKIP_GPU_TESTS").is_ok_and(|v| v == "1");
    if skip {
        eprintln!("GRASPFORGE_SKIP_GPU_TESTS=1: GPU test skipped on request");
    }
    skip
}

/// The adapter, or None when GPU tests are skipped on request; panics without one.
pub fn gpu_context() -> Option<graspforge::gpu::GpuContext> {
    if gpu_tests_skipped() {
        return None;
    }
    Some(graspforge::gpu::GpuContext::new_primary().unwrap_or_else(|e| panic!("GPU tests need an adapter: {e}")))
}

/// Whether an evaluation has a sensor or collision primitive within 10 um of a
/// threshold (the surface, the contact tolerance, the penetration allowance, the
/// reach of a proximity query): rounding may put a moved or mirrored copy of the
/// grasp on the other side of it, so comparisons skip such grasps.
pub fn near_threshold(e: &graspforge::metric::Evaluation, c: &graspforge::metric::MetricConfig) -> bool {
    let allowance = |depth: f32| (depth - c.penetration_allowance_m).abs() < 1e-5;
    e.sensors.iter().any(|s| {
        s.signed_distance.abs() < 1e-5
            || (s.gap - c.contact_tolerance_m).abs() < 1e-5
            || allowance(s.radius - s.signed_distance)
    }) || e.collisions.iter().any(|k| {
        allowance(k.radius - k.signed_distance) || (k.found && (k.signed_distance.abs() - k.radius).abs() < 1e-5)
    })
}

/// `synth` of `grasps` grasps at `budget` on the CPU into `dir`, without scenes or
/// thumbnails; the caller adds a mesh or options.
pub fn synth_command(grasps: usize, budget: usize, dir: &Path) -> Command {
    let mut c = bin();
    c.arg("synth")
        .args(["--grasps", &grasps.to_string(), "--budget", &budget.to_string()])
        .args(["--backend", "cpu", "--no-scenes", "--no-thumbnails", "-o"])
        .arg(dir);
    c
}

/// The lines of a file.
pub fn line_count(path: &Path) -> usize {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .count()
}

/// An axis-aligned box centred on the origin, faces outward.
pub fn cuboid(h: Vec3) -> Mesh {
    let positions = (0..8)
        .map(|i| {
            Vec3::new(
                if i & 1 == 0 { -h.x } else { h.x },
                if i & 2 == 0 { -h.y } else { h.y },
                if i & 4 == 0 { -h.z } else { h.z },
            )
        })
        .collect();
    let q = |a, b, c, d| [[a, b, c], [a, c, d]];
    let triangles = [
        q(0, 2, 3, 1),
        q(4, 5, 7, 6),
        q(0, 1, 5, 4),
        q(2, 6, 7, 3),
        q(0, 4, 6, 2),
        q(1, 3, 7, 5),
    ]
    .concat();
    Mesh { positions, triangles }
}

/// A Python with numpy for the tests' independent checks (`tests/tools/*.py`):
/// Debian's `/usr/bin/python3` (numpy from python3-numpy, .ci/install-deps), else the
/// `python3` on the path; panics when neither imports numpy.
pub fn python_with_numpy() -> Command {
    for python in ["/usr/bin/python3", "python3"] {
        let ok = Command::new(python)
            .args(["-c", "import numpy"])
            .output()
            .is_ok_and(|o| o.status.success());
        if ok {
            return Command::new(python);
        }
    }
    panic!("the test needs python3 with numpy (.ci/install-deps installs python3-numpy)")
}

/// A `.glb` hand rewritten as a `.gltf` with its buffer in a `.bin` file beside it
/// (`dir/hand.gltf`, `dir/hand.bin`, the name's space escaped in the URI): the same
/// hand in glTF's other layout.
pub fn gltf_copy_of(glb: &Path, dir: &Path) -> PathBuf {
    let bytes = std::fs::read(glb).unwrap();
    let word = |at: usize| u32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as usize;
    let json_len = word(12);
    let mut doc: serde_json::Value = serde_json::from_slice(&bytes[20..20 + json_len]).unwrap();
    let bin_at = 20 + json_len;
    let bin = &bytes[bin_at + 8..bin_at + 8 + word(bin_at)];
    std::fs::create_dir_all(dir).unwrap();
    std::fs::write(dir.join("hand buffer.bin"), bin).unwrap();
    doc["buffers"][0]["uri"] = serde_json::json!("hand%20buffer.bin");
    let path = dir.join("hand.gltf");
    std::fs::write(&path, serde_json::to_vec_pretty(&doc).unwrap()).unwrap();
    path
}

/// The `RESULT {json}` line a tool script printed (Blender's, Node's), parsed; a
/// panic with what it printed when there is none.
pub fn result_line(tool: &str, out: &std::process::Output) -> serde_json::Value {
    let text = String::from_utf8_lossy(&out.stdout);
    let line = text.lines().find_map(|l| l.strip_prefix("RESULT ")).unwrap_or_else(|| {
        panic!(
            "{tool} printed no result: {text}\n{}",
            String::from_utf8_lossy(&out.stderr)
        )
    });
    serde_json::from_str(line).unwrap()
}

/// tests/tools/shapes.py's household shapes (mug.obj, bottle.obj, ...) written into
/// `dir`, which is returned.
pub fn household_shapes(dir: &Path) -> PathBuf {
    let s = Command::new("python3")
        .arg("tests/tools/shapes.py")
        .arg(dir)
        .output()
        .unwrap();
    assert!(s.status.success(), "{}", String::from_utf8_lossy(&s.stderr));
    dir.to_path_buf()
}
