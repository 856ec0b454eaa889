#!/usr/bin/env python3
"""Measure whether graspforge's default grasps are believable, every line of issue 25 at
once, with independent tools where there are any:

    python3 tests/tools/believable.py OUT [--bin target/release/graspforge]
        [--python PYTHON] [--grasps 12] [--objects NAME,...] [-- SYNTH_ARGS...]

On the six YCB meshes of ../shared (banana, mustard bottle, tomato soup can, power
drill, scissors, cracker box) and four household shapes not in the repository
(tests/tools/shapes.py's mug, bottle, box and torus), at synth's defaults (plus SYNTH_ARGS)
with --grasps N (12):

- postures: `export --format mano` of every grasp, all objects together, against the
  376 captured human grasps of DexYCB (the reference for human-likeness) and, as a
  second reference of another style, the 367 GraspIt!-annotated grasps of
  YCB-Affordance, by tests/tools/check_natural.py (nearest-human median, joint
  profile, precision, recall, straight fingers; the per-joint table);
- hold: `quality --hold-scenes` and tests/tools/check_hold.py (MuJoCo, CoACD) on the
  same grasps: the share where the two verdicts agree and the share that holds in both;
- honest contact: the records with every wrist moved 30 cm along +x, through
  `quality --json`: the number of grasps in contact and that hold (both must be 0);
- validity and force closure by tests/tools/check_grasps.py (the scenes).

PYTHON (default: /tmp/venv/bin/python, else python3) needs numpy, scipy, trimesh,
mujoco, coacd and rtree. Everything lands in OUT; the summary is printed and written to
OUT/summary.json.
"""
import argparse, json, os, subprocess, sys, time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
SHARED = os.path.join(os.path.dirname(ROOT), "shared")
REFERENCE = os.path.join(SHARED, "data", "dexycb_mano", "dexycb_train_376.csv")
ANNOTATED = os.path.join(SHARED, "data", "ycb_affordance_mano", "mano_pose_367.csv")
YCB = ["banana.obj", "mustard_bottle.obj", "tomato_soup_can.obj", "power_drill.glb", "scissors.obj",
       "cracker_box.stl"]
SHAPES = ["mug.obj", "bottle.obj", "box.obj", "torus.obj"]


def run(cmd, **kw):
    print("$", " ".join(cmd), flush=True)
    return subprocess.run(cmd, check=True, **kw)


