"""One generation from the panel's settings: started on libcome's worker thread, polled by the
operator, and written onto the armature as an Action when done."""

import json
import math
import os
import tempfile

from . import binding
from .armature_bridge import ArmatureBridge, write_action
from .curve_path import curve_points, trajectory

COME_LEG_LENGTH = 0.815  # metres: hip to ankle of generated clips on average (0.80 .. 0.83)
LEGS = (("l_hip", "l_knee"), ("l_knee", "l_ankle"), ("r_hip", "r_knee"), ("r_knee", "r_ankle"))


def retarget_fps(scene):
    """libcome's output rate nearest to the scene's (20, 30 or 60)."""
    fps = scene.render.fps / scene.render.fps_base
    return min((20, 30, 60), key=lambda rate: abs(rate - fps))


def joint_map_file(settings, bridge):
    """The map to retarget with: the panel's map file, else its edited bone map (written to a
    temporary JSON), else None for the automatic one."""
    if settings.joint_map_file:
        return binding.bpy_abspath(settings.joint_map_file)
    if settings.bone_map and settings.bone_map_armature == bridge.obj.name:
        mapping = {row.joint: (row.bone or None) for row in settings.bone_map}
        handle, path = tempfile.mkstemp(prefix="come-joint-map-", suffix=".json")
        with os.fdopen(handle, "w") as f:
            json.dump(mapping, f)
        return path
    return None


def leg_length(bridge, joint_map):
    heads = {b.name: b.head_local for b in bridge.bones}
    return 0.5 * sum((heads[joint_map[a]] - heads[joint_map[b]]).length for a, b in LEGS)


def clip_leg_length(joints):
    total = 0.0
    index = {"l_hip": 1, "r_hip": 2, "l_knee": 4, "r_knee": 5, "l_ankle": 7, "r_ankle": 8}
    for frame in joints:
        total += 0.5 * sum(math.dist(frame[index[a]], frame[index[b]]) for a, b in LEGS)
    return total / max(len(joints), 1)


class GenerationTask:
    """Start with the scene's settings; poll() until it returns 'done', 'cancelled' or raises;
    then apply() writes the Action."""

    def __init__(self, context, armature_obj):
        come = binding.come
        settings = context.scene.come
        self.scene = context.scene
        self.settings = settings
        self.bridge = ArmatureBridge(armature_obj)
        map_path = joint_map_file(settings, self.bridge)
        self.character = self.bridge.character(come, map_path)
        self.joint_map = self.character.joint_map()
        self.model = binding.model(context)
        self.path_scale = None
        path = None
        if settings.path_curve is not None:
            frames = int(round(settings.seconds * self.model.fps))
            # The clip is in metres and libcome scales it to the character's legs; the path is
            # asked for at the size the motion will be scaled from (corrected in apply()).
            self.path_scale = leg_length(self.bridge, self.joint_map) / COME_LEG_LENGTH
            world_to_clip = lambda v: self.bridge.world_to_come(v) / self.path_scale
            path = trajectory(curve_points(context, settings.path_curve), frames, world_to_clip)
        self.request = dict(seconds=settings.seconds, cfg_scale=settings.cfg_scale,
                            steps=settings.steps, sampler=settings.sampler, seed=settings.seed,
                            trajectory=path)
        self.job = self.model.start(settings.prompt, **self.request)
        self.clip = None

    @property
    def progress(self):
        """0 .. 1 (1 once done)."""
        if self.clip is not None:
            return 1.0
        return self.job.progress if self.job._pointer else 0.0

    def cancel(self):
        self.job.cancel()

    def poll(self, timeout=0.0):
        """'running', 'done' or 'cancelled'; other failures raise come.ComeError."""
        come = binding.come
        try:
            if not self.job.wait(timeout):
                return "running"
        except come.Cancelled:
            self.job.close()
            return "cancelled"
        (self.clip,) = self.job.clips()
        self.job.close()
        return "done"

    def apply(self):
        """The finished clip on the armature as a new Action (also returned)."""
        s = self.settings
        factor = None
        if self.path_scale is not None:
            # Scale the ground motion by the legs' true ratio to the estimate, so the pelvis
            # meets the curve (a correction of a few percent).
            factor = clip_leg_length(self.clip.joints()) / COME_LEG_LENGTH
        action = write_clip(self.scene, self.bridge, self.character, self.clip,
                            f"come: {s.prompt[:48]}", ground_scale=factor)
        action["come_prompt"] = s.prompt
        for key, value in self.request.items():
            if key != "trajectory":
                action["come_" + key] = value
        action["come_path"] = s.path_curve.name if s.path_curve else ""
        return action


def _scale_ground(track, factor):
    o = track[0]
    return [(o[0] + (t[0] - o[0]) * factor, t[1], o[2] + (t[2] - o[2]) * factor) for t in track]


def write_clip(scene, bridge, character, clip, name, ground_scale=None):
    """A clip retargeted onto the armature (the scene's In place and Foot lock settings) as a new
    Action; ground_scale multiplies the ground motion. The scene's end frame follows the clip."""
    s = scene.come
    fps = retarget_fps(scene)
    animation = clip.retarget(character, fps=fps, in_place=s.in_place, foot_lock=s.foot_lock)
    rotations, translations = animation.rotations(), animation.translations()
    root_track = animation.root_translation() if s.in_place else None
    if ground_scale is not None:
        if root_track is not None:
            root_track = _scale_ground(root_track, ground_scale)
        else:
            for b, parent in enumerate(bridge.parents):
                if parent < 0:
                    scaled = _scale_ground([frame[b] for frame in translations], ground_scale)
                    for frame, t in zip(translations, scaled):
                        frame[b] = t
    action = write_action(bridge, rotations, translations, fps, scene, name, root_track)
    scene_fps = scene.render.fps / scene.render.fps_base
    scene.frame_end = scene.frame_start + int(round((len(rotations) - 1) * scene_fps / fps))
    return action


def import_motion_file(context, armature_obj, path):
    """A motion file of any rig (BVH, GLB, FBX, ...; or HumanML3D .npy) retargeted onto the
    armature as a new Action, through libcome's own reader and retargeting."""
    bridge = ArmatureBridge(armature_obj)
    come = binding.come
    binding.library(context)  # no model is needed
    with bridge.character(come, joint_map_file(context.scene.come, bridge)) as character, \
            come.Clip.load(path) as clip:
        action = write_clip(context.scene, bridge, character, clip,
                            f"come: {os.path.basename(path)}")
    action["come_source"] = path
    return action
