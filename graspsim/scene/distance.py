"""Signed distance from points to an object's collision shapes, and its gradient, in numpy.

Each collision shape of the object is one part: spheres, boxes, cylinders and capsules have
exact analytic signed distances; a mesh part is its convex hull (what PyBullet collides with)
as the maximum of its face planes' signed distances, exact inside and on the faces. Outside
beyond an edge the plane maximum falls short (at distance d from an edge between faces whose
normals differ by theta it reads d cos(theta / 2)), so a point outside within ``exact_below``
(an argument of the query) takes its exact distance to the hull (to its top face when the
foot point lies on it, else to the nearest edge between faces).
Compounds take the minimum over parts (exact outside). The gradient (unit outward normal) is
that of the part and face that decide the value. Distances are negative inside.

The physics engine collides with cylinders and convex hulls inflated by its collision margin
(PyBullet: 1 mm; spheres and boxes exactly, a box with its edges rounded by 1 mm), and stage
1 must agree with it, so those parts read ``model/margins.ENGINE_MARGIN`` less and a box is
rounded by ``ENGINE_ROUNDING``.

Measured against exact point-to-triangle distances and PyBullet on every shipped object
(tests/scene/test_distance.py: 95 % within 0.2 mm, none off by 0.5 mm) the hull planes need
no precomputed grid (trimesh's proximity queries need rtree, not installed; a plane grid that
lists each cell's candidate planes measured slower in the planner). Cost per point: 35-350 ns
for primitives and compounds, 1-2 us for the shipped meshes (105 planes for the bottle).
"""

from __future__ import annotations

import numpy as np

from graspsim.errors import SpecError
from graspsim.model.geometry import Geometry
from graspsim.model.margins import ENGINE_MARGIN, ENGINE_ROUNDING
from graspsim.model.transforms import rpy_to_matrix
from graspsim.scene.spec import ObjectSpec

#: m: by default a hull's distance is made exact below this (above, it is a lower bound)
EXACT_RANGE = 0.03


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


def _distance_only(kind: str, params):
    """The signed distance of a primitive without its gradient (the fast path of queries)."""
    if kind == "sphere":
        r = params
        return lambda p: np.linalg.norm(p, axis=-1) - r
    if kind == "box":
        half = params

        def box(p):
            q = np.abs(p) - half
            return (np.linalg.norm(np.maximum(q, 0.0), axis=-1)
                    + np.minimum(q.max(axis=-1), 0.0))
        return box
    r, half = params
    if kind == "cylinder":
        def cylinder(p):
            a = np.hypot(p[..., 0], p[..., 1]) - r
            b = np.abs(p[..., 2]) - half
            return np.hypot(np.maximum(a, 0.0), np.maximum(b, 0.0)) + np.minimum(
                np.maximum(a, b), 0.0)
        return cylinder

    def capsule(p):
        z = p[..., 2] - np.clip(p[..., 2], -half, half)
        return np.sqrt(p[..., 0] ** 2 + p[..., 1] ** 2 + z * z) - r
    return capsule


