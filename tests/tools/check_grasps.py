#!/usr/bin/env python3
"""Independent check of synthesized grasps, sharing no code with graspforge.

    python3 tests/tools/check_grasps.py OBJECT_MESH SYNTH_DIR [--scale S] [--samples N] [--json OUT]
    python3 tests/tools/check_grasps.py --table OUT.json...

SYNTH_DIR is what `graspforge synth -o SYNTH_DIR` wrote; the check reads its glTF
scenes (scenes/grasp-NN.glb): the hand's mesh and the sensors (empty nodes whose
extras carry name, group and radius). The object is read from its own file with
trimesh (metres; --scale for other units). Per grasp:

- penetration: the hand's surface, every vertex of its mesh and N area-weighted
  samples of its triangles (default 3000), against the object: the sign of every
  point by the exact generalized winding number summed over every triangle
  (Jacobson et al. 2013; libigl's winding_number, brute force), the depth of every
  point inside as its distance to the nearest triangle (libigl's AABB tree, exact).
  Valid: no point more than 2 mm inside;
- contacts: sensors whose sphere is within 2 mm of the surface (|signed distance of
  the centre - radius| <= 2 mm), by brute force in numpy over every triangle (and
  libigl's answer for the same points must agree to 1e-6 m); valid: at least 3, from
  2 or more groups;
- overlap volume: 1 mm voxels (their centres) inside both the hand and the object,
  by libigl's fast winding numbers (exact ones near the threshold), in cm^3;
- force closure: the Ferrari-Canny epsilon (Q1, L1 norm: unit normal forces) of the
  contact sensors' closest points, friction 0.5, 8-edge cones, torques about the
  object's centre of mass (of the solid when the mesh, its coincident vertices
  merged, is watertight; else the area centroid of its surface) divided by its radius
  (the largest distance from that centre to a vertex), from the
  convex hull of the primitive wrenches (scipy's qhull); force closure when epsilon > 0.
  Set beside the `epsilon` graspforge wrote in SYNTH_DIR/grasps.jsonl (its own
  quickhull): the table's last column is the largest difference.

--table prints one row per checked run (object) from the JSON files, and the totals.
Needs numpy, scipy, trimesh and libigl (pip install numpy scipy trimesh libigl).
"""
import argparse, glob, json, os, struct, sys

import numpy as np

TOL = 0.002  # metres: 2 mm, for penetration and contact
VOXEL = 0.001  # metres: 1 mm voxels
MU = 0.5
CONE_EDGES = 8


def read_glb(path):
    data = open(path, "rb").read()
    assert data[:4] == b"glTF", path
    n = struct.unpack_from("<I", data, 12)[0]
    doc = json.loads(data[20:20 + n])
    off = 20 + n
    bin_len = struct.unpack_from("<I", data, off)[0]
    blob = data[off + 8:off + 8 + bin_len]

    def accessor(i):
        a = doc["accessors"][i]
        v = doc["bufferViews"][a["bufferView"]]
        start = v.get("byteOffset", 0) + a.get("byteOffset", 0)
        comps = {"SCALAR": 1, "VEC3": 3}[a["type"]]
        dtype = {5126: np.float32, 5125: np.uint32, 5123: np.uint16}[a["componentType"]]
        arr = np.frombuffer(blob, dtype=dtype, count=a["count"] * comps, offset=start)
        return arr.reshape(-1, comps) if comps > 1 else arr

    hands, sensors = [], []
    for node in doc["nodes"]:
        extra = node.get("extras", {}).get("graspforge_sensor")
        if extra:
            sensors.append((extra["name"], extra["group"], extra["radius_m"], np.array(node["translation"], float)))
        elif "mesh" in node and node.get("name", "").startswith("hand"):
            prim = doc["meshes"][node["mesh"]]["primitives"][0]
            v = accessor(prim["attributes"]["POSITION"]).astype(float)
            f = accessor(prim["indices"]).reshape(-1, 3).astype(np.int64)
            hands.append((v, f))
    assert len(hands) == 1, f"{path}: expected one hand mesh"
    return hands[0], sensors


