"""graspforge's Python API: round trips, the command line's equality for a seed, bad
input, the lock released while it works."""

import json
import os
import subprocess
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import graspforge

ROOT = Path(__file__).resolve().parents[2]
SHARED = Path(os.environ.get("GRASPFORGE_SHARED", ROOT.parent / "shared"))


def binary():
    """The command built by `cargo build --release` (the README's test command
    builds it before pytest runs), or GRASPFORGE_BIN."""
    b = Path(os.environ.get("GRASPFORGE_BIN", ROOT / "target" / "release" / "graspforge"))
    assert b.is_file(), f"no graspforge binary at {b}: run cargo build --release first"
    return b


def box_mesh(size=0.03):
    """A closed box of 12 triangles, outward faces (x, y, z half-sizes)."""
    h = np.asarray(size, dtype=np.float64) * np.ones(3)
    v = np.array([[sx, sy, sz] for sz in (-1, 1) for sy in (-1, 1) for sx in (-1, 1)], dtype=np.float64) * h
    f = np.array(
        [[0, 2, 3], [0, 3, 1], [4, 5, 7], [4, 7, 6], [0, 1, 5], [0, 5, 4], [2, 6, 7], [2, 7, 3], [0, 4, 6], [0, 6, 2], [1, 3, 7], [1, 7, 5]]
    )
    return v, f


def test_synthesize_gives_one_row_per_grasp_in_every_array():
    trimesh = pytest.importorskip("trimesh")
    g = graspforge.synthesize(trimesh.creation.icosphere(radius=0.04), grasps=3, budget=200, backend="cpu")
    n = len(g["records"])
    assert n == 3
    assert g["posture"].shape == (n, 45) and g["posture"].dtype == np.float64
    assert g["wrist_rotation"].shape == (n, 3) and g["wrist_translation"].shape == (n, 3)
    assert g["metric"].shape == (n,) and g["epsilon"].shape == (n,)
    assert g["force_closure"].dtype == bool and g["force_closure"].all()
    assert g["sensor_centers"].shape == (n, 18, 3)
    # The arrays are the records' numbers.
    for k, r in enumerate(g["records"]):
        assert np.allclose(g["posture"][k], r["posture"])
        assert g["epsilon"][k] == r["epsilon"] > 0
        assert r["object"]["format"] == "arrays"
    # The sensors sit on the hand at the grasp: near the 4 cm ball, none far inside.
    radius = np.linalg.norm(g["sensor_centers"], axis=2)
    assert (radius < 0.04 + 0.15).all()


