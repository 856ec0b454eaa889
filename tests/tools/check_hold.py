#!/usr/bin/env python3
"""Independent re-run of graspforge's physics hold test in MuJoCo, sharing no code
with graspforge (nor its physics engine, rapier, nor its convex decomposition, V-HACD).

    python3 tests/tools/check_hold.py SCENES.json [--json OUT] [--cache DIR] [--workers N]
    python3 tests/tools/check_hold.py --table OUT.json...
    python3 tests/tools/check_hold.py --self-test

SCENES.json is the "graspforge-hold-scenes" file (version 1) graspforge writes
(`graspforge quality GRASPS.jsonl --hold-scenes FILE.json`): the protocol, the object's
mesh file and scale, and per grasp the palm (a convex quadrilateral swept by a sphere),
the five digits (chains of three capsules, each hanging from its parent by a hinge at
the grasp's posture, with its limits and its full torque `torque_nm`) and graspforge's
own displacements, squeeze displacement and verdict. Everything is metres in the
object's frame.

The test, per grasp and per gravity direction d of the protocol's (six), each from the
grasp's initial state in a fresh world:
- the palm is fixed in the world; a digit that squeezes has at each of its three hinges
  a torsional spring of stiffness torque_nm / squeeze_rad whose set point rises
  linearly from the hinge's starting angle to squeeze_rad (0.3 rad) beyond it over
  ramp_s and then stays for the rest of the test: at the grasp's posture it flexes
  with torque_nm, more where the object pushes the digit back, less where it gives
  way (graspforge computes torque_nm as digit_force_n, 3 N, times the hinge's
  distance to the digit's tip; checked here to 1%; a scenes file without squeeze_rad,
  the first protocol, gets the torque itself), applied explicitly (stable at this
  timestep: the shortest spring period, a distal link's, is about 10 ms, 20 steps); viscous
  damping joint_damping_nms_per_rad at each hinge and its joint limits; a digit that
  does not squeeze is welded (its links fixed where they start). Links are solid
  capsules of the protocol's density, weightless (MuJoCo gravcomp 1: gravity acts on
  the object only); the hand collides with the object only (no self-collision);
- the object is a free rigid body of the protocol's mass, uniform density: its centre
  of mass and inertia are the solid mesh's when the mesh (its coincident vertices
  merged) is watertight, else the union of its convex pieces'; its collision shape is
  CoACD's convex decomposition of the mesh (see below); Coulomb friction
  protocol.friction between hand and object, no restitution;
- squeeze_s with no gravity (the squeezing digits close on the object), then gravity
  (gravity_m_s2) along d for hold_s. The squeeze displacement is how far the object's
  centre of mass moved during the squeeze (start to the moment gravity switches on);
  the displacement is the distance of the centre of mass at the end from where the
  squeeze left it; the grasp holds when all six are below pass_m (2 cm).
Printed: per grasp its line, the six displacements (cm), the squeeze displacement of
each (cm), MuJoCo's verdict and graspforge's; then the totals: grasps, the share that holds by each, the share where
both agree, the share that holds by both. --json OUT writes the same and, per grasp,
how far the squeeze alone moved the object, the hand's penetration into the convex
pieces at the start and the deepest seen (every 10 steps). --table sums such files
and lists the grasps where the verdicts differ (worst displacement and squeeze
displacement of each).

The object's mesh: the file's (trimesh), times scale, coincident vertices merged and
any holes closed by a fan from each boundary loop's centroid (bunny_16301 is open at
its base; CoACD would make an open mesh a thin double-walled shell).
CoACD (coacd.run_coacd) of that mesh: threshold 0.01 (concavity error, of the mesh's size: keeps
concave features a finger can hook, handles and rims), preprocess_mode auto (a
manifold remesh only where the mesh is not manifold), resolution 2000, MCTS 20 nodes /
150 iterations / depth 3, merge on, decimate to at most 256 vertices a hull, seed 0.
CoACD's time grows steeply as the threshold falls, and on some meshes it does not end
at 0.01 (tomato_soup_can: 0.05 took 40 s, 0.03 90 s, 0.02 270 s, 0.01 over 80 min): a
try that has not finished in COACD_SECONDS (600 s) is stopped and the next threshold
of COACD_THRESHOLDS (0.02, then 0.05, the last without a limit) is tried; the
threshold used is in --json's settings.coacd_threshold (and settings.coacd). The
limit is wall-clock time, so a busy machine may fall back where a quiet one would not:
the cache keeps the pieces and the threshold that made them.
Cached per (the mesh file's SHA-256, scale) under --cache (/tmp/graspforge-coacd): each
`quality --hold-scenes` run writes its own copy of the object, the same bytes each time.

MuJoCo settings, chosen for grasping fidelity (not to agree with graspforge):
- timestep 0.5 ms, integrator implicitfast: the links are light (about 10 g) and close
  fast under 0.06 to 0.3 N m (their damping's time constant is about 1 ms), so the damping is
  integrated implicitly and the step is small enough for their impacts; halving it
  (with the contact time constant) moves the self-test's displacements by under 0.5 mm;
- elliptic friction cones (the Coulomb cone itself, not a pyramid) and impratio 10
  (friction constraints ten times stiffer than the normal ones: static friction creeps
  far less; MuJoCo's advice for grasping);
- condim 3: point contacts with Coulomb sliding friction only, as between the
  protocol's rigid bodies (no torsional or rolling friction); multiccd on, so a face on
  a face or on a capsule touches at several points, not one;
- contacts and joint limits: solref 0.002 1 (a 2 ms time constant, 4 steps, critically
  damped: no bounce; for contacts, the protocol's contact_time_constant_s and
  contact_damping_ratio when the scenes carry them, which graspforge's rapier test uses too) and solimp 0.95 0.99 0.001, stiffer than MuJoCo's defaults (20 ms,
  0.9 to 0.95: with those the pinch below sinks 7 mm into the box); here the
  self-test's contacts sink under 0.3 mm at their worst (the fingers' impact) and 0.01
  to 0.06 mm at rest under 3.5 to 7 N a contact; margin 0; no restitution;
- the object's inertia is given (the shape's mass properties above), the links' come
  from their capsules and the density; the palm and welded links are world geometry.
Limits: MuJoCo's contacts are soft (a little penetration and creep); the object is
CoACD's convex pieces, which bulge out of concave regions a little (--json gives each
grasp's penetration at the start: the hull in the hand, the hand pushed out).

--self-test runs synthetic scenes (synthetic_scene, torques F d as graspforge's) and
checks: a 4 cm box pinched between two opposed straight squeezing digits holds in all
six directions; a pad pinch (locked proximal joints, the distal link's tip on the
face) presses with the torque over the lever (2 tau / lever, within 10%) and holds at
friction 0.5 (mu N > 2 m g) but slips at 0.05 (mu N < m g / 2) where only friction
holds it; the pinch's digits 8 cm away: the box falls g t^2 / 2 (within 1%) where
nothing is in the way and rests on the palm under -z; the same with no torque, 10 cm
aside (clear of the falling box): the digits do not turn under gravity (weightless,
within 1 mrad; they would under +-x); a cage of welded links
around a ball holds with friction 0.
Needs numpy, trimesh, mujoco and coacd (pip install numpy trimesh mujoco coacd).
"""
import argparse, hashlib, json, os, sys, tempfile

