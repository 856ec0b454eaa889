"""The Blender add-on as an animator uses it, in Blender with a window (under Xvfb:
the modal operator, its timer, Esc, undo and screenshots need one), driven from
timers with simulated events (`--enable-event-simulate`):

    xvfb-run blender --factory-startup --enable-event-simulate \
        --python tests/tools/blender_addon.py -- ADDON_ZIP MUG_OBJ WEBXR_GLB OUT_DIR

or with `blender -b` (no window) the same but Esc, undo and the screenshot (there the
operators run as a script runs them: Synthesize waits for graspforge to finish).

For each hand (the WebXR right.glb, graspforge's default hand, a Rigify human
metarig's right hand skinned to a mesh built here, the same with Mixamo's names, these
two with the prop and the character away from the origin, turned): Synthesize 4 grasps of the mug,
then check that 4 actions exist on the armature; that at each action's last frame
the evaluated (skinned) mesh keeps its skin within 2 mm outside the prop; that Apply
keys the pose at the current frame, and again onto the prop once moved; that undo
takes the keys away again and then the actions. Once: a camera as the prop, an armature without hand bones, a prop 300 m
across are each reported in one line with nothing changed; a run cancelled with Esc
mid-way leaves no action, its progress having been shown. Screenshots of the panel
with a grasp applied go to OUT_DIR. Prints `RESULT {json}` and quits.
"""

import json
import os
import sys
import traceback

import addon_utils
import bmesh
import bpy
from mathutils import Matrix, Vector

ADDON_ZIP, MUG, WEBXR, OUT = sys.argv[sys.argv.index("--") + 1 :][:4]
result = {"cases": {}, "errors": [], "reports": [], "window": not bpy.app.background}
# With `blender -b` (no window): the operators run as scripts run them (Synthesize
# waits for graspforge), and what needs a window (Esc, undo, screenshots) is left out.
WINDOW = not bpy.app.background


def window_context():
    if not WINDOW:
        return {}
    win = bpy.context.window_manager.windows[0]
    area = next(a for a in win.screen.areas if a.type == "VIEW_3D")
    region = next(r for r in area.regions if r.type == "WINDOW")
    return {"window": win, "screen": win.screen, "area": area, "region": region}


def op(name, mode="EXEC_DEFAULT", **kw):
    """Runs bpy.ops.<name> in the 3D viewport's context as a button press does (an
    undo step pushed for it); its return set, or the error it raised as a string."""
    group, fn = name.split(".")
    with bpy.context.temp_override(**window_context()):
        try:
            return getattr(getattr(bpy.ops, group), fn)(mode, True, **kw)
        except RuntimeError as e:
            return str(e)


def clear_scene():
    for o in list(bpy.data.objects):
        bpy.data.objects.remove(o)
    for a in list(bpy.data.actions):
        bpy.data.actions.remove(a)
    s = bpy.context.scene.graspforge
    s.results.clear()
    s.prop = s.armature = s.result_armature = s.result_prop = s.base_action = None
    bpy.context.scene.frame_set(1)


def import_mug():
    # shapes.py writes +z up, as Blender is.
    bpy.ops.wm.obj_import(filepath=MUG, up_axis="Z", forward_axis="Y")
    return bpy.context.selected_objects[0]


def import_webxr():
    import numpy

    if not hasattr(numpy, "bool"):
        numpy.bool = bool
    before = set(bpy.data.objects)
    bpy.ops.import_scene.gltf(filepath=WEBXR)
    return next(o for o in bpy.data.objects if o not in before and o.type == "ARMATURE")


# A Rigify metarig's right hand, and a mesh skinned to it: a tube round each hand
# bone, bound wholly to it (radius in metres).
RIGIFY_RADII = {"hand.R": 0.016, "palm": 0.011, "thumb": (0.012, 0.010, 0.009), "f_": (0.009, 0.008, 0.007)}