def test_load_mesh_round_trips_a_file_and_synthesize_matches_the_command_line(tmp_path):
    mesh = SHARED / "meshes" / "ycb" / "banana.obj"
    v, f = graspforge.load_mesh(mesh)
    assert v.ndim == 2 and v.shape[1] == 3 and v.dtype == np.float64
    assert f.ndim == 2 and f.shape[1] == 3 and f.dtype == np.int64
    assert f.max() < len(v)
    args = ["--grasps", "3", "--seed", "7", "--budget", "600", "--backend", "cpu"]
    out = subprocess.run(
        [binary(), "synth", mesh, *args, "--no-scenes", "--no-thumbnails", "-o", tmp_path],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr
    cli = [json.loads(line) for line in (tmp_path / "grasps.jsonl").read_text().splitlines()]
    py = graspforge.synthesize(v, f, grasps=3, seed=7, budget=600, backend="cpu")["records"]
    assert len(py) == len(cli) == 3
    for a, b in zip(py, cli):
        # The same grasps, number for number; only where the mesh came from differs.
        for key in ("posture", "wrist", "metric", "epsilon", "closing", "seed", "run", "intrinsic"):
            assert a[key] == b[key], key
        assert a["object"]["triangles"] == b["object"]["triangles"]


def test_hand_describes_the_default_hands_and_files():
    right, left = graspforge.Hand("default-right"), graspforge.Hand("default-left")
    assert (right.side, left.side) == ("right", "left")
    assert right.joint_rest.shape == (15, 3) and len(right.joint_names) == 15
    assert len(right.sensor_names) == 18 and right.sensor_radii.shape == (18,)
    # A left hand is the right one mirrored across the hand frame's x-z plane.
    assert np.allclose(left.joint_rest * [1, -1, 1], right.joint_rest)
    rig = graspforge.Hand(str(SHARED / "hands" / "webxr-generic-hand" / "left.glb"))
    assert rig.side == "left"


def test_an_object_in_millimetres_is_warned_of_and_read_in_its_unit():
    # A 32 x 32 x 80 mm box written in millimetres: read as metres it is 80 m across.
    v, f = box_mesh([16.0, 16.0, 40.0])
    with pytest.warns(UserWarning, match=r"80\.0 m across .* a hand 0\.19 m long.*--units mm"):
        g = graspforge.synthesize(v, f, grasps=2, budget=200, require="sound", backend="cpu")
    assert len(g["records"]) == 0
    # units="auto" reads it in millimetres and says so; the records name that unit.
    with pytest.warns(UserWarning, match="--units auto: read in millimetres"):
        g = graspforge.synthesize(v, f, grasps=2, budget=600, units="auto", backend="cpu")
    assert len(g["records"]) == 2
    assert all(r["object"]["units"] == "mm" for r in g["records"])


def test_a_left_hand_synthesizes_mirrored_grasps():
    v, f = box_mesh([0.03, 0.02, 0.05])
    g = graspforge.synthesize(v, f, grasps=2, budget=600, hand="default-left", backend="cpu")
    assert len(g["records"]) == 2
    assert all(r["side"] == "left" and r["hand"] == "default-left" for r in g["records"])


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda v, f: graspforge.synthesize(v[:, :2], f), "vertices must have shape (N, 3)"),
        (lambda v, f: graspforge.synthesize(v, f[:, :2]), "faces must have shape (M, 3)"),
        (lambda v, f: graspforge.synthesize(v[:0], f), "the mesh is empty"),
        (lambda v, f: graspforge.synthesize(v, f[:0]), "the mesh is empty"),
        (lambda v, f: graspforge.synthesize(np.where(v > 0.02, np.nan, v), f), "NaN or infinite"),
        (lambda v, f: graspforge.synthesize(v, f + 100), "refers to vertex"),
        (lambda v, f: graspforge.synthesize(v, -f), "refers to vertex"),
        (lambda v, f: graspforge.synthesize(v, f.astype(float) + 0.5), "integer vertex indices"),
        (lambda v, f: graspforge.synthesize([["a", "b", "c"]], f), "not numbers"),
        (lambda v, f: graspforge.synthesize(object()), "give vertices"),
        (lambda v, f: graspforge.synthesize(v, f, grasps=0), "grasps must be a whole number of at least 1"),
        (lambda v, f: graspforge.synthesize(v, f, budgt=10), "unknown option budgt"),
        (lambda v, f: graspforge.synthesize(v, f, optimizer="newton"), '"newton" is not one of dhc, sa, ga'),
        (lambda v, f: graspforge.synthesize(v, f, budget=0), "must be at least 1 evaluation per run"),
        (lambda v, f: graspforge.synthesize(v, f, friction=-1), "friction"),
        (lambda v, f: graspforge.synthesize(v, f, hand="no-such-hand"), "no-such-hand"),
        (lambda v, f: graspforge.synthesize(v, f, units="furlong"), "unknown unit"),
        (lambda v, f: graspforge.load_mesh("/nonexistent/mesh.obj"), "cannot load mesh"),
        (lambda v, f: graspforge.Hand("/nonexistent/hand.glb"), "hand.glb"),
    ],
)
def test_bad_input_is_refused_in_one_line(call, message):
    v, f = box_mesh()
    with pytest.raises(graspforge.GraspforgeError) as e:
        call(v, f)
    text = str(e.value)
    assert message in text, text
    assert "\n" not in text.strip(), text


def test_the_lock_is_released_while_a_synthesis_runs():
    """A Python thread keeps running while another synthesizes."""
    v, f = box_mesh()
    ticks = []
    done = threading.Event()

    def tick():
        while not done.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.001)

    t = threading.Thread(target=tick)
    t.start()
    start = time.monotonic()
    graspforge.synthesize(v, f, grasps=4, budget=1500, runs_per_grasp=4, backend="cpu")
    end = time.monotonic()
    done.set()
    t.join()
    during = [x for x in ticks if start + 0.05 < x < end - 0.05]
    # With the lock held the thread could not tick at all until the call returned.
    assert end - start > 0.2
    assert len(during) > 20, f"{len(during)} ticks in {end - start:.2f} s"


