#!/usr/bin/env python3
"""Generates a library of N objects for the scale run (bench/scale/run.py):
primitives, unions of two primitives, and decimated variants of the shared meshes,
interleaved so that every hundred consecutive objects hold the same mix:

    python bench/scale/make_objects.py 1000 /tmp/scale/objects [--shared ../shared]

Needs numpy, trimesh, manifold3d (unions), fast-simplification (decimation) and
Pillow (trimesh reads the shared meshes' textures with it):
`pip install numpy trimesh manifold3d fast-simplification pillow`.
Objects are 4 to 20 cm across, in metres, named obj-NNNN-<kind>.<ext>.
"""

import argparse
import importlib.util
import sys
from pathlib import Path

for _module, _package in (("numpy", "numpy"), ("trimesh", "trimesh"), ("manifold3d", "manifold3d"), ("fast_simplification", "fast-simplification"), ("PIL", "pillow")):
    if importlib.util.find_spec(_module) is None:
        sys.exit(f"make_objects.py needs {_package}: pip install numpy trimesh manifold3d fast-simplification pillow")

import numpy as np
import trimesh

KINDS = ["box", "sphere", "cylinder", "capsule", "cone", "union", "union", "shared", "shared", "shared"]
SHARED_MESHES = [
    "meshes/stanford/bunny_1000.ply",
    "meshes/stanford/bunny_3851.ply",
    "meshes/stanford/dragon_10000.ply",
    "meshes/ycb/banana.obj",
    "meshes/ycb/mustard_bottle.obj",
    "meshes/ycb/power_drill.glb",
    "meshes/ycb/scissors.obj",
    "meshes/ycb/tomato_soup_can.obj",
    "meshes/ycb/cracker_box.stl",
]


def primitive(kind, rng):
    s = lambda lo, hi: float(rng.uniform(lo, hi))  # noqa: E731
    if kind == "box":
        return trimesh.creation.box(extents=[s(0.03, 0.12), s(0.03, 0.12), s(0.03, 0.2)])
    if kind == "sphere":
        return trimesh.creation.icosphere(subdivisions=3, radius=s(0.02, 0.06))
    if kind == "cylinder":
        return trimesh.creation.cylinder(radius=s(0.015, 0.05), height=s(0.05, 0.2), sections=48)
    if kind == "capsule":
        return trimesh.creation.capsule(height=s(0.04, 0.15), radius=s(0.015, 0.04), count=[24, 24])
    if kind == "cone":
        return trimesh.creation.cone(radius=s(0.02, 0.06), height=s(0.05, 0.15), sections=48)
    raise ValueError(kind)


def union(rng):
    a = primitive(str(rng.choice(["box", "sphere", "cylinder", "capsule"])), rng)
    b = primitive(str(rng.choice(["box", "sphere", "cylinder", "capsule"])), rng)
    b.apply_transform(trimesh.transformations.random_rotation_matrix(rng.random(3)))
    b.apply_translation(rng.uniform(-0.03, 0.03, 3))
    return trimesh.boolean.union([a, b], engine="manifold")


def decimated(shared, rng, cache):
    rel = SHARED_MESHES[int(rng.integers(len(SHARED_MESHES)))]
    if rel not in cache:
        m = trimesh.load(shared / rel, force="mesh")
        cache[rel] = m
    m = cache[rel].copy()
    keep = float(rng.uniform(0.2, 0.9))
    if len(m.faces) > 400:
        m = m.simplify_quadric_decimation(percent=1 - keep)
    size = float(np.max(m.extents))
    m.apply_scale(float(rng.uniform(0.06, 0.2)) / size)
    return m


def main():
    p = argparse.ArgumentParser()
    p.add_argument("count", type=int)
    p.add_argument("out", type=Path)
    p.add_argument("--shared", type=Path, default=Path(__file__).resolve().parents[3] / "shared")
    p.add_argument("--seed", type=int, default=1)
    a = p.parse_args()
    rng = np.random.default_rng(a.seed)
    a.out.mkdir(parents=True, exist_ok=True)
    cache = {}
    exts = ["obj", "ply", "stl"]
    for i in range(a.count):
        kind = KINDS[i % len(KINDS)]
        if kind == "union":
            m = union(rng)
        elif kind == "shared":
            m = decimated(a.shared, rng, cache)
        else:
            m = primitive(kind, rng)
        m.export(a.out / f"obj-{i:04d}-{kind}.{exts[i % 3]}")
    print(f"{a.count} objects in {a.out}")


if __name__ == "__main__":
    main()
