"""Mesh import: check a mesh file, decompose it if concave, write an object folder.

``graspsim objects import`` calls :func:`import_mesh`. The checks catch the usual problems
of meshes found online: holes (not watertight), millimetre units, degenerate triangles.
Scanned meshes are repaired first (:mod:`graspsim.scene.repair`: texture seams merged, small
holes filled); only meshes that stay open are refused.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
import yaml

from graspsim.assets import data_dir
from graspsim.errors import SpecError
from graspsim.model.geometry import load_mesh_file, write_obj
from graspsim.scene.repair import MAX_HOLE_EDGES, MAX_HOLE_FRACTION, repair_mesh
from graspsim.scene.spec import CONCAVE_RATIO, MARKER, ObjectSpec, load_object
from graspsim.types import GRASP_TYPES

MESH_SUFFIXES = (".obj", ".stl", ".ply")
#: Plausible bounding-box size of a hand-held object, metres.
MIN_EXTENT, MAX_EXTENT = 0.005, 1.0
DEFAULT_FRICTION = (0.8, 0.002, 0.0001)
_NAME = re.compile(r"^[a-z0-9][a-z0-9_\-]*$")

#: Splits a concave mesh (vertices, faces) into convex parts, each (vertices, faces).
Decomposer = Callable[[np.ndarray, np.ndarray], Sequence[tuple[np.ndarray, np.ndarray]]]


@dataclass(frozen=True)
class MeshCheck:
    """A mesh that passed the checks: scaled to metres, degenerate faces removed."""

    mesh: trimesh.Trimesh
    convex: bool
    notes: tuple[str, ...]


def _scale_hint(extent: float) -> str:
    for scale, unit in ((0.001, "millimetres"), (0.01, "centimetres"), (0.0254, "inches")):
        if MIN_EXTENT <= extent * scale <= MAX_EXTENT:
            return f"if the mesh is in {unit} use --scale {scale:g}"
    return "use --scale to convert it to metres"


def _scale_text(scale) -> str:
    return " x ".join(f"{v:g}" for v in np.atleast_1d(np.asarray(scale, dtype=float)))


def _non_finite_vertex(path: Path) -> str | None:
    """``vertex K of N is (x, y, z)`` for the first vertex of the file that is NaN or inf
    (read as it is, before any processing could drop it), else None."""
    try:
        raw = trimesh.load(str(path), force="mesh", process=False)
        vertices = np.asarray(raw.vertices, dtype=float)
    except Exception:  # noqa: BLE001 - unreadable files are refused by the full load next
        return None
    bad = np.flatnonzero(~np.isfinite(vertices).all(axis=1))
    if not len(bad):
        return None
    k = int(bad[0])
    xyz = ", ".join(f"{v:g}" for v in vertices[k])
    return f"vertex {k + 1} of {len(vertices)} is ({xyz})"


def check_mesh(path: str | Path, scale: float | Sequence[float] = 1.0,
               rpy: Sequence[float] | None = None) -> MeshCheck:
    """Read and check a mesh (format, units, degenerate faces, watertight); raise SpecError.

    ``scale`` is one factor to metres, or one per axis (x, y, z: a URDF's non-uniform
    ``<mesh scale>``); ``rpy`` turns the scaled mesh as a URDF shape's ``<origin rpy>`` does.
    """
    path = Path(path)
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise SpecError(path, None, f"unsupported mesh format (use {', '.join(MESH_SUFFIXES)})")
    if not path.is_file():
        raise SpecError(path, None, "no such file")
    factors = np.atleast_1d(np.asarray(scale, dtype=float))
    if factors.shape not in ((1,), (3,)) or not (np.all(np.isfinite(factors))
                                                 and np.all(factors > 0)):
        raise SpecError(path, "scale", f"must be > 0 (one factor or one per axis), got "
                        f"{_scale_text(factors)}")
    bad = _non_finite_vertex(path)
    if bad:
        raise SpecError(path, "vertices", f"{bad}: every coordinate must be a finite number "
                        "(fix or delete that vertex in a mesh editor)")
    try:
        mesh = load_mesh_file(path)
    except ValueError as exc:
        raise SpecError(path, None, str(exc)) from exc
    if not np.all(np.isfinite(mesh.vertices)):
        raise SpecError(path, "vertices", "non-finite vertex coordinates")
    notes = []
    if len(factors) == 3 and not np.allclose(factors, factors[0]):
        mesh.apply_transform(np.diag([*factors, 1.0]))
        notes.append(f"scaled {_scale_text(factors)} (x, y, z)")
    else:
        mesh.apply_scale(float(factors[0]))
    if rpy is not None and np.any(np.abs(np.asarray(rpy, dtype=float)) > 0):
        from graspsim.model.transforms import rpy_to_matrix

        turn = np.eye(4)
        turn[:3, :3] = rpy_to_matrix(rpy)
        mesh.apply_transform(turn)
        notes.append("turned by the URDF shape's origin rpy "
                     + " ".join(f"{float(v):g}" for v in rpy))
    extent = float(np.max(mesh.extents))
    if extent > MAX_EXTENT:
        raise SpecError(path, "scale", f"bounding box is {extent:.3g} m across, too large for a "
                        f"hand-held object; {_scale_hint(extent)}")
    if extent < MIN_EXTENT:
        raise SpecError(path, "scale", f"bounding box is {extent:.3g} m across, too small to "
                        f"grasp; {_scale_hint(extent)}")
    areas = mesh.area_faces
    degenerate = areas <= 1e-10 * extent**2
    if degenerate.all():
        raise SpecError(path, "faces", f"all {len(areas)} faces are degenerate (zero area)")
    if degenerate.any():
        mesh.update_faces(~degenerate)
        mesh.remove_unreferenced_vertices()
        notes.append(f"removed {int(degenerate.sum())} degenerate faces")
    if not mesh.is_watertight or not mesh.is_winding_consistent:
        mesh, report = repair_mesh(mesh)
        notes.extend(report.notes())
        if report.open_edges:
            biggest = max((h.perimeter for h in report.holes), default=0.0)
            holes = (f" in {len(report.holes)} hole(s), the largest {100 * biggest:.3g} cm "
                     "around" if report.holes else "")
            raise SpecError(path, "faces", f"mesh is not watertight after repair "
                            f"({report.open_edges} open edges{holes}); holes up to "
                            f"{MAX_HOLE_EDGES} edges or {100 * MAX_HOLE_FRACTION:g} % of the "
                            "mesh's size around are filled, close bigger ones in a mesh "
                            "editor (e.g. MeshLab: Close Holes) before import (mass "
                            "properties need a closed surface)")
    if not mesh.is_winding_consistent:
        raise SpecError(path, "faces", "inconsistent face winding (inside and outside mixed)")
    if mesh.volume < 0:
        mesh.invert()
        notes.append("faces pointed inward; inverted")
    ratio = float(mesh.convex_hull.volume / mesh.volume)
    convex = ratio <= CONCAVE_RATIO
    notes.append("convex" if convex else f"concave (hull/volume {ratio:.3f})")
    return MeshCheck(mesh=mesh, convex=convex, notes=tuple(notes))


def import_mesh(
    path: str | Path,
    name: str,
    mass: float,
    scale: float | Sequence[float] = 1.0,
    out_dir: str | Path | None = None,
    grasp_types: tuple[str, ...] = (),
    friction: tuple[float, float, float] = DEFAULT_FRICTION,
    description: str = "",
    color: tuple[float, float, float, float] = (0.7, 0.7, 0.7, 1.0),
    overwrite: bool = False,
    decompose: Decomposer | None = None,
    allow_concave: bool = False,
    rpy: Sequence[float] | None = None,
) -> tuple[ObjectSpec, tuple[str, ...]]:
    """Check a mesh, decompose it if concave, write object.yaml + URDF; returns (spec, notes).

    ``decompose(vertices, faces) -> [(vertices, faces), ...]`` splits a concave mesh into
    convex parts (the CLI hands in V-HACD or CoACD from ``graspsim.sim.decompose``). With
    ``allow_concave`` and no decomposer a concave mesh is kept whole: one collision part, which
    PyBullet treats as its convex hull.
    """
    if not _NAME.match(name):
        raise SpecError("--name", None, f"{name!r}: use lower-case letters, digits, _ and -")
    if not (np.isfinite(mass) and mass > 0):
        raise SpecError("--mass", None, f"must be > 0 kg, got {mass:g}")
    for g in grasp_types:
        if g not in GRASP_TYPES:
            known = ", ".join(GRASP_TYPES)
            raise SpecError("--grasp-type", None, f"unknown {g!r} (known: {known})")
    shipped = data_dir("objects") / name / MARKER
    if shipped.is_file() and not overwrite:
        raise SpecError("--name", None, f"{name!r} is a shipped object: an import of that name "
                        "would hide it wherever this folder is searched; choose another --name "
                        "(or --force to shadow the shipped one on purpose)")
    checked = check_mesh(path, scale, rpy)
    folder = Path(out_dir) if out_dir else data_dir("objects") / name
    if (folder / MARKER).exists() and not overwrite:
        raise SpecError(folder / MARKER, None, "already exists (use --force to replace it)")
    folder.mkdir(parents=True, exist_ok=True)
    mesh_file = f"{name}.obj"
    write_obj(checked.mesh, folder / mesh_file, comment=f"{name}, metres, from {Path(path).name}")
    shape: dict = {"type": "mesh", "file": mesh_file}
    notes = list(checked.notes)
    if not checked.convex:
        if decompose is None and not allow_concave:
            raise SpecError(path, None, "the mesh is concave and no convex decomposition was "
                                        "given (decompose=...)")
        if decompose is None:  # kept whole: what PyBullet would collide with anyway
            parts = [(np.asarray(checked.mesh.vertices), np.asarray(checked.mesh.faces))]
        else:
            parts = decompose(np.asarray(checked.mesh.vertices), np.asarray(checked.mesh.faces))
        (folder / "collision").mkdir(exist_ok=True)
        for old in (folder / "collision").glob("part_*.obj"):
            old.unlink()
        names = []
        for i, (verts, _faces) in enumerate(parts):
            hull = trimesh.Trimesh(verts, process=False).convex_hull
            names.append(f"collision/part_{i:02d}.obj")
            write_obj(hull, folder / names[-1], comment=f"{name} convex part {i}")
        shape["collision"] = names
        if decompose is None:
            notes.append("not decomposed (--decompose none): 1 collision part, the convex hull "
                         "(concavities are filled)")
        else:
            how = getattr(decompose, "label", "")
            notes.append(f"decomposed into {len(parts)} convex parts"
                         + (f" ({how})" if how else ""))
    data = {
        "description": description or f"imported from {Path(path).name}",
        "shape": shape,
        "mass": float(mass),
        "friction": dict(zip(("lateral", "spinning", "rolling"), map(float, friction),
                             strict=True)),
        "grasp_types": list(grasp_types),
        "color": [float(c) for c in color],
    }
    text = f"# written by graspsim objects import\nname: {name}\n"
    text += yaml.safe_dump(data, sort_keys=False, default_flow_style=None, width=100)
    (folder / MARKER).write_text(text)
    return load_object(folder), tuple(notes)
