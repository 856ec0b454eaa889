#!/usr/bin/env python3
"""A rigged hand's synthesis speed beside the default hand's, in one run: `graspforge
synth OBJECT --grasps G --hand H --no-thumbnails` for the default hands and the WebXR
generic hand's right.glb and left.glb, on YCB's banana and mustard bottle and two
household shapes not in the repository (tests/tools/shapes.py's ball and mug). Each
run is repeated R times, round-robin over hands and objects, and its least wall time
and least CPU time (user + system) kept; prints them per object, the totals, and each rig's ratio to the default hand of
its side:

    python3 bench/rig/run.py [--graspforge target/release/graspforge] [--grasps 8] [--repeats 3] [--out DIR]

The synth directories are left in --out for tests/tools/check_grasps.py.
"""

import argparse
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SHARED = ROOT.parent / "shared"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--graspforge", default=str(ROOT / "target/release/graspforge"))
    ap.add_argument("--grasps", type=int, default=8)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--out", default=None)
    a = ap.parse_args()
    out = Path(a.out or tempfile.mkdtemp(prefix="graspforge-rig-"))
    shapes = out / "shapes"
    subprocess.run([sys.executable, str(ROOT / "tests/tools/shapes.py"), str(shapes)], check=True, capture_output=True)
    objects = [SHARED / "meshes/ycb/banana.obj", SHARED / "meshes/ycb/mustard_bottle.obj", shapes / "ball.obj", shapes / "mug.obj"]
    webxr = SHARED / "hands/webxr-generic-hand"
    hands = [("default-right", "default-right"), ("right.glb", str(webxr / "right.glb")),
             ("default-left", "default-left"), ("left.glb", str(webxr / "left.glb"))]
    # Round-robin: each repeat runs every hand on every object, so that the machine's
    # drift from minute to minute (up to 30% here) falls on all hands alike.
    best = {}
    for _ in range(a.repeats):
        for obj in objects:
            for name, hand in hands:
                run_dir = out / name / obj.stem
                before = resource.getrusage(resource.RUSAGE_CHILDREN)
                t = time.perf_counter()
                subprocess.run([a.graspforge, "synth", str(obj), "--grasps", str(a.grasps), "--hand", hand,
                                "--no-thumbnails", "-o", str(run_dir)], check=True, capture_output=True)
                wall = time.perf_counter() - t
                after = resource.getrusage(resource.RUSAGE_CHILDREN)
                cpu = after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime
                w0, c0 = best.get((name, obj.stem), (float("inf"), float("inf")))
                best[(name, obj.stem)] = (min(w0, wall), min(c0, cpu))
    totals = {}
    print(f"{'hand':14} {'object':15} {'grasps':>6} {'wall s':>7} {'cpu s':>7}")
    for name, _ in hands:
        wall_total = cpu_total = 0.0
        for obj in objects:
            wall, cpu = best[(name, obj.stem)]
            grasps = sum(1 for _ in open(out / name / obj.stem / "grasps.jsonl"))
            print(f"{name:14} {obj.stem:15} {grasps:6} {wall:7.2f} {cpu:7.2f}")
            wall_total += wall
            cpu_total += cpu
        totals[name] = (wall_total, cpu_total)
        print(f"{name:14} {'(all)':15} {'':6} {wall_total:7.2f} {cpu_total:7.2f}")
    for rig, base in [("right.glb", "default-right"), ("left.glb", "default-left")]:
        w, c = (totals[rig][k] / totals[base][k] for k in (0, 1))
        print(f"{rig} / {base}: wall {w:.2f}x, cpu {c:.2f}x")
    print(f"synth directories in {out}")


if __name__ == "__main__":
    main()
