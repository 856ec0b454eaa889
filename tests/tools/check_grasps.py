#!/usr/bin/env python3
"""Independent check of synthesized grasps, sharing no code with graspforge.

    python3 tests/tools/check_grasps.py OBJECT_MESH SYNTH_DIR [--scale S] [--samples N] [--json OUT]
    python3 tests/tools/check_grasps.py --table OUT.json...
    python3 tests/tools/check_grasps.py --compare-blender SCENE.glb... [--blender BLENDER]

SYNTH_DIR is what `graspforge synth -o SYNTH_DIR` wrote; the check reads its glTF
scenes (scenes/grasp-NN.glb). The object is read from its own file with trimesh
(metres; --scale for other units). A scene holds one of two hands:

- a capsule scene (the default hands): a mesh node named `hand*` whose vertices are
  the hand's surface as stored, and the sensors (empty nodes whose extras carry
  `graspforge_sensor`: name, group and radius);
- a rig scene (`--hand FILE.glb`): the user's skinned mesh (a node with `mesh` and
  `skin`) posed by its skeleton, with no sensors. Its surface is the skin as a viewer
  (and Blender) shows it: linear blend skinning exactly as glTF specifies,
  v' = sum_i w_i (G(joint_i) IBM_i) v, with G every node's global matrix from the
  node tree (TRS or matrix; parents from `children`) at the nodes' stored
  transforms (the grasp: the scenes' animation ends there), the skinned node's own
  transform ignored. Weights are divided by their sum as Blender's armature modifier
  does (a vertex whose weights sum to 1e-4 or less is left unskinned there, and is
  counted here). Texture seams split the skin's vertices: they are welded by their
  bind position (the seam gap after skinning is reported), and inside/outside of the
  skin is its generalized winding number (|w| > 0.5), so a skin that is not
  watertight still gets an overlap volume (whether it is watertight is reported).
  Contacts (validity) come from the skin: welded skin vertices within 2 mm of the object's
  surface (|signed distance| <= 2 mm), each in the group of the skin joint carrying
  most of its weight (`thumb-*`: thumb; `*-finger-phalanx-*` and `*-finger-tip`:
  fingers; `wrist` and `*-finger-metacarpal`: palm), valid when at least 3 from 2 or
  more groups; force closure takes the skin's surface contacts as below (vertices and
  area samples), along the object's inward normal at the closest point.
  A rig scene that did carry sensors would use them for contacts, and the skin for
  penetration all the same.

Per grasp:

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
  contact sensors' closest points and of the hand's surface's contacts (its vertices
  and 20,000 area samples of its triangles within 2 mm of the object's surface, by
  libigl's AABB distance, the sign by its winding number; one per 2 mm cell of
  the object's closest point, each pushing along the line from the hand's point to the
  object's closest point, as a sensor does; a rig's skin along the object's inward
  face normal: the phalanges and the palm hold as well as the pads),
  friction 0.5, 8-edge cones, torques about the
  object's centre of mass (of the solid when the mesh, its coincident vertices
  merged, is watertight; else the area centroid of its surface) divided by its radius
  (the largest distance from that centre to a vertex), from the
  convex hull of the primitive wrenches (scipy's qhull, joggled: QJ); force closure when epsilon > 0.
  Set beside the `epsilon` graspforge wrote in SYNTH_DIR/grasps.jsonl (its own
  quickhull, at one contact per sensor and per capsule, so the values differ): the
  table's last column counts the grasps whose verdict is graspforge's.

Rig scenes also report skin_depth_mm (the same depth: the posed skin's deepest point
inside the object), the skin's overlap and its contacts; graspforge's epsilon is not
set beside theirs (it is taken at graspforge's sensors, which the scene does not hold).

--table prints one row per checked run (object) from the JSON files, and the totals;
its skin-depth column is '-' for capsule runs.

--compare-blender imports each scene with Blender's own glTF importer
(tests/tools/blender_skin.py, run headless) and reports the largest and median
distance between this script's skinned vertices and Blender's evaluated mesh, at the
stored pose (the scene imported without its animation), at the animation's last
frame, and at the frame Blender opens on (its current frame, 1).
Needs numpy, scipy, trimesh and libigl (pip install numpy scipy trimesh libigl); --compare-blender
also Blender (tested with Debian's 3.4.1).
"""
import argparse, glob, json, os, struct, subprocess, sys, tempfile