import numpy as np

COACD = dict(threshold=0.01, preprocess_mode="auto", resolution=2000, mcts_nodes=20,
             mcts_iterations=150, mcts_max_depth=3, merge=True, decimate=True,
             max_ch_vertex=256, seed=0)
# The thresholds tried in turn, each but the last for at most COACD_SECONDS (see the
# module docs).
COACD_THRESHOLDS = (COACD["threshold"], 0.02, 0.05)
COACD_SECONDS = 600
TIMESTEP = 0.0005
SOLREF = "0.002 1"
SOLIMP = "0.95 0.99 0.001"


def contact_solref(protocol):
    """The contacts' solref: the protocol's contact time constant and damping ratio
    (graspforge's rapier test uses the same spring), else SOLREF."""
    if "contact_time_constant_s" not in protocol:
        return SOLREF
    return f'{float(protocol["contact_time_constant_s"]):.9g} {float(protocol["contact_damping_ratio"]):.9g}'


PENETRATION_EVERY = 10  # steps


def fmt(v):
    return " ".join(f"{float(x):.9g}" for x in np.ravel(v))


# --- The object: mesh, convex decomposition, mass properties -------------------------

def load_mesh(path, scale):
    """The mesh (trimesh), scaled, its coincident vertices merged."""
    import trimesh
    m = trimesh.load(path, force="mesh", process=False)
    m = trimesh.Trimesh(np.asarray(m.vertices, float) * scale, np.asarray(m.faces, np.int64), process=False)
    m.merge_vertices(merge_tex=True, merge_norm=True)
    return m


def close_holes(m):
    """The mesh with each boundary loop closed by a fan from the loop's centroid (a scan
    open at its base, as bunny_16301, becomes a solid); unchanged when it has none."""
    import trimesh
    V, F = np.asarray(m.vertices, float), np.asarray(m.faces, np.int64)
    e = np.concatenate([F[:, [0, 1]], F[:, [1, 2]], F[:, [2, 0]]])
    _, inv, cnt = np.unique(np.sort(e, axis=1), axis=0, return_inverse=True, return_counts=True)
    border = [(int(a), int(b)) for a, b in e[cnt[inv.ravel()] == 1]]  # directed as in their faces
    if not border:
        return m
    out = {}
    for a, b in border:
        out.setdefault(a, []).append(b)
    V, fans, used = list(V), [], set()
    for a0, b0 in border:
        if (a0, b0) in used:
            continue
        loop, a = [], a0
        while True:
            nxt = [b for b in out[a] if (a, b) not in used]
            if not nxt:
                break
            used.add((a, nxt[0]))
            loop.append((a, nxt[0]))
            a = nxt[0]
            if a == a0:
                break
        c = len(V)
        V.append(np.mean([V[x] for x, _ in loop], axis=0))
        fans += [[b, a, c] for a, b in loop]  # the border's edges, the other way round
    return trimesh.Trimesh(np.array(V), np.concatenate([F, np.array(fans, np.int64)]), process=False)


def object_mesh(path, scale):
    """The object's surface as this check uses it: the file's mesh, scaled, coincident
    vertices merged, holes closed (close_holes)."""
    return close_holes(load_mesh(path, scale))


