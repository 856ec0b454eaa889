"""Synthesize (a modal operator: graspforge runs in the background, Esc cancels),
Apply and Cancel."""

import os
import shutil
import time

import bpy
from mathutils import Vector

from . import job, pose, rig, scene_glb

# A prop larger or smaller than this is not one a hand holds (or not in metres).
MAX_PROP_M = 5.0
MIN_PROP_M = 0.005
ERRORS = (rig.RigError, job.JobError, scene_glb.GlbError)


def prop_of(context, settings):
    """The prop (the setting, else the active object), checked: a mesh of a size a
    hand can hold, as Blender shows it (modifiers and world transform applied)."""
    prop = settings.prop or context.active_object
    if prop is None:
        raise rig.RigError("choose a mesh object as the prop")
    if prop.type != "MESH":
        raise rig.RigError(f"'{prop.name}' is a {prop.type.lower()}, not a mesh: choose a mesh object as the prop")
    evaluated = prop.evaluated_get(context.evaluated_depsgraph_get())
    corners = [prop.matrix_world @ Vector(c) for c in evaluated.bound_box]
    size = max(max(c[i] for c in corners) - min(c[i] for c in corners) for i in range(3))
    if size > MAX_PROP_M:
        raise rig.RigError(
            f"'{prop.name}' is {size:.1f} m across: graspforge grasps props a hand holds (up to {MAX_PROP_M:.0f} m); "
            "scale it to its real size in metres"
        )
    if size < MIN_PROP_M:
        raise rig.RigError(f"'{prop.name}' is {size * 1000:.1f} mm across, too small for a hand; scale it to metres")
    return prop


def _redraw(context):
    for window in context.window_manager.windows:
        for area in window.screen.areas:
            area.tag_redraw()


def _numpy_bool():
    """Blender 3.4's glTF importer still uses numpy.bool, gone from numpy 1.24 (as
    Debian's Blender has it): the alias it needs, where it is missing."""
    import numpy

    if not hasattr(numpy, "bool"):
        numpy.bool = bool


def default_hand(context, path, side):
    """graspforge's default hand as an armature in the scene (imported once, from
    the rigged hand graspforge wrote to `path`)."""
    for o in context.scene.objects:
        if o.type == "ARMATURE" and o.get("graspforge_default_hand") == side:
            return o, False
    _numpy_bool()
    before = set(bpy.data.objects)
    bpy.ops.import_scene.gltf(filepath=path)
    new = [o for o in bpy.data.objects if o not in before]
    arm = next((o for o in new if o.type == "ARMATURE"), None)
    if arm is None:
        raise job.JobError("graspforge's default hand did not import as an armature")
    arm.name = f"graspforge default hand ({side.lower()})"
    arm["graspforge_default_hand"] = side
    arm["graspforge_rest_world"] = pose.flat(arm.matrix_world)
    return arm, True


def _one_line(e):
    """An error as the one line the report bar shows: ours as they are, anything
    else (a file gone, a scene changed under the run) named by its kind."""
    if isinstance(e, ERRORS):
        return f"graspforge: {e}"
    return f"graspforge: {type(e).__name__}: {e}".splitlines()[0]