import numpy as np

TOL = 0.002  # metres: 2 mm, for penetration and contact
VOXEL = 0.001  # metres: 1 mm voxels
MU = 0.5
CONE_EDGES = 8
CONTACT_SAMPLES = 20000  # area samples of the hand's surface for its contacts
EPS_ZERO = 1e-6  # an epsilon at or below this is 0 (qhull's joggle)


COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT2": 4, "MAT3": 9, "MAT4": 16}
COMPONENT_TYPES = {5120: np.int8, 5121: np.uint8, 5122: np.int16, 5123: np.uint16, 5125: np.uint32,
                   5126: np.float32}


def parse_glb(path):
    """The JSON and the binary chunk of a .glb."""
    data = open(path, "rb").read()
    assert data[:4] == b"glTF", path
    n = struct.unpack_from("<I", data, 12)[0]
    doc = json.loads(data[20:20 + n])
    off = 20 + n
    blob = b""
    if off + 8 <= len(data):
        bin_len = struct.unpack_from("<I", data, off)[0]
        blob = data[off + 8:off + 8 + bin_len]
    return doc, blob


def read_accessor(doc, blob, i):
    """Accessor i as an (count, components) array (byte strides honoured; normalized
    integers as floats in [0, 1] or [-1, 1], as glTF defines them)."""
    a = doc["accessors"][i]
    assert "sparse" not in a, "sparse accessors are not read"
    comps = COMPONENTS[a["type"]]
    dtype = np.dtype(COMPONENT_TYPES[a["componentType"]])
    if "bufferView" not in a:
        arr = np.zeros((a["count"], comps), dtype)
    else:
        v = doc["bufferViews"][a["bufferView"]]
        assert v.get("buffer", 0) == 0, "only the .glb's own buffer is read"
        start = v.get("byteOffset", 0) + a.get("byteOffset", 0)
        stride = v.get("byteStride") or comps * dtype.itemsize
        assert a["type"] not in ("MAT2", "MAT3") or dtype.itemsize == 4, "padded matrix columns"
        arr = np.ndarray((a["count"], comps), dtype, buffer=blob, offset=start,
                         strides=(stride, dtype.itemsize)).copy()
    if a.get("normalized") and dtype.kind in "iu":
        info = np.iinfo(dtype)
        arr = np.maximum(arr.astype(float) / info.max, -1.0)
    return arr


def quat_matrix(q):
    x, y, z, w = q
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def local_matrix(node):
    """A node's local transform: its matrix (column-major), or T * R * S."""
    if "matrix" in node:
        return np.array(node["matrix"], float).reshape(4, 4).T
    m = np.eye(4)
    r = np.array(node.get("rotation", [0, 0, 0, 1]), float)
    m[:3, :3] = quat_matrix(r / np.linalg.norm(r)) * np.array(node.get("scale", [1, 1, 1]), float)[None]
    m[:3, 3] = node.get("translation", [0, 0, 0])
    return m


def global_matrices(doc):
    """Every node's global matrix, its parents found from `children`."""
    nodes = doc.get("nodes", [])
    parent = {}
    for i, n in enumerate(nodes):
        for c in n.get("children", []):
            assert c not in parent, f"node {c} has two parents"
            parent[c] = i
    G = [None] * len(nodes)

    def g(i):
        if G[i] is None:
            chain = []
            while i is not None and G[i] is None:
                chain.append(i)
                i = parent.get(i)
                assert len(chain) <= len(nodes), "a cycle in the node tree"
            m = np.eye(4) if i is None else G[i]
            for k in reversed(chain):
                m = m @ local_matrix(nodes[k])
                G[k] = m
            return m
        return G[i]

    return [g(i) for i in range(len(nodes))], parent


def joint_group(name):
    """The opposition group of a WebXR skin joint (None when the name is not WebXR's)."""
    if name.startswith("thumb-"):
        return "thumb"
    if name == "wrist" or name.endswith("-metacarpal"):
        return "palm"
    if "-finger-" in name:
        return "fingers"
    return None


def weld(V, F):
    """Vertices at the same position as one: (first of each, its index per vertex)."""
    _, first, inverse = np.unique(V, axis=0, return_index=True, return_inverse=True)
    return first, inverse.reshape(-1)


