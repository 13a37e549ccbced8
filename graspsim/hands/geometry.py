"""Link geometry (capsule, box, cylinder, sphere, mesh) and its mass properties.

Primitives use the URDF conventions: box ``size`` is full extents, cylinders and capsules run
along their local z axis and are centred on their origin (a capsule's ``length`` excludes the
two hemispherical caps). Inertias are about the centre of mass, for unit density.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from graspsim.model.transforms import rpy_to_matrix

GEOMETRY_TYPES = ("box", "cylinder", "capsule", "sphere", "mesh")


@dataclass(frozen=True)
class Geometry:
    """One collision or visual shape of a link, placed by origin xyz/rpy in the link frame."""

    type: str
    xyz: tuple[float, float, float] = (0.0, 0.0, 0.0)
    rpy: tuple[float, float, float] = (0.0, 0.0, 0.0)
    size: tuple[float, float, float] | None = None  # box
    radius: float | None = None  # cylinder, capsule, sphere
    length: float | None = None  # cylinder, capsule
    filename: str | None = None  # mesh, as written in the spec (relative to hand.yaml)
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
    import trimesh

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
    for k in range(3):  # deterministic signs: largest component of each axis positive
        if axes[np.argmax(np.abs(axes[:, k])), k] < 0:
            axes[:, k] = -axes[:, k]
    if np.linalg.det(axes) < 0:
        axes[:, 2] = -axes[:, 2]
    return moments, axes
