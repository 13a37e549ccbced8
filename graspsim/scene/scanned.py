"""Make a clean mesh look scanned: uneven triangles, vertex noise, cracks, seams, a moved origin.

What public scans (photogrammetry, structured light) bring along and the importer must cope
with (``graspsim.scene.repair``): faces of very different sizes, 0.2-0.5 mm of vertex noise,
texture seams (vertices duplicated along a cut, each copy with its own UV), small cracks (a
missing triangle or two), and a file origin at the base, at a bounding-box corner or a few
millimetres off the centroid. Every step draws from the caller's ``numpy.random.Generator``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import trimesh

#: Where a scan's file origin sits.
ORIGINS = ("base", "corner", "offset")
NOISE_RANGE = (0.0002, 0.0005)


@dataclass(frozen=True)
class ScannedMesh:
    """A scanned-style mesh (file frame) and what was done to it."""

    vertices: np.ndarray = field(repr=False)
    faces: np.ndarray = field(repr=False)
    uv: np.ndarray = field(repr=False)  # one texture coordinate per vertex
    noise_sigma: float  # metres, along the normals
    seams: int  # cut planes
    unwelded: int  # vertices that duplicate another vertex's position (seam copies)
    crack_faces: int  # faces removed (small holes the importer must fill)
    origin: str  # one of ORIGINS
    centroid: tuple[float, float, float]  # the closed shape's volume centroid, file frame (m)


def split_unevenly(vertices: np.ndarray, faces: np.ndarray, rng: np.random.Generator,
                   fraction: float) -> tuple[np.ndarray, np.ndarray]:
    """Split a random ``fraction`` of faces in three at a random inner point (stays closed)."""
    chosen = rng.random(len(faces)) < fraction
    bary = rng.dirichlet((2.0, 2.0, 2.0), int(chosen.sum()))
    tri = vertices[faces[chosen]]
    points = np.einsum("nk,nkd->nd", bary, tri)
    new = len(vertices) + np.arange(len(points))
    a, b, c = faces[chosen].T
    split = np.vstack([np.column_stack([a, b, new]), np.column_stack([b, c, new]),
                       np.column_stack([c, a, new])])
    return np.vstack([vertices, points]), np.vstack([faces[~chosen], split])


def add_noise(vertices: np.ndarray, faces: np.ndarray, rng: np.random.Generator,
              sigma: float) -> np.ndarray:
    """Vertices moved by N(0, sigma) along their normals and N(0, sigma/4) in every direction."""
    normals = trimesh.Trimesh(vertices, faces, process=False).vertex_normals
    along = rng.normal(0.0, sigma, len(vertices))[:, None] * normals
    return vertices + along + rng.normal(0.0, sigma / 4, vertices.shape)


def open_cracks(faces: np.ndarray, rng: np.random.Generator, count: int) -> np.ndarray:
    """Faces with ``count`` small cracks cut: one face, or two sharing an edge, removed each.

    Cracks share no vertex, so each leaves one simple hole of 3 or 4 edges.
    """
    n_vertices = int(faces.max()) + 1
    by_vertex: list[list[int]] = [[] for _ in range(n_vertices)]
    for i, tri in enumerate(faces.tolist()):
        for v in tri:
            by_vertex[v].append(i)
    pairs = trimesh.Trimesh(np.zeros((n_vertices, 3)), faces, process=False).face_adjacency
    neighbours: dict[int, list[int]] = {}
    for a, b in pairs.tolist():
        neighbours.setdefault(a, []).append(b)
        neighbours.setdefault(b, []).append(a)
    removed: list[int] = []
    blocked: set[int] = set()
    for f in rng.permutation(len(faces)).tolist():
        if count == 0:
            break
        group = [f]
        if rng.random() < 0.5 and neighbours.get(f):
            group.append(neighbours[f][int(rng.integers(len(neighbours[f])))])
        touching = {g for v in faces[group].ravel().tolist() for g in by_vertex[v]}
        if touching & blocked:
            continue
        removed.extend(group)
        blocked |= touching
        count -= 1
    keep = np.ones(len(faces), bool)
    keep[removed] = False
    return faces[keep]


def cut_seams(vertices: np.ndarray, faces: np.ndarray, rng: np.random.Generator,
              count: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Texture seams along ``count`` random planes: vertices on a cut duplicated (same place).

    Returns (vertices, faces, chart): ``chart`` numbers each vertex's texture chart, so copies
    of one position on two sides of a seam belong to different charts.
    """
    centre = vertices.mean(axis=0)
    extent = vertices.max(axis=0) - vertices.min(axis=0)
    face_chart = np.zeros(len(faces), np.int64)
    for k in range(count):
        normal = rng.normal(size=3)
        normal /= np.linalg.norm(normal)
        point = centre + rng.uniform(-0.25, 0.25, 3) * extent
        side = (vertices[faces].mean(axis=1) - point) @ normal > 0
        face_chart |= side.astype(np.int64) << k
    # one copy of a vertex per chart that uses it
    pairs = np.column_stack([faces.ravel(), np.repeat(face_chart, 3)])
    unique, inverse = np.unique(pairs, axis=0, return_inverse=True)
    new_faces = inverse.reshape(-1, 3)
    return vertices[unique[:, 0]], new_faces, unique[:, 1]


