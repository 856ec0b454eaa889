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

__all__ = ["GraspforgeError", "Hand", "load_mesh", "synthesize", "__version__"]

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
    v, f, _warnings = _native.load_mesh(str(path), units, float(scale))
    return v.reshape(-1, 3), f.reshape(-1, 3)


def synthesize(
    vertices: Any,
    faces: Any = None,
    grasps: int = 10,
    seed: int = 1,
    hand: str = "default-right",
    model: Optional[Union[str, Path]] = None,
    **synth_options: Any,
) -> Dict[str, Any]:
    """The ``grasps`` best distinct grasps of a mesh, as ``graspforge synth`` makes
    them.

    ``vertices`` (N, 3) float and ``faces`` (M, 3) int, or one object with
    ``.vertices`` and ``.faces`` (a trimesh.Trimesh). ``hand``: ``default-right``,
    ``default-left`` or a hand file (``.json``, a rigged ``.glb``/``.gltf``);
    ``model``: a grasp-space model file (default: the embedded models);
    ``synth_options``: any of :data:`SYNTH_OPTIONS` (``budget=600``,
    ``optimizer="dhc"``, ``backend="auto"``, ``require="force-closure"``, ...).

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
    options = dict(synth_options, grasps=int(grasps), seed=int(seed), hand=str(hand))
    if model is not None:
        options["model"] = str(model)
    text, centres = _native.synthesize(v, f, json.dumps(options))
    records: List[Dict[str, Any]] = [json.loads(line) for line in text.splitlines() if line.strip()]
    g = len(records)
    return {
        "posture": np.array([r["posture"] for r in records], dtype=np.float64).reshape(g, 45),
        "wrist_rotation": np.array([r["wrist"]["rotation"] for r in records], dtype=np.float64).reshape(g, 3),
        "wrist_translation": np.array([r["wrist"]["translation"] for r in records], dtype=np.float64).reshape(g, 3),
        "metric": np.array([r["metric"]["total"] for r in records], dtype=np.float64),
        "epsilon": np.array([r["epsilon"] for r in records], dtype=np.float64),
        "force_closure": np.array([bool(r["force_closure"]) for r in records], dtype=bool),
        "sensor_centers": np.asarray(centres, dtype=np.float64).reshape(g, -1, 3),
        "records": records,
    }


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
