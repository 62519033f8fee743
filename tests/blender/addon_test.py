"""The Blender add-on, headless in Debian's Blender: installed from its zip like a user does, then
generating onto the default mannequin (imported with Blender's glTF importer) and onto a
third-party rig built in Blender (bone names no rule knows, Blender's own bone rolls), with a
path curve and in place; each Action's bone directions are compared with the clip's joints.

Run by run_addon_test.sh:
  blender -b --factory-startup --python-exit-code 1 --python addon_test.py -- \
      ADDON.zip MODEL_DIR MANNEQUIN.glb OUT_DIR
"""

import json
import math
import os
import statistics
import sys

import bpy
from mathutils import Matrix, Vector

ADDON_ZIP, MODEL_DIR, MANNEQUIN, OUT_DIR = sys.argv[sys.argv.index("--") + 1:]
PROMPT = "A person walks forward and waves the right hand."
report = {}


def check(condition, message):
    if not condition:
        raise AssertionError(message)


def install_addon():
    """Installs the zip (once) and enables the add-on (again after each factory reset)."""
    import addon_utils

    if not any(m.__name__ == "come_motion" for m in addon_utils.modules()):
        bpy.ops.preferences.addon_install(filepath=ADDON_ZIP)
    bpy.ops.preferences.addon_enable(module="come_motion")
    prefs = bpy.context.preferences.addons["come_motion"].preferences
    prefs.model_dir = MODEL_DIR
    prefs.threads = 1
    from come_motion import binding

    # The binding and libcome inside the zip, not another copy on the path.
    check("come_motion" in binding.come.__file__ and "vendor" in binding.come.__file__,
          f"binding from {binding.come.__file__}")
    return binding


def select_only(obj):
    for other in bpy.context.scene.objects:
        other.select_set(False)
    obj.select_set(True)
    bpy.context.view_layer.objects.active = obj


def settings(**values):
    s = bpy.context.scene.come
    defaults = dict(prompt=PROMPT, seconds=3.0, steps=5, seed=1, cfg_scale=2.5,
                    sampler="dpmpp-ode", path_curve=None, in_place=False, foot_lock=True,
                    joint_map_file="")
    for key, value in {**defaults, **values}.items():
        setattr(s, key, value)
    return s


def generate():
    result = bpy.ops.come.generate()
    status = bpy.context.scene.come.status
    check(result == {"FINISHED"}, f"generate returned {result}: {status}")
    return bpy.context.active_object.animation_data.action


def clip_for(binding, s, path=None):
    """The clip the add-on generated, again (same model, seed and settings: the same clip)."""
    model = binding.model(bpy.context)
    return model.generate(s.prompt, seconds=s.seconds, cfg_scale=s.cfg_scale, steps=s.steps,
                          sampler=s.sampler, seed=s.seed, trajectory=path)[0]


RIGID_OFFSETS = ("l_hip", "r_hip", "l_collar", "r_collar", "neck", "l_foot", "r_foot")


def bone_direction_cosines(obj, joint_map, joints):
    """Per compared frame and mapped joint pair, the cosine between the Action's bone (parent
    head to child head, world) and the clip's (parent joint to child joint, turned to world)."""
    scene = bpy.context.scene
    fps = scene.render.fps / scene.render.fps_base
    parents = [-1, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 9, 9, 12, 13, 14, 16, 17, 18, 19]
    names = list(joint_map.keys())
    # The clip's frame (Y up, facing +Z) in Blender's world (Z up, facing -Y), written out here
    # rather than taken from the add-on, so a wrong axis convention there fails this test.
    check(obj.matrix_world.to_quaternion().angle < 1e-6, "the armature object is turned")
    to_world = Matrix(((1, 0, 0), (0, 0, -1), (0, 1, 0)))
    cosines = []
    frame = 0
    while True:
        clip_frame = frame * 20.0 / fps
        if clip_frame > len(joints) - 1:
            break
        if abs(clip_frame - round(clip_frame)) < 1e-6:
            scene.frame_set(scene.frame_start + frame)
            pose = joints[int(round(clip_frame))]
            for j, p in enumerate(parents):
                child, parent = joint_map[names[j]], joint_map[names[p]] if p >= 0 else None
                # Hips, collars and feet hang off their parents at offsets the rig's own rest
                # shape fixes; the limbs, the spine and the head are what retargeting aims.
                if p < 0 or child is None or parent is None or names[j] in RIGID_OFFSETS:
                    continue
                a = obj.matrix_world @ obj.pose.bones[child].head
                b = obj.matrix_world @ obj.pose.bones[parent].head
                clip_dir = to_world @ (Vector(pose[j]) - Vector(pose[p]))
                cosines.append((a - b).normalized().dot(clip_dir.normalized()))
        frame += 1
    check(len(cosines) > 100, f"only {len(cosines)} bone directions compared")
    return cosines