class GRASPFORGE_OT_synthesize(bpy.types.Operator):
    """Synthesize grasps of the prop with the hand, in the background (Esc cancels):
    one Action per grasp on the armature"""

    bl_idname = "graspforge.synthesize"
    bl_label = "Synthesize"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        return not context.scene.graspforge.running

    def invoke(self, context, event):
        if not self._begin(context):
            return {"CANCELLED"}
        wm = context.window_manager
        self._timer = wm.event_timer_add(0.1, window=context.window)
        wm.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def execute(self, context):
        # Without a window (scripts, `blender -b`): the same run, waited for.
        if not self._begin(context):
            return {"CANCELLED"}
        while not self._job.poll():
            time.sleep(0.05)
        return self._finish(context)

    def _begin(self, context):
        """Starts the run; False, said in the report bar, when it cannot start."""
        self._timer, self._job = None, None
        try:
            self._start(context)
        except Exception as e:
            self.report({"ERROR"}, _one_line(e))
            return False
        return True

    def _start(self, context):
        s = context.scene.graspforge
        prefs = context.preferences.addons[__package__].preferences
        binary = job.find_binary(prefs.binary)
        prop = prop_of(context, s)
        # What the run is for, fixed now: the settings may change while it runs, and
        # undo rebuilds the objects, so they are found again by name at the end.
        self._scene, self._side, self._prop_name = context.scene.name, s.side, prop.name
        side = s.side.lower()
        folder = job.new_folder()
        try:
            hand_path = os.path.join(folder, f"hand-{side}.glb")
            self._armature_name, self._names, self._rest_world = None, None, None
            if s.hand_source == "DEFAULT":
                job.run_quick(binary, ["hand", f"default-{side}", "-o", hand_path])
            else:
                if s.armature is None:
                    raise rig.RigError("choose the hand's armature, or the default hand")
                self._names, _ = rig.export_hand(context, s.armature, s.side, hand_path)
                self._armature_name, self._rest_world = s.armature.name, s.armature.matrix_world.copy()
            prop_path = os.path.join(folder, "prop.glb")
            rig.export_prop(context, prop, prop_path)
            self._hand_rest = scene_glb.rest(hand_path)
            self._job = job.Synthesis(binary, folder, prop_path, hand_path, s.grasps, s.grasp_type, s.seed)
        except BaseException:
            shutil.rmtree(folder, ignore_errors=True)
            raise
        self._hand_path = hand_path
        s.running, s.cancel_requested, s.progress = True, False, 0.0
        if context.workspace is not None:
            context.workspace.status_text_set(f"graspforge: grasping {prop.name}, Esc cancels")

    def _settings(self):
        scene = bpy.data.scenes.get(self._scene)
        return scene.graspforge if scene is not None else None

    def modal(self, context, event):
        s = self._settings()
        if event.type == "ESC" or s is None or s.cancel_requested:
            self._end(context)
            self.report({"WARNING"}, "graspforge: cancelled, nothing changed")
            return {"CANCELLED"}
        if event.type == "Z" and (event.ctrl or event.oskey):
            # No undo while graspforge runs: it would take back the run's own start.
            return {"RUNNING_MODAL"}
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        done = self._job.poll()
        s.progress = 100.0 * self._job.progress
        if context.workspace is not None:
            # Setting the status text redraws the status bar (not an area of the screen).
            context.workspace.status_text_set(
                f"graspforge: grasping {self._prop_name}, {s.progress:.0f}%, Esc cancels"
            )
        _redraw(context)
        if not done:
            return {"PASS_THROUGH"}
        return self._finish(context)

    def cancel(self, context):
        # Blender ends the modal itself (a new file, the window closed).
        self._end(context)

    def _end(self, context):
        if self._timer is not None:
            context.window_manager.event_timer_remove(self._timer)
            self._timer = None
        if self._job is not None:
            self._job.close()
        s = self._settings()
        if s is not None:
            s.running, s.cancel_requested = False, False
        if context.workspace is not None:
            context.workspace.status_text_set(None)
        _redraw(context)

    def _finish(self, context):
        made, imported = [], None
        try:
            s, scene = self._settings(), bpy.data.scenes[self._scene]
            prop = bpy.data.objects.get(self._prop_name)
            if prop is None:
                raise rig.RigError(f"the prop '{self._prop_name}' is gone")
            summary, scenes, records = self._job.result()
            names, rest_world = self._names, self._rest_world
            if self._armature_name is None:
                arm, new = default_hand(context, self._hand_path, self._side)
                imported = arm if new else None
                names = rig.hand_bones(arm, self._side)[1]
                rest_world = pose.matrix(arm["graspforge_rest_world"])
            else:
                arm = bpy.data.objects.get(self._armature_name)
                if arm is None:
                    raise rig.RigError(f"the armature '{self._armature_name}' is gone")
            base = arm.animation_data.action if arm.animation_data else None
            if base is not None and "graspforge_final" in base:
                # The armature shows a grasp of an earlier run: its own action is the one kept then.
                base = s.base_action if s.result_armature == arm else None
            fps = scene.render.fps / scene.render.fps_base
            for k, path in enumerate(scenes):
                label = f"{prop.name} grasp {k + 1:02d}"
                closing = scene_glb.closing(path)
                made.append(
                    pose.make_action(arm, names, self._hand_rest, rest_world, closing, prop, label, scene.frame_current, fps)
                )
        except Exception as e:
            for a in made:
                bpy.data.actions.remove(a)
            if imported is not None:
                for o in [c for c in imported.children] + [imported]:
                    bpy.data.objects.remove(o)
            self._end(context)
            self.report({"ERROR"}, _one_line(e))
            return {"CANCELLED"}
        self._end(context)
        s.results.clear()
        for action, r in zip(made, records):
            item = s.results.add()
            item.name, item.action = action.name, action
            item.metric = float(r.get("metric", {}).get("total", 0.0))
        s.result_armature, s.result_prop, s.base_action = arm, prop, base
        s.result_index = 0
        self.report(
            {"INFO"},
            f"graspforge: {len(made)} of {summary.get('requested', len(made))} grasps asked for, "
            f"of {prop.name} on {arm.name}, in {summary.get('seconds', 0):.1f} s",
        )
        return {"FINISHED"}


class GRASPFORGE_OT_apply(bpy.types.Operator):
    """Key the chosen grasp's pose (wrist included) at the current frame in the
    armature's own action"""

    bl_idname = "graspforge.apply"
    bl_label = "Apply"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        s = context.scene.graspforge
        return not s.running and 0 <= s.result_index < len(s.results) and s.result_armature is not None

    def execute(self, context):
        s = context.scene.graspforge
        item, arm, prop = s.results[s.result_index], s.result_armature, s.result_prop
        if item.action is None or prop is None:
            self.report({"ERROR"}, "graspforge: the grasp's action or prop is gone; synthesize again")
            return {"CANCELLED"}
        ad = arm.animation_data_create()
        if s.base_action is None:
            s.base_action = bpy.data.actions.new(f"{arm.name} pose")
        ad.action = s.base_action
        # The armature as its own action places it at this frame (not the preview's).
        context.view_layer.update()
        bases, placed = pose.final_bases(arm, item.action, prop)
        pose.key_pose(arm, bases, placed, context.scene.frame_current)
        if s.parent_to_prop and arm.parent != prop:
            # Parented where it is: the hand keeps its place and then follows the prop.
            world = arm.matrix_world.copy()
            arm.parent = prop
            arm.matrix_parent_inverse = prop.matrix_world.inverted() @ world @ arm.matrix_basis.inverted()
        self.report({"INFO"}, f"graspforge: {item.name} keyed on {arm.name} at frame {context.scene.frame_current}")
        return {"FINISHED"}


class GRASPFORGE_OT_cancel(bpy.types.Operator):
    """Stop the synthesis running (nothing is changed)"""

    bl_idname = "graspforge.cancel"
    bl_label = "Cancel"

    def execute(self, context):
        context.scene.graspforge.cancel_requested = True
        return {"FINISHED"}


CLASSES = (GRASPFORGE_OT_synthesize, GRASPFORGE_OT_apply, GRASPFORGE_OT_cancel)
