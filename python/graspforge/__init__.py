"""graspforge in Python: natural human grasps for arbitrary 3D objects.

    import graspforge, trimesh
    g = graspforge.synthesize(trimesh.creation.icosphere(radius=0.04), grasps=5)
    g["posture"].shape  # (5, 45)

Every function runs graspforge's own library (the Rust crate, through the compiled
extension ``graspforge._native``): the same seed and options give the same grasps as
``graspforge synth``. The Python lock is released while a synthesis runs, so threads
(or Ray tasks) run side by side. Errors are :class:`GraspforgeError` with the command
line's one-line message; arrays of the wrong shape, with NaN or empty are refused
before anything runs.
"""

from __future__ import annotations

import json
import os
import warnings
import stat
import tempfile
from pathlib import Path
from typing import Any, Dict, List, Optional, Tuple, Union

import numpy as np


def _quiet_vulkan_loader() -> None:
    """As the command does: Mesa's Vulkan drivers print `XDG_RUNTIME_DIR is invalid
    or not set` lines when it is unset (a container, a cluster job); it is pointed at
    a private folder (mode 0700, this user's) before any GPU is opened."""
    if os.environ.get("XDG_RUNTIME_DIR") or not hasattr(os, "getuid"):
        return
    d = Path(tempfile.gettempdir()) / f"graspforge-runtime-{os.getuid()}"
    try:
        d.mkdir(mode=0o700, exist_ok=True)
        st = d.lstat()
        if stat.S_ISDIR(st.st_mode) and st.st_uid == os.getuid() and st.st_mode & 0o077 == 0:
            os.environ["XDG_RUNTIME_DIR"] = str(d)
    except OSError:
        pass


_quiet_vulkan_loader()

from . import _native  # noqa: E402
from ._native import GraspforgeError  # noqa: E402

__all__ = ["GraspforgeError", "Hand", "evaluate", "export", "load_mesh", "quality", "synthesize", "train", "__version__"]

__version__ = _native.version()

#: The options :func:`synthesize` takes besides its named arguments, with
#: ``graspforge synth``'s defaults (the command line's option names, ``_`` for ``-``).
SYNTH_OPTIONS = tuple(o for o in _native.synth_options() if o not in ("grasps", "seed", "hand", "model"))


def _as_mesh(mesh: Any, faces: Any) -> Tuple[np.ndarray, np.ndarray]:
    """(vertices float64 (N, 3), faces int64 (M, 3)) from arrays or from an object
    with ``.vertices`` and ``.faces`` (a trimesh.Trimesh), checked."""
    if faces is None:
        if not (hasattr(mesh, "vertices") and hasattr(mesh, "faces")):
            raise GraspforgeError(
                "give vertices (N, 3) and faces (M, 3), or an object with .vertices and .faces (a trimesh.Trimesh)"
            )
        mesh, faces = mesh.vertices, mesh.faces
    try:
        v = np.asarray(mesh, dtype=np.float64)
    except (TypeError, ValueError) as e:
        raise GraspforgeError(f"vertices are not numbers: {e}") from None
    f = np.asarray(faces)
    if v.ndim != 2 or v.shape[1] != 3:
        raise GraspforgeError(f"vertices must have shape (N, 3), not {v.shape}")
    if f.ndim != 2 or f.shape[1] != 3:
        raise GraspforgeError(f"faces must have shape (M, 3), not {f.shape}")
    if v.shape[0] == 0 or f.shape[0] == 0:
        raise GraspforgeError(f"the mesh is empty: {v.shape[0]} vertices, {f.shape[0]} faces")
    if not np.isfinite(v).all():
        bad = int(np.argwhere(~np.isfinite(v))[0][0])
        raise GraspforgeError(f"vertex {bad} has a coordinate that is NaN or infinite")
    if f.dtype.kind not in "iu":
        if f.dtype.kind == "f" and np.isfinite(f).all() and (f == np.round(f)).all():
            f = f.astype(np.int64)
        else:
            raise GraspforgeError(f"faces must be integer vertex indices, not {f.dtype}")
    f = f.astype(np.int64, copy=False)
    if (f < 0).any() or (f >= v.shape[0]).any():
        t = int(np.argwhere((f < 0) | (f >= v.shape[0]))[0][0])
        raise GraspforgeError(f"face {t} refers to vertex {f[t].tolist()}, but there are {v.shape[0]} vertices")
    return np.ascontiguousarray(v), np.ascontiguousarray(f)


