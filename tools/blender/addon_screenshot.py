"""The README's picture of the Blender add-on: Blender's window (under Xvfb) with the COME panel
open, after generating onto the default mannequin. Run by addon_screenshot.sh."""

import math
import sys

import addon_utils
import bpy
from mathutils import Euler

ADDON_ZIP, MODEL_DIR, MANNEQUIN, OUT = sys.argv[sys.argv.index("--") + 1:]
PROMPT = "A person walks forward and waves the right hand."


def setup():
    if not any(m.__name__ == "come_motion" for m in addon_utils.modules()):
        bpy.ops.preferences.addon_install(filepath=ADDON_ZIP)
    bpy.ops.preferences.addon_enable(module="come_motion")
    bpy.context.preferences.addons["come_motion"].preferences.model_dir = MODEL_DIR
    for obj in list(bpy.data.objects):
        bpy.data.objects.remove(obj)
    import numpy

    numpy.bool = bool  # Debian's Blender 3.4 glTF importer and numpy 1.24
    bpy.ops.import_scene.gltf(filepath=MANNEQUIN)
    armature = next(o for o in bpy.context.scene.objects if o.type == "ARMATURE")
    bpy.context.view_layer.objects.active = armature
    armature.select_set(True)
    s = bpy.context.scene.come
    s.prompt, s.seconds, s.seed = PROMPT, 4.0, 1
    bpy.context.scene.render.fps = 30
    bpy.ops.come.generate()
    # The frame where the waving hand is highest.
    scene = bpy.context.scene
    hand = armature.pose.bones["R_Wrist"]
    heights = {}
    for frame in range(scene.frame_start, scene.frame_end + 1):
        scene.frame_set(frame)
        heights[frame] = (armature.matrix_world @ hand.head).z
    scene.frame_set(max(heights, key=heights.get))
    for area in bpy.context.screen.areas:
        if area.type == "VIEW_3D":
            space = area.spaces.active
            space.show_region_ui = True
            space.shading.type = "SOLID"
            region = next(r for r in area.regions if r.type == "WINDOW")
            with bpy.context.temp_override(area=area, region=region):
                bpy.ops.view3d.view_selected()
            # From the front and a little to the character's left.
            view = space.region_3d
            view.view_rotation = Euler((math.radians(78), 0, math.radians(-28))).to_quaternion()
            view.view_distance = 4.2
    return 2.0


def shoot():
    bpy.ops.screen.screenshot(filepath=OUT)
    image = bpy.data.images.load(OUT)  # 1200 pixels wide for the README
    image.scale(1200, image.size[1] * 1200 // image.size[0])
    image.save()
    bpy.ops.wm.quit_blender()


def run():
    setup()
    # The sidebar opens on its first tab (Blender 3.4 has no API to pick one): put the panel
    # there, with the add-on's own preference.
    bpy.context.preferences.addons["come_motion"].preferences.sidebar_tab = "Item"
    bpy.app.timers.register(shoot, first_interval=3.0)


bpy.app.timers.register(run, first_interval=1.0)
