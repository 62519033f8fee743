"""COME motion for Blender: generate an animation from a prompt onto the selected armature.

The add-on is a front end of libcome through its Python binding (`come`, vendored into the
add-on's zip by integrations/blender/package_addon.py, or importable from Blender's Python).
"""

bl_info = {
    "name": "COME Motion",
    "author": "COME motion",
    "version": (1, 2, 0),
    "blender": (3, 4, 0),
    "location": "3D Viewport > Sidebar > COME",
    "description": "Text-to-motion: a prompt (and an optional path curve) to an Action on the "
                   "selected armature",
    "category": "Animation",
}

import bpy

from . import operators, panel, preferences, settings

_classes = (
    preferences.ComePreferences,
    settings.ComeJointBone,
    settings.ComeSettings,
    operators.COME_OT_generate,
    operators.COME_OT_cancel,
    operators.COME_OT_import_motion,
    operators.COME_OT_map_bones,
    operators.COME_OT_save_joint_map,
    panel.COME_PT_generate,
    panel.COME_PT_bone_map,
)


def register():
    for cls in _classes:
        bpy.utils.register_class(cls)
    bpy.types.Scene.come = bpy.props.PointerProperty(type=settings.ComeSettings)
    tab = bpy.context.preferences.addons[__package__].preferences.sidebar_tab
    if tab and tab != panel.COME_PT_generate.bl_category:
        panel.set_category(tab)


def unregister():
    operators.cancel_running()
    del bpy.types.Scene.come
    for cls in reversed(_classes):
        bpy.utils.unregister_class(cls)