def rigify_hand():
    addon_utils.enable("rigify", default_set=True)
    with bpy.context.temp_override(**window_context()):
        bpy.ops.object.armature_human_metarig_add()
    arm = bpy.context.active_object
    bm = bmesh.new()
    deform = bm.verts.layers.deform.verify()
    mesh = bpy.data.meshes.new("rigify hand")
    obj = bpy.data.objects.new("rigify hand", mesh)
    bpy.context.scene.collection.objects.link(obj)
    hand = arm.data.bones["hand.R"]
    bones = [hand] + list(hand.children_recursive)
    for k, b in enumerate(bones):
        if b.name == "hand.R":
            r = RIGIFY_RADII["hand.R"]
        elif b.name.startswith("palm"):
            r = RIGIFY_RADII["palm"]
        else:
            radii = RIGIFY_RADII["thumb" if b.name.startswith("thumb") else "f_"]
            r = radii[int(b.name.split(".")[1]) - 1]
        obj.vertex_groups.new(name=b.name)
        made = bmesh.ops.create_cone(bm, segments=12, radius1=r, radius2=r, depth=b.length, cap_ends=True)
        # Along the bone (its Y axis), from head to tail, in world space.
        along = arm.matrix_world @ b.matrix_local @ Matrix.Translation((0, b.length / 2, 0)) @ Matrix.Rotation(-1.5708, 4, "X")
        bmesh.ops.transform(bm, matrix=along, verts=made["verts"])
        for v in made["verts"]:
            v[deform][k] = 1.0
    bm.to_mesh(mesh)
    bm.free()
    mod = obj.modifiers.new("Armature", "ARMATURE")
    mod.object = arm
    # Parented, as Blender's Ctrl+P "With Empty Groups" does: the mesh moves with the
    # armature object (a character's wrist, connected to its forearm, is placed by it).
    obj.parent = arm
    return arm


def mixamo_hand():
    """The Rigify hand with its bones renamed as Mixamo names them
    (`mixamorig:RightHand`, `mixamorig:RightHandIndex1`, ...; no tips, and the palm
    bones, which Mixamo lacks, left as they are)."""
    arm = rigify_hand()
    rename = {"hand.R": "mixamorig:RightHand"}
    for f in ("index", "middle", "ring", "pinky"):
        for k in (1, 2, 3):
            rename[f"f_{f}.0{k}.R"] = f"mixamorig:RightHand{f.capitalize()}{k}"
    for k in (1, 2, 3):
        rename[f"thumb.0{k}.R"] = f"mixamorig:RightHandThumb{k}"
    for old, new in rename.items():
        arm.data.bones[old].name = new
    arm.name = "mixamo rig"
    return arm


def penetration_mm(prop, arm):
    """The deepest vertex of the armature's evaluated skins inside the prop (mm)."""
    return skin_against(prop, arm)[0]


def gap_mm(prop, arm):
    """How near the armature's evaluated skins come to the prop (mm): a grasp
    touches it."""
    return skin_against(prop, arm)[1]


def skin_against(prop, arm):
    dg = bpy.context.evaluated_depsgraph_get()
    pe = prop.evaluated_get(dg)
    inv = pe.matrix_world.inverted()
    deepest, nearest = 0.0, float("inf")
    for o in bpy.data.objects:
        if o.type != "MESH" or not any(m.type == "ARMATURE" and m.object == arm for m in o.modifiers):
            continue
        oe = o.evaluated_get(dg)
        m = oe.to_mesh()
        for v in m.vertices:
            p = inv @ (oe.matrix_world @ v.co)
            ok, q, n, _ = pe.closest_point_on_mesh(p)
            if not ok:
                continue
            if (p - q).dot(n) < 0:
                deepest = max(deepest, (p - q).length)
            else:
                nearest = min(nearest, (p - q).length)
        oe.to_mesh_clear()
    scale = 1000 * pe.matrix_world.to_scale()[0]
    return deepest * scale, (0.0 if deepest > 0 else nearest * scale)


def graspforge_actions():
    return sorted(a.name for a in bpy.data.actions if "graspforge_armature" in a)


def keys_at(action, frame):
    return sum(1 for fc in action.fcurves for k in fc.keyframe_points if abs(k.co[0] - frame) < 1e-3) if action else 0