def load_mesh(path: Union[str, Path], units: str = "m", scale: float = 1.0) -> Tuple[np.ndarray, np.ndarray]:
    """A mesh file (OBJ, PLY, STL, glTF/GLB) as graspforge reads it: vertices
    (N, 3) float64 in metres and faces (M, 3) int64, welded and cleaned as every
    command cleans it (``units``: mm, cm, m or in; ``scale`` multiplies)."""
    v, f, load_warnings = _native.load_mesh(str(path), units, float(scale))
    _warn(load_warnings)
    return v.reshape(-1, 3), f.reshape(-1, 3)


def _warn(messages: List[str]) -> None:
    """Loading's warnings (an object out of hand scale: pass ``units="mm"`` for
    ``--units mm``) as Python warnings, from the caller's line."""
    for m in messages:
        warnings.warn(m, UserWarning, stacklevel=3)


def synthesize(
    vertices: Any,
    faces: Any = None,
    grasps: int = 10,
    seed: int = 1,
    hand: Optional[str] = None,
    model: Optional[Union[str, Path]] = None,
    **synth_options: Any,
) -> Dict[str, Any]:
    """The ``grasps`` best distinct grasps of a mesh, as ``graspforge synth`` makes
    them.

    ``vertices`` (N, 3) float and ``faces`` (M, 3) int, or one object with
    ``.vertices`` and ``.faces`` (a trimesh.Trimesh). ``hand``: ``default-right``,
    ``default-left`` or a hand file (``.json``, a rigged ``.glb``/``.gltf``; default:
    the model's hand, as ``graspforge synth``);
    ``model``: a grasp-space model file (default: the embedded models);
    ``synth_options``: any of :data:`SYNTH_OPTIONS` (``budget=600``,
    ``optimizer="dhc"``, ``backend="auto"``, ``require``: ``"hold"`` for fewer than 32
    grasps, else ``"force-closure"``, as ``graspforge synth``, ...; ``units``: the
    arrays' unit, ``"m"``, ``"mm"``, ``"cm"``, ``"in"`` or ``"auto"``, which reads
    millimetres or centimetres when metres would put the object out of hand scale).
    An object out of hand scale (its largest side over 3 m or under 5 mm) is warned
    of (a ``UserWarning`` naming its size and the unit that fixes it).

    Returns a dict of NumPy arrays, one row per grasp (G may be fewer than asked
    when fewer meet ``require``): ``posture`` (G, 45) exponential maps in MANO's
    joint order, ``wrist_rotation`` (G, 3) and ``wrist_translation`` (G, 3) (the hand
    frame in the object's), ``metric`` (G,), ``epsilon`` (G,), ``force_closure`` (G,)
    bool, ``sensor_centers`` (G, 18, 3), and ``records``: the JSON Lines records as
    dicts.
    """
    unknown = sorted(set(synth_options) - set(SYNTH_OPTIONS))
    if unknown:
        raise GraspforgeError(f"unknown option {unknown[0]} (known: {', '.join(SYNTH_OPTIONS)})")
    for key, value in (("grasps", grasps), ("seed", seed)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < (1 if key == "grasps" else 0):
            raise GraspforgeError(f"{key} must be a whole number{' of at least 1' if key == 'grasps' else ''}, not {value!r}")
    v, f = _as_mesh(vertices, faces)
    options = dict(synth_options, grasps=int(grasps), seed=int(seed))
    if hand is not None:
        options["hand"] = str(hand)
    if model is not None:
        options["model"] = str(model)
    text, centres, load_warnings = _native.synthesize(v, f, json.dumps(options))
    _warn(load_warnings)
    records: List[Dict[str, Any]] = [json.loads(line) for line in text.splitlines() if line.strip()]
    g = len(records)
    return {
        "posture": np.array([r["posture"] for r in records], dtype=np.float64).reshape(g, 45),
        "wrist_rotation": np.array([r["wrist"]["rotation"] for r in records], dtype=np.float64).reshape(g, 3),
        "wrist_translation": np.array([r["wrist"]["translation"] for r in records], dtype=np.float64).reshape(g, 3),
        "metric": np.array([r["metric"]["total"] for r in records], dtype=np.float64),
        "epsilon": np.array([r["epsilon"] for r in records], dtype=np.float64),
        "force_closure": np.array([bool(r["force_closure"]) for r in records], dtype=bool),
        "sensor_centers": np.asarray(centres, dtype=np.float64).reshape(g, -1, 3) if g else np.zeros((0, 18, 3)),
        "records": records,
    }


def _records_text(records: Any) -> str:
    """JSON Lines of grasp records: a path to a .jsonl file, a list of record dicts
    (``synthesize(...)["records"]``), or the dict ``synthesize`` returns."""
    if isinstance(records, dict) and "records" in records:
        records = records["records"]
    if isinstance(records, (str, Path)):
        try:
            return Path(records).read_text()
        except OSError as e:
            raise GraspforgeError(f"cannot read the records {records}: {e.strerror}") from None
    if not isinstance(records, (list, tuple)):
        raise GraspforgeError("records are a .jsonl path, a list of record dicts, or synthesize's result")
    return "".join(json.dumps(r) + "\n" for r in records)


def evaluate(records: Any, vertices: Any, faces: Any = None, backend: str = "auto", **metric_options: Any) -> Dict[str, Any]:
    """``graspforge eval`` in Python: every component of the grasp metric for each
    record on a mesh (each scored on its grasp type's pairs), on ``backend``
    (``auto``, ``gpu`` or ``cpu``). ``metric_options``: ``friction``,
    ``contact_tolerance_mm``, ``penetration_penalty``, ``penetration_allowance_mm``,
    ``units``, ``scale``.

    Returns ``metric`` (G,) (M, the total), ``contacts`` (G,), ``penetrating`` (G,)
    and ``evaluations``: per record the dict ``graspforge eval --json`` prints (the
    record with its ``metric``, ``sensors``, ``collisions``, ``pairs`` and
    ``angles``)."""
    v, f = _as_mesh(vertices, faces)
    options = dict(metric_options, backend=backend)
    text = _native.evaluate(_records_text(records), v, f, json.dumps(options))
    ev = [json.loads(line) for line in text.splitlines() if line.strip()]
    return {
        "metric": np.array([e["metric"]["total"] for e in ev], dtype=np.float64),
        "contacts": np.array([e["metric"]["contacts"] for e in ev], dtype=np.int64),
        "penetrating": np.array([e["metric"]["penetrating"] for e in ev], dtype=np.int64),
        "evaluations": ev,
    }


def quality(records: Any, vertices: Any, faces: Any = None, friction: float = 0.5, reference: Optional[Union[str, Path]] = None) -> Dict[str, Any]:
    """``graspforge quality`` in Python: the field's measures of each grasp (depth
    and volume of the drawn hand inside the object, contact, epsilon, force closure,
    the physics hold test) and of the set; with ``reference`` (a MANO pose CSV of
    human grasps), naturalness. Returns ``{"grasps": [...], "summary": {...},
    "naturalness": {...} or None}`` as ``graspforge quality --json`` prints it, plus
    ``hold`` (G,) and ``penetration_depth_m`` (G,) arrays."""
    v, f = _as_mesh(vertices, faces)
    options: Dict[str, Any] = {"friction": float(friction)}
    if reference is not None:
        options["reference"] = str(reference)
    out = json.loads(_native.quality(_records_text(records), v, f, json.dumps(options)))
    out["hold"] = np.array([g["hold"] for g in out["grasps"]], dtype=bool)
    out["penetration_depth_m"] = np.array([g["penetration_depth_m"] for g in out["grasps"]], dtype=np.float64)
    return out


def train(
    inputs: Any = (),
    format: str = "exp-map",
    output: Optional[Union[str, Path]] = None,
    hand: str = "default-right",
    **train_options: Any,
) -> Dict[str, Any]:
    """``graspforge train`` in Python: a grasp-space model set (PCA + GMM, K by BIC,
    tau; one model over all postures and one per class) from demonstration files of
    ``format`` (``exp-map``, ``glove``, ``bvh``, ``mano``, ``synthetic``), or from an
    array of postures (N, 45) (exponential maps in MANO's joint order, radians).
    ``train_options``: ``class_column``, ``labels`` (one per file), ``mapping``,
    ``sequence_column``, ``side`` (MANO rows' model), ``dims`` (2), ``max_k`` (10),
    ``seed``, ``restarts`` (3), ``tau_percentile`` (1). Writes the model file to
    ``output`` when given (what ``synthesize(model=...)`` reads). Returns the summary
    ``train --json`` prints, with ``model`` (the model file's JSON text)."""
    import tempfile as _tempfile

    files: List[str]
    with _tempfile.TemporaryDirectory() as tmp:
        if isinstance(inputs, np.ndarray) or (isinstance(inputs, (list, tuple)) and inputs and not isinstance(inputs[0], (str, Path))):
            p = np.asarray(inputs, dtype=np.float64)
            if p.ndim != 2 or p.shape[1] != 45:
                raise GraspforgeError(f"postures must have shape (N, 45), not {p.shape}")
            if not np.isfinite(p).all():
                raise GraspforgeError("a posture holds NaN or infinity")
            csv = Path(tmp) / "postures.csv"
            np.savetxt(csv, p, delimiter=",", fmt="%.9g")
            files, format = [str(csv)], "exp-map"
        else:
            files = [str(x) for x in ([inputs] if isinstance(inputs, (str, Path)) else inputs)]
        options = dict(train_options, format=format, hand=str(hand))
        model, summary = _native.train(files, json.dumps(options))
    if output is not None:
        Path(output).write_text(model)
    out = json.loads(summary)
    out["model"] = model
    return out


def export(
    records: Any,
    out: Union[str, Path],
    format: str = "gltf",
    vertices: Any = None,
    faces: Any = None,
    up_z: bool = False,
) -> str:
    """``graspforge export`` in Python: ``records`` (a .jsonl path, record dicts or
    :func:`synthesize`'s result) into the folder ``out`` as glTF scenes
    (``format="gltf"``, a glTF hand's own rig posed and animated; the object's
    ``vertices`` and ``faces``, or a trimesh, needed; ``up_z`` turns a Z-up scene
    upright), BVH motions (``bvh``) or MANO parameters (``mano``, for MANO's model
    of the records' side). Returns the line the command prints."""
    v = f = None
    if vertices is not None:
        v, f = _as_mesh(vertices, faces)
    options = {"format": format, "up_z": bool(up_z)}
    return _native.export(_records_text(records), str(out), v, f, json.dumps(options))


class Hand:
    """A hand graspforge synthesizes for: ``Hand("default-right")``,
    ``Hand("default-left")`` or a hand file. ``id``, ``side`` ("right"/"left"),
    ``length`` (metres), ``joint_names`` (15, MANO's order), ``joint_rest`` (15, 3:
    the flat hand's joint centres in the hand frame), ``sensor_names`` (18) and
    ``sensor_radii`` (18,)."""

    def __init__(self, spec: str = "default-right"):
        d = json.loads(_native.hand(str(spec)))
        self.spec = str(spec)
        self.id: str = d["id"]
        self.side: str = d["side"]
        self.length: float = float(d["length"])
        self.joint_names: List[str] = [j["name"] for j in d["joints"]]
        self.joint_rest = np.array([j["rest"] for j in d["joints"]], dtype=np.float64)
        self.sensor_names: List[str] = [s["name"] for s in d["sensors"]]
        self.sensor_groups: List[str] = [s["group"] for s in d["sensors"]]
        self.sensor_radii = np.array([s["radius"] for s in d["sensors"]], dtype=np.float64)

    def __repr__(self) -> str:
        return f"Hand({self.spec!r}: {self.id}, {self.side}, {self.length * 1000:.0f} mm)"
