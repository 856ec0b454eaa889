"""graspforge for Blender: natural grasps of a prop by an armature's hand (WebXR,
Mixamo or Rigify bone names, or graspforge's default hand), one Action per grasp,
from the sidebar (View3D > Sidebar > graspforge). graspforge runs in the background
as its command line; see the project's README."""

bl_info = {
    "name": "graspforge",
    "author": "graspforge developers",
    "version": (0, 1, 0),
    "blender": (3, 4, 0),
    "location": "View3D > Sidebar > graspforge",
    "description": "Natural human grasps of a prop, keyed on your hand rig",
    "category": "Animation",
}

if "bpy" in locals():
    import importlib

    for m in (scene_glb, rig, job, pose, properties, operators, panels):  # noqa: F821
        importlib.reload(m)
else:
    from . import scene_glb, rig, job, pose, properties, operators, panels

import bpy


def register():
    properties.register()
    for c in operators.CLASSES + panels.CLASSES:
        bpy.utils.register_class(c)
    bpy.types.STATUSBAR_HT_header.append(panels.draw_status)


def unregister():
    bpy.types.STATUSBAR_HT_header.remove(panels.draw_status)
    for c in reversed(operators.CLASSES + panels.CLASSES):
        bpy.utils.unregister_class(c)
    properties.unregister()
