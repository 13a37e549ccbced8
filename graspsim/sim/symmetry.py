"""Which rotations of an object do not count as losing it: its symmetry, from its shape.

The rule: an object whose collision shape is a body of revolution may turn about its axis
of revolution inside a grasp and still be held (a ball rolling between two fingertips, a
pen spinning in a chuck); only the rest of the rotation (the *swing*, the part that tilts
the axis) counts against the rotation limit. A sphere (every collision part a sphere about
one centre) is symmetric about every axis, so no rotation counts. The symmetry is read
from the declared collision primitives only: a box with a square section or a mesh with
equal principal moments of inertia is *not* treated as symmetric (equal moments do not make
a shape round). Pure numpy: no pybullet.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial.transform import Rotation

_ROUND = ("sphere", "cylinder", "capsule")


@dataclass(frozen=True)
class Symmetry:
    """``kind`` is ``none``, ``axis`` (``axis``: unit vector in the object frame) or ``sphere``."""

    kind: str = "none"
    axis: tuple[float, float, float] | None = None


NO_SYMMETRY = Symmetry()


def _rpy_z(rpy) -> np.ndarray:
    return Rotation.from_euler("xyz", rpy).apply([0.0, 0.0, 1.0])


def symmetry_of_parts(parts, tol: float = 1e-6) -> Symmetry:
    """The symmetry of a set of collision Geometry parts (object frame); see the module rule."""
    parts = tuple(parts)
    if not parts or any(p.type not in _ROUND for p in parts):
        return NO_SYMMETRY
    centres = np.array([p.xyz for p in parts], dtype=float)
    if all(p.type == "sphere" for p in parts) and np.ptp(centres, axis=0).max() < tol:
        return Symmetry("sphere")
    axes = [_rpy_z(p.rpy) for p in parts if p.type != "sphere"]
    if not axes:  # spheres only, on distinct centres: the line through them, if one
        line = centres[np.argmax(np.linalg.norm(centres - centres[0], axis=1))] - centres[0]
        axes = [line / np.linalg.norm(line)]
    axis = axes[0] / np.linalg.norm(axes[0])
    if any(abs(abs(a @ axis) - 1.0) > tol for a in axes):
        return NO_SYMMETRY
    offsets = centres - centres[0]
    off_axis = offsets - np.outer(offsets @ axis, axis)
    if np.abs(off_axis).max() > tol:  # parts not on one line along the axis
        return NO_SYMMETRY
    if axis[np.argmax(np.abs(axis))] < 0:
        axis = -axis
    return Symmetry("axis", tuple(float(v) for v in axis))


def symmetry_of(obj) -> Symmetry:
    """The symmetry of an ObjectSpec (its collision primitives; meshes have none)."""
    return symmetry_of_parts(getattr(obj, "collision", ()) or ())


def counted_rotation(delta: np.ndarray, symmetry: Symmetry = NO_SYMMETRY) -> float:
    """Angle (rad) of an object-frame rotation matrix that counts against the limit.

    ``delta`` maps object coordinates after to object coordinates before (``R_before^T
    R_after`` of palm-from-object rotations). The twist about the symmetry axis is removed
    (swing-twist decomposition: ``q = swing * twist``); a sphere counts nothing.
    """
    if symmetry.kind == "sphere":
        return 0.0
    rot = Rotation.from_matrix(delta)
    if symmetry.kind != "axis":
        return float(rot.magnitude())
    axis = np.asarray(symmetry.axis, dtype=float)
    x, y, z, w = rot.as_quat()
    projected = (np.array([x, y, z]) @ axis) * axis
    norm = float(np.hypot(np.linalg.norm(projected), w))
    if norm < 1e-12:  # a half turn about an axis normal to the symmetry axis: all swing
        return float(rot.magnitude())
    twist = Rotation.from_quat([*(projected / norm), w / norm])
    return float((rot * twist.inv()).magnitude())
