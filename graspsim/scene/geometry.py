"""An object's shape at its resting pose, in axes of its own: centroid, horizontal axes, extents.

What a grasp rule needs to know about where the object is, taken from its mesh and not from
the frame the file happened to be written in. The vertical stays the world's z (the object
rests on a table); the two horizontal axes are those of the smallest rectangle around the
mesh's footprint (a yawed box or plate gets its long and thin sides), turned by less than
45 deg from the world's x and y so that an object already aligned with the world keeps the
world's axes exactly. A footprint with no preferred direction (a can, a ball: every enclosing
rectangle about as small) keeps the world's axes.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError
from scipy.spatial.transform import Rotation

#: A footprint whose largest enclosing rectangle (over every direction) is less than this much
#: larger than its smallest has no long side worth aligning to: the world's axes are kept.
ROUND_RATIO = 1.1
#: rad: a yaw this small is taken as zero, so world-aligned objects keep the world's axes exactly.
YAW_EPS = 1e-9


@dataclass(frozen=True)
class RestGeometry:
    """The object's mesh at rest: centroid (world), axes (world-from-axes), bounds along them."""

    centroid: np.ndarray  # world xyz of the volume centroid (or the declared centre of mass)
    axes: np.ndarray  # 3x3, columns: first and second horizontal axis, world z
    lo: np.ndarray  # min over the mesh's vertices v of axes.T @ v (world coordinates on the axes)
    hi: np.ndarray  # max of the same

    @property
    def extents(self) -> np.ndarray:
        """Size along each of the three axes (m)."""
        return self.hi - self.lo

    @property
    def yaw(self) -> float:
        """rad: the first horizontal axis' angle from the world's x."""
        return float(np.arctan2(self.axes[1, 0], self.axes[0, 0]))

    def local(self, p: np.ndarray) -> np.ndarray:
        """A world point (or direction) in coordinates along the axes."""
        return self.axes.T @ np.asarray(p, dtype=float)

    def frame(self) -> np.ndarray:
        """World-from-geometry 4x4: the axes at the centroid."""
        out = np.eye(4)
        out[:3, :3] = self.axes
        out[:3, 3] = self.centroid
        return out


def declared_com(obj) -> np.ndarray | None:
    """The centre of mass (object frame) when the object's file states one, else None.

    Generated objects (primitives, meshes) have their frame at the mesh's volume centroid and
    state nothing; a referenced URDF states one when its ``<inertial>`` has an ``<origin>``.
    """
    if obj.shape_type != "urdf":
        return None
    link = ET.parse(obj.urdf_path).getroot().find("link")
    inertial = None if link is None else link.find("inertial")
    if inertial is None or inertial.find("origin") is None:
        return None
    return np.asarray(obj.com, dtype=float)


def footprint_yaw(points: np.ndarray) -> float:
    """rad in (-pi/4, pi/4]: the direction of the smallest rectangle around 2-D points.

    0 when no rectangle is much smaller than the others (``ROUND_RATIO``) or the points span
    no area.
    """
    pts = np.asarray(points, dtype=float)[:, :2]
    try:
        hull = pts[ConvexHull(pts).vertices]
    except (QhullError, ValueError):
        return 0.0
    edges = np.roll(hull, -1, axis=0) - hull
    edge_angles = np.mod(np.arctan2(edges[:, 1], edges[:, 0]), np.pi / 2)
    grid = np.linspace(0.0, np.pi / 2, 90, endpoint=False)
    candidates = np.concatenate([edge_angles, grid])
    c, s = np.cos(candidates), np.sin(candidates)
    u = hull @ np.stack([c, s])  # (n_hull, n_angles): coordinate along each rotated x
    v = hull @ np.stack([-s, c])
    areas = np.ptp(u, axis=0) * np.ptp(v, axis=0)
    smallest = int(np.argmin(areas[:len(edge_angles)]))
    if areas[smallest] <= 0 or areas.max() < ROUND_RATIO * areas[smallest]:
        return 0.0
    yaw = float(edge_angles[smallest])
    if yaw > np.pi / 4:
        yaw -= np.pi / 2
    return 0.0 if abs(yaw) < YAW_EPS else yaw


def volume_centroid(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    """Centroid of the volume a closed triangle mesh bounds (of its vertices if it bounds none)."""
    a, b, c = (vertices[faces[:, k]] for k in range(3))
    six_v = np.einsum("ij,ij->i", a, np.cross(b, c))  # 6 x signed volume of each tetrahedron
    total = six_v.sum()
    if abs(total) < 1e-15:
        return vertices.mean(axis=0)
    return (six_v[:, None] * (a + b + c)).sum(axis=0) / (4.0 * total)


def rest_geometry(obj) -> RestGeometry:
    """The object's centroid, horizontal axes and bounds at its resting pose (world frame)."""
    xyz, quat = obj.rest_pose
    rest = Rotation.from_quat(quat)
    mesh = obj.trimesh()
    verts = rest.apply(mesh.vertices) + np.asarray(xyz, dtype=float)
    com = declared_com(obj)
    if com is None:
        centroid = volume_centroid(verts, np.asarray(mesh.faces))
    else:
        centroid = rest.apply(com) + np.asarray(xyz, dtype=float)
    yaw = footprint_yaw(verts)
    axes = np.eye(3) if yaw == 0.0 else Rotation.from_euler("z", yaw).as_matrix()
    local = verts @ axes  # rows: axes.T @ v
    return RestGeometry(centroid, axes, local.min(axis=0), local.max(axis=0))


__all__ = ["RestGeometry", "declared_com", "footprint_yaw", "rest_geometry", "volume_centroid"]