def closest_on_triangles(p, a, b, c):
    """Closest points on triangles (a, b, c: (T, 3)) to points p (P, 3): (P, T, 3).
    Ericson's Voronoi-region method, vectorised."""
    P, T = p.shape[0], a.shape[0]
    p = p[:, None, :]
    ab, ac = (b - a)[None], (c - a)[None]
    ap = p - a[None]
    d1 = np.einsum("ptk,ptk->pt", np.broadcast_to(ab, (P, T, 3)), ap)
    d2 = np.einsum("ptk,ptk->pt", np.broadcast_to(ac, (P, T, 3)), ap)
    bp = p - b[None]
    d3 = np.einsum("ptk,ptk->pt", np.broadcast_to(ab, (P, T, 3)), bp)
    d4 = np.einsum("ptk,ptk->pt", np.broadcast_to(ac, (P, T, 3)), bp)
    cp = p - c[None]
    d5 = np.einsum("ptk,ptk->pt", np.broadcast_to(ab, (P, T, 3)), cp)
    d6 = np.einsum("ptk,ptk->pt", np.broadcast_to(ac, (P, T, 3)), cp)
    va = d3 * d6 - d5 * d4
    vb = d5 * d2 - d1 * d6
    vc = d1 * d4 - d3 * d2
    with np.errstate(divide="ignore", invalid="ignore"):
        denom = va + vb + vc
        v = np.where(denom != 0, vb / denom, 0.0)
        w = np.where(denom != 0, vc / denom, 0.0)
        out = a[None] + ab * v[..., None] + ac * w[..., None]
        # Edge regions (checked in reverse order of priority, so earlier wins).
        e_bc = (va <= 0) & ((d4 - d3) >= 0) & ((d5 - d6) >= 0)
        wbc = (d4 - d3) / ((d4 - d3) + (d5 - d6))
        out = np.where(e_bc[..., None], b[None] + (c - b)[None] * wbc[..., None], out)
        e_ac = (vb <= 0) & (d2 >= 0) & (d6 <= 0)
        wac = d2 / (d2 - d6)
        out = np.where(e_ac[..., None], a[None] + ac * wac[..., None], out)
        e_ab = (vc <= 0) & (d1 >= 0) & (d3 <= 0)
        vab = d1 / (d1 - d3)
        out = np.where(e_ab[..., None], a[None] + ab * vab[..., None], out)
    out = np.where(((d6 >= 0) & (d5 <= d6))[..., None], np.broadcast_to(c[None], out.shape), out)
    out = np.where(((d3 >= 0) & (d4 <= d3))[..., None], np.broadcast_to(b[None], out.shape), out)
    out = np.where(((d1 <= 0) & (d2 <= 0))[..., None], np.broadcast_to(a[None], out.shape), out)
    return out


def winding_numbers(p, a, b, c):
    """The exact generalized winding number at points p (P, 3) of triangles a, b, c."""
    A, B, C = a[None] - p[:, None], b[None] - p[:, None], c[None] - p[:, None]
    la, lb, lc = (np.linalg.norm(X, axis=2) for X in (A, B, C))
    num = np.einsum("ptk,ptk->pt", A, np.cross(B, C))
    den = la * lb * lc + np.einsum("ptk,ptk->pt", A, B) * lc + np.einsum("ptk,ptk->pt", A, C) * lb \
        + np.einsum("ptk,ptk->pt", B, C) * la
    return (2 * np.arctan2(num, den)).sum(axis=1) / (4 * np.pi)