class _Planes:
    """A convex hull as its face planes (unit normals, offsets): max of n . p - c, made exact
    outside near edges and corners by the distance to the hull's feature edges."""

    def __init__(self, mesh):
        normals = np.asarray(mesh.face_normals, dtype=float)
        offsets = np.einsum("ij,ij->i", normals, np.asarray(mesh.triangles_center, float))
        # coplanar triangles make one plane (a group); the hull's edges between groups
        key = np.round(np.column_stack([normals, offsets]), 9)
        _, first, group = np.unique(key, axis=0, return_index=True, return_inverse=True)
        order = np.argsort(first)  # planes in the order of their first triangle
        rank = np.empty_like(order)
        rank[order] = np.arange(len(order))
        self.group = rank[group.ravel()]  # plane of each triangle
        self.normals, self.offsets = normals[first[order]], offsets[first[order]]
        self.gram = self.normals @ self.normals.T  # cosines between the planes' normals
        adj = np.asarray(mesh.face_adjacency)
        feature = self.group[adj[:, 0]] != self.group[adj[:, 1]]
        edges = np.asarray(mesh.face_adjacency_edges)[feature]
        v = np.asarray(mesh.vertices, dtype=float)
        self.edge_a, self.edge_b = v[edges[:, 0]], v[edges[:, 1]]
        self.edge_planes = self.group[adj[feature]]  # (E, 2) the planes either side
        # each plane's edges, as one list and per plane its start and count
        sides = np.concatenate([self.edge_planes[:, 0], self.edge_planes[:, 1]])
        ids = np.tile(np.arange(len(self.edge_planes)), 2)
        order = np.argsort(sides, kind="stable")
        self.plane_edges = ids[order]
        self.plane_edge_count = np.bincount(sides, minlength=len(self.normals))
        self.plane_edge_start = np.cumsum(self.plane_edge_count) - self.plane_edge_count

    def __call__(self, p: np.ndarray, grad: bool = True,
                 exact_below=0.0) -> tuple[np.ndarray, np.ndarray | None]:
        values = p @ self.normals.T - self.offsets
        d = values.max(axis=-1)
        g = self.normals[np.argmax(values, axis=-1)] if grad else None
        # outside, closer than exact_below: beyond an edge the plane maximum falls short
        near = (d > 0.0) & (d < exact_below)
        if near.any():
            sel = np.nonzero(near)
            q, top = p[sel], values[sel]
            exact, closest = self._exact(q, np.argmax(top, axis=-1), d[sel], top)
            d[sel] = exact
            if grad:
                g[sel] = (q - closest) / np.maximum(exact, 1e-12)[:, None]
        return d, g

    def _exact(self, q: np.ndarray, plane: np.ndarray, value: np.ndarray, values: np.ndarray):
        """Distance and closest hull point of outside points q (K, 3) whose top plane is given;
        ``values`` (K, planes): the point's plane values. The closest point lies on the top
        face, or on an edge of a face the point sees."""
        visible = values > 0.0
        foot = q - value[:, None] * self.normals[plane]
        # the foot lies on the top face when it is inside every other plane; its values are
        # the point's less the step along the top normal (no triangle needed)
        at_foot = values - value[:, None] * self.gram[plane]
        at_foot[np.arange(len(q)), plane] = 0.0
        inside = at_foot.max(axis=1) <= 1e-12
        # the (point, edge) pairs: every edge of every face the point sees (an edge between
        # two seen faces comes twice; the minimum does not change)
        k, f = np.nonzero(visible & ~inside[:, None])
        counts = self.plane_edge_count[f]
        k = np.repeat(k, counts)
        e = self.plane_edges[np.repeat(self.plane_edge_start[f] - np.cumsum(counts) + counts,
                                       counts) + np.arange(counts.sum())]
        exact, closest = value.copy(), foot.copy()
        if len(k):
            a, ab = self.edge_a[e], self.edge_b[e] - self.edge_a[e]
            t = np.clip(np.einsum("ij,ij->i", q[k] - a, ab)
                        / np.maximum(np.einsum("ij,ij->i", ab, ab), 1e-18), 0.0, 1.0)
            points = a + t[:, None] * ab
            dist = np.linalg.norm(q[k] - points, axis=1)
            # k ascends (nonzero is row-major): each point's nearest edge by a segment minimum
            start = np.flatnonzero(np.r_[True, k[1:] != k[:-1]])
            least = np.minimum.reduceat(dist, start)
            owner = k[start]
            hit = np.flatnonzero(dist == np.repeat(least, np.diff(np.r_[start, len(k)])))
            first = hit[np.r_[True, k[hit[1:]] != k[hit[:-1]]]]
            exact[owner] = least
            closest[owner] = points[first]
        return exact, closest


