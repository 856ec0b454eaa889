#!/usr/bin/env python3
"""Whether two builds of graspforge write the same bytes: `synth` (seeded) on the six
YCB objects of ../shared/meshes/ycb with the default hand and the WebXR right.glb
rig, `export` of each as glTF scenes, BVH and MANO, and `library` of the six, run by
each binary into its own folder; then every file both wrote is compared byte for byte
(the library's summary.json, which records its wall time, is left out, and the
folders' own paths are replaced before comparing). Prints each difference
and exits 1 on any:

    python3 tests/tools/identical.py BEFORE_BINARY AFTER_BINARY [--out DIR] [--grasps 4]

A refactor's check: build the commit before (`git worktree add`), then compare.
"""

import argparse
import filecmp
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SHARED = ROOT.parent / "shared"
# Written with wall times in them: not compared (every other file is).
TIMED = {"summary.json"}


def run(binary, out, grasps):
    ycb = sorted((SHARED / "meshes/ycb").iterdir())
    rig = SHARED / "hands/webxr-generic-hand/right.glb"
    for mesh in ycb:
        for hand, tag in [("default-right", "default"), (str(rig), "rig")]:
            d = out / f"{mesh.stem}-{tag}"
            subprocess.run([binary, "synth", str(mesh), "--grasps", str(grasps), "--hand", hand,
                            "--seed", "7", "-o", str(d)], check=True, capture_output=True)
            records = d / "grasps.jsonl"
            for fmt in ["gltf", "bvh", "mano"]:
                subprocess.run([binary, "export", str(records), str(mesh), "--format", fmt,
                                "-o", str(d / f"export-{fmt}")], check=True, capture_output=True)
    subprocess.run([binary, "library", str(SHARED / "meshes/ycb"), "--grasps-per-object", str(grasps),
                    "-o", str(out / "library")], check=True, capture_output=True)


def files(root):
    return sorted(p.relative_to(root) for p in root.rglob("*") if p.is_file() and p.name not in TIMED)


def normalised(path, folder):
    data = path.read_bytes()
    return data.replace(str(folder).encode(), b"OUT")


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("before")
    ap.add_argument("after")
    ap.add_argument("--out", default=None)
    ap.add_argument("--grasps", type=int, default=4)
    a = ap.parse_args()
    out = Path(a.out or tempfile.mkdtemp(prefix="graspforge-identical-"))
    dirs = {}
    for name, binary in [("before", a.before), ("after", a.after)]:
        dirs[name] = out / name
        run(binary, dirs[name], a.grasps)
    before, after = files(dirs["before"]), files(dirs["after"])
    bad = 0
    for rel in sorted(set(before) ^ set(after)):
        print(f"only in {'before' if rel in before else 'after'}: {rel}")
        bad += 1
    same = 0
    for rel in sorted(set(before) & set(after)):
        if normalised(dirs["before"] / rel, dirs["before"]) == normalised(dirs["after"] / rel, dirs["after"]):
            same += 1
        else:
            print(f"differs: {rel}")
            bad += 1
    print(f"{same} files identical, {bad} differences ({out})")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
