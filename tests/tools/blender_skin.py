"""Writes a graspforge rig scene's skinned hand as Blender evaluates it, for
check_grasps.py --compare-blender:

    blender -b --python tests/tools/blender_skin.py -- SCENE.glb OUT.npy [--state STATE]

The scene is imported with Blender's own glTF importer (default options), the skinned
mesh (the mesh object with an Armature modifier) is evaluated through the depsgraph,
and its vertices, in world space and Blender's vertex order, go to OUT.npy (float64,
(N, 3)) in glTF's frame: the importer turns glTF's Y-up into Blender's Z-up,
(x, y, z) -> (x, -z, y); this undoes it. STATE:

- stored (default): the nodes' stored transforms, without the animation (the scene
  is imported from a copy with its `animations` removed);
- end: the importer's action (it makes the scene's first animation the armature's
  action) at its last frame (the last key's time times the scene's fps);
- current: as the importer leaves it, at the scene's current frame (1: what a user
  sees on opening the file);
- a frame number.

Debian's Blender 3.4 add-on still uses numpy.bool, gone from numpy: it gets an alias.
"""
import json, os, struct, sys, tempfile

import numpy

if not hasattr(numpy, "bool"):
    numpy.bool = bool
import bpy

args = sys.argv[sys.argv.index("--") + 1:]
scene_path, out_path = args[0], args[1]
state = args[args.index("--state") + 1] if "--state" in args else "stored"


def without_animations(path):
    """A copy of the .glb with its animations removed (the binary chunk kept)."""
    data = open(path, "rb").read()
    n = struct.unpack_from("<I", data, 12)[0]
    doc = json.loads(data[20:20 + n])
    doc.pop("animations", None)
    js = json.dumps(doc).encode()
    js += b" " * (-len(js) % 4)
    rest = data[20 + n:]
    out = struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(js) + len(rest)) + struct.pack("<I4s", len(js), b"JSON") + js + rest
    fd, tmp = tempfile.mkstemp(suffix=".glb")
    os.write(fd, out)
    os.close(fd)
    return tmp


bpy.ops.wm.read_factory_settings(use_empty=True)
path = without_animations(scene_path) if state == "stored" else scene_path
bpy.ops.import_scene.gltf(filepath=path)
if path != scene_path:
    os.remove(path)
scene = bpy.context.scene
skinned = [o for o in bpy.data.objects if o.type == "MESH" and any(m.type == "ARMATURE" for m in o.modifiers)]
assert len(skinned) == 1, f"expected one skinned mesh, found {[o.name for o in skinned]}"
ob = skinned[0]
arma = next(m.object for m in ob.modifiers if m.type == "ARMATURE")
action = arma.animation_data.action if arma.animation_data else None
frame = scene.frame_current
if state == "end":
    assert action is not None, "no action to evaluate"
    frame = action.frame_range[1]
elif state not in ("stored", "current"):
    frame = float(state)
if frame != scene.frame_current:
    scene.frame_set(int(frame), subframe=frame - int(frame))
deps = bpy.context.evaluated_depsgraph_get()
ev = ob.evaluated_get(deps)
mesh = ev.to_mesh()
mw = numpy.array(ev.matrix_world)
co = numpy.empty(len(mesh.vertices) * 3, numpy.float32)
mesh.vertices.foreach_get("co", co)
co = co.reshape(-1, 3).astype(float) @ mw[:3, :3].T + mw[:3, 3]
ev.to_mesh_clear()
gltf = numpy.stack([co[:, 0], co[:, 2], -co[:, 1]], axis=1)
numpy.save(out_path, gltf)
print("BLENDER_SKIN " + json.dumps({
    "object": ob.name, "vertices": len(gltf), "state": state, "frame": frame,
    "action": action.name if action else None,
    "action_range": list(action.frame_range) if action else None,
    "fps": scene.render.fps / scene.render.fps_base,
}))