def main():
    argv = sys.argv[1:]
    extra = []
    if "--" in argv:
        i = argv.index("--")
        argv, extra = argv[:i], argv[i + 1:]
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--bin", default=os.path.join(ROOT, "target", "release", "graspforge"))
    default_py = "/tmp/venv/bin/python" if os.path.exists("/tmp/venv/bin/python") else "python3"
    ap.add_argument("--python", default=default_py)
    ap.add_argument("--grasps", type=int, default=12)
    ap.add_argument("--objects", default=None, help="comma-separated subset of the object names")
    ap.add_argument("--skip-hold", action="store_true", help="postures, contact and validity only")
    a = ap.parse_args(argv)
    out = os.path.abspath(a.out)
    os.makedirs(out, exist_ok=True)
    shapes = os.path.join(out, "shapes")
    run([sys.executable, os.path.join(HERE, "shapes.py"), shapes], stdout=subprocess.DEVNULL)
    meshes = [os.path.join(SHARED, "meshes", "ycb", m) for m in YCB]
    meshes += [os.path.join(shapes, m) for m in SHAPES]
    if a.objects:
        keep = a.objects.split(",")
        meshes = [m for m in meshes if os.path.splitext(os.path.basename(m))[0] in keep]
    synth_s = 0.0
    csv_rows, header = [], None
    moved_contact = moved_hold = moved_total = 0
    checks, holds = [], []
    for mesh in meshes:
        name = os.path.splitext(os.path.basename(mesh))[0]
        d = os.path.join(out, name)
        t = time.time()
        run([a.bin, "synth", mesh, "--grasps", str(a.grasps), "-o", d, "--no-thumbnails"] + extra,
            stdout=subprocess.DEVNULL)
        synth_s += time.time() - t
        grasps = os.path.join(d, "grasps.jsonl")
        run([a.bin, "export", grasps, mesh, "--format", "mano", "-o", os.path.join(d, "mano")],
            stdout=subprocess.DEVNULL)
        with open(os.path.join(d, "mano", "mano.csv")) as f:
            lines = f.read().splitlines()
        header = lines[0]
        csv_rows += lines[1:]
        if not a.skip_hold:
            hold = os.path.join(d, "hold.json")
            run([a.bin, "quality", grasps, mesh, "--json", "--hold-scenes", hold],
                stdout=open(os.path.join(d, "quality.json"), "w"))
            run([a.python, os.path.join(HERE, "check_hold.py"), hold, "--json",
                 os.path.join(d, "mujoco.json")], stdout=open(os.path.join(d, "mujoco.txt"), "w"))
            holds.append(os.path.join(d, "mujoco.json"))
        moved = os.path.join(d, "moved.jsonl")
        with open(grasps) as f, open(moved, "w") as g:
            for line in f:
                r = json.loads(line)
                r["wrist"]["translation"][0] += 0.3
                g.write(json.dumps(r) + "\n")
        q = subprocess.run([a.bin, "quality", moved, mesh, "--json"], check=True,
                           capture_output=True, text=True)
        for gq in json.loads(q.stdout)["grasps"]:
            moved_total += 1
            moved_contact += bool(gq["in_contact"])
            moved_hold += bool(gq.get("hold"))
        run([a.python, os.path.join(HERE, "check_grasps.py"), mesh, d, "--json",
             os.path.join(d, "check.json")], stdout=open(os.path.join(d, "check.txt"), "w"))
        checks.append(os.path.join(d, "check.json"))
    ours = os.path.join(out, "ours_mano.csv")
    with open(ours, "w") as f:
        f.write("\n".join([header] + csv_rows) + "\n")
    natural_json = os.path.join(out, "natural.json")
    nat = subprocess.run([a.python, os.path.join(HERE, "check_natural.py"), ours, REFERENCE,
                          "--json", natural_json], check=True, capture_output=True, text=True)
    print(nat.stdout)
    natural = json.load(open(natural_json))
    annotated_json = os.path.join(out, "natural_annotated.json")
    subprocess.run([a.python, os.path.join(HERE, "check_natural.py"), ours, ANNOTATED,
                    "--json", annotated_json], check=True, capture_output=True, text=True)
    annotated = json.load(open(annotated_json))
    summary = {"objects": [os.path.basename(m) for m in meshes], "grasps": len(csv_rows),
               "synth_s": round(synth_s, 1), "synth_args": extra,
               "natural": {k: natural[k] for k in natural if k != "nn_deg"},
               "natural_annotated": {k: annotated[k] for k in ("nn_deg_median", "profile_deg", "precision")},
               "moved_30cm": {"grasps": moved_total, "in_contact": moved_contact, "hold": moved_hold}}
    valid = fc = total = 0
    for c in checks:
        for gr in json.load(open(c))["grasps"]:
            total += 1
            valid += bool(gr["valid"])
            fc += bool(gr["force_closure"])
    summary["check"] = {"grasps": total, "valid": valid, "force_closure": fc}
    if holds:
        agree = both = ours_hold = theirs = n = 0
        for h in holds:
            for gr in json.load(open(h))["grasps"]:
                n += 1
                ours_hold += bool(gr["graspforge_hold"])
                theirs += bool(gr["hold"])
                agree += bool(gr["graspforge_hold"]) == gr["hold"]
                both += bool(gr["graspforge_hold"]) and gr["hold"]
        summary["hold"] = {"grasps": n, "graspforge": ours_hold, "mujoco": theirs,
                           "agree": agree, "both": both,
                           "agree_share": round(agree / max(n, 1), 3),
                           "both_share": round(both / max(n, 1), 3)}
    with open(os.path.join(out, "summary.json"), "w") as f:
        json.dump(summary, f, indent=1)
    print(json.dumps(summary, indent=1))


if __name__ == "__main__":
    main()
