"""Convex decomposition of a concave mesh: PyBullet's V-HACD (quietly) or CoACD (optional).

``objects import --decompose none|vhacd|coacd`` picks one through :func:`decomposer`.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from graspsim.errors import GraspSimError, SimulationError
from graspsim.sim.bullet import quiet_stdout, vhacd

#: The choices of ``objects import --decompose``.
DECOMPOSITIONS = ("none", "vhacd", "coacd")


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
        vhacd(src, dst, log, resolution)
        if not os.path.isfile(dst):
            raise SimulationError("V-HACD produced no output")
        parts = _read_parts(Path(dst))
    if not parts:
        raise SimulationError("V-HACD returned no convex parts")
    return parts


convex_decomposition.label = "V-HACD"


def coacd_decomposition(vertices: np.ndarray, faces: np.ndarray, rng: np.random.Generator,
                        threshold: float = 0.05) -> list[tuple[np.ndarray, np.ndarray]]:
    """Convex parts (vertices, faces) of a closed mesh by CoACD (``pip install coacd``).

    CoACD's own search is seeded from ``rng``: the same generator state gives the same parts.
    """
    try:
        import coacd
    except ImportError:
        raise GraspSimError("--decompose coacd needs the optional package 'coacd' (pip install "
                            "coacd, or pip install 'graspsim[coacd]'); or use --decompose "
                            "vhacd") from None
    coacd.set_log_level("error")
    seed = int(rng.integers(0, 2**31 - 1))
    with quiet_stdout():
        parts = coacd.run_coacd(coacd.Mesh(np.asarray(vertices, float), np.asarray(faces, int)),
                                threshold=threshold, seed=seed)
    out = [(np.asarray(v, dtype=float), np.asarray(f, dtype=np.int64)) for v, f in parts]
    if not out:
        raise SimulationError("CoACD returned no convex parts")
    return out


def decomposer(name: str, rng: np.random.Generator | None = None):
    """The decomposition called ``name`` (``none`` -> None: collide with the convex hull)."""
    if name == "none":
        return None
    if name == "vhacd":
        return convex_decomposition
    if name == "coacd":
        if rng is None:
            raise GraspSimError("CoACD needs a random generator (its search is seeded)")

        def run(vertices, faces):
            return coacd_decomposition(vertices, faces, rng)

        run.label = "CoACD"
        return run
    raise GraspSimError(f"unknown decomposition {name!r} (known: {', '.join(DECOMPOSITIONS)})")
