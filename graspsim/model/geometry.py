"""The one geometry type (box, cylinder, capsule, sphere, mesh) of hand links and objects.

Primitives use the URDF conventions: box ``size`` is full extents, cylinders and capsules run
along their local z axis and are centred on their origin (a capsule's ``length`` excludes the
two hemispherical caps). Inertias are about the centre of mass, for unit density unless a
mass or density is given. Every shape can also be turned into a placed ``trimesh.Trimesh``.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np
import trimesh

from graspsim.model.text import vec
from graspsim.model.transforms import rpy_to_matrix, transform

GEOMETRY_TYPES = ("box", "cylinder", "capsule", "sphere", "mesh")

#: Primitive kinds and the size fields each one needs (metres).
PRIMITIVE_FIELDS: dict[str, tuple[str, ...]] = {
    "sphere": ("radius",),
    "box": ("size",),
    "cylinder": ("radius", "length"),
    "capsule": ("radius", "length"),
}

_SPHERE_SUBDIVISIONS = 4
_SECTIONS = 64
#: Significant digits of OBJ vertex coordinates.
OBJ_DIGITS = 7


@dataclass(frozen=True)
class Geometry:
    """One collision or visual shape of a link, placed by origin xyz/rpy in the link frame."""

    type: str
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    size: tuple[float, float, float] | None = None  # box
    radius: float | None = None  # cylinder, capsule, sphere
    length: float | None = None  # cylinder, capsule
    filename: str | None = None  # mesh, as written in the spec (relative to its YAML file)
    mesh_path: Path | None = field(default=None, compare=False)  # resolved path
    scale: tuple[float, float, float] = (1.0, 1.0, 1.0)

    def volume_and_inertia(self) -> tuple[float, np.ndarray, np.ndarray]:
        """Volume, centre and inertia about the centre (link frame and axes), density 1."""
        rot = rpy_to_matrix(self.rpy)
        centre = np.asarray(self.xyz, dtype=float)
        if self.type == "mesh":
            volume, local_com, local_inertia = _mesh_properties(self)
        else:
            volume, local_inertia = _primitive_properties(self)
            local_com = np.zeros(3)
        return volume, centre + rot @ local_com, rot @ local_inertia @ rot.T

    def shifted(self, offset) -> Geometry:
        """The same shape moved by ``offset`` (in its parent frame)."""
        xyz = tuple(float(v) for v in np.asarray(self.xyz) + offset)
        return replace(self, xyz=xyz)

    def mesh(self, base_dir: Path | None = None) -> trimesh.Trimesh:
        """A closed triangle mesh of the shape, placed at its origin in the parent frame."""
        if self.type == "mesh":
            path = self.mesh_path or Path(base_dir or ".") / str(self.filename)
            mesh = load_mesh_file(Path(path))
            sx, sy, sz = self.scale
            mesh.apply_scale(sx if sx == sy == sz else self.scale)
        else:
            mesh = primitive_mesh(self.type, {"size": self.size, "radius": self.radius,
                                              "length": self.length})
        mesh.apply_transform(transform(self.xyz, self.rpy))
        return mesh


def _primitive_properties(g: Geometry) -> tuple[float, np.ndarray]:
    if g.type == "box":
        x, y, z = g.size
        v = x * y * z
        return v, np.diag([y * y + z * z, x * x + z * z, x * x + y * y]) * v / 12.0
    if g.type == "sphere":
        r = g.radius
        v = 4.0 / 3.0 * np.pi * r**3
        return v, np.eye(3) * 0.4 * v * r * r
    if g.type == "cylinder":
        r, h = g.radius, g.length
        v = np.pi * r * r * h
        ixx = v * (3 * r * r + h * h) / 12.0
        return v, np.diag([ixx, ixx, 0.5 * v * r * r])
    if g.type == "capsule":
        r, h = g.radius, g.length
        vc = np.pi * r * r * h
        vh = 2.0 / 3.0 * np.pi * r**3  # one hemisphere
        izz = 0.5 * vc * r * r + 2 * (0.4 * vh * r * r)
        # hemisphere about its own centroid (3r/8 from the flat face), shifted to the capsule centre
        d = h / 2.0 + 3.0 * r / 8.0
        ih = vh * (0.4 * r * r - (3.0 * r / 8.0) ** 2) + vh * d * d
        ixx = vc * (3 * r * r + h * h) / 12.0 + 2 * ih
        return vc + 2 * vh, np.diag([ixx, ixx, izz])
    raise ValueError(f"unknown geometry type {g.type!r}")


def _mesh_properties(g: Geometry) -> tuple[float, np.ndarray, np.ndarray]:
    mesh = trimesh.load(str(g.mesh_path), force="mesh")
    mesh.apply_transform(np.diag([*g.scale, 1.0]))
    if not mesh.is_watertight:
        mesh = mesh.convex_hull
    mesh.density = 1.0
    return float(mesh.volume), np.asarray(mesh.center_mass), np.asarray(mesh.moment_inertia)


def combined_mass_properties(
    shapes: tuple[Geometry, ...], mass: float | None, density: float | None
) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass, centre of mass and inertia about the CoM for a set of shapes of uniform density.

    With ``mass`` given the density is chosen so that the shapes weigh ``mass`` in total.
    """
    props = [s.volume_and_inertia() for s in shapes]
    total_volume = sum(p[0] for p in props)
    if total_volume <= 0:
        raise ValueError("shapes have no volume")
    rho = mass / total_volume if mass is not None else density
    com = sum(p[0] * p[1] for p in props) / total_volume
    inertia = np.zeros((3, 3))
    for v, c, i in props:
        d = c - com
        inertia += rho * (i + v * (np.dot(d, d) * np.eye(3) - np.outer(d, d)))
    return rho * total_volume, com, inertia


