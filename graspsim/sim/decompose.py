"""Convex decomposition of a concave mesh with PyBullet's V-HACD, quietly."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from graspsim.errors import SimulationError
from graspsim.sim.bullet import pybullet, quiet_stdout


def _read_parts(path: Path) -> list[tuple[np.ndarray, np.ndarray]]:
    """Split V-HACD's OBJ output (one ``o`` block per convex part, global vertex numbers)."""
    parts: list[tuple[list, list]] = []
    vertices: list[list[float]] = []
    for line in path.read_text().splitlines():
        if line.startswith("o "):
            parts.append(([], []))
        elif line.startswith("v "):
            vertices.append([float(v) for v in line.split()[1:4]])
            if not parts:
                parts.append(([], []))
            parts[-1][0].append(len(vertices) - 1)
        elif line.startswith("f "):
            parts[-1][1].append([int(tok.split("/")[0]) - 1 for tok in line.split()[1:4]])
    all_vertices = np.asarray(vertices, dtype=float)
    out = []
    for indices, faces in parts:
        if not indices or not faces:
            continue
        remap = {g: i for i, g in enumerate(indices)}
        local_faces = np.array([[remap[g] for g in f] for f in faces], dtype=np.int64)
        out.append((all_vertices[indices], local_faces))
    return out


def convex_decomposition(
    vertices: np.ndarray, faces: np.ndarray, resolution: int = 100_000
) -> list[tuple[np.ndarray, np.ndarray]]:
    """Convex parts (vertices, faces) of a closed mesh, by V-HACD; deterministic for equal input."""
    with tempfile.TemporaryDirectory(prefix="graspsim-vhacd-") as tmp:
        src, dst, log = (os.path.join(tmp, n) for n in ("in.obj", "out.obj", "log.txt"))
        with open(src, "w") as fh:
            fh.writelines(f"v {x:.9g} {y:.9g} {z:.9g}\n" for x, y, z in vertices)
            fh.writelines(f"f {a + 1} {b + 1} {c + 1}\n" for a, b, c in faces)
        with quiet_stdout():
            pybullet.vhacd(src, dst, log, resolution=resolution, maxNumVerticesPerCH=64,
                           concavity=0.0025, pca=0, mode=0, convexhullApproximation=1)
        if not os.path.isfile(dst):
            raise SimulationError("V-HACD produced no output")
        parts = _read_parts(Path(dst))
    if not parts:
        raise SimulationError("V-HACD returned no convex parts")
    return parts
