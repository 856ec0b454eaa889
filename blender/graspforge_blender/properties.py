"""The add-on's settings (per scene), its list of grasps and its preferences."""

import bpy

GRASP_TYPES = ("all", "cylindrical", "spherical", "palmar", "tip", "lateral", "hook")


def _show_grasp(self, context):
    """Stepping through the list: the chosen grasp's action on the armature, at its
    last frame."""
    if not (0 <= self.result_index < len(self.results)):
        return
    item = self.results[self.result_index]
    arm = self.result_armature
    if arm is None or item.action is None:
        return
    arm.animation_data_create().action = item.action
    context.scene.frame_set(int(round(item.action.get("graspforge_last_frame", context.scene.frame_current))))


class GraspItem(bpy.types.PropertyGroup):
    action: bpy.props.PointerProperty(type=bpy.types.Action)
    metric: bpy.props.FloatProperty(name="M", description="graspforge's grasp metric (lower is better)")


class GraspforgeSettings(bpy.types.PropertyGroup):
    prop: bpy.props.PointerProperty(
        type=bpy.types.Object, name="Prop", description="The mesh to grasp (the active object when empty)"
    )
    hand_source: bpy.props.EnumProperty(
        name="Hand",
        items=(
            ("ARMATURE", "Armature", "An armature with a skinned hand (WebXR, Mixamo or Rigify bone names)"),
            ("DEFAULT", "Default hand", "graspforge's default hand, added to the scene as an armature"),
        ),
        default="ARMATURE",
    )
    armature: bpy.props.PointerProperty(
        type=bpy.types.Object,
        name="Armature",
        description="The hand's armature",
        poll=lambda self, o: o.type == "ARMATURE",
    )
    side: bpy.props.EnumProperty(
        name="Side", items=(("RIGHT", "Right", "The right hand"), ("LEFT", "Left", "The left hand")), default="RIGHT"
    )
    grasps: bpy.props.IntProperty(name="Grasps", default=4, min=1, max=64, description="How many distinct grasps")
    grasp_type: bpy.props.EnumProperty(
        name="Grasp type",
        items=[(t, t.capitalize(), f"graspforge's {t} grasp model" if t != "all" else "Any grasp type") for t in GRASP_TYPES],
        default="all",
    )
    seed: bpy.props.IntProperty(name="Seed", default=1, min=0, description="Another seed, other grasps")
    parent_to_prop: bpy.props.BoolProperty(
        name="Parent to prop", description="Apply also parents the armature to the prop, so that the hand follows it"
    )
    running: bpy.props.BoolProperty(options={"SKIP_SAVE"})
    cancel_requested: bpy.props.BoolProperty(options={"SKIP_SAVE"})
    progress: bpy.props.FloatProperty(name="Progress", subtype="PERCENTAGE", min=0, max=100, options={"SKIP_SAVE"})
    results: bpy.props.CollectionProperty(type=GraspItem)
    result_index: bpy.props.IntProperty(name="Grasp", update=_show_grasp)
    result_armature: bpy.props.PointerProperty(type=bpy.types.Object)
    result_prop: bpy.props.PointerProperty(type=bpy.types.Object)
    base_action: bpy.props.PointerProperty(type=bpy.types.Action)


class GraspforgePreferences(bpy.types.AddonPreferences):
    bl_idname = __package__
    binary: bpy.props.StringProperty(
        name="graspforge",
        subtype="FILE_PATH",
        description="The graspforge command (empty: $GRASPFORGE, or graspforge on the PATH)",
    )

    def draw(self, context):
        self.layout.prop(self, "binary")


CLASSES = (GraspItem, GraspforgeSettings, GraspforgePreferences)


def register():
    for c in CLASSES:
        bpy.utils.register_class(c)
    bpy.types.Scene.graspforge = bpy.props.PointerProperty(type=GraspforgeSettings)


def unregister():
    del bpy.types.Scene.graspforge
    for c in reversed(CLASSES):
        bpy.utils.unregister_class(c)
