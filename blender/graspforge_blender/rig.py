"""The user's hand rig: which bones are the hand's (WebXR, Mixamo or Rigify names),
and a copy of the hand written as a glTF hand with WebXR joint names for graspforge.

Nothing here changes the user's objects: the export works on copies (armature data,
meshes) that are removed before it returns.
"""

import bmesh
import bpy

from . import scene_glb

FINGERS = ("index", "middle", "ring", "pinky")
# WebXR joint names: the wrist, each finger's metacarpal (optional), its three
# phalanges and tip; the thumb's metacarpal, two phalanges and tip.
WEBXR_JOINTS = (
    [f"{f}-finger-phalanx-{p}" for f in FINGERS for p in ("proximal", "intermediate", "distal")]
    + ["thumb-metacarpal", "thumb-phalanx-proximal", "thumb-phalanx-distal"]
)
WEBXR_METACARPALS = [f"{f}-finger-metacarpal" for f in FINGERS]
WEBXR_TIPS = [f"{f}-finger-tip" for f in FINGERS] + ["thumb-tip"]
# Each tip's distal joint (a tip the rig lacks is put at that bone's tail).
TIP_OF = dict(zip(WEBXR_TIPS, [f"{f}-finger-phalanx-distal" for f in FINGERS] + ["thumb-phalanx-distal"]))


class RigError(Exception):
    """A hand graspforge cannot use, said in one line."""


def _webxr(side):
    names = {"wrist": "wrist"}
    names.update({n: n for n in WEBXR_JOINTS + WEBXR_METACARPALS + WEBXR_TIPS})
    return names


def _mixamo(side):
    s = "Right" if side == "RIGHT" else "Left"
    names = {"wrist": f"{s}Hand"}
    for f in FINGERS:
        c = f.capitalize()
        for k, p in enumerate(("proximal", "intermediate", "distal")):
            names[f"{f}-finger-phalanx-{p}"] = f"{s}Hand{c}{k + 1}"
        names[f"{f}-finger-tip"] = f"{s}Hand{c}4"
    names["thumb-metacarpal"] = f"{s}HandThumb1"
    names["thumb-phalanx-proximal"] = f"{s}HandThumb2"
    names["thumb-phalanx-distal"] = f"{s}HandThumb3"
    names["thumb-tip"] = f"{s}HandThumb4"
    return names


def _rigify(side):
    s = "R" if side == "RIGHT" else "L"
    names = {"wrist": f"hand.{s}"}
    for k, f in enumerate(FINGERS):
        names[f"{f}-finger-metacarpal"] = f"palm.0{k + 1}.{s}"
        for j, p in enumerate(("proximal", "intermediate", "distal")):
            names[f"{f}-finger-phalanx-{p}"] = f"f_{f}.0{j + 1}.{s}"
    names["thumb-metacarpal"] = f"thumb.01.{s}"
    names["thumb-phalanx-proximal"] = f"thumb.02.{s}"
    names["thumb-phalanx-distal"] = f"thumb.03.{s}"
    return names


SCHEMES = (("WebXR", _webxr), ("Mixamo", _mixamo), ("Rigify", _rigify))
REQUIRED = ["wrist"] + WEBXR_JOINTS


def _bone_named(bones, name):
    """The bone called `name`, or `prefix:name` (Mixamo's `mixamorig:`), or
    `prefix_name`; None when there is none or several."""
    hits = [b for b in bones if b.name == name]
    if not hits:
        hits = [b for b in bones if b.name.endswith(":" + name) or b.name.endswith("_" + name)]
    return hits[0].name if len(hits) == 1 else None


def hand_bones(armature, side):
    """{WebXR name: the armature's bone name} for the first naming scheme that has
    every required bone (the wrist and the 15 joints); optional bones (metacarpals,
    tips) where the rig has them. Raises RigError naming what is missing."""
    if armature is None or armature.type != "ARMATURE":
        kind = "nothing" if armature is None else f"a {armature.type.lower()}"
        raise RigError(f"the hand must be an armature with a skinned mesh, not {kind}")
    bones = armature.data.bones
    best = None
    for scheme, names_of in SCHEMES:
        names = names_of(side)
        found = {w: _bone_named(bones, b) for w, b in names.items()}
        missing = [names[w] for w in REQUIRED if found.get(w) is None]
        if not missing:
            return scheme, {w: b for w, b in found.items() if b is not None}
        if best is None or len(missing) < len(best[1]):
            best = (scheme, missing)
    scheme, missing = best
    raise RigError(
        f"armature '{armature.name}' lacks {len(missing)} hand bones graspforge needs "
        f"(nearest to {scheme} names, {side.lower()} hand): {', '.join(missing[:6])}"
        + (", ..." if len(missing) > 6 else "")
        + " (WebXR, Mixamo or Rigify bone names are expected)"
    )


def skinned_meshes(armature):
    """The meshes an armature deforms (an Armature modifier on it)."""
    return [
        o
        for o in bpy.data.objects
        if o.type == "MESH" and any(m.type == "ARMATURE" and m.object == armature for m in o.modifiers)
    ]


def _subtree(bone):
    out = [bone]
    for c in bone.children:
        out.extend(_subtree(c))
    return out


