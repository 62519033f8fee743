"""Joint targets: a joint of the clip at a position at a frame, met by sampling-time guidance
(come_generate_params.targets): end-effector targets, pelvis waypoints, keyframe poses."""

import math

from . import _library as L

JOINT_NAMES = ("pelvis", "l_hip", "r_hip", "spine1", "l_knee", "r_knee", "spine2", "l_ankle",
               "r_ankle", "spine3", "l_foot", "r_foot", "neck", "l_collar", "r_collar", "head",
               "l_shoulder", "r_shoulder", "l_elbow", "r_elbow", "l_wrist", "r_wrist")


class Target:
    """frame (20 fps) and joint (an index in HumanML3D's order or a name such as "r_wrist"),
    position (x, y, z) in metres in `space` ("world": the clip's global frame; "body": x, z from
    the pelvis over the ground in its heading, y the height), weight in (0, 100], horizontal:
    only x and z count."""

    def __init__(self, frame, joint, position, weight=1.0, space="world", horizontal=False):
        if isinstance(joint, str):
            if joint not in JOINT_NAMES:
                raise ValueError(f"joint {joint!r} is not one of {', '.join(JOINT_NAMES)}")
            joint = JOINT_NAMES.index(joint)
        if space not in L.SPACES:
            raise ValueError(f"space {space!r} is not 'world' or 'body'")
        values = [float(v) for v in position]
        if len(values) != 3 or not all(math.isfinite(v) for v in values):
            raise ValueError("position must be three finite numbers (x, y, z)")
        self.frame, self.joint, self.position = int(frame), int(joint), tuple(values)
        self.weight, self.space, self.horizontal = float(weight), space, bool(horizontal)

    def __repr__(self):
        return (f"Target(frame={self.frame}, joint={JOINT_NAMES[self.joint]!r}, "
                f"position={self.position}, weight={self.weight}, space={self.space!r}, "
                f"horizontal={self.horizontal})")


def to_structs(targets):
    """A ctypes array of come_joint_target for a list of Target."""
    array = (L.JointTargetStruct * len(targets))()
    for i, t in enumerate(targets):
        if not isinstance(t, Target):
            raise TypeError(f"targets[{i}] is not a come.Target")
        array[i].frame, array[i].joint = t.frame, t.joint
        array[i].x, array[i].y, array[i].z = t.position
        array[i].weight, array[i].space = t.weight, L.SPACES[t.space]
        array[i].horizontal = 1 if t.horizontal else 0
    return array


def from_struct(s):
    space = "body" if s.space == L.SPACES["body"] else "world"
    return Target(s.frame, s.joint, (s.x, s.y, s.z), s.weight, space, s.horizontal != 0)
