"""Closed triangle meshes for generated household objects: lathes, star surfaces, tubes, plates.

Every builder returns ``(vertices, faces)`` as numpy arrays (metres, outward winding) of one
closed shell; an object is one or more shells (:func:`concatenate`). Nothing here is random:
the shapes' parameters (and any jitter) are drawn by the caller (``graspsim.scene.household``).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import trimesh

Shell = tuple[np.ndarray, np.ndarray]


def _outward(vertices: np.ndarray, faces: np.ndarray) -> Shell:
    """The shell with its faces flipped when its signed volume is negative."""
    tri = vertices[faces]
    volume = np.einsum("ij,ij->i", tri[:, 0], np.cross(tri[:, 1], tri[:, 2])).sum() / 6.0
    return vertices, (faces[:, ::-1].copy() if volume < 0 else faces)


def concatenate(shells: list[Shell]) -> Shell:
    """Several shells as one (vertices, faces) pair (shells keep their own vertices)."""
    vertices, faces, n = [], [], 0
    for v, f in shells:
        vertices.append(v)
        faces.append(f + n)
        n += len(v)
    return np.vstack(vertices), np.vstack(faces).astype(np.int64)


def lathe(radius: np.ndarray, z: np.ndarray, sections: int, phase: np.ndarray | None = None,
          bump: Callable[[np.ndarray, np.ndarray], np.ndarray] | None = None) -> Shell:
    """A solid of revolution about z: profile ``radius(z)`` from the bottom pole to the top pole.

    ``radius`` and ``z`` list the profile's rings bottom to top; the first and last radius must
    be 0 (the poles). ``phase[i]`` turns ring i (radians, uneven triangulation); ``bump(theta,
    z)`` scales the radius per vertex (lumps of fruit, dents of a can).
    """
    radius, z = np.asarray(radius, float), np.asarray(z, float)
    if radius[0] != 0 or radius[-1] != 0 or len(radius) < 3:
        raise ValueError("a lathe profile runs pole to pole (radius 0 first and last)")
    rings = len(radius) - 2
    phase = np.zeros(rings) if phase is None else np.asarray(phase, float)
    theta = 2 * np.pi * np.arange(sections)[None, :] / sections + phase[:, None]
    zz = np.repeat(z[1:-1, None], sections, axis=1)
    r = np.repeat(radius[1:-1, None], sections, axis=1)
    if bump is not None:
        r = r * bump(theta, zz)
    ring_pts = np.stack([r * np.cos(theta), r * np.sin(theta), zz], axis=-1).reshape(-1, 3)
    vertices = np.vstack([[0.0, 0.0, z[0]], ring_pts, [0.0, 0.0, z[-1]]])
    top = len(vertices) - 1
    j = np.arange(sections)
    jn = (j + 1) % sections
    faces = [np.column_stack([np.zeros(sections, int), 1 + jn, 1 + j])]
    for i in range(rings - 1):
        a, b = 1 + i * sections, 1 + (i + 1) * sections
        faces.append(np.column_stack([a + j, a + jn, b + jn]))
        faces.append(np.column_stack([a + j, b + jn, b + j]))
    last = 1 + (rings - 1) * sections
    faces.append(np.column_stack([last + j, last + jn, np.full(sections, top)]))
    return _outward(vertices, np.vstack(faces).astype(np.int64))


def sphere_directions(subdivisions: int) -> Shell:
    """Unit directions and faces of an icosphere (the rays of :func:`star_surface`)."""
    ico = trimesh.creation.icosphere(subdivisions=subdivisions)
    return np.asarray(ico.vertices, float), np.asarray(ico.faces, np.int64)


def star_surface(radius_of: Callable[[np.ndarray], np.ndarray], subdivisions: int = 4) -> Shell:
    """A shell star-shaped about the origin: each icosphere direction u goes to radius_of(u) u."""
    directions, faces = sphere_directions(subdivisions)
    return _outward(directions * radius_of(directions)[:, None], faces)


def rounded_box_radius(size, edge: float) -> Callable[[np.ndarray], np.ndarray]:
    """Ray length from the centre to a box of full ``size`` with edges rounded by ``edge``."""
    half = np.asarray(size, float) / 2.0
    inner = half - edge

    def sdf(p: np.ndarray) -> np.ndarray:
        q = np.abs(p) - inner
        return (np.linalg.norm(np.maximum(q, 0.0), axis=-1) + np.minimum(q.max(axis=-1), 0.0)
                - edge)

    def radius_of(u: np.ndarray) -> np.ndarray:
        lo, hi = np.zeros(len(u)), np.full(len(u), float(np.linalg.norm(half)) * 1.01)
        for _ in range(48):  # bisection on the signed distance along each ray
            mid = 0.5 * (lo + hi)
            inside = sdf(u * mid[:, None]) < 0
            lo, hi = np.where(inside, mid, lo), np.where(inside, hi, mid)
        return 0.5 * (lo + hi)

    return radius_of


def rounded_box(size, edge: float, subdivisions: int = 4) -> Shell:
    """A box of full ``size`` (x, y, z), centred, with edges and corners rounded by ``edge``."""
    return star_surface(rounded_box_radius(size, edge), subdivisions)


def tube(path: np.ndarray, radius: float, sections: int) -> Shell:
    """A round tube along a polyline, both ends capped flat (a handle, a bar, a stick)."""
    path = np.asarray(path, float)
    tangents = np.gradient(path, axis=0)
    tangents /= np.linalg.norm(tangents, axis=1, keepdims=True)
    seed = np.array([0.0, 0.0, 1.0]) if abs(tangents[0, 2]) < 0.9 else np.array([1.0, 0, 0])
    normal = np.cross(tangents[0], seed)
    normal /= np.linalg.norm(normal)
    theta = 2 * np.pi * np.arange(sections) / sections
    rings = []
    for t in tangents:  # parallel transport keeps the rings from twisting
        normal = normal - np.dot(normal, t) * t
        normal /= np.linalg.norm(normal)
        binormal = np.cross(t, normal)
        rings.append(np.outer(np.cos(theta), normal) + np.outer(np.sin(theta), binormal))
    ring_pts = (path[:, None, :] + radius * np.asarray(rings)).reshape(-1, 3)
    vertices = np.vstack([path[:1], ring_pts, path[-1:]])
    n, k = len(path), sections
    j = np.arange(k)
    jn = (j + 1) % k
    faces = [np.column_stack([np.zeros(k, int), 1 + jn, 1 + j])]
    for i in range(n - 1):
        a, b = 1 + i * k, 1 + (i + 1) * k
        faces.append(np.column_stack([a + j, a + jn, b + jn]))
        faces.append(np.column_stack([a + j, b + jn, b + j]))
    last = 1 + (n - 1) * k
    faces.append(np.column_stack([last + j, last + jn, np.full(k, len(vertices) - 1)]))
    return _outward(vertices, np.vstack(faces).astype(np.int64))


def _ear_clip(poly: np.ndarray) -> np.ndarray:
    """Triangles (index triples) of a simple counter-clockwise polygon, by ear clipping."""
    idx = list(range(len(poly)))
    out = []

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    guard = 0
    while len(idx) > 3 and guard < 10 * len(poly) ** 2:
        guard += 1
        for k in range(len(idx)):
            i0, i1, i2 = idx[k - 1], idx[k], idx[(k + 1) % len(idx)]
            a, b, c = poly[i0], poly[i1], poly[i2]
            if cross(a, b, c) <= 1e-15:
                continue  # reflex or flat corner
            others = [poly[m] for m in idx if m not in (i0, i1, i2)]
            if any(cross(a, b, p) >= 0 and cross(b, c, p) >= 0 and cross(c, a, p) >= 0
                   for p in others):
                continue
            out.append((i0, i1, i2))
            idx.pop(k)
            break
        else:
            raise ValueError("polygon is not simple or not counter-clockwise")
    out.append(tuple(idx))
    return np.asarray(out, np.int64)


def plate(outline: np.ndarray, thickness: float) -> Shell:
    """A flat plate: a counter-clockwise outline in the (x, z) plane extruded along y, centred."""
    outline = np.asarray(outline, float)
    area = 0.5 * np.sum(outline[:, 0] * np.roll(outline[:, 1], -1)
                        - np.roll(outline[:, 0], -1) * outline[:, 1])
    if area < 0:
        outline = outline[::-1]
    n = len(outline)
    caps = _ear_clip(outline)
    front = np.column_stack([outline[:, 0], np.full(n, -thickness / 2), outline[:, 1]])
    back = front.copy()
    back[:, 1] = thickness / 2
    vertices = np.vstack([front, back])
    i = np.arange(n)
    inext = (i + 1) % n
    faces = [caps, caps[:, ::-1] + n,
             np.column_stack([inext, i, i + n]), np.column_stack([inext, i + n, inext + n])]
    return _outward(vertices, np.vstack(faces).astype(np.int64))


def arc(centre, start: float, stop: float, radius, count: int) -> np.ndarray:
    """Points of an (elliptic) arc in the (x, z) plane: angles start..stop, radius (rx, rz)."""
    rx, rz = (radius, radius) if np.isscalar(radius) else radius
    angle = np.linspace(start, stop, count)
    return np.column_stack([centre[0] + rx * np.cos(angle), centre[1] + rz * np.sin(angle)])


def shift(shell: Shell, offset) -> Shell:
    """The shell moved by ``offset`` (metres)."""
    return shell[0] + np.asarray(offset, float), shell[1]


def rotate(shell: Shell, matrix: np.ndarray) -> Shell:
    """The shell turned by a 3x3 rotation matrix about the origin."""
    return shell[0] @ np.asarray(matrix, float).T, shell[1]