def test_evaluate_and_quality_match_the_command_line(tmp_path):
    mesh = SHARED / "meshes" / "ycb" / "tomato_soup_can.obj"
    v, f = graspforge.load_mesh(mesh)
    g = graspforge.synthesize(v, f, grasps=2, budget=200, backend="cpu")
    records = tmp_path / "grasps.jsonl"
    records.write_text("".join(json.dumps(r) + "\n" for r in g["records"]))
    # eval: the same metric as synth kept, and as the command prints.
    e = graspforge.evaluate(g, v, f, backend="cpu")
    assert np.allclose(e["metric"], g["metric"], rtol=1e-6)
    out = subprocess.run([binary(), "eval", mesh, "--grasps", records, "--backend", "cpu", "--json"], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    cli = [json.loads(line) for line in out.stdout.splitlines()]
    assert [c["metric"] for c in cli] == [x["metric"] for x in e["evaluations"]]
    assert [c["sensors"] for c in cli] == [x["sensors"] for x in e["evaluations"]]
    # quality: the measures the command gives.
    q = graspforge.quality(records, v, f, reference=SHARED / "data" / "ycb_affordance_mano" / "mano_pose_367.csv")
    out = subprocess.run(
        [binary(), "quality", records, mesh, "--json", "--reference", SHARED / "data" / "ycb_affordance_mano" / "mano_pose_367.csv"],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr
    cli = json.loads(out.stdout)
    assert q["summary"] == cli["summary"]
    assert q["naturalness"] == cli["naturalness"]
    for a, b in zip(q["grasps"], cli["grasps"]):
        assert a == b
    assert q["hold"].shape == (2,) and q["penetration_depth_m"].shape == (2,)
    with pytest.raises(graspforge.GraspforgeError, match="no grasp records"):
        graspforge.quality([], v, f)


def test_train_and_export_match_the_command_line(tmp_path):
    csv = SHARED / "data" / "ycb_affordance_mano" / "mano_pose_367.csv"
    t = graspforge.train(csv, format="mano", output=tmp_path / "py.json", class_column="feix_taxonomy")
    out = subprocess.run(
        [binary(), "train", csv, "--format", "mano", "--class-column", "feix_taxonomy", "-o", tmp_path / "cli.json", "--json"],
        capture_output=True,
        text=True,
    )
    assert out.returncode == 0, out.stderr
    cli = json.loads(out.stdout)
    assert (tmp_path / "py.json").read_bytes() == (tmp_path / "cli.json").read_bytes()
    assert t["samples"] == cli["samples"] == 367 and t["log_tau"] == cli["log_tau"]
    # From an array of postures, and the model used to synthesize.
    postures = graspforge.synthesize(*box_mesh(), grasps=4, budget=150, require="sound", backend="cpu")["posture"]
    many = np.repeat(postures, 30, axis=0) + np.random.default_rng(1).normal(0, 0.02, (120, 45))
    a = graspforge.train(many, output=tmp_path / "mine.json", max_k=3)
    assert a["samples"] == 120
    g = graspforge.synthesize(*box_mesh(), grasps=1, budget=100, model=tmp_path / "mine.json", require="sound", keep_unsound=True, backend="cpu")
    assert g["records"][0]["model"] == str(tmp_path / "mine.json")
    with pytest.raises(graspforge.GraspforgeError, match="shape"):
        graspforge.train(np.zeros((5, 44)))
    # export: the same files as the command writes.
    v, f = box_mesh()
    g = graspforge.synthesize(v, f, grasps=2, budget=600, hand="default-left", backend="cpu")
    records = tmp_path / "grasps.jsonl"
    records.write_text("".join(json.dumps(r) + "\n" for r in g["records"]))
    mesh = tmp_path / "box.obj"
    mesh.write_text("".join(f"v {x} {y} {z}\n" for x, y, z in v) + "".join(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in f))
    for fmt in ["mano", "bvh", "gltf"]:
        line = graspforge.export(g, tmp_path / f"py-{fmt}", format=fmt, vertices=v, faces=f)
        assert "wrote" in line
        r = subprocess.run([binary(), "export", records, mesh, "--format", fmt, "-o", tmp_path / f"cli-{fmt}"], capture_output=True, text=True)
        assert r.returncode == 0, r.stderr
        names = sorted(p.name for p in (tmp_path / f"cli-{fmt}").iterdir())
        assert names == sorted(p.name for p in (tmp_path / f"py-{fmt}").iterdir())
        for n in names:
            if fmt != "gltf":
                assert (tmp_path / f"cli-{fmt}" / n).read_bytes() == (tmp_path / f"py-{fmt}" / n).read_bytes(), n
    with pytest.raises(graspforge.GraspforgeError, match="need the object"):
        graspforge.export(g, tmp_path / "none", format="gltf")


def test_no_grasp_found_gives_empty_arrays_of_the_same_shapes():
    """A 1 mm box cannot be grasped: nothing meets the requirement, and every array
    has zero rows of the usual width."""
    g = graspforge.synthesize(*box_mesh(0.0005), grasps=2, budget=20, backend="cpu")
    assert g["records"] == []
    assert g["posture"].shape == (0, 45) and g["wrist_rotation"].shape == (0, 3)
    assert g["sensor_centers"].shape == (0, 18, 3) and g["force_closure"].shape == (0,)