def edge_watertight(F):
    """Every undirected edge in exactly two triangles, once each way."""
    e = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    e = e[e[:, 0] != e[:, 1]]
    directed, dcount = np.unique(e, axis=0, return_counts=True)
    und, ucount = np.unique(np.sort(e, axis=1), axis=0, return_counts=True)
    return bool(np.all(dcount == 1) and np.all(ucount == 2))


def skin_scene(doc, blob, node_index, G, parent):
    """The posed skin of skinned node node_index: linear blend skinning as glTF
    specifies (the node's own transform ignored), weights divided by their sum as
    Blender does. Returns a dict (see read_glb)."""
    node = doc["nodes"][node_index]
    skin = doc["skins"][node["skin"]]
    joints = skin["joints"]
    if "inverseBindMatrices" in skin:
        ibm = read_accessor(doc, blob, skin["inverseBindMatrices"]).reshape(-1, 4, 4).transpose(0, 2, 1).astype(float)
    else:
        ibm = np.tile(np.eye(4), (len(joints), 1, 1))
    M = np.stack([G[j] for j in joints]) @ ibm  # (J, 4, 4) joint matrices
    Vs, Fs, Js, Ws, rest = [], [], [], [], []
    base = 0
    for prim in doc["meshes"][node["mesh"]]["primitives"]:
        if prim.get("mode", 4) != 4:
            continue
        att = prim["attributes"]
        V = read_accessor(doc, blob, att["POSITION"]).astype(float)
        F = (read_accessor(doc, blob, prim["indices"]).reshape(-1, 3).astype(np.int64)
             if "indices" in prim else np.arange(len(V)).reshape(-1, 3))
        sets = sorted(int(k.split("_")[1]) for k in att if k.startswith("JOINTS_"))
        J = np.concatenate([read_accessor(doc, blob, att[f"JOINTS_{s}"]).astype(np.int64) for s in sets], axis=1)
        W = np.concatenate([read_accessor(doc, blob, att[f"WEIGHTS_{s}"]).astype(float) for s in sets], axis=1)
        Vs.append(V); Fs.append(F + base); Js.append(J); Ws.append(W)
        base += len(V)
    V, F, J, W = (np.concatenate(x) for x in (Vs, Fs, Js, Ws))
    W = np.where(W > 0, W, 0.0)
    assert J[W > 0].max() < len(joints), "a joint index past the skin's joints"
    total = W.sum(axis=1)
    unskinned = total <= 1e-4  # Blender's armature modifier leaves these as they are
    Wn = W / np.where(unskinned, 1.0, total)[:, None]
    S = np.einsum("vk,vkij->vij", Wn, M[J])  # per-vertex skinning matrix
    Vh = np.concatenate([V, np.ones((len(V), 1))], axis=1)
    posed = np.einsum("vij,vj->vi", S, Vh)[:, :3]
    if unskinned.any():
        posed[unskinned] = (Vh[unskinned] @ G[node_index].T)[:, :3]
    # Repeated joints in one vertex: glTF adds their weights (as here); Blender's
    # importer keeps the last one.
    repeated = sum(int(((J[:, a] == J[:, b]) & (W[:, a] > 0) & (W[:, b] > 0)).sum())
                   for a in range(J.shape[1]) for b in range(a + 1, J.shape[1]))
    names = [doc["nodes"][j].get("name", str(j)) for j in joints]
    # Per-joint weight (repeats added), for the group of each vertex.
    per_joint = np.zeros((len(V), len(joints)))
    np.add.at(per_joint, (np.repeat(np.arange(len(V)), J.shape[1]), J.ravel()), W.ravel())
    main = per_joint.argmax(axis=1)
    first, inverse = weld(V, F)
    Vw = posed[first]
    Fw = inverse[F]
    Fw = Fw[(Fw[:, 0] != Fw[:, 1]) & (Fw[:, 1] != Fw[:, 2]) & (Fw[:, 2] != Fw[:, 0])]
    seam_gap = float(np.linalg.norm(posed - Vw[inverse], axis=1).max())
    a, b, c = Vw[Fw[:, 0]], Vw[Fw[:, 1]], Vw[Fw[:, 2]]
    volume = float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6)
    return {
        "name": node.get("name", str(node_index)),
        "posed": posed,  # every vertex, in the file's order (for the Blender comparison)
        "V": Vw, "F": Fw,  # welded
        "groups": [joint_group(names[k]) for k in main[first]],
        "joint_names": names,
        "weight_sum": (float(total.min()), float(total.max())),
        "unskinned": int(unskinned.sum()),
        "repeated_joints": repeated,
        "seam_gap_m": seam_gap,
        "watertight": edge_watertight(Fw),
        "volume_m3": volume,
        "vertices": (len(V), len(Vw)),
        # Joints whose parent is not a joint of the skin (a flat skeleton: all of them but none).
        "joints_without_joint_parent": sum(parent.get(j) not in joints for j in joints),
        "joints_without_parent": [names[k] for k, j in enumerate(joints) if j not in parent],
    }