def _hull_planes(g: Geometry, source) -> _Planes:
    try:
        mesh = g.mesh(source.parent).convex_hull
    except ValueError as exc:
        raise SpecError(source, "shape.collision", str(exc)) from exc
    return _Planes(mesh)


class ObjectDistanceField:
    """Signed distance (m) and outward normal of an object placed at a pose (world frame)."""

    def __init__(self, obj: ObjectSpec, pose=None, margins: dict[str, float] | None = None):
        from scipy.spatial.transform import Rotation

        xyz, quat = pose if pose is not None else obj.rest_pose
        self.rotation = Rotation.from_quat(np.asarray(quat, float)).as_matrix()
        self.position = np.asarray(xyz, dtype=float)
        shapes = obj.collision or ()
        margins = ENGINE_MARGIN if margins is None else margins
        #: (rotation part<-object, origin in object frame, distance and gradient, margin,
        #: distance only or None)
        self._parts = []
        for g in shapes:
            rot = rpy_to_matrix(g.rpy)
            origin = np.asarray(g.xyz, dtype=float)
            if g.type == "mesh":
                planes = _hull_planes(g, obj.source)
                rot, origin = np.eye(3), np.zeros(3)  # the planes are in the object frame
                self._parts.append((rot, origin, planes, margins.get("mesh", 0.0), None))
            elif g.type == "sphere":
                r = float(g.radius)
                self._parts.append((rot, origin, lambda p, r=r: _sphere(p, r),
                                    margins.get("sphere", 0.0), _distance_only("sphere", r)))
            elif g.type == "box":
                rounding = min(ENGINE_ROUNDING.get("box", 0.0), 0.5 * min(g.size))
                half = 0.5 * np.asarray(g.size, dtype=float) - rounding
                self._parts.append((rot, origin, lambda p, h=half: _box(p, h),
                                    margins.get("box", 0.0) + rounding,
                                    _distance_only("box", half)))
            elif g.type in ("cylinder", "capsule"):
                shape = _cylinder if g.type == "cylinder" else _capsule
                r, h = float(g.radius), 0.5 * float(g.length)
                self._parts.append((rot, origin, lambda p, r=r, h=h, f=shape: f(p, r, h),
                                    margins.get(g.type, 0.0), _distance_only(g.type, (r, h))))
        if not self._parts:  # an object without listed shapes: the hull of its mesh
            self._parts.append((np.eye(3), np.zeros(3), _Planes(obj.trimesh().convex_hull),
                                margins.get("mesh", 0.0), None))

    def __call__(self, points: np.ndarray,
                 exact_below: float = EXACT_RANGE) -> tuple[np.ndarray, np.ndarray]:
        """Signed distances (...,) and unit outward normals (..., 3) at world points (..., 3).

        Distances above ``exact_below`` may be lower bounds (hulls beyond an edge).
        """
        p = (np.asarray(points, dtype=float) - self.position) @ self.rotation  # object frame
        best, grad = None, None
        for rot, origin, fn, margin, _ in self._parts:
            q = (p - origin) @ rot
            d, g = (fn(q, exact_below=exact_below + margin) if isinstance(fn, _Planes)
                    else fn(q))
            d = d - margin
            g = g @ rot.T
            if best is None:
                best, grad = d, g
            else:
                closer = d < best
                best = np.where(closer, d, best)
                grad = np.where(closer[..., None], g, grad)
        return best, grad @ self.rotation.T

    def distance(self, points: np.ndarray, exact_below=EXACT_RANGE) -> np.ndarray:
        """Signed distances (...,) at world points (..., 3), without the normals; above
        ``exact_below`` (a number or one per point) they may be lower bounds (0: a lower bound
        wherever outside)."""
        p = (np.asarray(points, dtype=float) - self.position) @ self.rotation
        best = None
        for rot, origin, fn, margin, fast in self._parts:
            q = (p - origin) @ rot
            d = (fn(q, grad=False, exact_below=exact_below + margin)[0]
                 if fast is None else fast(q)) - margin
            best = d if best is None else np.minimum(best, d)
        return best
