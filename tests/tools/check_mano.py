#!/usr/bin/env python3
"""Loads `export --format mano` arrays as a MANO layer (smplx, manopth) takes them
and poses graspforge's own skeleton with MANO's kinematic chain, independently of
graspforge's code:

    python3 tests/tools/check_mano.py EXPORT_DIR SKELETON.json

EXPORT_DIR holds mano_global_orient.npy, mano_hand_pose.npy and mano_transl.npy.
SKELETON.json: {"side": "right"|"left", "rest_joints": 15 x 3 (graspforge's hand
frame, metres, MANO's joint order without the wrist), "posed_joints": G x 15 x 3 (the
object's frame, graspforge's forward kinematics)}.

Checked, exit 1 on any failure:
- the arrays are float32 of shapes (G, 3), (G, 45), (G, 3), as smplx's
  `MANO(global_orient=(G, 3), hand_pose=(G, 45), transl=(G, 3))` takes them;
- MANO's chain (parents of MANO's 16 joints: the wrist, then index, middle, little,
  ring and thumb, three each; each joint turns its children about itself by the
  axis-angle of `hand_pose`, the wrist by `global_orient`, then `transl` is added)
  on the rest joints, put into MANO's canonical frame of that side as the README
  states it, lands every joint within 0.01 mm of graspforge's posed joints;
- that frame is MANO's: in it the fingers point along -x (right model) or +x (left
  model), the index lies towards +z of the little finger, the thumb's base towards
  +z, and the fingers flexed by the grasps' own hand_pose (global_orient left out)
  move their last joints towards -y, the palm's side.
"""

import json
import sys
from pathlib import Path

import numpy as np

# MANO's 16 joints: 0 the wrist; 1-3 index, 4-6 middle, 7-9 little, 10-12 ring,
# 13-15 thumb (each from its base to its last joint).
PARENTS = [-1, 0, 1, 2, 0, 4, 5, 0, 7, 8, 0, 10, 11, 0, 13, 14]


def to_mano(side, v):
    """graspforge's hand frame (fingers +x, thumb +y on a right hand and -y on a left
    one, palm -z) into MANO's canonical frame of that side (right: fingers -x; left:
    fingers +x; both: thumb +z, palm -y)."""
    v = np.asarray(v, dtype=np.float64)
    x, y, z = v[..., 0], v[..., 1], v[..., 2]
    if side == "right":
        return np.stack([-x, z, y], axis=-1)
    return np.stack([x, z, -y], axis=-1)


def rodrigues(r):
    r = np.asarray(r, dtype=np.float64)
    angle = np.linalg.norm(r)
    if angle < 1e-12:
        return np.eye(3)
    k = r / angle
    K = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
    return np.eye(3) + np.sin(angle) * K + (1 - np.cos(angle)) * K @ K


def mano_joints(rest16, global_orient, hand_pose, transl):
    """MANO's forward kinematics of the 16 joints (smplx's batch_rigid_transform,
    then + transl)."""
    rotations = [rodrigues(global_orient)] + [rodrigues(hand_pose[j]) for j in range(15)]
    R = [None] * 16
    p = [None] * 16
    for i in range(16):
        if PARENTS[i] < 0:
            R[i] = rotations[i]
            p[i] = rest16[i]
        else:
            q = PARENTS[i]
            R[i] = R[q] @ rotations[i]
            p[i] = p[q] + R[q] @ (rest16[i] - rest16[q])
    return np.array(p) + np.asarray(transl, dtype=np.float64)


def main():
    export, skeleton_path = Path(sys.argv[1]), Path(sys.argv[2])
    skeleton = json.loads(skeleton_path.read_text())
    side = skeleton["side"]
    failures = []
    arrays = {name: np.load(export / f"mano_{name}.npy") for name in ["global_orient", "hand_pose", "transl"]}
    g = arrays["hand_pose"].shape[0]
    for name, width in [("global_orient", 3), ("hand_pose", 45), ("transl", 3)]:
        a = arrays[name]
        if a.dtype != np.float32 or a.shape != (g, width):
            failures.append(f"mano_{name}.npy is {a.dtype} {a.shape}, not float32 ({g}, {width})")
    posed = np.asarray(skeleton["posed_joints"], dtype=np.float64)
    if posed.shape != (g, 15, 3):
        failures.append(f"{posed.shape[0]} posed skeletons for {g} grasps")
    # The wrist is the hand frame's origin.
    rest16 = np.vstack([np.zeros(3), to_mano(side, skeleton["rest_joints"])])
    worst = 0.0
    for k in range(min(g, posed.shape[0])):
        pose = arrays["hand_pose"][k].astype(np.float64).reshape(15, 3)
        got = mano_joints(rest16, arrays["global_orient"][k], pose, arrays["transl"][k])
        worst = max(worst, float(np.abs(got[1:] - posed[k]).max()))
        # Flexion towards the palm (-y), in the canonical frame.
        local = mano_joints(rest16, np.zeros(3), pose, np.zeros(3))
        for digit, last in [("index", 3), ("middle", 6), ("little", 9), ("ring", 12)]:
            if local[last, 1] > rest16[last, 1] + 1e-4:
                failures.append(f"grasp {k}: the {digit} finger moves towards +y (the back of MANO's hand)")
    if worst > 1e-5:
        failures.append(f"MANO's chain puts a joint {worst * 1000:.4f} mm from graspforge's")
    # The canonical layout of MANO's model of this side.
    finger = rest16[3] - rest16[1]
    along = -1.0 if side == "right" else 1.0
    if finger[0] * along < 0.8 * np.linalg.norm(finger):
        failures.append(f"the index points along {finger / np.linalg.norm(finger)}, not {'-x' if along < 0 else '+x'}")
    if not rest16[1, 2] > rest16[7, 2]:
        failures.append("the index is not towards +z of the little finger")
    if not rest16[13, 2] > rest16[4, 2]:
        failures.append("the thumb's base is not towards +z")
    print(json.dumps({"grasps": g, "side": side, "worst_joint_mm": worst * 1000, "failures": failures}))
    sys.exit(1 if failures else 0)


if __name__ == "__main__":
    main()