def rejected(case):
    """A non-mesh prop, an armature without hand bones and a 300 m prop: each one
    line in the report bar (the operator's error), nothing changed."""
    s = bpy.context.scene.graspforge
    before = (sorted(o.name for o in bpy.data.objects), graspforge_actions())
    out = {}
    cam = bpy.data.objects.new("camera", bpy.data.cameras.new("camera"))
    bpy.context.scene.collection.objects.link(cam)
    bare = bpy.data.objects.new("bare armature", bpy.data.armatures.new("bare"))
    bpy.context.scene.collection.objects.link(bare)
    big = bpy.data.objects.new("big", s.prop.data)
    big.scale = (3000, 3000, 3000)
    bpy.context.scene.collection.objects.link(big)
    bpy.context.view_layer.update()
    kept = (s.prop, s.armature)
    for what, prop, armature in (("camera", cam, kept[1]), ("bare", kept[0], bare), ("big", big, kept[1])):
        s.prop, s.armature = prop, armature
        out[what] = str(op("graspforge.synthesize", "INVOKE_DEFAULT" if WINDOW else "EXEC_DEFAULT"))
    s.prop, s.armature = kept
    for o in (cam, bare, big):
        bpy.data.objects.remove(o)
    out["unchanged"] = before == (sorted(o.name for o in bpy.data.objects), graspforge_actions())
    return out


def steps():
    """The test, as a generator: each `yield` lets Blender run (timers, redraws)."""
    for case in os.environ.get("CASES", "webxr,default,rigify,mixamo").split(","):
        # Undo rebuilds the scene's data: nothing from before it is used after it.
        s = bpy.context.scene.graspforge
        clear_scene()
        prop = import_mug()
        s.prop, s.grasps, s.seed = prop, 4, 1
        if case == "default":
            s.hand_source = "DEFAULT"
        else:
            s.hand_source = "ARMATURE"
            s.armature = {"webxr": import_webxr, "rigify": rigify_hand, "mixamo": mixamo_hand}[case]()
        if case in ("rigify", "mixamo"):
            # Neither the prop nor the character at the origin, as in a user's scene.
            prop.location, prop.rotation_euler = (0.3, -0.2, 0.8), (0.4, 0.2, 1.0)
            s.armature.location, s.armature.rotation_euler = (1.0, 2.0, 0.5), (0.0, 0.0, 0.52)
            bpy.context.view_layer.update()
        r = {}
        # The scene as a user's would be: its making an undo step.
        if WINDOW:
            op("ed.undo_push", message=f"{case} scene")
        if case == "webxr" and not WINDOW:
            r["rejected"] = rejected(case)
        if case == "webxr" and WINDOW:
            r["rejected"] = rejected(case)
            # Cancel mid-run: 16 grasps, Esc once the progress bar has moved.
            s.grasps = 16
            r["cancel_started"] = str(op("graspforge.synthesize", "INVOKE_DEFAULT"))
            seen = 0.0
            while s.running and seen == 0.0:
                seen = s.progress
                yield 0.05
            # The status bar's progress, once drawn.
            yield 0.25
            with bpy.context.temp_override(**window_context()):
                bpy.ops.screen.screenshot(filepath=os.path.join(OUT, "blender-addon-progress.png"))
            r["running_at_esc"] = s.running
            win = bpy.context.window_manager.windows[0]
            win.event_simulate(type="ESC", value="PRESS")
            win.event_simulate(type="ESC", value="RELEASE")
            for _ in range(100):
                if not s.running:
                    break
                yield 0.05
            r["cancel"] = {"progress_seen": seen, "running_after": s.running, "actions": graspforge_actions()}
            s.grasps = 4
        base = graspforge_actions()
        r["started"] = str(op("graspforge.synthesize", "INVOKE_DEFAULT" if WINDOW else "EXEC_DEFAULT"))
        while s.running:
            yield 0.1
        arm = s.result_armature
        made = [a for a in graspforge_actions() if a not in base]
        r["actions"] = made
        r["results"] = len(s.results)
        r["armature"] = arm.name if arm else None
        pen = []
        for k in range(len(s.results)):
            s.result_index = k
            yield 0.01
            pen.append([round(v, 3) for v in skin_against(prop, arm)])
        r["penetration_mm"] = [p[0] for p in pen]
        r["gap_mm"] = [p[1] for p in pen]
        # Apply grasp 2 at frame 100, parented to the prop.
        bpy.context.scene.frame_set(100)
        s.result_index = 1
        s.parent_to_prop = case == "webxr"
        bpy.context.scene.frame_set(100)
        r["apply"] = str(op("graspforge.apply", "INVOKE_DEFAULT" if WINDOW else "EXEC_DEFAULT"))
        yield 0.1
        r["apply_keys"] = keys_at(arm.animation_data.action, 100)
        r["apply_action"] = arm.animation_data.action.name if arm.animation_data.action else None
        r["apply_penetration_mm"] = round(penetration_mm(prop, arm), 3)
        r["parented"] = arm.parent == prop
        # The prop moved since: Apply puts the hand on it where it is now.
        prop.location = prop.location + Vector((-0.4, 0.3, 0.2))
        prop.rotation_euler = (prop.rotation_euler[0] + 0.5, prop.rotation_euler[1], prop.rotation_euler[2])
        bpy.context.scene.frame_set(120)
        op("graspforge.apply", "INVOKE_DEFAULT" if WINDOW else "EXEC_DEFAULT")
        bpy.context.scene.frame_set(120)
        r["moved_prop_penetration_mm"], r["moved_prop_gap_mm"] = [round(v, 3) for v in skin_against(prop, arm)]
        if not WINDOW:
            result["cases"][case] = r
            continue
        if case == "webxr":
            screenshot(arm, prop, os.path.join(OUT, "blender-addon-panel.png"))
            yield 1.0
        # Undo: the second Apply's keys go, then the first's, then the actions.
        arm_name, applied = arm.name, r["apply_action"]
        op("ed.undo")
        yield 0.1
        r["undo_moved_keys"] = keys_at(bpy.data.actions.get(applied), 120)
        op("ed.undo")
        yield 0.1
        r["undo_apply_armature"] = arm_name in bpy.data.objects
        r["undo_apply_actions"] = [a for a in graspforge_actions() if a not in base]
        action = bpy.data.actions.get(applied)
        r["undo_apply_keys"] = keys_at(action, 100)
        op("ed.undo")
        yield 0.1
        s = bpy.context.scene.graspforge
        r["undo_results"] = len(s.results)
        r["undo_synth_actions"] = [a for a in graspforge_actions() if a not in base]
        result["cases"][case] = r
        yield 0.1