def _centroid(vertices: np.ndarray, faces: np.ndarray) -> np.ndarray:
    return np.asarray(trimesh.Trimesh(vertices, faces, process=False).center_mass)


def _origin(vertices: np.ndarray, centroid: np.ndarray, rng: np.random.Generator,
            mode: str) -> np.ndarray:
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    if mode == "base":
        xy = 0.5 * (lo[:2] + hi[:2]) + rng.uniform(-0.006, 0.006, 2)
        return np.array([xy[0], xy[1], lo[2]])
    if mode == "corner":
        return lo.copy()
    direction = rng.normal(size=3)
    return centroid + direction / np.linalg.norm(direction) * rng.uniform(0.003, 0.01)


def _uv(vertices: np.ndarray, chart: np.ndarray) -> np.ndarray:
    """Cylindrical texture coordinates, one tile per chart (copies on a seam differ)."""
    lo, hi = vertices.min(axis=0), vertices.max(axis=0)
    centre = 0.5 * (lo + hi)
    u = (np.arctan2(vertices[:, 1] - centre[1], vertices[:, 0] - centre[0]) + np.pi) / (2 * np.pi)
    v = (vertices[:, 2] - lo[2]) / max(hi[2] - lo[2], 1e-9)
    tiles = int(chart.max()) + 1
    return np.column_stack([(chart + 0.98 * u) / tiles, 0.98 * v])


def scan_style(vertices: np.ndarray, faces: np.ndarray, rng: np.random.Generator,
               max_noise: float = NOISE_RANGE[1], origin: str | None = None) -> ScannedMesh:
    """Turn a clean closed mesh (shells welded) into a scanned-style one (see module doc)."""
    v, f = split_unevenly(np.asarray(vertices, float), np.asarray(faces, np.int64), rng,
                          float(rng.uniform(0.1, 0.3)))
    sigma = float(rng.uniform(min(NOISE_RANGE[0], max_noise), min(NOISE_RANGE[1], max_noise)))
    v = add_noise(v, f, rng, sigma)
    centroid = _centroid(v, f)
    cracks = int(rng.integers(1, 4))
    f_cracked = open_cracks(f, rng, cracks)
    seams = int(rng.integers(1, 4))
    v_seam, f_seam, chart = cut_seams(v, f_cracked, rng, seams)
    mode = origin or str(rng.choice(ORIGINS))
    shift = _origin(v, centroid, rng, mode)
    v_seam = v_seam - shift
    used = len(np.unique(f_cracked))
    return ScannedMesh(v_seam, f_seam, _uv(v_seam, chart), sigma, seams,
                       int(len(v_seam) - used), int(len(f) - len(f_cracked)), mode,
                       tuple(float(c) for c in centroid - shift))
