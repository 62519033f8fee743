"""Motion clips (generated or loaded), their retargeted animations, and export."""

import ctypes
import os

from . import _library as L
from ._handle import Handle
from .errors import check
from .targets import from_struct

JOINTS = 22  # HumanML3D's joints
FEATURES = 263  # HumanML3D's features per frame


def _copy_floats(fill, what):
    needed = check(fill(None, 0), what)
    buffer = (ctypes.c_float * max(int(needed), 1))()
    check(fill(buffer, needed), what)
    return buffer, int(needed)


def _rows(buffer, count, width):
    return [tuple(buffer[i * width:(i + 1) * width]) for i in range(count)]


def retarget_params(fps=30, in_place=False, foot_lock=False):
    lib = L.load()
    params = L.RetargetParams()
    check(lib.come_retarget_params_init(ctypes.byref(params), ctypes.sizeof(params)),
          "come_retarget_params_init")
    if fps not in (20, 30, 60):
        raise ValueError(f"fps must be 20, 30 or 60, not {fps!r}")
    params.fps = fps
    params.in_place = 1 if in_place else 0
    params.foot_lock = 1 if foot_lock else 0
    return params


class Clip(Handle):
    """A clip of HumanML3D motion at 20 fps: 22 joint positions (metres, Y up) per frame."""

    _free_name = "come_clip_free"

    @classmethod
    def load_features(cls, npy_path):
        """A clip from a HumanML3D feature file (.npy, frames x 263)."""
        lib = L.load()
        out = ctypes.c_void_p()
        check(lib.come_clip_load_features(os.fsencode(npy_path), ctypes.byref(out)),
              f"load_features({npy_path})")
        return cls(out.value, lib)

    @classmethod
    def load(cls, path, joint_map=None):
        """A clip from HumanML3D features (.npy) or a motion file of any rig (.bvh, .glb,
        .gltf, .fbx, .dae; an exported clip, say), mapped automatically or by `joint_map`."""
        lib = L.load()
        out = ctypes.c_void_p()
        check(lib.come_clip_load(os.fsencode(path), os.fsencode(joint_map) if joint_map else None,
                                 ctypes.byref(out)), f"clip_load({path})")
        return cls(out.value, lib)

    @property
    def frames(self):
        return check(self._lib.come_clip_frames(self._h), "come_clip_frames")

    @property
    def fps(self):
        return float(self._lib.come_clip_fps(self._h))

    @property
    def seconds(self):
        return self.frames / self.fps

    @property
    def transitions(self):
        """A composed timeline's transitions: the frames where a segment starts (after the
        first); empty for other clips."""
        count = check(self._lib.come_clip_transition_count(self._h), "come_clip_transition_count")
        return [self._lib.come_clip_transition_frame(self._h, i) for i in range(count)]

    @property
    def heading(self):
        """The start heading in radians about +Y: joints() are features() turned by it (0 for
        clips from files)."""
        radians = ctypes.c_float()
        check(self._lib.come_clip_heading(self._h, ctypes.byref(radians)), "come_clip_heading")
        return radians.value

    def pose_targets(self, clip_frame, frame, weight=1.0, space="body"):
        """The 22 targets of a keyframe pose: this clip's frame `clip_frame` struck at frame
        `frame` of a clip to generate (Model.generate(..., targets=...))."""
        if space not in L.SPACES:
            raise ValueError(f"space {space!r} is not 'world' or 'body'")
        args = (self._h, int(clip_frame), int(frame), float(weight), L.SPACES[space])
        count = check(self._lib.come_pose_targets(*args, None, 0), "come_pose_targets")
        array = (L.JointTargetStruct * count)()
        check(self._lib.come_pose_targets(*args, ctypes.cast(array, ctypes.c_void_p), count),
              "come_pose_targets")
        return [from_struct(s) for s in array]

    def joints(self):
        """frames lists of 22 (x, y, z) joint positions, in HumanML3D's joint order."""
        buffer, n = _copy_floats(lambda d, c: self._lib.come_clip_copy_joints(self._h, d, c),
                                 "come_clip_copy_joints")
        frames = n // (JOINTS * 3)
        return [_rows(buffer[f * JOINTS * 3:(f + 1) * JOINTS * 3], JOINTS, 3)
                for f in range(frames)]

    def features(self):
        """frames rows of the 263 HumanML3D features."""
        buffer, n = _copy_floats(lambda d, c: self._lib.come_clip_copy_features(self._h, d, c),
                                 "come_clip_copy_features")
        return [list(buffer[f * FEATURES:(f + 1) * FEATURES]) for f in range(n // FEATURES)]

    def retarget(self, character=None, fps=30, in_place=False, foot_lock=False):
        """The clip on `character` (None: the built-in mannequin) as local bone rotations."""
        params = retarget_params(fps, in_place, foot_lock)
        out = ctypes.c_void_p()
        check(self._lib.come_clip_retarget(self._h, character._h if character else None, ctypes.byref(params),
                                           ctypes.byref(out)), "come_clip_retarget")
        return Animation(out.value, self._lib)

    def export(self, path, character=None, fps=30, in_place=False, foot_lock=False):
        """Writes .glb (skinned character) or .bvh, by the extension, atomically."""
        params = retarget_params(fps, in_place, foot_lock)
        check(self._lib.come_clip_export(self._h, character._h if character else None, ctypes.byref(params),
                                         os.fsencode(path)), f"export({path})")


class Animation(Handle):
    """A clip retargeted onto a character: per frame, each bone's local rotation."""

    _free_name = "come_animation_free"

    @property
    def frames(self):
        return check(self._lib.come_animation_frames(self._h), "come_animation_frames")

    @property
    def fps(self):
        return float(self._lib.come_animation_fps(self._h))

    @property
    def bone_count(self):
        return check(self._lib.come_animation_bone_count(self._h), "come_animation_bone_count")

    def rotations(self):
        """frames lists of bone_count local rotations (x, y, z, w), the character's bone order."""
        buffer, n = _copy_floats(
            lambda d, c: self._lib.come_animation_copy_rotations(self._h, d, c),
            "come_animation_copy_rotations")
        bones = self.bone_count
        return [_rows(buffer[f * bones * 4:(f + 1) * bones * 4], bones, 4)
                for f in range(n // (bones * 4))]

    def translations(self):
        """frames lists of bone_count local translations (x, y, z); with in_place the root
        bone's lacks the ground motion, which root_translation() returns."""
        buffer, n = _copy_floats(
            lambda d, c: self._lib.come_animation_copy_translations(self._h, d, c),
            "come_animation_copy_translations")
        bones = self.bone_count
        return [_rows(buffer[f * bones * 3:(f + 1) * bones * 3], bones, 3)
                for f in range(n // (bones * 3))]

    def root_translation(self):
        """frames (x, y, z): the root bone's translation, or the root track when in place."""
        buffer, n = _copy_floats(
            lambda d, c: self._lib.come_animation_copy_root_translation(self._h, d, c),
            "come_animation_copy_root_translation")
        return _rows(buffer, n // 3, 3)