def principal_axes(inertia: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Diagonal moments and a rotation R (columns = principal axes) with inertia = R diag R^T."""
    scale = max(float(np.abs(inertia).max()), 1e-30)
    off = np.abs(inertia - np.diag(np.diag(inertia))).max()
    if off <= 1e-9 * scale:
        return np.diag(inertia).copy(), np.eye(3)
    moments, axes = np.linalg.eigh(inertia)
    axes = _canonical_degenerate_axes(moments, axes, scale)
    for k in range(3):  # deterministic signs: largest component of each axis positive
        if axes[np.argmax(np.abs(axes[:, k])), k] < 0:
            axes[:, k] = -axes[:, k]
    if np.linalg.det(axes) < 0:
        axes[:, 2] = -axes[:, 2]
    return moments, axes


def _canonical_degenerate_axes(moments: np.ndarray, axes: np.ndarray, scale: float) -> np.ndarray:
    """Principal axes with a fixed basis inside a plane of equal moments (a cylinder's):
    there LAPACK may return any two orthogonal axes, and which it returns changes with the
    BLAS build and thread count, so the written URDF would too. The first axis of the plane
    is the projection of the world axis it keeps most of, the second completes the frame."""
    for k in range(2):
        if abs(moments[k + 1] - moments[k]) > 1e-9 * scale:
            continue
        if k == 0 and abs(moments[2] - moments[1]) <= 1e-9 * scale:
            return np.eye(3)  # all moments equal: any frame, the identity
        plane = axes[:, [k, k + 1]]
        other = axes[:, 2 if k == 0 else 0]
        projections = plane @ plane.T  # the projector onto the plane, applied to e_x, e_y, e_z
        i = int(np.argmax(np.linalg.norm(projections, axis=0) - 1e-9 * np.arange(3)))
        u = projections[:, i] / np.linalg.norm(projections[:, i])
        out = axes.copy()
        out[:, k], out[:, k + 1] = u, np.cross(other, u)
        return out
    return axes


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


def load_mesh_file(path: Path) -> trimesh.Trimesh:
    """Read a mesh file (.obj/.stl/.ply) as a single Trimesh; raises ValueError if unreadable."""
    try:
        loaded = trimesh.load(str(path), force="mesh", process=True)
    except Exception as exc:  # trimesh raises many types for bad files
        raise ValueError(f"cannot read mesh: {exc}") from exc
    if not isinstance(loaded, trimesh.Trimesh) or len(loaded.faces) == 0:
        raise ValueError("file holds no triangles")
    return loaded


def mesh_mass_properties(mesh: trimesh.Trimesh, mass: float | None, density: float | None):
    """(mass, centre of mass, 3x3 inertia about the CoM) of a closed mesh of uniform density."""
    props = mesh.mass_properties  # computed with density 1
    volume = float(props["volume"])
    if not volume > 0:
        raise ValueError(f"mesh encloses no volume ({volume:.3g} m^3)")
    total = float(mass) if mass is not None else float(density) * volume
    inertia = np.asarray(props["inertia"], dtype=float) * (total / volume)
    return total, np.asarray(props["center_mass"], dtype=float), inertia


def write_obj(mesh: trimesh.Trimesh, path: Path, comment: str = "") -> None:
    """Write a mesh as OBJ with fixed float formatting, so the same mesh gives the same bytes."""
    lines = [f"# {comment}"] if comment else []
    lines += ["v " + vec(v, OBJ_DIGITS) for v in np.asarray(mesh.vertices)]
    lines += ["f " + " ".join(str(int(i) + 1) for i in f) for f in np.asarray(mesh.faces)]
    Path(path).write_text("\n".join(lines) + "\n")
