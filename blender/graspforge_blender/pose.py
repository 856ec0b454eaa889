"""Grasps on the user's armature: each bone's pose from graspforge's scene, as
Blender's pose-bone values (its rest, its parent's pose), keyed into Actions.

A graspforge scene moves each joint rigidly; a joint's motion (its global matrix in
the scene against its global at the hand file's rest) carries the skin bound to it
from rest to the grasp whatever the bones' axes are, so the user's bones are posed
from these motions with their own rest matrices: nothing depends on how the rig
orients its bones.
"""

import json

import bpy
from mathutils import Matrix

from .scene_glb import BLENDER_TO_GLTF, GLTF_TO_BLENDER


def motions(hand_rest, frame):
    """{WebXR name: the joint's motion in Blender's world at synthesis} of one key."""
    return {
        n: GLTF_TO_BLENDER @ m @ hand_rest[n].inverted() @ BLENDER_TO_GLTF
        for n, m in frame.items()
        if n in hand_rest
    }


def _walk(bone):
    yield bone
    for c in bone.children:
        yield from _walk(c)


def bone_bases(armature, names, moved, rest_world, world):
    """The pose of `moved` ({WebXR name: world motion of the hand that rested where
    the armature at `rest_world` rests}) on the armature as it is now placed at
    `world`: ({bone name: basis matrix}, the armature object's world matrix for it,
    None when it stays). A wrist connected to its parent (a character's forearm)
    cannot move by itself: the armature object is moved so that the wrist lands on
    the grasp."""
    data = armature.data
    wrist = data.bones[names["wrist"]]
    placed = None
    if wrist.use_connect and wrist.parent is not None:
        parent_pose = armature.pose.bones[wrist.parent.name].matrix
        head = (parent_pose @ wrist.parent.matrix_local.inverted() @ wrist.matrix_local).translation
        want = (moved["wrist"] @ rest_world @ wrist.matrix_local).translation
        placed = Matrix.Translation(want - world @ head) @ world
    into = (placed or world).inverted()
    target = {names[n]: into @ m @ rest_world for n, m in moved.items() if n in names}
    pose, bases = {}, {}
    # Parents before children: every hand bone's chain (joints may be flat siblings).
    order = []
    for name in names.values():
        for bone in _walk(data.bones[name]):
            if bone not in order:
                order.append(bone)
    order.sort(key=lambda b: len(b.parent_recursive))
    for bone in order:
        rest = bone.matrix_local
        parent = bone.parent
        if parent is None:
            frame = Matrix.Identity(4)
        else:
            parent_pose = pose.get(parent.name, armature.pose.bones[parent.name].matrix)
            frame = parent_pose @ parent.matrix_local.inverted()
        if bone.name in target:
            pose[bone.name] = target[bone.name] @ rest
            bases[bone.name] = (frame @ rest).inverted() @ pose[bone.name]
        else:
            pose[bone.name] = frame @ rest @ armature.pose.bones[bone.name].matrix_basis
    return bases, placed


def _key_bone(pb, basis, frame, previous):
    loc, rot, _ = basis.decompose()
    group = pb.name
    if not pb.bone.use_connect:
        pb.location = loc
        pb.keyframe_insert("location", frame=frame, group=group)
    if pb.rotation_mode == "QUATERNION":
        if previous is not None:
            rot.make_compatible(previous)
        pb.rotation_quaternion = rot
        pb.keyframe_insert("rotation_quaternion", frame=frame, group=group)
    elif pb.rotation_mode == "AXIS_ANGLE":
        axis, angle = rot.to_axis_angle()
        pb.rotation_axis_angle = (angle, *axis)
        pb.keyframe_insert("rotation_axis_angle", frame=frame, group=group)
    else:
        pb.rotation_euler = rot.to_euler(pb.rotation_mode, pb.rotation_euler)
        pb.keyframe_insert("rotation_euler", frame=frame, group=group)
    return rot


def key_pose(armature, bases, placed, frame, previous=None, origin=None):
    """Sets and keys each bone's basis at `frame` in the armature's active action,
    and the object's place when the wrist is placed by it: moved from `origin`
    (its world matrix and location when the pose was worked out; by default as they
    are) to `placed`, which differ by a translation, through its location alone, its
    rotation and scale left as they are. Returns the rotations keyed."""
    if placed is not None:
        world, location = origin or (armature.matrix_world.copy(), armature.location.copy())
        delta = placed.translation - world.translation
        if armature.parent is not None:
            delta = (armature.parent.matrix_world @ armature.matrix_parent_inverse).inverted().to_3x3() @ delta
        armature.location = location + delta
        armature.keyframe_insert("location", frame=frame, group="Object Transforms")
    previous = previous or {}
    return {
        name: _key_bone(armature.pose.bones[name], basis, frame, previous.get(name))
        for name, basis in bases.items()
    }


def flat(m):
    """A 4x4 matrix as 16 numbers, row by row (as a custom property keeps it)."""
    return [v for row in m for v in row]


def matrix(values):
    """The 4x4 matrix of `flat`'s 16 numbers."""
    values = list(values)
    return Matrix([values[r * 4 : r * 4 + 4] for r in range(4)])


def make_action(armature, names, hand_rest, rest_world, closing, prop, label, frame_start, fps):
    """One grasp's Action: the closing motion keyed on the armature from
    `frame_start` (`rest_world`: where the armature was when its hand was written
    for graspforge); the final pose's world motions and the prop's and hand's
    places kept on it, for Apply."""
    times, frames = closing
    action = bpy.data.actions.new(label)
    action.use_fake_user = True
    ad = armature.animation_data_create()
    before = ad.action
    ad.action = action
    world = armature.matrix_world.copy()
    location = armature.location.copy()
    previous = None
    try:
        for t, f in zip(times, frames):
            bases, placed = bone_bases(armature, names, motions(hand_rest, f), rest_world, world)
            previous = key_pose(armature, bases, placed, frame_start + t * fps, previous, (world, location))
    except BaseException:
        bpy.data.actions.remove(action)
        raise
    finally:
        armature.location = location
        ad.action = before
    final = motions(hand_rest, frames[-1])
    action["graspforge_armature"] = armature.name
    action["graspforge_prop"] = prop.name
    action["graspforge_prop_matrix"] = flat(prop.matrix_world)
    action["graspforge_rest_world"] = flat(rest_world)
    action["graspforge_names"] = json.dumps(names)
    action["graspforge_final"] = json.dumps({n: flat(m) for n, m in final.items()})
    action["graspforge_last_frame"] = frame_start + times[-1] * fps
    return action


def final_bases(armature, action, prop):
    """The bases of an action's final pose for the armature and prop where they are
    now (the prop may have moved since the grasp was made)."""
    names = json.loads(action["graspforge_names"])
    then = matrix(action["graspforge_prop_matrix"])
    carry = prop.matrix_world @ then.inverted()
    moved = {n: carry @ matrix(v) for n, v in json.loads(action["graspforge_final"]).items()}
    rest_world = matrix(action["graspforge_rest_world"])
    return bone_bases(armature, names, moved, rest_world, armature.matrix_world.copy())