class Object:
    def __init__(self, V, F):
        self.V, self.F = V, F
        self.a, self.b, self.c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
        self.lo, self.hi = V.min(axis=0), V.max(axis=0)

    def chunks(self, n, size):
        step = max(1, size // max(1, len(self.F)))
        for i in range(0, n, step):
            yield slice(i, min(n, i + step))

    def signed(self, p, want_points=False):
        """Brute force: the distance to the nearest triangle, negative inside (winding
        number above 0.5), and the closest points."""
        d = np.empty(len(p))
        q = np.empty((len(p), 3))
        for s in self.chunks(len(p), 500_000):
            x = closest_on_triangles(p[s], self.a, self.b, self.c)
            dist = np.linalg.norm(x - p[s][:, None], axis=2)
            k = dist.argmin(axis=1)
            d[s] = dist[np.arange(len(k)), k]
            q[s] = x[np.arange(len(k)), k]
            inside = winding_numbers(p[s], self.a, self.b, self.c) > 0.5
            d[s] = np.where(inside, -d[s], d[s])
        return (d, q) if want_points else d

    def inside(self, p):
        """Points that may be inside (in the box) get the exact winding number."""
        out = np.zeros(len(p), bool)
        box = np.all((p >= self.lo) & (p <= self.hi), axis=1)
        idx = np.nonzero(box)[0]
        for s in self.chunks(len(idx), 500_000):
            out[idx[s]] = winding_numbers(p[idx[s]], self.a, self.b, self.c) > 0.5
        return out


def inside_mesh(V, F, points):
    """Winding number above 0.5: libigl's fast winding number, and its exact one where
    the fast one is within 0.1 of the threshold."""
    import igl
    w = igl.fast_winding_number(V, F, points)
    unsure = np.abs(w - 0.5) < 0.1
    if unsure.any():
        w[unsure] = igl.winding_number(V, F, points[unsure])
    return w > 0.5


def surface_samples(V, F, n, rng):
    a, b, c = V[F[:, 0]], V[F[:, 1]], V[F[:, 2]]
    area = 0.5 * np.linalg.norm(np.cross(b - a, c - a), axis=1)
    t = rng.choice(len(F), size=n, p=area / area.sum())
    u, v = rng.random(n), rng.random(n)
    flip = u + v > 1
    u, v = np.where(flip, 1 - u, u), np.where(flip, 1 - v, v)
    return a[t] + (b[t] - a[t]) * u[:, None] + (c[t] - a[t]) * v[:, None]


def epsilon(points, normals, centre, radius):
    """Ferrari-Canny Q1 of contacts (inward unit normals), friction MU, CONE_EDGES."""
    from scipy.spatial import ConvexHull, QhullError
    wrenches = []
    for p, n in zip(points, normals):
        t1 = np.cross(n, [1.0, 0, 0] if abs(n[0]) < 0.9 else [0, 1.0, 0])
        t1 /= np.linalg.norm(t1)
        t2 = np.cross(n, t1)
        for k in range(CONE_EDGES):
            th = 2 * np.pi * k / CONE_EDGES
            f = n + MU * (np.cos(th) * t1 + np.sin(th) * t2)
            wrenches.append(np.concatenate([f, np.cross(p - centre, f) / radius]))
    W = np.array(wrenches)
    if len(W) < 7 or np.linalg.matrix_rank(W, tol=1e-9) < 6:
        return 0.0
    try:
        hull = ConvexHull(W)
    except QhullError:
        return 0.0
    offsets = hull.equations[:, -1]  # a . x + b <= 0 inside, |a| = 1
    return float(max(0.0, -offsets.max()))


def load_object(path, scale):
    import trimesh
    m = trimesh.load(path, force="mesh", process=False)
    V = np.asarray(m.vertices, float) * scale
    F = np.asarray(m.faces, np.int64)
    return Object(V, F), m


def check(object_path, synth_dir, scale=1.0, samples=3000, seed=1):
    import igl
    obj, tm = load_object(object_path, scale)
    try:
        # Watertight once coincident vertices are one (texture seams split them).
        welded = tm.copy()
        welded.merge_vertices(merge_tex=True, merge_norm=True)
        centre = np.asarray(welded.center_mass if welded.is_watertight else tm.centroid, float) * scale
    except Exception:
        centre = obj.V.mean(axis=0)
    radius = float(np.linalg.norm(obj.V - centre, axis=1).max())
    rng = np.random.default_rng(seed)
    rows = []
    # graspforge's own epsilon per rank, to set beside this one.
    records = os.path.join(synth_dir, "grasps.jsonl")
    theirs = [json.loads(l).get("epsilon") for l in open(records)] if os.path.exists(records) else []
    for scene in sorted(glob.glob(os.path.join(synth_dir, "scenes", "*.glb"))):
        rank = int(os.path.basename(scene).split("-")[1].split(".")[0])
        (HV, HF), sensors = read_glb(scene)
        pts = np.concatenate([HV, surface_samples(HV, HF, samples, rng)])
        # Only points in the object's box can be inside it.
        box = np.all((pts >= obj.lo) & (pts <= obj.hi), axis=1)
        inside_pts = pts[box][igl.winding_number(obj.V, obj.F, pts[box]) > 0.5] if box.any() else pts[:0]
        depth = 0.0
        if len(inside_pts):
            d2, _, _ = igl.point_mesh_squared_distance(inside_pts, obj.V, obj.F)
            depth = float(np.sqrt(d2.max()))
        centres = np.array([s[3] for s in sensors])
        sd, closest = obj.signed(centres, want_points=True)
        d2, _, _ = igl.point_mesh_squared_distance(centres, obj.V, obj.F)
        assert np.allclose(np.abs(sd), np.sqrt(d2), atol=1e-6), f"{scene}: numpy and libigl disagree"
        radii = np.array([s[2] for s in sensors])
        touching = np.abs(sd - radii) <= TOL
        groups = sorted({sensors[i][1] for i in np.nonzero(touching)[0]})
        # Overlap volume: voxel centres inside both.
        lo = np.maximum(HV.min(axis=0), obj.lo)
        hi = np.minimum(HV.max(axis=0), obj.hi)
        volume = 0.0
        if np.all(hi > lo):
            axes = [np.arange(lo[k] + VOXEL / 2, hi[k], VOXEL) for k in range(3)]
            grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
            if len(grid):
                g = grid[inside_mesh(HV, HF, grid)]
                if len(g):
                    volume = float(inside_mesh(obj.V, obj.F, g).sum()) * (VOXEL * 100) ** 3
        # Force closure at the contact sensors' closest points.
        idx = np.nonzero(touching)[0]
        normals = []
        for i in idx:
            v = centres[i] - closest[i]
            nv = np.linalg.norm(v)
            out = v / nv if nv > 1e-9 else np.zeros(3)
            normals.append(-out if sd[i] >= 0 else out)
        eps = epsilon(closest[idx], normals, centre, radius) if len(idx) else 0.0
        rows.append({
            "scene": os.path.basename(scene),
            "depth_mm": depth * 1e3,
            "contacts": int(touching.sum()),
            "groups": groups,
            "overlap_cm3": volume,
            "epsilon": eps,
            "force_closure": eps > 0,
            "graspforge_epsilon": theirs[rank - 1] if rank <= len(theirs) else None,
            "valid": bool(depth <= TOL and touching.sum() >= 3 and len(groups) >= 2),
        })
    return {"object": object_path, "dir": synth_dir, "grasps": rows}


def summary(run):
    g = run["grasps"]
    n = len(g)
    if n == 0:
        return {"object": os.path.basename(run["object"]), "grasps": 0}
    return {
        "object": os.path.basename(run["object"]),
        "grasps": n,
        "valid": sum(r["valid"] for r in g),
        "max_depth_mm": max(r["depth_mm"] for r in g),
        "median_overlap_cm3": float(np.median([r["overlap_cm3"] for r in g])),
        "force_closure": sum(r["force_closure"] for r in g),
        "median_contacts": float(np.median([r["contacts"] for r in g])),
        "max_epsilon_difference": max((abs(r["epsilon"] - r["graspforge_epsilon"]) for r in g
                                       if r.get("graspforge_epsilon") is not None), default=None),
    }


def table(runs):
    lines = ["| object | grasps | valid | max depth (mm) | median overlap (cm^3) | force closure | median contacts | max epsilon difference |",
             "|---|---|---|---|---|---|---|---|"]
    tot = {"grasps": 0, "valid": 0, "fc": 0, "overlaps": []}
    for run in runs:
        s = summary(run)
        if s["grasps"] == 0:
            lines.append(f"| {s['object']} | 0 | - | - | - | - | - | - |")
            continue
        lines.append(
            f"| {s['object']} | {s['grasps']} | {s['valid']} ({100 * s['valid'] / s['grasps']:.0f}%) | "
            f"{s['max_depth_mm']:.2f} | {s['median_overlap_cm3']:.3f} | {s['force_closure']} "
            f"({100 * s['force_closure'] / s['grasps']:.0f}%) | {s['median_contacts']:.0f} | "
            f"{'-' if s['max_epsilon_difference'] is None else format(s['max_epsilon_difference'], '.1e')} |")
        tot["grasps"] += s["grasps"]
        tot["valid"] += s["valid"]
        tot["fc"] += s["force_closure"]
        tot["overlaps"] += [r["overlap_cm3"] for r in run["grasps"]]
    if tot["grasps"]:
        lines.append(
            f"| **all** | {tot['grasps']} | {tot['valid']} ({100 * tot['valid'] / tot['grasps']:.1f}%) | | "
            f"{np.median(tot['overlaps']):.3f} | {tot['fc']} ({100 * tot['fc'] / tot['grasps']:.1f}%) | | |")
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mesh", nargs="?")
    ap.add_argument("dir", nargs="?")
    ap.add_argument("--scale", type=float, default=1.0)
    ap.add_argument("--samples", type=int, default=3000)
    ap.add_argument("--json")
    ap.add_argument("--table", nargs="+")
    a = ap.parse_args()
    if a.table:
        print(table([json.load(open(p)) for p in a.table]))
        return
    run = check(a.mesh, a.dir, a.scale, a.samples)
    if a.json:
        json.dump(run, open(a.json, "w"), indent=1)
    print(table([run]))


if __name__ == "__main__":
    main()