def decompose(path, scale, cache):
    """CoACD's convex pieces of the object's mesh (object_mesh), each closed shell of it on
    its own (coacd_shell), and the threshold that made them (COACD_THRESHOLDS): a list of
    (V, F) and a float, cached under `cache` (None: not cached)."""
    name = None
    if cache:
        # By the file's content: every `quality --hold-scenes` run writes its own copy
        # of the object next to its scenes, the same bytes for the same object.
        with open(path, "rb") as fh:
            content = hashlib.sha256(fh.read()).hexdigest()
        key = json.dumps([content, scale, COACD, "closed holes", "per shell"], sort_keys=True)
        name = os.path.join(cache, hashlib.sha1(key.encode()).hexdigest() + ".npz")
        if os.path.exists(name):
            z = np.load(name)
            threshold = float(z["threshold"]) if "threshold" in z else COACD["threshold"]
            return [(z[f"v{i}"], z[f"f{i}"]) for i in range(int(z["n"]))], threshold
    m = object_mesh(path, scale)
    for k, threshold in enumerate(COACD_THRESHOLDS):
        last = k == len(COACD_THRESHOLDS) - 1
        parts = decompose_within(m, threshold, None if last else COACD_SECONDS)
        if parts is not None:
            break
        print(f"note: CoACD at threshold {threshold} did not finish in {COACD_SECONDS} s; "
              f"trying {COACD_THRESHOLDS[k + 1]}", file=sys.stderr)
    import trimesh
    # Flat pieces (under 1 mm^3) are dropped: MuJoCo cannot make a solid of them.
    hulls = [(np.asarray(v, float), np.asarray(f, np.int64)) for v, f in parts
             if len(v) >= 4 and trimesh.convex.convex_hull(np.asarray(v, float)).volume > 1e-9]
    if name:
        os.makedirs(cache, exist_ok=True)
        arrays = {"n": np.array(len(hulls)), "threshold": np.array(threshold)}
        for i, (v, f) in enumerate(hulls):
            arrays[f"v{i}"], arrays[f"f{i}"] = v, f
        tmp = name + f".{os.getpid()}.tmp.npz"
        np.savez(tmp, **arrays)
        os.replace(tmp, name)
    return hulls, threshold


def decompose_within(m, threshold, seconds):
    """CoACD's pieces of mesh `m` at `threshold`, every shell on its own (coacd_shell);
    None when `seconds` (None: no limit) passed first: the work runs in a child process,
    stopped then."""
    if seconds is None:
        return decompose_now(m, threshold)
    import multiprocessing as mp, shutil
    folder = tempfile.mkdtemp(prefix="check-hold-coacd-")
    out = os.path.join(folder, "parts.npz")
    # A daemon, killed in any case: CoACD does not stop for a signal, and an
    # interrupted check must not wait for it.
    child = mp.get_context("fork").Process(target=_decompose_to, args=(m, threshold, out), daemon=True)
    try:
        child.start()
        child.join(seconds)
        if child.is_alive():
            return None
        if child.exitcode != 0:
            sys.exit(f"error: CoACD failed (exit {child.exitcode})")
        z = np.load(out)
        return [(z[f"v{i}"], z[f"f{i}"]) for i in range(int(z["n"]))]
    finally:
        if child.is_alive():
            child.kill()
            child.join()
        shutil.rmtree(folder, ignore_errors=True)


def _decompose_to(m, threshold, out):
    parts = decompose_now(m, threshold)
    arrays = {"n": np.array(len(parts))}
    for i, (v, f) in enumerate(parts):
        arrays[f"v{i}"], arrays[f"f{i}"] = np.asarray(v, float), np.asarray(f, np.int64)
    np.savez(out, **arrays)


def decompose_now(m, threshold):
    import coacd
    coacd.set_log_level("error")
    shells = m.split(only_watertight=False)
    parts = []
    for shell in (shells if len(shells) > 1 else [m]):
        parts += coacd_shell(shell, threshold)
    return parts


def coacd_shell(m, threshold):
    """CoACD's pieces of one shell at `threshold`: a closed, consistently wound one as it
    is (preprocess_mode off); another as COACD says (auto: remeshed where not manifold)."""
    import coacd
    closed = m.is_watertight and m.is_winding_consistent
    kw = dict(COACD, threshold=threshold)
    if closed:
        kw["preprocess_mode"] = "off"
    return coacd.run_coacd(coacd.Mesh(np.asarray(m.vertices, float), np.asarray(m.faces, np.int64)), **kw)


def mass_properties(path, scale, hulls, mass):
    """Centre of mass and inertia (about it, object frame) for uniform density and total
    `mass`: the solid mesh's when watertight, else the union of the convex pieces'."""
    import trimesh
    m = object_mesh(path, scale)
    if m.is_watertight and m.volume > 0:
        return np.asarray(m.center_mass, float), np.asarray(m.moment_inertia, float) * mass / m.mass, "mesh"
    pieces = [trimesh.convex.convex_hull(v) for v, _ in hulls]
    vols = np.array([p.volume for p in pieces])
    coms = np.array([p.center_mass for p in pieces])
    com = (vols[:, None] * coms).sum(0) / vols.sum()
    rho = mass / vols.sum()
    inertia = np.zeros((3, 3))
    for p, vol, c in zip(pieces, vols, coms):
        r = c - com
        inertia += np.asarray(p.moment_inertia) * rho / p.density + rho * vol * (r @ r * np.eye(3) - np.outer(r, r))
    return com, inertia, "convex pieces"


# --- The MuJoCo model -----------------------------------------------------------------

