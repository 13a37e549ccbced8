"""Signed distance from points to an object's collision shapes, and its gradient, in numpy.

Each collision shape of the object is one part: spheres, boxes, cylinders and capsules have
exact analytic signed distances; a mesh part is its convex hull (what PyBullet collides with)
as the maximum of its face planes' signed distances, exact inside and on the faces, a lower
bound outside near an edge (at distance d from an edge between faces whose normals differ by
theta it reads d cos(theta / 2): 0.1 % off on a 64-sided bottle, 29 % off at a box corner).
Compounds take the minimum over parts (exact outside). The gradient (unit outward normal) is
that of the part and face that decide the value. Distances are negative inside.

Measured against trimesh's exact ``proximity.signed_distance`` on the shipped objects, the
hull planes were the faster choice and no less exact within the contact distance, so no
distance grid is built (``bench/planner.py --part speed`` prints the rate).
"""

from __future__ import annotations

import numpy as np

from graspsim.errors import SpecError
from graspsim.model.geometry import Geometry
from graspsim.model.transforms import rpy_to_matrix
from graspsim.scene.spec import ObjectSpec


def _box(p: np.ndarray, half: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    q = np.abs(p) - half
    outside = np.maximum(q, 0.0)
    out_len = np.linalg.norm(outside, axis=-1)
    inside = np.minimum(q.max(axis=-1), 0.0)
    sign = np.where(p < 0, -1.0, 1.0)
    axis = np.argmax(q, axis=-1)
    grad_in = np.zeros_like(p)
    np.put_along_axis(grad_in, axis[..., None], np.take_along_axis(sign, axis[..., None], -1),
                      axis=-1)
    grad_out = sign * outside / np.maximum(out_len, 1e-12)[..., None]
    grad = np.where((out_len > 0)[..., None], grad_out, grad_in)
    return out_len + inside, grad


def _sphere(p: np.ndarray, r: float) -> tuple[np.ndarray, np.ndarray]:
    n = np.linalg.norm(p, axis=-1)
    grad = p / np.maximum(n, 1e-12)[..., None]
    grad[n < 1e-12] = (0.0, 0.0, 1.0)
    return n - r, grad


def _cylinder(p: np.ndarray, r: float, half: float) -> tuple[np.ndarray, np.ndarray]:
    rho = np.linalg.norm(p[..., :2], axis=-1)
    radial = p[..., :2] / np.maximum(rho, 1e-12)[..., None]
    radial[rho < 1e-12] = (1.0, 0.0)
    q = np.stack([rho - r, np.abs(p[..., 2]) - half], axis=-1)
    d2, g2 = _rect(q)
    sz = np.where(p[..., 2] < 0, -1.0, 1.0)
    grad = np.concatenate([radial * g2[..., :1], (g2[..., 1] * sz)[..., None]], axis=-1)
    return d2, grad


def _rect(q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Signed distance in the (radial, axial) half plane of q = (rho - r, |z| - h)."""
    outside = np.maximum(q, 0.0)
    out_len = np.linalg.norm(outside, axis=-1)
    inside = np.minimum(q.max(axis=-1), 0.0)
    axis = np.argmax(q, axis=-1)
    grad_in = np.stack([axis == 0, axis == 1], axis=-1).astype(float)
    grad_out = outside / np.maximum(out_len, 1e-12)[..., None]
    grad = np.where((out_len > 0)[..., None], grad_out, grad_in)
    return out_len + inside, grad


def _capsule(p: np.ndarray, r: float, half: float) -> tuple[np.ndarray, np.ndarray]:
    axial = p.copy()
    axial[..., :2] = 0.0
    axial[..., 2] = np.clip(p[..., 2], -half, half)
    return _sphere(p - axial, r)


class _Planes:
    """A convex hull as its face planes (unit normals, offsets): max of n . p - c."""

    def __init__(self, normals: np.ndarray, offsets: np.ndarray):
        self.normals, self.offsets = normals, offsets

    def __call__(self, p: np.ndarray, grad: bool = True) -> tuple[np.ndarray, np.ndarray | None]:
        values = p @ self.normals.T - self.offsets
        if not grad:
            return values.max(axis=-1), None
        k = np.argmax(values, axis=-1)
        return np.take_along_axis(values, k[..., None], -1)[..., 0], self.normals[k]


def _hull_planes(g: Geometry, source) -> _Planes:
    try:
        mesh = g.mesh(source.parent).convex_hull
    except ValueError as exc:
        raise SpecError(source, "shape.collision", str(exc)) from exc
    normals = np.asarray(mesh.face_normals, dtype=float)
    offsets = np.einsum("ij,ij->i", normals, np.asarray(mesh.triangles_center, dtype=float))
    # coplanar triangles give one plane
    key = np.round(np.column_stack([normals, offsets]), 9)
    _, keep = np.unique(key, axis=0, return_index=True)
    keep = np.sort(keep)
    return _Planes(normals[keep], offsets[keep])


class ObjectDistanceField:
    """Signed distance (m) and outward normal of an object placed at a pose (world frame)."""

    def __init__(self, obj: ObjectSpec, pose=None):
        from scipy.spatial.transform import Rotation

        xyz, quat = pose if pose is not None else obj.rest_pose
        self.rotation = Rotation.from_quat(np.asarray(quat, float)).as_matrix()
        self.position = np.asarray(xyz, dtype=float)
        shapes = obj.collision or ()
        self._parts = []  # (rotation part<-object, origin in object frame, function)
        for g in shapes:
            rot = rpy_to_matrix(g.rpy)
            origin = np.asarray(g.xyz, dtype=float)
            if g.type == "mesh":
                planes = _hull_planes(g, obj.source)
                rot, origin = np.eye(3), np.zeros(3)  # the planes are in the object frame
                self._parts.append((rot, origin, planes))
            elif g.type == "sphere":
                self._parts.append((rot, origin, lambda p, r=float(g.radius): _sphere(p, r)))
            elif g.type == "box":
                half = 0.5 * np.asarray(g.size, dtype=float)
                self._parts.append((rot, origin, lambda p, h=half: _box(p, h)))
            elif g.type == "cylinder":
                self._parts.append((rot, origin, lambda p, r=float(g.radius),
                                    h=0.5 * float(g.length): _cylinder(p, r, h)))
            elif g.type == "capsule":
                self._parts.append((rot, origin, lambda p, r=float(g.radius),
                                    h=0.5 * float(g.length): _capsule(p, r, h)))
        if not self._parts:  # an object without listed shapes: the hull of its mesh
            mesh = obj.trimesh().convex_hull
            normals = np.asarray(mesh.face_normals, dtype=float)
            offsets = np.einsum("ij,ij->i", normals, np.asarray(mesh.triangles_center))
            self._parts.append((np.eye(3), np.zeros(3), _Planes(normals, offsets)))

    def __call__(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Signed distances (...,) and unit outward normals (..., 3) at world points (..., 3)."""
        p = (np.asarray(points, dtype=float) - self.position) @ self.rotation  # object frame
        best, grad = None, None
        for rot, origin, fn in self._parts:
            d, g = fn((p - origin) @ rot)
            g = g @ rot.T
            if best is None:
                best, grad = d, g
            else:
                closer = d < best
                best = np.where(closer, d, best)
                grad = np.where(closer[..., None], g, grad)
        return best, grad @ self.rotation.T

    def distance(self, points: np.ndarray) -> np.ndarray:
        """Signed distances (...,) at world points (..., 3), without the normals."""
        p = (np.asarray(points, dtype=float) - self.position) @ self.rotation
        best = None
        for rot, origin, fn in self._parts:
            q = (p - origin) @ rot
            d = fn(q, grad=False)[0] if isinstance(fn, _Planes) else fn(q)[0]
            best = d if best is None else np.minimum(best, d)
        return best