def summarise(name, cosines):
    ordered = sorted(cosines)
    summary = {"mean": statistics.mean(cosines), "p05": ordered[len(ordered) // 20],
               "count": len(cosines)}
    report[name] = summary
    print(f"addon_test: {name}: bone direction cosine mean {summary['mean']:.4f}, "
          f"5th percentile {summary['p05']:.4f} over {summary['count']}")
    check(summary["mean"] > 0.98 and summary["p05"] > 0.9, f"{name}: bones do not follow "
          f"the clip: {summary}")


def import_gltf(path):
    # Debian's Blender 3.4 glTF importer still uses numpy.bool, which Debian 12's numpy (1.24)
    # removed; give it the alias back.
    import numpy

    numpy.bool = bool
    bpy.ops.import_scene.gltf(filepath=path)


def mannequin(binding):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    install_addon()
    bpy.context.scene.render.fps = 30
    import_gltf(MANNEQUIN)
    armatures = [o for o in bpy.context.scene.objects if o.type == "ARMATURE"]
    check(len(armatures) == 1, f"{len(armatures)} armatures in the mannequin")
    obj = armatures[0]
    select_only(obj)
    s = settings()
    action = generate()
    check(action.name.startswith("come: ") and action["come_seed"] == 1, action.name)
    rotation_curves = [c for c in action.fcurves if c.data_path.endswith("rotation_quaternion")]
    check(len(rotation_curves) == 4 * len(obj.data.bones), f"{len(rotation_curves)} curves")
    start, end = action.frame_range
    check(abs((end - start) - (60 - 1) * 30 / 20) <= 1.0, f"frame range {start} .. {end}")
    from come_motion.armature_bridge import ArmatureBridge

    bridge = ArmatureBridge(obj)
    with bridge.character(binding.come) as character:
        joint_map = character.joint_map()
    joints = clip_for(binding, s).joints()
    summarise("mannequin", bone_direction_cosines(obj, joint_map, joints))


# A humanoid in Blender's convention (Z up, facing -Y, its left at +X), as a third-party tool
# names and builds it: (bone, parent, head, tail).
THIRD_PARTY = [
    ("torso_joint_1", None, (0, 0, 0.95), (0, 0, 1.05)),
    ("torso_joint_2", "torso_joint_1", (0, 0, 1.05), (0, 0, 1.17)),
    ("torso_joint_3", "torso_joint_2", (0, 0, 1.17), (0, 0, 1.27)),
    ("neck_joint_1", "torso_joint_3", (0, 0, 1.42), (0, 0, 1.54)),
    ("head_joint_1", "neck_joint_1", (0, 0, 1.54), (0, 0, 1.74)),
]
for side, x in (("L", 1), ("R", -1)):
    THIRD_PARTY += [
        (f"arm_joint_{side}_1", "torso_joint_3", (0.07 * x, 0, 1.37), (0.17 * x, 0, 1.37)),
        (f"arm_joint_{side}_2", f"arm_joint_{side}_1", (0.17 * x, 0, 1.37),
         (0.43 * x, 0, 1.37)),
        (f"arm_joint_{side}_3", f"arm_joint_{side}_2", (0.43 * x, 0, 1.37),
         (0.68 * x, 0, 1.37)),
        (f"arm_joint_{side}_4", f"arm_joint_{side}_3", (0.68 * x, 0, 1.37),
         (0.76 * x, 0, 1.37)),
        (f"leg_joint_{side}_1", "torso_joint_1", (0.1 * x, 0, 0.9), (0.1 * x, 0, 0.5)),
        (f"leg_joint_{side}_2", f"leg_joint_{side}_1", (0.1 * x, 0, 0.5), (0.1 * x, 0, 0.1)),
        (f"leg_joint_{side}_3", f"leg_joint_{side}_2", (0.1 * x, 0, 0.1),
         (0.1 * x, -0.12, 0.02)),
        (f"leg_joint_{side}_4", f"leg_joint_{side}_3", (0.1 * x, -0.12, 0.02),
         (0.1 * x, -0.2, 0.02)),
    ]


def third_party_rig():
    data = bpy.data.armatures.new("figure")
    obj = bpy.data.objects.new("figure", data)
    bpy.context.scene.collection.objects.link(obj)
    select_only(obj)
    bpy.ops.object.mode_set(mode="EDIT")
    for name, parent, head, tail in THIRD_PARTY:
        bone = data.edit_bones.new(name)
        bone.head, bone.tail = head, tail
        if parent:
            bone.parent = data.edit_bones[parent]
    bpy.ops.object.mode_set(mode="OBJECT")
    return obj


def quarter_arc(radius=2.0):
    curve = bpy.data.curves.new("path", "CURVE")
    spline = curve.splines.new("POLY")
    points = [(radius * (1 - math.cos(t)), -radius * math.sin(t), 0.0)
              for t in (math.pi / 2 * i / 32 for i in range(33))]
    spline.points.add(len(points) - 1)
    for point, (x, y, z) in zip(spline.points, points):
        point.co = (x, y, z, 1.0)
    obj = bpy.data.objects.new("path", curve)
    bpy.context.scene.collection.objects.link(obj)
    return obj, points


def along(points, fraction):
    lengths = [0.0]
    for a, b in zip(points, points[1:]):
        lengths.append(lengths[-1] + math.dist(a[:2], b[:2]))
    s = lengths[-1] * fraction
    for i in range(len(points) - 1):
        if lengths[i + 1] >= s:
            u = (s - lengths[i]) / max(lengths[i + 1] - lengths[i], 1e-9)
            return Vector(points[i][:2]).lerp(Vector(points[i + 1][:2]), u)
    return Vector(points[-1][:2])


def pelvis_path_error(obj, pelvis_bone, points, clip_frames, in_place):
    """Largest horizontal distance of the pelvis from the curve (the object's location when in
    place), at the frames where the Action's and the clip's frames coincide."""
    scene = bpy.context.scene
    fps = scene.render.fps / scene.render.fps_base
    worst, frame = 0.0, 0
    while frame * 20.0 / fps <= clip_frames - 1:
        clip_frame = frame * 20.0 / fps
        if abs(clip_frame - round(clip_frame)) < 1e-6:
            scene.frame_set(scene.frame_start + frame)
            pelvis = obj.matrix_world @ obj.pose.bones[pelvis_bone].head
            expected = along(points, round(clip_frame) / (clip_frames - 1))
            worst = max(worst, (pelvis.to_2d() - expected).length)
        frame += 1
    return worst


def third_party(binding):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    install_addon()
    bpy.context.scene.render.fps = 30
    obj = third_party_rig()
    curve, points = quarter_arc()
    select_only(obj)
    s = settings(seconds=4.0, path_curve=curve)
    # The proposed bone map, shown for editing and saved as JSON.
    check(bpy.ops.come.map_bones() == {"FINISHED"}, "map_bones")
    proposed = {row.joint: row.bone or None for row in s.bone_map}
    check(proposed["pelvis"] == "torso_joint_1" and proposed["l_wrist"] == "arm_joint_L_4" and
          proposed["r_knee"] == "leg_joint_R_2" and proposed["head"] == "head_joint_1",
          f"proposed map {proposed}")
    saved = os.path.join(OUT_DIR, "figure_map.json")
    check(bpy.ops.come.save_joint_map(filepath=saved) == {"FINISHED"}, "save_joint_map")
    with open(saved) as f:
        check(json.load(f) == proposed, "the saved map is the panel's")

    action = generate()
    from come_motion.armature_bridge import ArmatureBridge
    from come_motion.curve_path import curve_points, trajectory
    from come_motion.generation import COME_LEG_LENGTH, leg_length

    bridge = ArmatureBridge(obj)
    scale = leg_length(bridge, proposed) / COME_LEG_LENGTH
    path = trajectory(curve_points(bpy.context, curve), 80,
                      lambda v: bridge.world_to_come(v) / scale)
    joints = clip_for(binding, s, path).joints()
    summarise("third-party rig", bone_direction_cosines(obj, proposed, joints))
    error = pelvis_path_error(obj, "torso_joint_1", points, len(joints), in_place=False)
    report["path error (m)"] = error
    print(f"addon_test: pelvis from the quarter-arc curve: at most {error:.3f} m")
    check(error < 0.05, f"the pelvis leaves the path curve by {error:.3f} m")

    # In place: the bones stay on the spot, the object carries the root motion.
    s.in_place = True
    action = generate()
    check(any(c.data_path == "location" for c in action.fcurves), "no object location keys")
    error = pelvis_path_error(obj, "torso_joint_1", points, len(joints), in_place=True)
    report["in-place path error (m)"] = error
    check(error < 0.05, f"in place, the pelvis leaves the path curve by {error:.3f} m")
    scene = bpy.context.scene
    scene.frame_set(scene.frame_end)
    local = obj.pose.bones["torso_joint_1"].head
    check(local.to_2d().length < 0.15, f"in place, the pelvis moved {local.to_2d().length} m "
          "within the armature")


def imported_motion(binding):
    """A BVH of another rig (the SMPL skeleton, as exported) imported onto the third-party rig."""
    bpy.ops.wm.read_factory_settings(use_empty=True)
    install_addon()
    bpy.context.scene.render.fps = 30
    obj = third_party_rig()
    select_only(obj)
    s = settings(seconds=4.0)
    take = os.path.join(OUT_DIR, "take.bvh")
    clip_for(binding, s).export(take, fps=30)
    check(bpy.ops.come.import_motion(filepath=take) == {"FINISHED"}, "import_motion")
    action = obj.animation_data.action
    check(action["come_source"] == take, action.name)
    with binding.come.Clip.load(take) as clip:
        joints = clip.joints()
    from come_motion.armature_bridge import ArmatureBridge

    with ArmatureBridge(obj).character(binding.come) as character:
        mapping = character.joint_map()
    summarise("imported BVH", bone_direction_cosines(obj, mapping, joints))


def refusals_and_cancel(binding):
    bpy.ops.wm.read_factory_settings(use_empty=True)
    install_addon()
    obj = third_party_rig()
    select_only(obj)
    from come_motion import operators
    from come_motion.generation import GenerationTask

    check("UNDO" in operators.COME_OT_generate.bl_options, "generation is not undoable")
    # A map naming a bone the rig lacks: a clear error, no Action.
    bad = os.path.join(OUT_DIR, "bad_map.json")
    with open(bad, "w") as f:
        json.dump({"head": "no_such_bone"}, f)
    settings(joint_map_file=bad)
    try:
        bpy.ops.come.generate()  # an operator's error report raises in scripts
        check(False, "a bad map was accepted")
    except RuntimeError as error:
        check("no_such_bone" in str(error), str(error))
    check("no_such_bone" in bpy.context.scene.come.status, bpy.context.scene.come.status)
    check(obj.animation_data is None, "an Action was written after an error")
    # Cancel: a long generation stops, and nothing is written.
    s = settings(seconds=9.8, steps=1000)
    task = GenerationTask(bpy.context, obj)
    task.cancel()
    state = task.poll(timeout=60)
    check(state == "cancelled", f"cancel gave {state}")
    check(obj.animation_data is None, "an Action was written after a cancel")
    # Nothing selected.
    bpy.context.view_layer.objects.active = None
    check(not operators.COME_OT_generate.poll(bpy.context), "generate without an armature")
    del s


def main():
    os.makedirs(OUT_DIR, exist_ok=True)
    binding = install_addon()
    mannequin(binding)
    third_party(binding)
    imported_motion(binding)
    refusals_and_cancel(binding)
    with open(os.path.join(OUT_DIR, "addon_report.json"), "w") as f:
        json.dump(report, f, indent=2)
    print("addon_test: all checks passed")


main()
