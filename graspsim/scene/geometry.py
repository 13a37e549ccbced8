"""Object geometry: primitives as trimesh meshes, poses, and a deterministic OBJ writer.

Every shape — primitive, compound of primitives, or mesh file — ends up as one
``trimesh.Trimesh`` so a single code path computes volume, centre of mass and inertia.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import trimesh
from scipy.spatial.transform import Rotation

#: Primitive kinds and the size fields each one needs (metres).
PRIMITIVE_FIELDS: dict[str, tuple[str, ...]] = {
    "sphere": ("radius",),
    "box": ("size",),
    "cylinder": ("radius", "length"),
    "capsule": ("radius", "length"),
}

_SPHERE_SUBDIVISIONS = 4
_SECTIONS = 64


@dataclass(frozen=True)
class Geom:
    """One URDF geometry element: a primitive or a mesh file, placed in the object frame."""

    kind: str  # sphere | box | cylinder | capsule | mesh
    params: tuple[tuple[str, object], ...]  # e.g. (("radius", 0.03), ("length", 0.12))
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def param(self, key: str) -> object:
        """The value of one size parameter."""
        return dict(self.params)[key]

    def shifted(self, offset: np.ndarray) -> Geom:
        """The same geometry moved by ``offset`` (object frame)."""
        xyz = tuple(float(v) for v in np.asarray(self.xyz) + offset)
        return Geom(self.kind, self.params, xyz, self.rpy)


def pose_matrix(xyz, rpy) -> np.ndarray:
    """4x4 transform from a translation and fixed-axis roll-pitch-yaw (URDF convention)."""
    out = np.eye(4)
    out[:3, :3] = Rotation.from_euler("xyz", rpy).as_matrix()
    out[:3, 3] = xyz
    return out


def rpy_to_quat(rpy) -> tuple[float, float, float, float]:
    """Quaternion (x, y, z, w) of a URDF roll-pitch-yaw."""
    q = Rotation.from_euler("xyz", rpy).as_quat()
    return tuple(float(v) for v in q)


def primitive_mesh(kind: str, params: dict) -> trimesh.Trimesh:
    """A closed triangle mesh of a primitive centred at its origin (cylinder, capsule along z)."""
    if kind == "sphere":
        return trimesh.creation.icosphere(_SPHERE_SUBDIVISIONS, radius=float(params["radius"]))
    if kind == "box":
        return trimesh.creation.box(extents=[float(v) for v in params["size"]])
    if kind == "cylinder":
        return trimesh.creation.cylinder(
            radius=float(params["radius"]), height=float(params["length"]), sections=_SECTIONS
        )
    if kind == "capsule":
        return trimesh.creation.capsule(
            height=float(params["length"]), radius=float(params["radius"]), count=[32, 32]
        )
    raise ValueError(f"not a primitive: {kind}")


def geom_mesh(geom: Geom, base_dir: Path | None = None) -> trimesh.Trimesh:
    """The mesh of one Geom, placed at its pose."""
    if geom.kind == "mesh":
        mesh = load_mesh_file(Path(base_dir or ".") / str(geom.param("filename")))
        scale = float(geom.param("scale"))
        mesh.apply_scale(scale)
    else:
        mesh = primitive_mesh(geom.kind, dict(geom.params))
    mesh.apply_transform(pose_matrix(geom.xyz, geom.rpy))
    return mesh


def load_mesh_file(path: Path) -> trimesh.Trimesh:
    """Read a mesh file (.obj/.stl/.ply) as a single Trimesh; raises ValueError if unreadable."""
    try:
        loaded = trimesh.load(str(path), force="mesh", process=True)
    except Exception as exc:  # trimesh raises many types for bad files
        raise ValueError(f"cannot read mesh: {exc}") from exc
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise ValueError("file holds no triangles")
    return loaded


def mass_properties(mesh: trimesh.Trimesh, mass: float | None, density: float | None):
    """(mass, centre of mass, 3x3 inertia about the CoM) of a closed mesh of uniform density."""
    props = mesh.mass_properties  # computed with density 1
    volume = float(props["volume"])
    if not volume > 0:
        raise ValueError(f"mesh encloses no volume ({volume:.3g} m^3)")
    total = float(mass) if mass is not None else float(density) * volume
    inertia = np.asarray(props["inertia"], dtype=float) * (total / volume)
    return total, np.asarray(props["center_mass"], dtype=float), inertia


def fmt(value: float) -> str:
    """Stable short text for a float: 7 significant digits, numerical noise below 1e-12 is 0."""
    value = float(value)
    text = "0" if abs(value) < 1e-12 else f"{value:.7g}"
    return "0" if text in ("-0", "0") else text


def write_obj(mesh: trimesh.Trimesh, path: Path, comment: str = "") -> None:
    """Write a mesh as OBJ with fixed float formatting, so the same mesh gives the same bytes."""
    lines = [f"# {comment}"] if comment else []
    lines += ["v " + " ".join(fmt(c) for c in v) for v in np.asarray(mesh.vertices)]
    lines += ["f " + " ".join(str(int(i) + 1) for i in f) for f in np.asarray(mesh.faces)]
    Path(path).write_text("\n".join(lines) + "\n")