def palm_geoms(palm):
    """The rounded slab, exactly: the quadrilateral's prism (thickness 2 r) and a capsule
    along each edge (the points within r of a convex quadrilateral)."""
    q = np.asarray(palm["corners"], float)
    r = float(palm["radius"])
    c = q.mean(0)
    n = np.cross(q[1] - q[0], q[2] - q[0]) + np.cross(q[2] - q[0], q[3] - q[0])
    n /= np.linalg.norm(n)
    u = q[0] - c
    u /= np.linalg.norm(u)
    w = np.cross(n, u)
    q = q[np.argsort(np.arctan2((q - c) @ w, (q - c) @ u))]  # cyclic order
    prism = np.concatenate([q + r * n, q - r * n])
    asset = f'<mesh name="palm" vertex="{fmt(prism)}" inertia="shell"/>'
    geoms = ['<geom class="hand" type="mesh" mesh="palm"/>']
    for i in range(4):
        geoms.append(f'<geom class="hand" type="capsule" size="{r:.9g}" fromto="{fmt(q[i])} {fmt(q[(i + 1) % 4])}"/>')
    return asset, geoms


def link_geom(link, density):
    a, b, r = np.asarray(link["a"], float), np.asarray(link["b"], float), float(link["radius"])
    if np.linalg.norm(b - a) < 1e-7:
        return f'<geom class="hand" type="sphere" size="{r:.9g}" pos="{fmt(a)}" density="{density:.9g}"/>'
    return f'<geom class="hand" type="capsule" size="{r:.9g}" fromto="{fmt(a)} {fmt(b)}" density="{density:.9g}"/>'


def build_xml(protocol, hulls, com, inertia, grasp, timestep=None):
    mu = float(protocol["friction"])
    solref = contact_solref(protocol)
    density = float(protocol["link_density_kg_m3"])
    damping = float(protocol["joint_damping_nms_per_rad"])
    assets, world = [], []
    for i, (v, f) in enumerate(hulls):
        assets.append(f'<mesh name="hull{i}" vertex="{fmt(v)}" inertia="shell"/>')
    a, g = palm_geoms(grasp["palm"])
    assets.append(a)
    world += g
    joints = []
    for k, digit in enumerate(grasp["digits"]):
        links = digit["links"]
        if not digit.get("squeeze", False):
            world += [link_geom(l, density) for l in links]  # welded to the fixed palm
            continue
        opening, closing = "", ""
        for j, l in enumerate(links):
            jt = l["joint"]
            axis = np.asarray(jt["axis"], float)
            axis /= np.linalg.norm(axis)
            lo, hi = float(jt["min_rad"]), float(jt["max_rad"])
            name = f"d{k}j{j}"
            joints.append((name, float(jt["torque_nm"])))
            # gravcomp 1: the hand's weight is carried (gravity acts on the object only).
            opening += (f'<body name="d{k}l{j}" gravcomp="1"><joint name="{name}" type="hinge" pos="{fmt(jt["centre"])}" '
                        f'axis="{fmt(axis)}" range="{lo:.9g} {max(hi, lo + 1e-9):.9g}" limited="true" '
                        f'damping="{damping:.9g}"/>{link_geom(l, density)}')
            closing += "</body>"
        world.append(opening + closing)
    I = inertia
    full = fmt([I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[0, 2], I[1, 2]])
    obj = (f'<body name="object"><freejoint/><inertial pos="{fmt(com)}" mass="{float(protocol["object_mass_kg"]):.9g}" '
           f'fullinertia="{full}"/>' + "".join(f'<geom class="object" type="mesh" mesh="hull{i}"/>'
                                                for i in range(len(hulls))) + "</body>")
    return f"""<mujoco model="hold">
<compiler angle="radian" balanceinertia="true"/>
<option timestep="{timestep or TIMESTEP}" integrator="implicitfast" cone="elliptic" impratio="10" gravity="0 0 0">
  <flag multiccd="enable"/>
</option>
<default>
  <geom condim="3" friction="{mu:.9g} 0 0" solref="{solref}" solimp="{SOLIMP}" margin="0"/>
  <joint solreflimit="{SOLREF}" solimplimit="{SOLIMP}" armature="0"/>
  <default class="hand"><geom contype="1" conaffinity="0"/></default>
  <default class="object"><geom contype="0" conaffinity="1"/></default>
</default>
<asset>{"".join(assets)}</asset>
<worldbody>{"".join(world)}{obj}</worldbody>
</mujoco>""", joints


