"""An armature as libcome sees a character, and a retargeted animation back as an Action.

libcome's characters are Y-up (glTF's convention: the character faces +Z); Blender is Z-up (the
character faces -Y). The armature's bones go to libcome in armature space turned by `to_come`
(the object's rotation, then Z-up to Y-up), so "up" is the world's up whatever the object's
rotation, and lengths stay in armature units (libcome scales the motion to the legs).
"""

from mathutils import Matrix, Quaternion, Vector

# Blender world (Z up, -Y forward) to libcome's (Y up, +Z forward): x, y, z -> x, z, -y.
Z_UP_TO_Y_UP = Matrix(((1, 0, 0, 0), (0, 0, 1, 0), (0, -1, 0, 0), (0, 0, 0, 1)))


class ArmatureBridge:
    def __init__(self, obj):
        if obj is None or obj.type != "ARMATURE":
            raise ValueError("select an armature (the character to animate)")
        self.obj = obj
        bones = obj.data.bones
        if not bones:
            raise ValueError(f"armature '{obj.name}' has no bones")
        # Parents before children, as libcome needs.
        self.bones = []
        pending = [b for b in bones if b.parent is None]
        while pending:
            bone = pending.pop(0)
            self.bones.append(bone)
            pending[0:0] = list(bone.children)
        index = {b.name: i for i, b in enumerate(self.bones)}
        self.parents = [index[b.parent.name] if b.parent else -1 for b in self.bones]
        rotation = obj.matrix_world.to_quaternion().to_matrix().to_4x4()
        self.to_come = Z_UP_TO_Y_UP @ rotation
        self.rest_local = []
        for bone in self.bones:
            if bone.parent is None:
                local = self.to_come @ bone.matrix_local
            else:
                local = bone.parent.matrix_local.inverted() @ bone.matrix_local
            self.rest_local.append(local)
        self._rest_inverse = [m.inverted() for m in self.rest_local]

    @property
    def names(self):
        return [b.name for b in self.bones]

    def rest_trs(self):
        """Per bone (translation, rotation xyzw, scale) for come.Character.create."""
        out = []
        for m in self.rest_local:
            t, q, s = m.decompose()
            out.append(((t.x, t.y, t.z), (q.x, q.y, q.z, q.w), (s.x, s.y, s.z)))
        return out

    def character(self, come, joint_map=None):
        return come.Character.create(self.names, self.parents, self.rest_trs(), joint_map)

    def basis(self, bone, rotation_xyzw, translation_xyz):
        """The pose bone's matrix_basis for one frame of libcome's local rotation and
        translation (a root's in libcome's frame; other bones keep their rest offsets)."""
        x, y, z, w = rotation_xyzw
        rotation = Quaternion((w, x, y, z)).to_matrix().to_4x4()
        rest = self.rest_local[bone]
        if self.parents[bone] < 0:
            translation = Vector(translation_xyz)
        else:
            translation = rest.to_translation()
        scale = Matrix.Diagonal(rest.to_scale().to_4d())
        local = Matrix.Translation(translation) @ rotation @ scale
        return self._rest_inverse[bone] @ local

    def world_offset(self, come_vector):
        """A libcome-frame displacement (armature units) as a world-space one."""
        m = self.obj.matrix_world
        return (m.to_3x3() @ (self.to_come.inverted().to_3x3() @ Vector(come_vector)))

    def world_to_come(self, world_vector):
        """A world-space displacement in libcome's frame, in armature units."""
        m = self.obj.matrix_world.to_3x3().inverted()
        return self.to_come.to_3x3() @ (m @ Vector(world_vector))


def _curve(action, data_path, index, group, keys):
    fcurve = action.fcurves.new(data_path, index=index, action_group=group)
    fcurve.keyframe_points.add(len(keys))
    flat = [v for key in keys for v in key]
    fcurve.keyframe_points.foreach_set("co", flat)
    for point in fcurve.keyframe_points:
        point.interpolation = "LINEAR"
    fcurve.update()


def write_action(bridge, rotations, translations, animation_fps, scene, name, root_track=None):
    """A new Action on the armature: per bone, quaternion rotation keys (locations for roots), at
    the scene's frame rate from its start frame; root_track (in place): the armature object's
    location keys. Returns the Action."""
    import bpy

    obj = bridge.obj
    action = bpy.data.actions.new(name)
    scene_fps = scene.render.fps / scene.render.fps_base
    step = scene_fps / animation_fps
    frames = [scene.frame_start + i * step for i in range(len(rotations))]
    for b, bone in enumerate(bridge.bones):
        pose_bone = obj.pose.bones[bone.name]
        pose_bone.rotation_mode = "QUATERNION"
        quaternions, locations = [], []
        previous = None
        for f, frame in enumerate(frames):
            basis = bridge.basis(b, rotations[f][b], translations[f][b])
            location, quaternion, _ = basis.decompose()
            if previous is not None and previous.dot(quaternion) < 0:
                quaternion.negate()  # the shorter way between keys
            previous = quaternion
            quaternions.append(quaternion)
            locations.append(location)
        path = f'pose.bones["{bpy.utils.escape_identifier(bone.name)}"]'
        for i in range(4):
            _curve(action, path + ".rotation_quaternion", i, bone.name,
                   [(frame, q[i]) for frame, q in zip(frames, quaternions)])
        if bridge.parents[b] < 0:
            for i in range(3):
                _curve(action, path + ".location", i, bone.name,
                       [(frame, v[i]) for frame, v in zip(frames, locations)])
    if root_track is not None:
        start = obj.location.copy()
        origin = Vector(root_track[0])
        for i in range(3):
            keys = [(frame, (start + bridge.world_offset(Vector(t) - origin))[i])
                    for frame, t in zip(frames, root_track)]
            _curve(action, "location", i, "Object Transforms", keys)
    if obj.animation_data is None:
        obj.animation_data_create()
    obj.animation_data.action = action
    return action
