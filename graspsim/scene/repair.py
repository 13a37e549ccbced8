"""Repairs for scanned meshes: texture seams, duplicate faces, small holes, winding.

Textured scans (OBJ with UVs) store one vertex per (position, UV) pair, so every texture seam
looks like an open edge. Merging vertices by position closes them; what is left open after
that is a real hole. Small holes — at most ``MAX_HOLE_EDGES`` edges (a missing triangle or
two), or a perimeter at most ``MAX_HOLE_FRACTION`` of the mesh's largest extent (a hole about
a sixth of the object across) — are filled with a fan of triangles from the hole's centroid;
bigger holes are reported, never guessed.
"""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass

import numpy as np
import trimesh

#: A hole is "small" (filled) when its perimeter is at most this fraction of the largest extent.
MAX_HOLE_FRACTION = 0.5
#: A hole with at most this many edges is always filled (a missing triangle or quad).
MAX_HOLE_EDGES = 4


@dataclass(frozen=True)
class Hole:
    """One boundary loop: its vertex indices in order and its perimeter (mesh units)."""

    loop: tuple[int, ...]
    perimeter: float


@dataclass(frozen=True)
class RepairReport:
    """What :func:`repair_mesh` did, and what is still open."""

    merged_vertices: int
    removed_faces: int
    filled_holes: int
    open_edges: int
    holes: tuple[Hole, ...]  # holes left open
    fixed_winding: bool

    def notes(self) -> tuple[str, ...]:
        """One short phrase per repair that changed something (for the import report)."""
        out = []
        if self.merged_vertices:
            out.append(f"merged {self.merged_vertices} duplicate vertices (texture seams)")
        if self.removed_faces:
            out.append(f"removed {self.removed_faces} duplicate faces")
        if self.filled_holes:
            out.append(f"filled {self.filled_holes} small hole(s)")
        if self.fixed_winding:
            out.append("made the face winding consistent")
        return tuple(out)


def open_edges(mesh: trimesh.Trimesh) -> np.ndarray:
    """Directed edges (a, b) used by exactly one face, as the face lists them."""
    edges = mesh.edges  # directed, face order
    once = trimesh.grouping.group_rows(mesh.edges_sorted, require_count=1)
    return edges[once] if len(once) else np.zeros((0, 2), dtype=int)


def boundary_loops(mesh: trimesh.Trimesh) -> list[Hole]:
    """The mesh's holes: closed loops of open edges (a vertex shared by two loops splits them)."""
    edges = open_edges(mesh)
    nxt: dict[int, list[int]] = defaultdict(list)
    for a, b in edges:
        nxt[int(a)].append(int(b))
    verts = np.asarray(mesh.vertices)
    holes, used = [], set()
    for a0, b0 in edges:
        if (int(a0), int(b0)) in used:
            continue
        loop, a, b = [int(a0)], int(a0), int(b0)
        used.add((a, b))
        while b != loop[0]:
            loop.append(b)
            options = [c for c in nxt.get(b, []) if (b, c) not in used]
            if not options:
                break  # not a closed loop (non-manifold boundary): leave it open
            a, b = b, options[0]
            used.add((a, b))
        if b == loop[0] and len(loop) >= 3:
            pts = verts[loop]
            perim = float(np.linalg.norm(pts - np.roll(pts, -1, axis=0), axis=1).sum())
            holes.append(Hole(tuple(loop), perim))
    return holes


def _fill(mesh: trimesh.Trimesh, holes: list[Hole]) -> trimesh.Trimesh:
    """The mesh with each hole closed by a fan from its centroid (winding matches the faces)."""
    verts = [np.asarray(mesh.vertices)]
    faces = [np.asarray(mesh.faces)]
    n = len(verts[0])
    for hole in holes:
        loop = np.array(hole.loop)
        if len(loop) == 3:
            faces.append(loop[::-1][None])  # the face edges run a->b; the fill runs b->a
            continue
        centre = verts[0][loop].mean(axis=0)
        verts.append(centre[None])
        c = n
        n += 1
        nxt = np.roll(loop, -1)
        faces.append(np.column_stack([nxt, loop, np.full(len(loop), c)]))
    return trimesh.Trimesh(np.vstack(verts), np.vstack(faces), process=False)


def repair_mesh(mesh: trimesh.Trimesh,
                max_hole_fraction: float = MAX_HOLE_FRACTION) -> tuple[trimesh.Trimesh,
                                                                      RepairReport]:
    """Merge vertices by position, drop duplicate faces, fill small holes, fix winding.

    Returns the repaired mesh (a new object; UVs and normals are dropped — physics needs
    neither) and a report of what changed and what stays open.
    """
    n_before = len(mesh.vertices)
    f_before = len(mesh.faces)
    merged = trimesh.Trimesh(np.asarray(mesh.vertices, dtype=float),
                             np.asarray(mesh.faces), process=False)
    merged.merge_vertices(merge_tex=True, merge_norm=True)
    merged.update_faces(merged.unique_faces())
    merged.update_faces(merged.nondegenerate_faces())
    merged.remove_unreferenced_vertices()
    n_merged = n_before - len(merged.vertices)
    removed = f_before - len(merged.faces)
    fixed_winding = False
    if not merged.is_winding_consistent:
        trimesh.repair.fix_winding(merged)
        fixed_winding = True
    extent = float(np.max(merged.extents)) if len(merged.vertices) else 0.0
    holes = boundary_loops(merged)
    small = [h for h in holes
             if len(h.loop) <= MAX_HOLE_EDGES or h.perimeter <= max_hole_fraction * extent]
    if small:
        merged = _fill(merged, small)
        merged.merge_vertices()
    left = boundary_loops(merged)
    n_open = len(open_edges(merged))
    report = RepairReport(max(0, n_merged), max(0, removed), len(small), n_open, tuple(left),
                          fixed_winding)
    return merged, report