def simulate(xml, joints, protocol, directions=None, probe=False):
    """Per direction: the displacement (m) of the object's centre of mass from the end
    of the squeeze, the squeeze's own (m), and the deepest penetration (m); with probe,
    also the total normal force on the object at the end of the squeeze (N) and the
    largest turn of any hinge during the hold (rad). `joints`: (name, full torque)."""
    import mujoco
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    obj = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "object")
    ids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, j) for j, _ in joints]
    dofs = [m.jnt_dofadr[i] for i in ids]
    qadr = [m.jnt_qposadr[i] for i in ids]
    torque = np.array([t for _, t in joints], float)
    # A spring per hinge (the protocol's squeeze_rad): stiffness torque / delta, its set
    # point rising from the grasp's angle (0) to delta; without one (the first
    # protocol), the torque itself.
    delta = protocol.get("squeeze_rad")
    ramp = float(protocol["ramp_s"])
    nsq = int(round(float(protocol["squeeze_s"]) / m.opt.timestep))
    nhold = int(round(float(protocol["hold_s"]) / m.opt.timestep))
    g = float(protocol["gravity_m_s2"])
    out = []
    for direction in directions if directions is not None else protocol["directions"]:
        mujoco.mj_resetData(m, d)
        m.opt.gravity[:] = 0
        d.qfrc_applied[:] = 0
        mujoco.mj_forward(m, d)
        start = d.xipos[obj].copy()
        initial = max(0.0, -float(d.contact.dist[:d.ncon].min())) if d.ncon else 0.0
        deepest, normal, turn = initial, None, 0.0
        for step in range(nsq + nhold):
            # The torques (or the springs' set points) rise linearly over the ramp
            # (their value at the step's end), then stay.
            rise = min(1.0, (step + 1) * m.opt.timestep / ramp)
            if delta is None:
                d.qfrc_applied[dofs] = torque * rise
            else:
                d.qfrc_applied[dofs] = torque / float(delta) * (rise * float(delta) - d.qpos[qadr])
            if step == nsq:
                if probe:
                    normal = normal_force(m, d, obj)
                mujoco.mj_kinematics(m, d)
                settled = d.xipos[obj].copy()
                squeeze = float(np.linalg.norm(settled - start))
                q_settled = d.qpos[qadr].copy()
                dvec = np.asarray(direction, float)
                m.opt.gravity[:] = g * dvec / np.linalg.norm(dvec)
            mujoco.mj_step(m, d)
            if probe and step >= nsq and qadr:
                turn = max(turn, float(np.abs(d.qpos[qadr] - q_settled).max()))
            if step % PENETRATION_EVERY == 0 and d.ncon:
                deepest = max(deepest, -float(d.contact.dist[:d.ncon].min()))
        mujoco.mj_kinematics(m, d)  # xipos of the final qpos (mj_step leaves the previous one's)
        disp = float(np.linalg.norm(d.xipos[obj] - settled))
        # MuJoCo resets the state when it diverges: count that as falling, not holding.
        if not np.isfinite(disp) or d.warning[mujoco.mjtWarning.mjWARN_BADQACC].number > 0:
            disp = float("inf")
        out.append({"displacement_m": disp, "penetration_m": deepest, "initial_penetration_m": initial,
                    "squeeze_m": squeeze, "normal_n": normal, "turn_rad": turn})
    return out


def normal_force(m, d, obj):
    import mujoco
    f = np.zeros(6)
    total = 0.0
    for i in range(d.ncon):
        c = d.contact[i]
        if obj in (m.geom_bodyid[c.geom1], m.geom_bodyid[c.geom2]):
            mujoco.mj_contactForce(m, d, i, f)
            total += f[0]
    return total


# --- Running a scenes file ---------------------------------------------------------------

_WORK = {}


def _init(protocol, hulls, com, inertia):
    _WORK.update(protocol=protocol, hulls=hulls, com=com, inertia=inertia)


def _run_grasp(grasp):
    w = _WORK
    gf = grasp.get("graspforge") or {}
    outside = sum(not (l["joint"]["min_rad"] <= 0 <= l["joint"]["max_rad"])
                  for dg in grasp["digits"] if dg.get("squeeze") for l in dg["links"])
    try:
        xml, joints = build_xml(w["protocol"], w["hulls"], w["com"], w["inertia"], grasp)
        res = simulate(xml, joints, w["protocol"])
    except Exception as e:  # a scene MuJoCo cannot build: reported, not held
        print(f"line {grasp.get('line')}: {e}", file=sys.stderr)
        return {"line": grasp.get("line"), "error": str(e), "displacement_m": [float("inf")] * 6,
                "squeeze_displacement_m": float("inf"), "hold": False,
                "graspforge_displacement_m": gf.get("displacement_m"),
                "graspforge_squeeze_displacement_m": gf.get("squeeze_displacement_m"),
                "graspforge_hold": gf.get("hold")}
    disp = [r["displacement_m"] for r in res]
    return {
        "line": grasp.get("line"),
        "joints_outside_limits": outside,
        "displacement_m": disp,
        "squeeze_displacement_m": max(r["squeeze_m"] for r in res),
        "initial_penetration_mm": 1e3 * res[0]["initial_penetration_m"],
        "penetration_mm": 1e3 * max(r["penetration_m"] for r in res),
        "hold": bool(all(x < float(w["protocol"]["pass_m"]) for x in disp)),
        "graspforge_displacement_m": gf.get("displacement_m"),
        "graspforge_squeeze_displacement_m": gf.get("squeeze_displacement_m"),
        "graspforge_hold": gf.get("hold"),
    }


def totals(rows):
    n = len(rows)
    both = [r for r in rows if r.get("graspforge_hold") is not None]
    t = {"grasps": n, "hold": sum(r["hold"] for r in rows), "compared": len(both),
         "graspforge_hold": sum(bool(r["graspforge_hold"]) for r in both),
         "agree": sum(r["hold"] == bool(r["graspforge_hold"]) for r in both),
         "both_hold": sum(r["hold"] and bool(r["graspforge_hold"]) for r in both)}
    return t


def share(k, n):
    return f"{k}/{n} ({100 * k / n:.0f}%)" if n else "-"


PROTOCOL_KEYS = ("object_mass_kg", "friction", "digit_force_n", "ramp_s", "link_density_kg_m3",
                 "joint_damping_nms_per_rad", "squeeze_s", "hold_s", "gravity_m_s2", "directions", "pass_m")


