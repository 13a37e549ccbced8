"""A hand's collision shapes as spheres in their link frames, for distance queries in numpy.

Every collision shape of every link (the hand spec's, or an external URDF's) becomes a set of
spheres (centre in the link frame, radius): a sphere is itself, a capsule is spheres along its
axis ``spacing`` apart (the union bulges in by at most ``r - sqrt(r^2 - spacing^2 / 4)``, 0.2 mm
for a 10 mm capsule at 4 mm), and a box, cylinder or mesh is points (radius 0) on its surface,
the vertices of its triangle mesh subdivided to edges of at most ``surface_spacing`` (PyBullet
collides with a mesh's convex hull, so a mesh is hulled first). A shape's distance to a field is
then ``min(field(centre) - radius)`` over its spheres. Radii include the physics engine's
collision margin of the shape type (``model/margins.py``). A box's surface points lie on a grid of
at most ``surface_spacing`` over each face (its edges and corners included). The spheres of a
shape are grouped in clusters of about ``CLUSTER`` across, each with a bounding sphere, so a
query skips the spheres of clusters far from the object.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import trimesh

from graspsim.hands.spec import HandSpec
from graspsim.model.geometry import Geometry
from graspsim.model.margins import ENGINE_MARGIN
from graspsim.model.transforms import transform

#: m between sphere centres along a capsule's axis
SPACING = 0.004
#: m: spacing of the surface points of boxes, and longest mesh edge of cylinders and meshes
SURFACE_SPACING = 0.008
#: m: edge of the cells that group a shape's spheres into clusters
CLUSTER = 0.025


@dataclass(frozen=True)
class HandCollisionModel:
    """Spheres of a hand's collision shapes, in clusters; spheres are sorted by cluster and
    clusters by shape, so each cluster's spheres and each shape's clusters are contiguous."""

    link_names: tuple[str, ...]  # every link of the hand (HandKinematics.link_names order)
    centres: np.ndarray  # (P, 3) in the owning link's frame
    radii: np.ndarray  # (P,)
    link: np.ndarray  # (P,) index into link_names
    shape: np.ndarray  # (P,) index of the collision shape (0 .. n_shapes - 1)
    shape_link: np.ndarray  # (S,) link index of each shape
    cluster_start: np.ndarray  # (C + 1,) first sphere of each cluster, then P
    cluster_shape: np.ndarray  # (C,)
    cluster_link: np.ndarray  # (C,)
    cluster_centres: np.ndarray  # (C, 3) bounding sphere centre, link frame
    cluster_radii: np.ndarray  # (C,)

    @property
    def n_shapes(self) -> int:
        """Number of collision shapes."""
        return len(self.shape_link)


def shape_spheres(g: Geometry, spacing: float = SPACING,
                  surface_spacing: float = SURFACE_SPACING) -> tuple[np.ndarray, np.ndarray]:
    """(centres (K, 3), radii (K,)) of one collision shape in its link frame."""
    place = transform(g.xyz, g.rpy)
    if g.type == "sphere":
        local = np.zeros((1, 3))
        radii = np.array([float(g.radius) + ENGINE_MARGIN.get("sphere", 0.0)])
    elif g.type == "capsule":
        n = max(2, int(np.ceil(float(g.length) / spacing)) + 1)
        local = np.zeros((n, 3))
        local[:, 2] = np.linspace(-0.5 * g.length, 0.5 * g.length, n)
        radii = np.full(n, float(g.radius) + ENGINE_MARGIN.get("capsule", 0.0))
    elif g.type == "box":
        axes = [np.linspace(-0.5 * e, 0.5 * e, max(2, int(np.ceil(e / surface_spacing)) + 1))
                for e in g.size]
        grid = np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, 3)
        half = 0.5 * np.asarray(g.size, dtype=float)
        on_face = np.any(np.isclose(np.abs(grid), half, rtol=0.0, atol=1e-12), axis=1)
        local = grid[on_face]
        radii = np.full(len(local), ENGINE_MARGIN.get("box", 0.0))
    else:
        mesh = g.mesh()
        mesh.apply_transform(np.linalg.inv(place))  # back to the shape's own frame
        if g.type == "mesh":
            mesh = mesh.convex_hull
        vertices, _ = trimesh.remesh.subdivide_to_size(mesh.vertices, mesh.faces,
                                                       max_edge=surface_spacing, max_iter=20)
        local = np.unique(np.round(np.asarray(vertices, dtype=float), 9), axis=0)
        radii = np.full(len(local), ENGINE_MARGIN.get(g.type, 0.0))
    return local @ place[:3, :3].T + place[:3, 3], radii


def link_collisions(hand: HandSpec) -> dict[str, tuple[Geometry, ...]]:
    """Collision shapes by link name, from the hand spec or its external URDF."""
    if hand.links is not None:
        return {name: link.collisions for name, link in hand.links.items()}
    from graspsim.model.urdf import read_urdf

    model = read_urdf(hand.urdf_path, strict_shapes=False)
    return {name: tuple(s.geometry for s in link.collisions) for name, link in model.links.items()}


def _clusters(centres: np.ndarray, size: float) -> list[np.ndarray]:
    """Index sets of spheres grouped by cells of ``size`` (deterministic order)."""
    cells = np.floor(centres / size).astype(np.int64)
    _, inverse = np.unique(cells, axis=0, return_inverse=True)
    return [np.nonzero(inverse.ravel() == k)[0] for k in range(inverse.max() + 1)]


def hand_collision_model(hand: HandSpec, spacing: float = SPACING,
                         surface_spacing: float = SURFACE_SPACING,
                         cluster: float = CLUSTER) -> HandCollisionModel:
    """The sphere model of every collision shape of a hand."""
    names = hand.link_names
    shapes = link_collisions(hand)
    centres, radii, link, shape, shape_link = [], [], [], [], []
    starts, c_shape, c_link, c_centre, c_radius = [0], [], [], [], []
    for li, name in enumerate(names):
        for g in shapes.get(name, ()):
            c, r = shape_spheres(g, spacing, surface_spacing)
            si = len(shape_link)
            shape_link.append(li)
            for idx in _clusters(c, cluster):
                cc, rr = c[idx], r[idx]
                lo, hi = cc.min(axis=0), cc.max(axis=0)
                mid = 0.5 * (lo + hi)
                centres.append(cc)
                radii.append(rr)
                link.append(np.full(len(rr), li))
                shape.append(np.full(len(rr), si))
                starts.append(starts[-1] + len(rr))
                c_shape.append(si)
                c_link.append(li)
                c_centre.append(mid)
                c_radius.append(float(np.max(np.linalg.norm(cc - mid, axis=1) + rr)))
    if not centres:
        from graspsim.errors import SpecError

        raise SpecError(hand.source, "collision", "the hand has no collision shapes")
    return HandCollisionModel(
        tuple(names), np.vstack(centres), np.concatenate(radii),
        np.concatenate(link).astype(int), np.concatenate(shape).astype(int),
        np.array(shape_link, dtype=int), np.array(starts, dtype=int),
        np.array(c_shape, dtype=int), np.array(c_link, dtype=int), np.array(c_centre),
        np.array(c_radius))
