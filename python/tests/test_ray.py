"""graspforge.ray.library on a local Ray cluster of two workers: a worker killed
mid-run and the run resumed lose nothing and duplicate nothing, and the library is
the one `graspforge library` makes."""

import json
import os
import shutil
import signal
import subprocess
import threading
import time
from pathlib import Path

import pytest

ray = pytest.importorskip("ray")

import graspforge  # noqa: E402
import graspforge.ray  # noqa: E402

from test_api import SHARED, binary  # noqa: E402


@pytest.fixture(scope="module")
def cluster():
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False, configure_logging=False)
    yield
    ray.shutdown()


def objects(tmp_path):
    """Six objects: the YCB meshes."""
    d = tmp_path / "objects"
    shutil.copytree(SHARED / "meshes" / "ycb", d)
    return d


def records_by_object(out: Path):
    lines = (out / "library.jsonl").read_text().splitlines()
    by = {}
    for line in lines:
        r = json.loads(line)
        by.setdefault(r["object_id"], []).append(line)
    return lines, by


def busy_workers():
    """The process ids of the workers running an object's task (Ray names a worker's
    process `ray::<task>` while it runs one)."""
    out = subprocess.run(["ps", "-eo", "pid,args"], capture_output=True, text=True).stdout
    return [int(line.split()[0]) for line in out.splitlines()[1:] if "ray::_object" in line]


def test_a_killed_worker_and_a_resumed_run_lose_and_duplicate_nothing(cluster, tmp_path):
    src = objects(tmp_path)
    out = tmp_path / "lib"
    options = dict(grasps_per_object=3, budget=150, backend="cpu", require="sound", scenes=False)
    killed = []

    def killer():
        # Kill one worker while it runs an object's task.
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not killed:
            busy = busy_workers()
            if busy:
                os.kill(busy[0], signal.SIGKILL)
                killed.append(busy[0])
                return
            time.sleep(0.05)

    t = threading.Thread(target=killer)
    t.start()
    summary = graspforge.ray.library(src, out, **options)
    t.join()
    assert killed, "no worker was busy to kill"
    # The killed worker's object was run again: every object once, none failed.
    assert summary["objects"] == 6 and summary["failed"] == 0, summary
    lines, by = records_by_object(out)
    assert sorted(by) == sorted(p.name for p in src.iterdir())
    assert all(len(v) == 3 for v in by.values()), {k: len(v) for k, v in by.items()}
    assert len(lines) == len(set(lines)) == summary["grasps"] == 18
    # A resumed run (a driver killed and started again) finds every object done.
    again = graspforge.ray.library(src, out, resume=True, **options)
    assert again["already_done"] == 6 and again["synthesized"] == 0
    assert records_by_object(out)[0] == lines
    # The same library as the command line's.
    cli_out = tmp_path / "cli"
    r = subprocess.run(
        [
            binary(), "library", src, "-o", cli_out, "--grasps-per-object", "3", "--budget", "150",
            "--backend", "cpu", "--require", "sound", "--no-scenes", "--no-thumbnails",
        ],
        capture_output=True,
        text=True,
    )
    assert r.returncode == 0, r.stderr
    assert (cli_out / "library.jsonl").read_text().splitlines() == lines


def test_a_driver_killed_mid_run_is_resumed(cluster, tmp_path):
    """Objects done before the driver died stay done; the rest are made once."""
    src = objects(tmp_path)
    out = tmp_path / "lib"
    options = dict(grasps_per_object=2, budget=120, backend="cpu", require="sound", scenes=False)
    # A first run over half of the objects stands for a driver killed halfway.
    first = tmp_path / "first"
    first.mkdir()
    for p in sorted(src.iterdir())[:3]:
        shutil.copy(p, first / p.name)
    graspforge.ray.library(first, out, **options)
    for p in sorted(src.iterdir())[:3]:
        assert graspforge.ray.is_done(out, p.name)
    # The resumed run over all of them.
    s = graspforge.ray.library(src, out, resume=True, **options)
    assert (s["already_done"], s["synthesized"], s["failed"]) == (3, 3, 0), s
    lines, by = records_by_object(out)
    assert len(lines) == len(set(lines)) == 12 and all(len(v) == 2 for v in by.values())


def test_a_resume_with_other_settings_is_refused(cluster, tmp_path):
    src = objects(tmp_path)
    out = tmp_path / "lib"
    graspforge.ray.library(src, out, grasps_per_object=1, budget=100, backend="cpu", require="sound", scenes=False)
    with pytest.raises(graspforge.GraspforgeError, match="--resume continues a run made with budget"):
        graspforge.ray.library(src, out, resume=True, grasps_per_object=1, budget=200, backend="cpu", require="sound")
