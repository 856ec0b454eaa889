"""The sidebar panel (View3D > Sidebar > graspforge), its list of grasps, and the
progress bar in the status bar."""

import bpy


class GRASPFORGE_UL_grasps(bpy.types.UIList):
    def draw_item(self, context, layout, data, item, icon, active_data, active_property, index=0, flt_flag=0):
        row = layout.row()
        row.label(text=item.name, icon="ACTION")
        row.label(text=f"M {item.metric:.1f}")


class GRASPFORGE_PT_synthesize(bpy.types.Panel):
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "graspforge"
    bl_label = "graspforge"
    bl_ui_units_x = 16

    def draw(self, context):
        s = context.scene.graspforge
        layout = self.layout
        col = layout.column()
        col.prop(s, "prop")
        col.row().prop(s, "hand_source", expand=True)
        if s.hand_source == "ARMATURE":
            col.prop(s, "armature")
        col.prop(s, "side")
        col.prop(s, "grasps")
        col.prop(s, "grasp_type")
        col.prop(s, "seed")
        if s.running:
            row = col.row()
            row.prop(s, "progress", slider=True)
            row.operator("graspforge.cancel", text="", icon="CANCEL")
        else:
            col.operator("graspforge.synthesize", icon="VIEW_PAN")
        if len(s.results):
            layout.label(text=f"Grasps on {s.result_armature.name if s.result_armature else '?'}")
            layout.template_list("GRASPFORGE_UL_grasps", "", s, "results", s, "result_index", rows=4)
            row = layout.row()
            row.prop(s, "parent_to_prop")
            row.operator("graspforge.apply", icon="KEY_HLT")


def draw_status(self, context):
    s = context.scene.graspforge
    if s.running:
        row = self.layout.row(align=True)
        row.label(text="graspforge")
        row.prop(s, "progress", text="", slider=True)
        row.label(text="Esc cancels")


CLASSES = (GRASPFORGE_UL_grasps, GRASPFORGE_PT_synthesize)