def animation_end_delta(doc, blob):
    """The largest difference between an animation's last key and the node's stored
    transform (quaternions up to sign), over every channel; None without animations."""
    worst = None
    for anim in doc.get("animations", []):
        for ch in anim["channels"]:
            path, n = ch["target"]["path"], ch["target"].get("node")
            if n is None or path == "weights":
                continue
            out = read_accessor(doc, blob, anim["samplers"][ch["sampler"]]["output"]).astype(float)
            if anim["samplers"][ch["sampler"]].get("interpolation") == "CUBICSPLINE":
                out = out[1::3]
            default = {"rotation": [0, 0, 0, 1], "translation": [0, 0, 0], "scale": [1, 1, 1]}[path]
            stored = np.array(doc["nodes"][n].get(path, default), float)
            d = np.abs(out[-1] - stored).max()
            if path == "rotation":
                d = min(d, np.abs(out[-1] + stored).max())
            worst = d if worst is None else max(worst, d)
    return None if worst is None else float(worst)


def read_glb(path):
    """The hand of a scene: {"kind": "capsule" | "rig", "V", "F" (the hand's surface),
    "sensors": [(name, group, radius, centre)], and for a rig the skin's details}."""
    doc, blob = parse_glb(path)

    def accessor(i):
        a = read_accessor(doc, blob, i)
        return a if a.shape[1] > 1 else a.reshape(-1)

    hands, sensors, skins = [], [], []
    G, parent = global_matrices(doc)
    for k, node in enumerate(doc["nodes"]):
        extra = node.get("extras", {}).get("graspforge_sensor")
        if extra:
            sensors.append((extra["name"], extra["group"], extra["radius_m"], np.array(node["translation"], float)))
        elif "mesh" in node and "skin" in node:
            skins.append(k)
        elif "mesh" in node and node.get("name", "").startswith("hand"):
            prim = doc["meshes"][node["mesh"]]["primitives"][0]
            v = accessor(prim["attributes"]["POSITION"]).astype(float)
            f = accessor(prim["indices"]).reshape(-1, 3).astype(np.int64)
            hands.append((v, f))
    if skins:
        assert len(skins) == 1, f"{path}: expected one skinned mesh"
        rig = skin_scene(doc, blob, skins[0], G, parent)
        rig["animation_end_delta"] = animation_end_delta(doc, blob)
        rig.update(kind="rig", sensors=sensors, doc=doc, blob=blob, G=G)
        return rig
    assert len(hands) == 1, f"{path}: expected one hand mesh"
    (v, f), = hands
    return {"kind": "capsule", "V": v, "F": f, "sensors": sensors, "doc": doc, "blob": blob, "G": G}


def scene_object(scene):
    """The world-space vertices of the scene's node named `object` (None without one)."""
    doc, blob, G = scene["doc"], scene["blob"], scene["G"]
    for k, node in enumerate(doc["nodes"]):
        if node.get("name") == "object" and "mesh" in node:
            V = np.concatenate([read_accessor(doc, blob, p["attributes"]["POSITION"]).astype(float)
                                for p in doc["meshes"][node["mesh"]]["primitives"]])
            return V @ G[k][:3, :3].T + G[k][:3, 3]
    return None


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


