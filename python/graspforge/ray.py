"""Grasp libraries on a Ray cluster: one task per object.

    import ray, graspforge.ray
    ray.init()                      # or ray.init(address="auto") on a cluster
    summary = graspforge.ray.library("meshes/", "lib/", grasps_per_object=10)

The library is the one ``graspforge library`` writes (``objects/<slug>/grasps.jsonl``
with its ``done.json``, ``library.jsonl``, the ``.npy`` arrays, ``summary.json``,
``report.html``), made by the same Rust code: each task synthesizes one object and
commits it atomically (records, then the completion marker), so a task killed with
its worker leaves nothing behind and Ray runs it again; a driver killed mid-run is
resumed by calling ``library(..., resume=True)`` again, which skips every object
already done. Nothing is lost and nothing is duplicated: an object's records are
written whole or not at all, and the library's files are made from the done
objects once, at the end. Every object's seed follows from its id, so a task run
twice writes the same bytes.

Slurm or Kubernetes job arrays keep working without Ray: ``graspforge library
--shard i/n`` per job, then ``graspforge merge``.
"""

from __future__ import annotations

import json
import time
from pathlib import Path
from typing import Any, Dict, Optional, Union

from . import GraspforgeError, _native


def _object(input: str, out: str, options: str, object_id: str) -> Dict[str, Any]:
    """One object's work, in a Ray worker: synthesize and commit it (the Python lock
    released while it runs)."""
    try:
        return json.loads(_native.library_object(input, out, options, object_id))
    except GraspforgeError as e:
        return {"id": object_id, "error": str(e)}


def library(
    input: Union[str, Path],
    out: Union[str, Path],
    grasps_per_object: int = 10,
    resume: bool = False,
    scenes: bool = True,
    thumbnails: bool = False,
    num_cpus_per_task: float = 1.0,
    max_retries: int = 3,
    **synth_options: Any,
) -> Dict[str, Any]:
    """A grasp library of every mesh in ``input`` (a folder, searched recursively,
    or a manifest file as ``graspforge library`` reads it) into ``out``, one Ray task
    per object, on the cluster ``ray.init`` connected to (started locally if none).

    ``synth_options``: those of :func:`graspforge.synthesize` (``budget``, ``hand``,
    ``model``, ``require``, ``seed``, ...). ``resume=True`` continues a library
    (the settings must be the ones it was made with). A task whose worker dies is
    retried up to ``max_retries`` times; an object that fails is logged in
    ``failures.jsonl`` and the run goes on. Returns the summary (``summary.json``),
    with every object short of ``grasps_per_object`` named in ``shortfalls``.
    """
    import ray

    if not ray.is_initialized():
        ray.init()
    # Paths absolute: workers on other nodes resolve them from their own folders.
    for key in ("model", "hand"):
        if key in synth_options and synth_options[key] is not None and Path(str(synth_options[key])).exists():
            synth_options[key] = str(Path(str(synth_options[key])).resolve())
    options = dict(synth_options, grasps=int(grasps_per_object))
    options.setdefault("scenes", bool(scenes))
    options.setdefault("thumbnails", bool(thumbnails))
    text = json.dumps(options)
    input, out = str(Path(input).resolve()), str(Path(out).resolve())
    start = time.monotonic()
    plan = json.loads(_native.library_begin(input, out, text, bool(resume)))
    todo = [e["id"] for e in plan["entries"] if not e["done"]]
    task = ray.remote(num_cpus=num_cpus_per_task, max_retries=max_retries, retry_exceptions=False)(_object)
    pending = {task.remote(input, out, text, i): i for i in todo}
    tally = {"synthesized": 0, "already_done": len(plan["entries"]) - len(todo), "failed": 0, "failures": [], "made": 0}
    while pending:
        ready, _ = ray.wait(list(pending), num_returns=1)
        for ref in ready:
            object_id = pending.pop(ref)
            try:
                r = ray.get(ref)
            except Exception as e:  # the task's worker died more often than retried
                r = {"id": object_id, "error": f"its task failed: {type(e).__name__}: {e}".splitlines()[0]}
            if "error" in r:
                print(f"warning: {object_id}: skipped: {r['error']}")
                tally["failed"] += 1
                tally["failures"].append([object_id, r["error"]])
                continue
            if r.get("already_done"):
                tally["already_done"] += 1
                continue
            tally["synthesized"] += 1
            tally["made"] += r["grasps"]
            if r.get("note"):
                print(r["note"])
    tally["seconds"] = time.monotonic() - start
    return json.loads(_native.library_finish(input, out, text, json.dumps(tally)))


def is_done(out: Union[str, Path], object_id: str) -> bool:
    """Whether the library in ``out`` holds ``object_id`` committed (its records and
    a completion marker that agrees with them)."""
    return bool(_native.library_is_done(str(out), str(object_id)))


__all__ = ["library", "is_done"]


def _main(argv: Optional[list] = None) -> None:
    """``python -m graspforge.ray INPUT OUT [--grasps-per-object N] [--resume]
    [--address A]``: a library on a Ray cluster, its summary printed as JSON."""
    import argparse

    import ray

    p = argparse.ArgumentParser(prog="python -m graspforge.ray", description=_main.__doc__)
    p.add_argument("input")
    p.add_argument("out")
    p.add_argument("--grasps-per-object", type=int, default=10)
    p.add_argument("--budget", type=int, default=600)
    p.add_argument("--resume", action="store_true")
    p.add_argument("--no-scenes", action="store_true")
    p.add_argument("--address", default=None)
    a = p.parse_args(argv)
    ray.init(address=a.address)
    s = library(a.input, a.out, a.grasps_per_object, resume=a.resume, scenes=not a.no_scenes, budget=a.budget)
    print(json.dumps(s))


if __name__ == "__main__":
    _main()
