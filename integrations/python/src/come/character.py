"""Characters to retarget onto: a file (.glb, .gltf, .fbx, .dae) or an engine's own skeleton."""

import ctypes
import json
import math
import os

from . import _library as L
from ._handle import Handle
from .errors import check, copied_string


class Character(Handle):
    _free_name = "come_character_free"

    @classmethod
    def load(cls, path, joint_map=None):
        """A character file; bones mapped automatically, or by `joint_map` (a JSON file path)."""
        lib = L.load()
        out = ctypes.c_void_p()
        check(lib.come_character_load(os.fsencode(path),
                                      os.fsencode(joint_map) if joint_map else None,
                                      ctypes.byref(out)), f"character_load({path})")
        return cls(out.value, lib)

    @classmethod
    def create(cls, names, parents, rest_local, joint_map=None):
        """An engine skeleton: bone names, parent indices (-1 for roots, parents first) and rest
        local transforms, each (translation xyz, rotation quaternion xyzw, scale xyz)."""
        count = len(names)
        if not (len(parents) == count and len(rest_local) == count):
            raise ValueError(f"names ({count}), parents ({len(parents)}) and rest_local "
                             f"({len(rest_local)}) must have one entry per bone")
        trs = (ctypes.c_float * (10 * max(count, 1)))()
        for i, (t, q, s) in enumerate(rest_local):
            values = [*t, *q, *s]
            if len(values) != 10 or not all(math.isfinite(v) for v in values):
                raise ValueError(f"rest_local[{i}] ({names[i]!r}) must be finite translation "
                                 f"(3), rotation xyzw (4) and scale (3)")
            trs[10 * i:10 * i + 10] = values
        encoded = [n.encode("utf-8") for n in names]
        name_array = (ctypes.c_char_p * max(count, 1))(*encoded)
        parent_array = (ctypes.c_int32 * max(count, 1))(*parents)
        lib = L.load()
        out = ctypes.c_void_p()
        check(lib.come_character_create(count, name_array, parent_array, trs,
                                        os.fsencode(joint_map) if joint_map else None,
                                        ctypes.byref(out)), "character_create")
        return cls(out.value, lib)

    @property
    def bone_count(self):
        return check(self._lib.come_character_bone_count(self._h), "come_character_bone_count")

    def bone_names(self):
        return [copied_string(lambda d, c, i=i: self._lib.come_character_bone_name(self._h, i, d, c),
                              "come_character_bone_name") for i in range(self.bone_count)]

    def joint_map(self):
        """{HumanML3D joint: bone name or None}: the map this character retargets with."""
        text = copied_string(lambda d, c: self._lib.come_character_joint_map(self._h, d, c),
                             "come_character_joint_map")
        return json.loads(text)
