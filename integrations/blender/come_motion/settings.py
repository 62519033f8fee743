"""What the panel edits, stored on the scene (saved with the .blend file)."""

import bpy

SAMPLER_ITEMS = [
    ("dpmpp-ode", "DPM-Solver++ (2M)", "DPM-Solver++ second order, deterministic (default)"),
    ("dpmpp-sde", "DPM-Solver++ SDE", "DPM-Solver++ second order SDE (the paper's)"),
    ("ddim", "DDIM", "Deterministic DDIM"),
    ("ddpm", "DDPM", "Ancestral DDPM"),
    ("lcm", "LCM (fast)", "The model's distilled student: 1 to 4 steps, for quick previews"),
]


def _is_curve(_self, obj):
    return obj.type == "CURVE"


class ComeJointBone(bpy.types.PropertyGroup):
    """One row of the bone map: a HumanML3D joint and the armature's bone that plays it."""

    joint: bpy.props.StringProperty(name="Joint")
    bone: bpy.props.StringProperty(name="Bone", description="Empty: no bone plays this joint")


class ComeSettings(bpy.types.PropertyGroup):
    prompt: bpy.props.StringProperty(
        name="Prompt", default="A person walks forward and waves the right hand.")
    seconds: bpy.props.FloatProperty(name="Seconds", default=4.0, min=2.0, max=9.8)
    cfg_scale: bpy.props.FloatProperty(name="CFG", default=2.5, min=0.0, max=20.0,
                                       description="Classifier-free guidance scale")
    steps: bpy.props.IntProperty(name="Steps", default=10, min=1, max=1000)
    seed: bpy.props.IntProperty(name="Seed", default=0, min=0)
    sampler: bpy.props.EnumProperty(name="Sampler", items=SAMPLER_ITEMS, default="dpmpp-ode")
    path_curve: bpy.props.PointerProperty(
        name="Path", type=bpy.types.Object, poll=_is_curve,
        description="A curve the pelvis follows over the ground, from where the character "
                    "stands (the curve's first point) at constant speed; empty: free")
    in_place: bpy.props.BoolProperty(
        name="In place", default=False,
        description="Keep the bones on the spot and put the root motion on the armature "
                    "object's location (in the same Action)")
    foot_lock: bpy.props.BoolProperty(name="Foot lock", default=True,
                                      description="Planted feet stay put (two-bone IK)")
    joint_map_file: bpy.props.StringProperty(
        name="Map file", subtype="FILE_PATH",
        description="A joint map JSON (from 'Save map' or `come export --save-joint-map`); "
                    "empty: the bone map below, or the automatic one")
    bone_map: bpy.props.CollectionProperty(type=ComeJointBone)
    bone_map_armature: bpy.props.StringProperty(
        description="The armature the bone map was made for")
    progress: bpy.props.FloatProperty(name="Progress", subtype="PERCENTAGE", min=0.0,
                                      max=100.0, precision=0)
    status: bpy.props.StringProperty(name="Status")