def check_format(doc, name):
    """The protocol's fields and each hinge's torque_nm are there (the first draft's
    protocol-wide joint_torque_nm is not accepted); warns when a torque is not
    digit_force_n times the hinge's distance to its digit's tip (its last link's end)."""
    p = doc["protocol"]
    missing = [k for k in PROTOCOL_KEYS if k not in p]
    assert not missing, f"{name}: the protocol lacks {missing}"
    assert "joint_torque_nm" not in p, f"{name}: joint_torque_nm is the first draft's protocol"
    worst = 0.0
    for g in doc["grasps"]:
        for dg in g["digits"]:
            assert len(dg["links"]) == 3, f"{name} line {g.get('line')}: a digit of {len(dg['links'])} links"
            tip = np.asarray(dg["links"][-1]["b"], float)
            for l in dg["links"]:
                jt = l["joint"]
                assert "torque_nm" in jt, f"{name} line {g.get('line')}: a hinge without torque_nm"
                want = float(p["digit_force_n"]) * np.linalg.norm(np.asarray(jt["centre"], float) - tip)
                worst = max(worst, abs(float(jt["torque_nm"]) - want) / max(want, 1e-9))
    if worst > 0.01:
        print(f"warning: {name}: a hinge's torque_nm differs from digit_force_n x its distance to the tip "
              f"by {100 * worst:.1f}%", file=sys.stderr)


def check(scenes_path, cache, workers=2):
    doc = json.load(open(scenes_path))
    assert doc.get("format") == "graspforge-hold-scenes" and doc.get("version") == 1, f"{scenes_path}: not a v1 hold-scenes file"
    protocol, o = doc["protocol"], doc["object"]
    check_format(doc, scenes_path)
    scale = float(o.get("scale", 1.0))
    if "bounds_m" in o:  # optional: the object's box as graspforge loaded it, to check the frame
        lo, hi = load_mesh(o["path"], scale).bounds
        off = float(np.abs(np.asarray(o["bounds_m"], float) - np.array([lo, hi])).max())
        if off > 1e-4:
            print(f"warning: the mesh's bounds here differ from graspforge's by {1e3 * off:.2f} mm: "
                  "not the same frame?", file=sys.stderr)
    hulls, threshold = decompose(o["path"], scale, cache)
    com, inertia, source = mass_properties(o["path"], scale, hulls, float(protocol["object_mass_kg"]))
    args = (protocol, hulls, com, inertia)
    grasps = doc["grasps"]
    if workers > 1 and len(grasps) > 1:
        import multiprocessing as mp
        with mp.get_context("fork").Pool(workers, _init, args) as pool:
            rows = pool.map(_run_grasp, grasps, chunksize=1)
    else:
        _init(*args)
        rows = [_run_grasp(g) for g in grasps]
    return {"scenes": os.path.abspath(scenes_path), "object": o["path"], "scale": scale, "hulls": len(hulls),
            "centre_of_mass_m": com.tolist(), "mass_properties_of": source,
            "settings": {"timestep_s": TIMESTEP, "solref": SOLREF, "solimp": SOLIMP, "coacd": dict(COACD, threshold=threshold),
                         "coacd_threshold": threshold},
            "grasps": rows, "totals": totals(rows)}


def object_name(run):
    """The object's file name, or for graspforge's FILE.object.obj beside FILE.json the
    scenes file's folder (one folder per object)."""
    base = os.path.basename(run["object"])
    if base == os.path.splitext(os.path.basename(run["scenes"]))[0] + ".object.obj":
        return os.path.basename(os.path.dirname(os.path.abspath(run["scenes"]))) or base
    return base


def verdict(h):
    return "-" if h is None else ("hold" if h else "fail")


def report(run):
    lines = [f"{object_name(run)}: {run['hulls']} convex pieces, centre of mass of the {run['mass_properties_of']}",
             "line | displacement +x -x +y -y +z -z (cm) | squeeze mujoco, graspforge (cm) | mujoco | graspforge"]
    for r in run["grasps"]:
        d = " ".join(f"{100 * x:7.2f}" for x in r["displacement_m"])
        gs = r.get("graspforge_squeeze_displacement_m")
        sq = f"{100 * r['squeeze_displacement_m']:.2f}, " + ("-" if gs is None else f"{100 * gs:.2f}")
        lines.append(f"{r['line']} | {d} | {sq} | {verdict(r['hold'])} | {verdict(r['graspforge_hold'])}")
    t = run["totals"]
    lines.append(f"grasps {t['grasps']}; hold by mujoco {share(t['hold'], t['grasps'])}, by graspforge "
                 f"{share(t['graspforge_hold'], t['compared'])}; agree {share(t['agree'], t['compared'])}; "
                 f"hold by both {share(t['both_hold'], t['compared'])}")
    return "\n".join(lines)


def table(runs):
    lines = ["| object | grasps | hold (mujoco) | hold (graspforge) | agree | hold by both |", "|---|---|---|---|---|---|"]
    rows = []
    for run in runs:
        t = totals(run["grasps"])
        rows += run["grasps"]
        lines.append(f"| {object_name(run)} | {t['grasps']} | {share(t['hold'], t['grasps'])} | "
                     f"{share(t['graspforge_hold'], t['compared'])} | {share(t['agree'], t['compared'])} | "
                     f"{share(t['both_hold'], t['compared'])} |")
    t = totals(rows)
    lines.append(f"| **all** | {t['grasps']} | {share(t['hold'], t['grasps'])} | {share(t['graspforge_hold'], t['compared'])} | "
                 f"{share(t['agree'], t['compared'])} | {share(t['both_hold'], t['compared'])} |")
    lines += ["", "disagreements: object | line | graspforge worst, mujoco worst (cm) | squeeze graspforge, mujoco (cm) | hold by"]
    for run in runs:
        for r in run["grasps"]:
            if r.get("graspforge_hold") is None or r["hold"] == bool(r["graspforge_hold"]):
                continue
            gw = 100 * max(r["graspforge_displacement_m"])
            mw = 100 * max(r["displacement_m"])
            gs = r.get("graspforge_squeeze_displacement_m")
            gs = "-" if gs is None else f"{100 * gs:.2f}"
            lines.append(f"{object_name(run)} | {r['line']} | {gw:.2f}, {mw:.2f} | "
                         f"{gs}, {100 * r['squeeze_displacement_m']:.2f} | {'mujoco' if r['hold'] else 'graspforge'}")
    return "\n".join(lines)


