#!/usr/bin/env python3
"""Independent check of how human a set of hand postures is, sharing no code with
graspforge (numpy only):

    python3 tests/tools/check_natural.py OURS.csv REFERENCE.csv [--exclude-objects A,B] [--json OUT]

Both files are MANO pose CSVs (the layout `export --format mano` writes and
`train --format mano` reads: columns j0_x .. j14_z, axis-angle per joint in MANO's
joint order, relative to the flat hand). Measures, as issue 25 defines them:

- distance of two postures: the mean over the 15 joints of the geodesic angle
  between their rotations (degrees);
- per posture of OURS, the distance to its nearest REFERENCE posture (`nn_deg`);
- precision: the share of OURS inside some reference posture's 3-NN ball (the
  distance from that reference posture to its third nearest other reference
  posture); recall: the share of the reference inside some posture of OURS's 3-NN
  ball (Kynkaanniemi et al. 2019);
- joint profile: the mean over the 15 joints of |mean rotation angle of OURS - mean
  rotation angle of the reference| (degrees; independent of axis conventions);
- straight fingers: the share of fingers (index, middle, ring, little) of OURS whose
  MCP, PIP and DIP rotation angles add up to under 30 degrees (captured hands almost
  never hold a finger straight in a grasp), and the same share of the reference.

The reference for human-likeness is the captured one, DexYCB
(`../shared/data/dexycb_mano/dexycb_train_376.csv`); YCB-Affordance's grasps
(`../shared/data/ycb_affordance_mano/mano_pose_367.csv`) were posed by people in
GraspIt!, not captured, and are a second reference of that annotation style.
`--mirror` reads OURS as left-hand MANO poses and mirrors them onto the right hand
(axis-angle (x, -y, -z)) before comparing with a right-hand reference.

`--exclude-objects` drops reference rows whose `object` column contains any of the
given substrings (to measure a reference's own objects against the others').
"""
import argparse, csv, json, sys

import numpy as np

JOINTS = 15


def read(path, exclude=(), only=(), mirror=False):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        sys.exit(f"{path}: no rows")
    cols = [f"j{j}_{a}" for j in range(JOINTS) for a in "xyz"]
    out, names = [], []
    for r in rows:
        obj = r.get("object", "")
        if exclude and any(e in obj for e in exclude):
            continue
        if only and not any(o in obj for o in only):
            continue
        out.append([float(r[c]) for c in cols])
        names.append(obj)
    out = np.asarray(out, float).reshape(-1, JOINTS, 3)
    if mirror:
        out = out * np.array([1.0, -1.0, -1.0])
    return out, names


# MANO's joint order: index 0-2, middle 3-5, pinky 6-8, ring 9-11, thumb 12-14.
FINGERS = [(0, 1, 2), (3, 4, 5), (6, 7, 8), (9, 10, 11)]
STRAIGHT_DEG = 30.0


def straight_share(poses):
    """The share of fingers whose MCP + PIP + DIP rotation angles are under 30 deg."""
    ang = np.degrees(np.linalg.norm(poses, axis=2))
    total = np.stack([ang[:, list(f)].sum(axis=1) for f in FINGERS], axis=1)
    return float(np.mean(total < STRAIGHT_DEG))


def rotations(v):
    """Rodrigues: rotation matrices (..., 3, 3) of rotation vectors (..., 3)."""
    theta = np.linalg.norm(v, axis=-1, keepdims=True)
    k = np.where(theta > 1e-12, v / np.maximum(theta, 1e-12), 0.0)
    K = np.zeros(v.shape[:-1] + (3, 3))
    K[..., 0, 1], K[..., 0, 2] = -k[..., 2], k[..., 1]
    K[..., 1, 0], K[..., 1, 2] = k[..., 2], -k[..., 0]
    K[..., 2, 0], K[..., 2, 1] = -k[..., 1], k[..., 0]
    s, c = np.sin(theta)[..., None], np.cos(theta)[..., None]
    return np.eye(3) + s * K + (1 - c) * (K @ K)


def distances(a, b):
    """(len(a), len(b)) mean per-joint geodesic angles, degrees."""
    ra, rb = rotations(a), rotations(b)  # (A, 15, 3, 3), (B, 15, 3, 3)
    # trace(Ra^T Rb) for every pair and joint.
    tr = np.einsum("ajkl,bjkl->abj", ra, rb)
    ang = np.arccos(np.clip(0.5 * (tr - 1.0), -1.0, 1.0))
    return np.degrees(ang.mean(axis=2))


def kth_radius(d, k=3, self_set=True):
    s = np.sort(d, axis=1)
    return s[:, k] if self_set else s[:, k - 1]


def measure(ours, ref):
    d = distances(ours, ref)
    nn = d.min(axis=1)
    r_ref = kth_radius(distances(ref, ref))
    precision = float(np.mean((d <= r_ref[None, :]).any(axis=1)))
    if len(ours) > 3:
        r_ours = kth_radius(distances(ours, ours))
        recall = float(np.mean((d <= r_ours[:, None]).any(axis=0)))
    else:
        recall = float("nan")
    ang_o = np.degrees(np.linalg.norm(ours, axis=2)).mean(axis=0)
    ang_r = np.degrees(np.linalg.norm(ref, axis=2)).mean(axis=0)
    return {
        "postures": len(ours),
        "reference": len(ref),
        "nn_deg_median": float(np.median(nn)),
        "nn_deg_mean": float(np.mean(nn)),
        "precision": precision,
        "recall": recall,
        "profile_deg": float(np.mean(np.abs(ang_o - ang_r))),
        "straight_fingers": straight_share(ours),
        "reference_straight_fingers": straight_share(ref),
        "mean_angle_deg": ang_o.round(1).tolist(),
        "reference_mean_angle_deg": ang_r.round(1).tolist(),
        "nn_deg": nn.round(2).tolist(),
    }


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("ours")
    ap.add_argument("reference")
    ap.add_argument("--exclude-objects", default="")
    ap.add_argument("--only-objects", default="", help="take OURS from these objects of a reference-layout file")
    ap.add_argument("--mirror", action="store_true", help="OURS are left-hand poses: mirror them onto the right")
    ap.add_argument("--json")
    a = ap.parse_args()
    exclude = [e for e in a.exclude_objects.split(",") if e]
    only = [e for e in a.only_objects.split(",") if e]
    ours, _ = read(a.ours, only=only, mirror=a.mirror)
    ref, _ = read(a.reference, exclude=exclude)
    m = measure(ours, ref)
    names = ["index1", "index2", "index3", "middle1", "middle2", "middle3", "pinky1", "pinky2", "pinky3",
             "ring1", "ring2", "ring3", "thumb1", "thumb2", "thumb3"]
    print(f"postures {m['postures']} against {m['reference']}: NN median {m['nn_deg_median']:.1f} deg "
          f"(mean {m['nn_deg_mean']:.1f}), precision {m['precision']:.2f}, recall {m['recall']:.2f}, "
          f"profile {m['profile_deg']:.1f} deg, straight fingers {100 * m['straight_fingers']:.1f}% "
          f"(reference {100 * m['reference_straight_fingers']:.1f}%)")
    print("joint      ours  human")
    for n, o, h in zip(names, m["mean_angle_deg"], m["reference_mean_angle_deg"]):
        print(f"{n:9s} {o:5.1f}  {h:5.1f}")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(m, f, indent=1)


if __name__ == "__main__":
    main()