def inside_mesh(V, F, points, either_orientation=False):
    """Winding number above 0.5 (its magnitude, with either_orientation): libigl's fast
    winding number, and its exact one where the fast one is within 0.1 of the threshold."""
    import igl
    w = igl.fast_winding_number(V, F, points)
    if either_orientation:
        w = np.abs(w)
    unsure = np.abs(w - 0.5) < 0.1
    if unsure.any():
        w[unsure] = igl.winding_number(V, F, points[unsure])
        if either_orientation:
            w[unsure] = np.abs(w[unsure])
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
    # Joggled (qhull's QJ, as graspforge's own hull): many contacts on one flat face
    # give coplanar wrenches, on which plain qhull stops with a precision or topology
    # error (a box's grasps all did).
    try:
        hull = ConvexHull(W, qhull_options="QJ")
    except QhullError as e:
        print(f"qhull: {str(e).splitlines()[0]}", file=sys.stderr)
        return 0.0
    offsets = hull.equations[:, -1]  # a . x + b <= 0 inside, |a| = 1
    # The joggle moves a zero by about 1e-11 of the wrenches' scale (about 1): below
    # EPS_ZERO is none.
    eps = float(max(0.0, -offsets.max()))
    return eps if eps > EPS_ZERO else 0.0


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
        hand = read_glb(scene)
        HV, HF, sensors, rig = hand["V"], hand["F"], hand["sensors"], hand["kind"] == "rig"
        pts = np.concatenate([HV, surface_samples(HV, HF, samples, rng)])
        # Only points in the object's box can be inside it.
        box = np.all((pts >= obj.lo) & (pts <= obj.hi), axis=1)
        inside_pts = pts[box][igl.winding_number(obj.V, obj.F, pts[box]) > 0.5] if box.any() else pts[:0]
        depth = 0.0
        if len(inside_pts):
            d2, _, _ = igl.point_mesh_squared_distance(inside_pts, obj.V, obj.F)
            depth = float(np.sqrt(d2.max()))
        # The hand's surface contacts: its vertices and CONTACT_SAMPLES area samples of
        # its triangles within TOL of the surface (libigl's AABB distance, the sign by
        # the exact winding number), one per 2 mm cell of the object's closest point (a
        # capsule's long side has vertices at its ends only: the vertices alone miss
        # where it touches between them).
        cand = np.concatenate([HV, surface_samples(HV, HF, CONTACT_SAMPLES, rng)])
        cand = cand[np.all((cand >= obj.lo - TOL) & (cand <= obj.hi + TOL), axis=1)]
        surface_points, surface_normals = [], []
        if len(cand):
            d2, face, closest_c = igl.point_mesh_squared_distance(cand, obj.V, obj.F)
            close = np.sqrt(d2) <= TOL
            cand, face, closest_c = cand[close], face[close], closest_c[close]
        if len(cand):
            inside_c = inside_mesh(obj.V, obj.F, cand)
            n = np.cross(obj.b - obj.a, obj.c - obj.a)[face]
            face_n = n / np.linalg.norm(n, axis=1, keepdims=True)
            _, first = np.unique(np.floor(closest_c / TOL).astype(np.int64), axis=0, return_index=True)
            for i in np.sort(first):
                surface_points.append(closest_c[i])
                v = closest_c[i] - cand[i]
                nv = np.linalg.norm(v)
                if rig or nv <= 1e-6:
                    # A rig's skin along the object's inward face normal.
                    surface_normals.append(-face_n[i])
                else:
                    # The capsule hand pushes along the line from its surface to the
                    # object's closest point (as a sensor does).
                    surface_normals.append(v / nv if not inside_c[i] else -v / nv)
        # The skin's vertices' signed distances (a rig's contacts without sensors).
        near = np.nonzero(np.all((HV >= obj.lo - TOL) & (HV <= obj.hi + TOL), axis=1))[0]
        vsd = np.full(len(HV), np.inf)
        vclosest = np.zeros((len(HV), 3))
        if len(near) and not sensors:
            vsd[near], vclosest[near] = obj.signed(HV[near], want_points=True)
        if sensors:
            centres = np.array([s[3] for s in sensors])
            sd, closest = obj.signed(centres, want_points=True)
            d2, _, _ = igl.point_mesh_squared_distance(centres, obj.V, obj.F)
            assert np.allclose(np.abs(sd), np.sqrt(d2), atol=1e-6), f"{scene}: numpy and libigl disagree"
            radii = np.array([s[2] for s in sensors])
            touching = np.abs(sd - radii) <= TOL
            groups = sorted({sensors[i][1] for i in np.nonzero(touching)[0]})
        else:
            # Contacts from the posed skin: welded vertices within TOL of the surface.
            assert rig, f"{scene}: no sensors"
            sd, closest = vsd, vclosest
            touching = np.abs(sd) <= TOL
            groups = sorted({hand["groups"][i] for i in np.nonzero(touching)[0]} - {None})
        # Overlap volume: voxel centres inside both.
        lo = np.maximum(HV.min(axis=0), obj.lo)
        hi = np.minimum(HV.max(axis=0), obj.hi)
        volume = 0.0
        if np.all(hi > lo):
            axes = [np.arange(lo[k] + VOXEL / 2, hi[k], VOXEL) for k in range(3)]
            grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
            if len(grid):
                g = grid[inside_mesh(HV, HF, grid, either_orientation=rig)]
                if len(g):
                    volume = float(inside_mesh(obj.V, obj.F, g).sum()) * (VOXEL * 100) ** 3
        # Force closure at the contacts' closest points: the sensors' and the hand's
        # surface's (its phalanges and palm hold too), or the skin's.
        idx = np.nonzero(touching)[0]
        if sensors:
            normals = []
            for i in idx:
                v = centres[i] - closest[i]
                nv = np.linalg.norm(v)
                out = v / nv if nv > 1e-9 else np.zeros(3)
                normals.append(-out if sd[i] >= 0 else out)
            points = [closest[i] for i in idx] + surface_points
            normals += surface_normals
        else:
            points, normals = surface_points, surface_normals
        eps = epsilon(np.array(points), normals, centre, radius) if len(points) else 0.0
        row = {
            "scene": os.path.basename(scene),
            "depth_mm": depth * 1e3,
            "contacts": int(touching.sum()),
            "groups": groups,
            "overlap_cm3": volume,
            "epsilon": eps,
            "force_closure": eps > 0,
            # graspforge's, set beside (its contacts are one per sensor and primitive,
            # these every 2 mm cell of the hand's surface: the values differ, the
            # verdicts should not).
            "graspforge_epsilon": theirs[rank - 1] if rank <= len(theirs) and sensors else None,
            "valid": bool(depth <= TOL and touching.sum() >= 3 and len(groups) >= 2),
        }
        if rig:
            ov = scene_object(hand)
            row.update({
                "hand": "rig",
                "skin_depth_mm": depth * 1e3,
                "contact_source": "sensors" if sensors else "skin",
                "skin": {
                    "node": hand["name"],
                    "vertices": hand["vertices"][0], "welded_vertices": hand["vertices"][1],
                    "triangles": len(HF),
                    "watertight_welded": hand["watertight"],
                    "volume_cm3": hand["volume_m3"] * 1e6,
                    "seam_gap_mm": hand["seam_gap_m"] * 1e3,
                    "weight_sum": hand["weight_sum"],
                    "unskinned_vertices": hand["unskinned"],
                    "repeated_joints": hand["repeated_joints"],
                    "joints_without_joint_parent": hand["joints_without_joint_parent"],
                    "animation_end_delta": hand["animation_end_delta"],
                    "contact_groups": {g: int(sum(hand["groups"][i] == g for i in idx)) for g in ("thumb", "fingers", "palm")},
                },
                # The scene's object against the object's own file (largest box corner offset).
                "object_box_offset_mm": None if ov is None else float(
                    max(np.abs(ov.min(axis=0) - obj.lo).max(), np.abs(ov.max(axis=0) - obj.hi).max()) * 1e3),
            })
        rows.append(row)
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
        "max_skin_depth_mm": max((r["skin_depth_mm"] for r in g if r.get("skin_depth_mm") is not None), default=None),
        "median_overlap_cm3": float(np.median([r["overlap_cm3"] for r in g])),
        "force_closure": sum(r["force_closure"] for r in g),
        "median_contacts": float(np.median([r["contacts"] for r in g])),
        "force_closure_agrees": sum((r["graspforge_epsilon"] > 0) == r["force_closure"] for r in g
                                    if r.get("graspforge_epsilon") is not None),
        "force_closure_compared": sum(r.get("graspforge_epsilon") is not None for r in g),
    }