# --- Self-test ------------------------------------------------------------------------------

PROTOCOL = {"object_mass_kg": 0.1, "friction": 0.5, "digit_force_n": 3.0, "squeeze_rad": 0.3, "ramp_s": 0.1, "link_density_kg_m3": 1100.0,
            "joint_damping_nms_per_rad": 0.01, "squeeze_s": 0.25, "hold_s": 1.0, "gravity_m_s2": 9.81,
            "directions": [[1, 0, 0], [-1, 0, 0], [0, 1, 0], [0, -1, 0], [0, 0, 1], [0, 0, -1]], "pass_m": 0.02}


def straight_digit(name, x, side, squeeze, z0=-0.02, length=0.06, radius=0.009, lo=-0.5, hi=0.9):
    """Three links standing up from z0 at (x, 0), flexing towards x = 0 (side: +1 for a
    digit at +x, whose tip then moves to -x)."""
    axis = [0.0, -1.0 * side, 0.0]
    zs = z0 + np.linspace(0, length, 4)
    links = [{"a": [x, 0.0, zs[j]], "b": [x, 0.0, zs[j + 1]], "radius": radius,
              "joint": {"centre": [x, 0.0, zs[j]], "axis": axis, "min_rad": lo, "max_rad": hi}} for j in range(3)]
    return {"name": name, "squeeze": squeeze, "links": links}


def cage_bar(name, out, radius=0.009, r_obj=0.02, gap=0.004):
    """A welded bar of a cage: up the side of a ball of radius r_obj (centred at the
    origin) on the side `out` (a unit vector in the xy plane), then over it to near the
    pole, its three links chords clear of the ball by about 2 mm."""
    out, up = np.asarray(out, float), np.array([0.0, 0.0, 1.0])
    R = r_obj + radius + gap
    pts = [R * out - 0.03 * up] + [R * (np.cos(t) * out + np.sin(t) * up) for t in (0.0, 0.75, 1.5)]
    links = [{"a": pts[j].tolist(), "b": pts[j + 1].tolist(), "radius": radius,
              "joint": {"centre": pts[j].tolist(), "axis": np.cross(out, up).tolist(), "min_rad": -0.5, "max_rad": 0.9}}
             for j in range(3)]
    return {"name": name, "squeeze": False, "links": links}


def pad_digit(name, side, h=0.02, radius=0.009, clear=0.003, tip_z=0.015):
    """A pad pinch of the box's face x = side * h: the two proximal joints locked (their
    range [0, 0]) with their links clear of the box, the distal link's joint at the
    box's bottom edge height and its tip touching the face at tip_z, so the normal force
    is the torque over the lever: tau / (tip_z + h)."""
    x0, x1 = side * (h + radius + clear), side * (h + radius)
    pts = [[x0, 0.0, -0.06], [x0, 0.0, -0.04], [x0, 0.0, -h], [x1, 0.0, tip_z]]
    ranges = [(0.0, 0.0), (0.0, 0.0), (-0.5, 0.9)]
    links = [{"a": pts[j], "b": pts[j + 1], "radius": radius,
              "joint": {"centre": pts[j], "axis": [0.0, -1.0 * side, 0.0], "min_rad": ranges[j][0],
                        "max_rad": ranges[j][1]}} for j in range(3)]
    return {"name": name, "squeeze": True, "links": links}


def set_torques(digits, force):
    """Each hinge's torque_nm as graspforge's: force times its distance to the tip."""
    for dg in digits:
        tip = np.asarray(dg["links"][-1]["b"], float)
        for l in dg["links"]:
            l["joint"]["torque_nm"] = float(force * np.linalg.norm(np.asarray(l["joint"]["centre"], float) - tip))
    return digits


