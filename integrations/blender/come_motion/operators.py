"""The panel's buttons: generate (in the background, with progress and cancel), cancel, and the
bone map (propose from the armature, save as JSON)."""

import json

import bpy
from bpy_extras.io_utils import ExportHelper, ImportHelper

from . import binding
from .armature_bridge import ArmatureBridge
from .generation import GenerationTask, import_motion_file

_running = None  # the one generation in flight: (task, operator)


def cancel_running():
    if _running is not None:
        _running[0].cancel()


def _armature(context):
    obj = context.active_object
    if obj is None or obj.type != "ARMATURE":
        raise ValueError("select an armature (the character to animate)")
    return obj


class COME_OT_generate(bpy.types.Operator):
    """Generate motion from the prompt onto the selected armature as a new Action"""

    bl_idname = "come.generate"
    bl_label = "Generate"
    bl_options = {"REGISTER", "UNDO"}

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return _running is None and obj is not None and obj.type == "ARMATURE"

    def _start(self, context):
        settings = context.scene.come
        settings.status = "starting"
        settings.progress = 0.0
        try:
            return GenerationTask(context, _armature(context))
        except Exception as error:  # a bad setting, an unmappable rig, a missing model
            settings.status = f"error: {error}"
            self.report({"ERROR"}, str(error))
            return None

    def _finish(self, context, task, state):
        settings = context.scene.come
        if state == "cancelled":
            settings.status = "cancelled"
            self.report({"WARNING"}, "COME: generation cancelled")
            return {"CANCELLED"}
        action = task.apply()
        settings.progress = 100.0
        settings.status = f"done: {action.name}"
        self.report({"INFO"}, f"COME: wrote Action '{action.name}'")
        return {"FINISHED"}

    def execute(self, context):
        """From scripts: runs to the end on this thread (progress in the window manager)."""
        task = self._start(context)
        if task is None:
            return {"CANCELLED"}
        wm = context.window_manager
        wm.progress_begin(0, 100)
        try:
            while True:
                state = task.poll(timeout=0.05)
                context.scene.come.progress = 100.0 * task.progress
                wm.progress_update(int(context.scene.come.progress))
                if state != "running":
                    break
        except Exception as error:
            context.scene.come.status = f"error: {error}"
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        finally:
            wm.progress_end()
        return self._finish(context, task, state)

    def invoke(self, context, event):
        """From the panel: generation runs on libcome's thread; Blender stays responsive."""
        global _running
        task = self._start(context)
        if task is None:
            return {"CANCELLED"}
        _running = (task, self)
        self._timer = context.window_manager.event_timer_add(0.1, window=context.window)
        context.window_manager.modal_handler_add(self)
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        global _running
        task = _running[0]
        if event.type == "ESC":
            task.cancel()
        if event.type != "TIMER":
            return {"PASS_THROUGH"}
        try:
            state = task.poll()
        except Exception as error:
            state = "error"
            context.scene.come.status = f"error: {error}"
            self.report({"ERROR"}, str(error))
        context.scene.come.progress = 100.0 * task.progress
        for area in context.screen.areas:
            if area.type == "VIEW_3D":
                area.tag_redraw()
        if state == "running":
            return {"RUNNING_MODAL"}
        context.window_manager.event_timer_remove(self._timer)
        _running = None
        if state == "error":
            return {"CANCELLED"}
        return self._finish(context, task, state)


class COME_OT_import_motion(bpy.types.Operator, ImportHelper):
    """Retarget a motion file of any rig (BVH, GLB, FBX, COLLADA, or a HumanML3D .npy) onto the
    selected armature as a new Action"""

    bl_idname = "come.import_motion"
    bl_label = "Import motion"
    bl_options = {"REGISTER", "UNDO"}
    filter_glob: bpy.props.StringProperty(default="*.bvh;*.glb;*.gltf;*.fbx;*.dae;*.npy",
                                          options={"HIDDEN"})

    @classmethod
    def poll(cls, context):
        obj = context.active_object
        return _running is None and obj is not None and obj.type == "ARMATURE"

    def execute(self, context):
        try:
            action = import_motion_file(context, _armature(context), self.filepath)
        except Exception as error:  # an unreadable file, a rig that cannot be mapped
            context.scene.come.status = f"error: {error}"
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        context.scene.come.status = f"done: {action.name}"
        self.report({"INFO"}, f"COME: wrote Action '{action.name}'")
        return {"FINISHED"}


class COME_OT_cancel(bpy.types.Operator):
    """Cancel the generation in progress"""

    bl_idname = "come.cancel"
    bl_label = "Cancel"

    @classmethod
    def poll(cls, context):
        return _running is not None

    def execute(self, context):
        cancel_running()
        return {"FINISHED"}


class COME_OT_map_bones(bpy.types.Operator):
    """Propose which bone plays each joint (from the map file, else the automatic map) for
    editing below"""

    bl_idname = "come.map_bones"
    bl_label = "Map bones"
    bl_options = {"REGISTER", "UNDO"}

    def execute(self, context):
        settings = context.scene.come
        try:
            bridge = ArmatureBridge(_armature(context))
            path = binding.bpy_abspath(settings.joint_map_file) or None
            with bridge.character(binding.come, path) as character:
                mapping = character.joint_map()
        except Exception as error:
            self.report({"ERROR"}, str(error))
            return {"CANCELLED"}
        settings.bone_map.clear()
        for joint, bone in mapping.items():
            row = settings.bone_map.add()
            row.joint = joint
            row.bone = bone or ""
        settings.bone_map_armature = bridge.obj.name
        settings.joint_map_file = ""  # the rows below are now the map
        return {"FINISHED"}


class COME_OT_save_joint_map(bpy.types.Operator, ExportHelper):
    """Save the bone map as a joint map JSON (for `come export --joint-map` and engines)"""

    bl_idname = "come.save_joint_map"
    bl_label = "Save map"
    filename_ext = ".json"

    @classmethod
    def poll(cls, context):
        return len(context.scene.come.bone_map) > 0

    def execute(self, context):
        mapping = {row.joint: (row.bone or None) for row in context.scene.come.bone_map}
        with open(self.filepath, "w") as f:
            json.dump(mapping, f, indent=2)
            f.write("\n")
        self.report({"INFO"}, f"COME: saved {self.filepath}")
        return {"FINISHED"}