def table(runs):
    lines = ["| object | grasps | valid | max depth (mm) | max skin depth (mm) | median overlap (cm^3) | force closure | median contacts | force closure as graspforge's |",
             "|---|---|---|---|---|---|---|---|---|"]
    tot = {"grasps": 0, "valid": 0, "fc": 0, "overlaps": []}
    for run in runs:
        s = summary(run)
        if s["grasps"] == 0:
            lines.append(f"| {s['object']} | 0 | - | - | - | - | - | - | - |")
            continue
        lines.append(
            f"| {s['object']} | {s['grasps']} | {s['valid']} ({100 * s['valid'] / s['grasps']:.0f}%) | "
            f"{s['max_depth_mm']:.2f} | {'-' if s['max_skin_depth_mm'] is None else format(s['max_skin_depth_mm'], '.2f')} | "
            f"{s['median_overlap_cm3']:.3f} | {s['force_closure']} "
            f"({100 * s['force_closure'] / s['grasps']:.0f}%) | {s['median_contacts']:.0f} | "
            f"{'-' if not s['force_closure_compared'] else str(s['force_closure_agrees']) + '/' + str(s['force_closure_compared'])} |")
        tot["grasps"] += s["grasps"]
        tot["valid"] += s["valid"]
        tot["fc"] += s["force_closure"]
        tot["overlaps"] += [r["overlap_cm3"] for r in run["grasps"]]
    if tot["grasps"]:
        lines.append(
            f"| **all** | {tot['grasps']} | {tot['valid']} ({100 * tot['valid'] / tot['grasps']:.1f}%) | | | "
            f"{np.median(tot['overlaps']):.3f} | {tot['fc']} ({100 * tot['fc'] / tot['grasps']:.1f}%) | | |")
    return "\n".join(lines)