def synthetic_scene(kind, folder):
    """A hold-scenes document for the self-test, its mesh written in `folder`; the object
    rests on the palm (below it, at -z), a 4 cm box unless said:
    "pinch": two opposed straight squeezing digits (3 free joints each) on the box's
    +-x faces, friction 0.5; "pad", "pad-slippery": a pad pinch (pad_digit), friction
    0.5 and 0.05; "far": the pinch's digits 8 cm from the box; "limp": the same with no
    torque, 10 cm aside in y; "cage": a 4 cm ball in a cage of four welded digits, friction 0."""
    import trimesh
    protocol = dict(PROTOCOL)
    h, pr, r = 0.02, 0.012, 0.009
    mesh = trimesh.creation.icosphere(subdivisions=3, radius=h) if kind == "cage" else \
        trimesh.creation.box(extents=[2 * h] * 3)
    path = os.path.join(folder, f"{kind}.obj")
    mesh.export(path)
    zp = -h - pr  # the palm's plane: its top face touches the object
    palm = {"corners": [[-0.06, -0.04, zp], [0.06, -0.04, zp], [0.06, 0.04, zp], [-0.06, 0.04, zp]], "radius": pr}
    if kind == "pinch":
        digits = [straight_digit("index", h + r, 1, True), straight_digit("thumb", -h - r, -1, True)]
    elif kind in ("pad", "pad-slippery"):
        digits = [pad_digit("index", 1), pad_digit("thumb", -1)]
        protocol["friction"] = 0.05 if kind == "pad-slippery" else 0.5
    elif kind == "limp":
        # 8 cm away in x and 10 cm aside in y, clear of the box falling along any axis;
        # under +-x gravity turns their (weightless) links about their hinges.
        digits = [straight_digit("index", h + 0.08 + r, 1, True), straight_digit("thumb", -h - 0.08 - r, -1, True)]
        for dg in digits:
            for l in dg["links"]:
                for k in ("a", "b"):
                    l[k][1] += 0.1
                l["joint"]["centre"][1] += 0.1
    elif kind == "far":
        # 8 cm away: no posture of the 6 cm digits reaches the box (at 5 cm the ramped
        # proximal torques, three times the distal ones, curl the tip into its edge).
        digits = [straight_digit("index", h + 0.08 + r, 1, True), straight_digit("thumb", -h - 0.08 - r, -1, True)]
    elif kind == "cage":
        digits = [cage_bar(n, o) for n, o in
                  zip(["index", "middle", "ring", "pinky"], [[1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, -1, 0]])]
        protocol["friction"] = 0.0
    else:
        raise ValueError(kind)
    set_torques(digits, 0.0 if kind == "limp" else protocol["digit_force_n"])
    return {"format": "graspforge-hold-scenes", "version": 1, "protocol": protocol,
            "object": {"path": path, "scale": 1.0},
            "grasps": [{"line": 1, "palm": palm, "digits": digits}]}


def self_test():
    """Runs the synthetic scenes; True when every check passes."""
    import shutil
    folder = tempfile.mkdtemp(prefix="check-hold-")
    ok = True
    for kind in ("pinch", "pad", "pad-slippery", "far", "limp", "cage"):
        doc = synthetic_scene(kind, folder)
        p, o = doc["protocol"], doc["object"]
        hulls, _ = decompose(o["path"], 1.0, None)
        com, inertia, _ = mass_properties(o["path"], 1.0, hulls, p["object_mass_kg"])
        xml, joints = build_xml(p, hulls, com, inertia, doc["grasps"][0])
        res = simulate(xml, joints, p, probe=True)
        disp = np.array([r["displacement_m"] for r in res])
        hold = bool((disp < p["pass_m"]).all())
        normal = res[0]["normal_n"]  # on the object, summed, at the end of the squeeze
        weight = p["object_mass_kg"] * p["gravity_m_s2"]
        fall = 0.5 * p["gravity_m_s2"] * p["hold_s"] ** 2
        lever = 0.015 + 0.02
        notes = ""
        # The directions nothing but friction resists: +-y (and +z but for "pinch",
        # whose distal links curl over the box); the palm is at -z, the digits at +-x.
        if kind == "pinch":
            passed = hold
        elif kind == "pad":
            tau = doc["grasps"][0]["digits"][0]["links"][2]["joint"]["torque_nm"]  # the distal hinge's
            want = 2 * tau / lever
            notes = f"; 2 tau / lever = {want:.2f} N"
            passed = hold and abs(normal - want) < 0.1 * want and p["friction"] * normal > 2 * weight
        elif kind == "pad-slippery":
            passed = (not hold) and p["friction"] * normal < 0.5 * weight and (disp[[2, 3, 4]] > p["pass_m"]).all()
        elif kind in ("far", "limp"):
            notes = f"; free fall g t^2 / 2 = {100 * fall:.2f} cm"
            passed = (not hold) and np.allclose(disp[[2, 3, 4]], fall, rtol=0.01) and disp[5] < p["pass_m"]
            # Where the box does not hit the digits (limp: nowhere).
            turn = max(res[k]["turn_rad"] for k in (range(6) if kind == "limp" else (2, 3, 4, 5)))
            notes += f"; the hinges turn under gravity by {1e3 * turn:.3f} mrad"
            if kind == "limp":
                passed = passed and turn < 1e-3
        else:
            passed = hold
        ok &= bool(passed)
        print(f"{kind:12s} friction {p['friction']:.2f}: displacement (cm) "
              + " ".join(f"{100 * x:.2f}" for x in disp)
              + f"; squeeze {100 * res[0]['squeeze_m']:.2f} cm; {'hold' if hold else 'fail'}; normal force {normal:.2f} N{notes}, mu N = "
              f"{p['friction'] * normal:.2f} N vs m g = {weight:.2f} N; deepest penetration "
              f"{1e3 * max(r['penetration_m'] for r in res):.3f} mm: {'ok' if passed else 'FAILED'}")
    shutil.rmtree(folder, ignore_errors=True)
    return ok


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scenes", nargs="?")
    ap.add_argument("--json")
    ap.add_argument("--cache", default="/tmp/graspforge-coacd")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--table", nargs="+")
    ap.add_argument("--self-test", action="store_true")
    a = ap.parse_args()
    if a.self_test:
        sys.exit(0 if self_test() else 1)
    if a.table:
        print(table([json.load(open(p)) for p in a.table]))
        return
    if not a.scenes:
        ap.error("SCENES.json, --table or --self-test")
    run = check(a.scenes, a.cache, a.workers)
    if a.json:
        json.dump(run, open(a.json, "w"), indent=1)
    print(report(run))


if __name__ == "__main__":
    main()
