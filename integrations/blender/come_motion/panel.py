"""The sidebar panel (3D Viewport > Sidebar > COME)."""

import bpy

from . import operators


class COME_PT_generate(bpy.types.Panel):
    bl_label = "COME Motion"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "COME"

    def draw(self, context):
        layout = self.layout
        settings = context.scene.come
        obj = context.active_object
        if obj is None or obj.type != "ARMATURE":
            layout.label(text="Select an armature", icon="INFO")
        else:
            layout.label(text=obj.name, icon="ARMATURE_DATA")
        layout.prop(settings, "prompt", text="")
        col = layout.column(align=True)
        col.prop(settings, "seconds")
        col.prop(settings, "cfg_scale")
        col.prop(settings, "steps")
        col.prop(settings, "seed")
        layout.prop(settings, "sampler")
        layout.prop(settings, "path_curve")
        row = layout.row()
        row.prop(settings, "in_place")
        row.prop(settings, "foot_lock")
        if operators._running is not None:
            layout.prop(settings, "progress", slider=True)
            layout.operator("come.cancel", icon="CANCEL")
        else:
            row = layout.row(align=True)
            row.operator("come.generate", icon="PLAY")
            row.operator("come.import_motion", icon="IMPORT")
        if settings.status:
            layout.label(text=settings.status)


class COME_PT_bone_map(bpy.types.Panel):
    bl_label = "Bone map"
    bl_space_type = "VIEW_3D"
    bl_region_type = "UI"
    bl_category = "COME"
    bl_parent_id = "COME_PT_generate"
    bl_options = {"DEFAULT_CLOSED"}

    def draw(self, context):
        layout = self.layout
        settings = context.scene.come
        layout.prop(settings, "joint_map_file")
        row = layout.row(align=True)
        row.operator("come.map_bones")
        row.operator("come.save_joint_map")
        obj = context.active_object
        if not settings.bone_map or obj is None or obj.type != "ARMATURE":
            return
        if settings.bone_map_armature != obj.name:
            layout.label(text=f"Map made for '{settings.bone_map_armature}'", icon="ERROR")
            return
        for row in settings.bone_map:
            layout.prop_search(row, "bone", obj.data, "bones", text=row.joint)


def set_category(category):
    """Moves the panels to another sidebar tab (re-registering them, as Blender requires)."""
    for cls in (COME_PT_bone_map, COME_PT_generate):
        bpy.utils.unregister_class(cls)
    for cls in (COME_PT_generate, COME_PT_bone_map):
        cls.bl_category = category
        bpy.utils.register_class(cls)
