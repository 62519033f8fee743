"""A humanoid engine skeleton for the tests, and forward kinematics of retargeted animations.

The skeleton has HumanML3D's topology, bone names that no naming rule knows ("Bone.000", ...),
and a rest orientation per bone that is not the identity (as DCC tools' bones have), so the tests
check the ABI's local-rotation convention and the automatic mapping by shape together.
"""

import math

# Rest positions of a T-pose (metres, Y up, facing +Z, the character's left at +X), by joint.
OFFSETS = [
    (0, 0.95, 0), (0.1, -0.05, 0), (-0.1, -0.05, 0), (0, 0.1, 0), (0, -0.4, 0), (0, -0.4, 0),
    (0, 0.12, 0), (0, -0.4, 0), (0, -0.4, 0), (0, 0.1, 0), (0, -0.05, 0.12), (0, -0.05, 0.12),
    (0, 0.15, 0), (0.07, 0.1, 0), (-0.07, 0.1, 0), (0, 0.12, 0), (0.1, 0, 0), (-0.1, 0, 0),
    (0.26, 0, 0), (-0.26, 0, 0), (0.25, 0, 0), (-0.25, 0, 0),
]


def q_mul(a, b):
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def q_conj(q):
    return (-q[0], -q[1], -q[2], q[3])


def q_rotate(q, v):
    x, y, z, _ = q_mul(q_mul(q, (v[0], v[1], v[2], 0.0)), q_conj(q))
    return (x, y, z)


def q_axis_angle(axis, angle):
    n = math.sqrt(sum(c * c for c in axis))
    s = math.sin(angle / 2) / n
    return (axis[0] * s, axis[1] * s, axis[2] * s, math.cos(angle / 2))


def sub(a, b):
    return tuple(x - y for x, y in zip(a, b))


def add(a, b):
    return tuple(x + y for x, y in zip(a, b))


def cosine(a, b):
    na = math.sqrt(sum(x * x for x in a))
    nb = math.sqrt(sum(x * x for x in b))
    return sum(x * y for x, y in zip(a, b)) / (na * nb) if na > 1e-9 and nb > 1e-9 else 1.0


def engine_skeleton(parents):
    """(names, parents, rest_local) for Character.create: global rest positions from OFFSETS,
    each bone turned by its own rest orientation."""
    positions, orientations = [], []
    for j, parent in enumerate(parents):
        base = (0.0, 0.0, 0.0) if parent < 0 else positions[parent]
        positions.append(add(base, OFFSETS[j]))
        orientations.append(q_axis_angle((1.0, 0.3 * j, -0.2), 0.37 * (j + 1)))
    rest = []
    for j, parent in enumerate(parents):
        if parent < 0:
            rest.append((positions[j], orientations[j], (1.0, 1.0, 1.0)))
            continue
        inverse_parent = q_conj(orientations[parent])
        translation = q_rotate(inverse_parent, sub(positions[j], positions[parent]))
        rotation = q_mul(inverse_parent, orientations[j])
        rest.append((translation, rotation, (1.0, 1.0, 1.0)))
    names = [f"Bone.{j:03d}" for j in range(len(parents))]
    return names, list(parents), rest


def global_positions(parents, rest, rotations, root):
    """Bone positions of one animation frame: local rotations and the root's translation."""
    positions, orientations = [], []
    for j, parent in enumerate(parents):
        if parent < 0:
            positions.append(tuple(root))
            orientations.append(rotations[j])
            continue
        positions.append(add(positions[parent], q_rotate(orientations[parent], rest[j][0])))
        orientations.append(q_mul(orientations[parent], rotations[j]))
    return positions
