"""A curve object as a pelvis trajectory: its points, from the first, at constant speed."""

import math

PELVIS_HEIGHT = 0.93  # HumanML3D's standing pelvis height (the ControlNet's training paths)


def curve_points(context, curve_obj):
    """World-space points along the evaluated curve (its resolution), in order."""
    depsgraph = context.evaluated_depsgraph_get()
    evaluated = curve_obj.evaluated_get(depsgraph)
    mesh = evaluated.to_mesh()
    try:
        points = [curve_obj.matrix_world @ v.co for v in mesh.vertices]
    finally:
        evaluated.to_mesh_clear()
    if len(points) < 2:
        raise ValueError(f"curve '{curve_obj.name}' has fewer than two points")
    return points


def trajectory(points, frames, to_come):
    """frames (x, y, z) pelvis positions in libcome's frame at constant speed along `points`
    (world space), the first at the origin. to_come maps a world displacement to libcome's
    frame."""
    ground = [to_come(p - points[0]) for p in points]
    lengths = [0.0]
    for a, b in zip(ground, ground[1:]):
        lengths.append(lengths[-1] + math.hypot(b.x - a.x, b.z - a.z))
    total = lengths[-1]
    if total <= 1e-6:
        raise ValueError("the path curve has no length over the ground")
    out, segment = [], 0
    for f in range(frames):
        s = total * f / max(frames - 1, 1)
        while segment < len(lengths) - 2 and lengths[segment + 1] < s:
            segment += 1
        span = lengths[segment + 1] - lengths[segment]
        u = 0.0 if span <= 0 else (s - lengths[segment]) / span
        a, b = ground[segment], ground[segment + 1]
        out.append((a.x + (b.x - a.x) * u, PELVIS_HEIGHT, a.z + (b.z - a.z) * u))
    return out