def screenshot(arm, prop, path):
    ctx = window_context()
    space = ctx["area"].spaces.active
    space.show_region_ui = True
    space.overlay.show_bones = False
    for o in bpy.context.view_layer.objects:
        o.select_set(o in (arm, prop) or o.parent == arm)
    with bpy.context.temp_override(**ctx):
        bpy.ops.view3d.view_selected()

    # The panel as it is in the sidebar's graspforge tab, opened where the pointer is.
    win = ctx["window"]
    win.event_simulate(type="MOUSEMOVE", value="NOTHING", x=ctx["area"].x + 40, y=ctx["area"].y + ctx["area"].height - 120)

    def panel():
        with bpy.context.temp_override(**window_context()):
            bpy.ops.wm.call_panel(name="GRASPFORGE_PT_synthesize", keep_open=True)
        return None

    bpy.app.timers.register(panel, first_interval=0.1)

    def shoot():
        with bpy.context.temp_override(**window_context()):
            bpy.ops.screen.screenshot(filepath=path)
        return None

    bpy.app.timers.register(shoot, first_interval=0.6)


def main():
    try:
        bpy.context.preferences.view.show_splash = False
        with bpy.context.temp_override(**window_context()):
            bpy.ops.preferences.addon_install(filepath=ADDON_ZIP, overwrite=True)
        if not WINDOW:
            # The Rigify metarig's operator needs the add-on before its first use.
            addon_utils.enable("rigify", default_set=True)
        addon_utils.enable("graspforge_blender", default_set=True)
    except Exception:
        result["errors"].append(traceback.format_exc())
        finish()
        return
    gen = steps()
    if not WINDOW:
        try:
            for _ in gen:
                pass
        except Exception:
            result["errors"].append(traceback.format_exc())
        print("RESULT " + json.dumps(result), flush=True)
        return

    def tick():
        try:
            return next(gen)
        except StopIteration:
            finish()
        except Exception:
            result["errors"].append(traceback.format_exc())
            finish()
        return None

    bpy.app.timers.register(tick, first_interval=0.5)


def finish():
    print("RESULT " + json.dumps(result), flush=True)
    def quit():
        bpy.ops.wm.quit_blender()

    bpy.app.timers.register(quit, first_interval=1.0)


main()
