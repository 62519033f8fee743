"""Where libcome and the model are, set once in Blender's add-on preferences."""

import os

import bpy


def _move_panels(prefs, _context):
    from . import panel

    panel.set_category(prefs.sidebar_tab or "COME")


class ComePreferences(bpy.types.AddonPreferences):
    bl_idname = __package__

    library_path: bpy.props.StringProperty(
        name="libcome",
        description="libcome.so; empty: the copy inside the add-on, $COME_LIBRARY or an "
                    "installed libcome",
        subtype="FILE_PATH",
        default=os.environ.get("COME_LIBRARY", ""),
    )
    model_dir: bpy.props.StringProperty(
        name="Model folder",
        description="A packaged COME model (model.json and its weights), such as "
                    "assets/models/default",
        subtype="DIR_PATH",
        default=os.environ.get("COME_MODEL", ""),
    )
    threads: bpy.props.IntProperty(
        name="Threads", description="CPU threads for generation (0: every core; read when "
                                    "the model is first loaded)",
        default=0, min=0, max=256,
    )

    sidebar_tab: bpy.props.StringProperty(
        name="Sidebar tab", description="The 3D Viewport sidebar tab the panel is in",
        default="COME", update=_move_panels,
    )

    def draw(self, context):
        layout = self.layout
        layout.prop(self, "library_path")
        layout.prop(self, "model_dir")
        layout.prop(self, "threads")
        layout.prop(self, "sidebar_tab")