def compare_blender(scene, blender="blender", states=("stored", "end", "current")):
    """This script's skinned vertices against Blender's evaluated mesh (blender_skin.py)
    in each state: the largest and median distance in mm, matched by vertex order when
    Blender kept every vertex (the importer keeps the file's order without
    merge_vertices), else each Blender vertex to its nearest skinned vertex."""
    from scipy.spatial import cKDTree
    hand = read_glb(scene)
    assert hand["kind"] == "rig", f"{scene}: not a rig scene"
    P = hand["posed"]
    script = os.path.join(os.path.dirname(os.path.abspath(__file__)), "blender_skin.py")
    out = {"scene": scene, "vertices": len(P)}
    with tempfile.TemporaryDirectory() as tmp:
        for state in states:
            npy = os.path.join(tmp, f"{state}.npy")
            run = subprocess.run([blender, "-b", "--factory-startup", "--python", script, "--", scene, npy,
                                  "--state", state], capture_output=True, text=True)
            info = [json.loads(l.split(" ", 1)[1]) for l in run.stdout.splitlines() if l.startswith("BLENDER_SKIN ")]
            if run.returncode != 0 or not info or not os.path.exists(npy):
                raise RuntimeError(f"blender failed on {scene} ({state}):\n{run.stdout[-2000:]}\n{run.stderr[-2000:]}")
            B = np.load(npy)
            if len(B) == len(P):
                d, match = np.linalg.norm(B - P, axis=1), "order"
            else:
                d, match = cKDTree(P).query(B)[0], "nearest"
            out[state] = {"max_mm": float(d.max() * 1e3), "median_mm": float(np.median(d) * 1e3),
                          "match": match, "blender_vertices": len(B), "frame": info[0]["frame"],
                          "action": info[0]["action"]}
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("mesh", nargs="?")
    ap.add_argument("dir", nargs="?")
    ap.add_argument("--scale", type=float, default=1.0)
    ap.add_argument("--samples", type=int, default=3000)
    ap.add_argument("--json")
    ap.add_argument("--table", nargs="+")
    ap.add_argument("--compare-blender", nargs="+", metavar="SCENE")
    ap.add_argument("--blender", default="blender")
    a = ap.parse_args()
    if a.compare_blender:
        rows = [compare_blender(s, a.blender) for s in a.compare_blender]
        if a.json:
            json.dump(rows, open(a.json, "w"), indent=1)
        print("| scene | state (frame) | match | max (mm) | median (mm) |\n|---|---|---|---|---|")
        for r in rows:
            for state in ("stored", "end", "current"):
                s = r[state]
                print(f"| {r['scene']} | {state} ({s['frame']:g}) | {s['match']} | {s['max_mm']:.2e} | {s['median_mm']:.2e} |")
        return
    if a.table:
        print(table([json.load(open(p)) for p in a.table]))
        return
    run = check(a.mesh, a.dir, a.scale, a.samples)
    if a.json:
        json.dump(run, open(a.json, "w"), indent=1)
    print(table([run]))


if __name__ == "__main__":
    main()