def _prune_to_hand(mesh_obj, hand_groups):
    """Deletes the vertices of a mesh copy whose largest deform weight is not one of
    the hand's bones (a whole character's body), and returns how many are left."""
    index_ok = {g.index for g in mesh_obj.vertex_groups if g.name in hand_groups}
    bm = bmesh.new()
    bm.from_mesh(mesh_obj.data)
    layer = bm.verts.layers.deform.verify()
    drop = []
    for v in bm.verts:
        weights = v[layer]
        best = max(weights.items(), key=lambda kv: kv[1], default=None)
        if best is None or best[0] not in index_ok:
            drop.append(v)
    bmesh.ops.delete(bm, geom=drop, context="VERTS")
    bm.to_mesh(mesh_obj.data)
    left = len(bm.verts)
    bm.free()
    return left


def export_hand(context, armature, side, path):
    """Writes the armature's hand as a glTF hand with WebXR names to `path`, at its
    rest pose; returns ({WebXR name: bone name}, scheme)."""
    scheme, names = hand_bones(armature, side)
    meshes = skinned_meshes(armature)
    if not meshes:
        raise RigError(f"armature '{armature.name}' deforms no mesh (an Armature modifier on a mesh is needed)")
    # The hand's bones: the named ones and those under them (a rig's joints may be
    # flat siblings, as the WebXR hand's are, rather than under the wrist).
    hand_groups = {b.name for n in names.values() for b in _subtree(armature.data.bones[n])}
    arm_data = armature.data.copy()
    arm_copy = bpy.data.objects.new("graspforge hand export", arm_data)
    arm_copy.matrix_world = armature.matrix_world.copy()
    arm_data.pose_position = "REST"
    coll = bpy.data.collections.new("graspforge export")
    context.scene.collection.children.link(coll)
    coll.objects.link(arm_copy)
    copies = []
    try:
        for m in meshes:
            c = m.copy()
            c.data = m.data.copy()
            c.animation_data_clear()
            coll.objects.link(c)
            c.parent = arm_copy if m.parent == armature else None
            c.matrix_world = m.matrix_world.copy()
            for mod in c.modifiers:
                if mod.type == "ARMATURE" and mod.object == armature:
                    mod.object = arm_copy
            if _prune_to_hand(c, hand_groups) > 0:
                copies.append(c)
        if not copies:
            raise RigError(f"no vertex of '{armature.name}''s meshes is weighted to its hand bones")
        # The WebXR names (a bone's vertex group is renamed with it, on the copies only).
        for webxr, bone in names.items():
            old = arm_data.bones[bone].name
            arm_data.bones[bone].name = webxr
            for c in copies:
                g = c.vertex_groups.get(old)
                if g is not None:
                    g.name = webxr
        tips = {}
        for tip, distal in TIP_OF.items():
            if tip not in names:
                b = arm_data.bones[distal]
                tips[tip] = (distal, armature.matrix_world @ b.tail_local)
        _write_selected(context, [arm_copy] + copies, path, skins=True)
    finally:
        for c in copies + [o for o in coll.objects if o not in copies and o != arm_copy]:
            data = c.data
            bpy.data.objects.remove(c)
            if data is not None and data.users == 0:
                bpy.data.meshes.remove(data)
        bpy.data.objects.remove(arm_copy)
        bpy.data.armatures.remove(arm_data)
        bpy.data.collections.remove(coll)
    _add_tips(path, tips)
    return names, scheme


def _write_selected(context, objects, path, skins):
    """glTF-binary export of `objects` only (Y-up), the selection put back after."""
    view_layer = context.view_layer
    selected = [o for o in view_layer.objects if o.select_get()]
    active = view_layer.objects.active
    try:
        for o in selected:
            o.select_set(False)
        for o in objects:
            o.select_set(True)
        view_layer.objects.active = objects[0]
        bpy.ops.export_scene.gltf(
            filepath=path,
            export_format="GLB",
            use_selection=True,
            # Modifiers applied as Blender shows them (the exporter leaves out
            # Armature modifiers when it writes skins).
            export_apply=True,
            export_animations=False,
            export_skins=skins,
            export_yup=True,
        )
    finally:
        for o in objects:
            if o.name in view_layer.objects:
                o.select_set(False)
        for o in selected:
            o.select_set(True)
        view_layer.objects.active = active


def export_prop(context, prop, path):
    """Writes the prop as Blender shows it (modifiers applied, in world space)."""
    _write_selected(context, [prop], path, skins=False)


def _add_tips(path, tips):
    """Adds a node per missing fingertip (at its distal bone's tail) to a .glb."""
    if not tips:
        return
    doc, binary = scene_glb.read_glb(path)
    glob = scene_glb.node_globals(doc, {})
    by_name = {n.get("name"): i for i, n in enumerate(doc["nodes"])}
    for tip, (distal, world) in tips.items():
        d = by_name[distal]
        at = scene_glb.BLENDER_TO_GLTF @ world
        local = glob[d].inverted() @ at
        doc["nodes"].append({"name": tip, "translation": list(local)})
        doc["nodes"][d].setdefault("children", []).append(len(doc["nodes"]) - 1)
    scene_glb.write_glb(path, doc, binary)
