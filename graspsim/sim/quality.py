"""Analytic grasp quality as GraspIt! computes it: L1 grasp wrench space, epsilon and volume.

Each contact is a point contact with Coulomb friction; its cone is linearised by
``n_edges`` unit-normal-force edges ``n + mu (cos a t1 + sin a t2)``. Each edge gives a
wrench ``(f, (p - c) x f / max_radius)``, so torque and force are comparable. The L1 grasp
wrench space is the convex hull of all edge wrenches; epsilon (Ferrari-Canny) is the
distance from the origin to its nearest facet, -1 when the origin is not strictly inside
(no force closure); volume is the hull's 6-D volume.

Soft-finger contacts: ``torsion`` > 0 adds two pure-torsion edges ``(n, ±torsion·n /
max_radius)`` per contact (torsional friction coefficient in metres: torque per unit normal
force), the linear approximation of a soft contact. The default 0 gives GraspIt!'s hard
point contacts. Pure numpy/scipy: no pybullet here.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import ConvexHull, QhullError


@dataclass(frozen=True)
class GraspQuality:
    """Quality of one grasp: epsilon (-1 without force closure), hull volume, force closure."""

    epsilon: float
    volume: float
    force_closure: bool
    n_contacts: int


def _tangents(normals: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit tangents per normal, orthogonal to it and to each other."""
    helper = np.where(np.abs(normals[:, [0]]) < 0.9, [[1.0, 0.0, 0.0]], [[0.0, 1.0, 0.0]])
    t1 = np.cross(normals, helper)
    t1 /= np.linalg.norm(t1, axis=1, keepdims=True)
    t2 = np.cross(normals, t1)
    return t1, t2


def contact_wrenches(points, normals, center, max_radius: float, mu: float, n_edges: int = 8,
                     torsion: float = 0.0) -> np.ndarray:
    """The primitive wrenches (K * edges, 6) of the linearised friction cones."""
    points = np.asarray(points, dtype=float).reshape(-1, 3)
    normals = np.asarray(normals, dtype=float).reshape(-1, 3)
    if points.shape != normals.shape:
        raise ValueError(f"points {points.shape} and normals {normals.shape} differ")
    if not max_radius > 0:
        raise ValueError(f"max_radius must be > 0, got {max_radius}")
    if mu < 0 or n_edges < 1 or torsion < 0:
        raise ValueError("need mu >= 0, n_edges >= 1, torsion >= 0")
    if len(points) == 0:
        return np.zeros((0, 6))
    normals = normals / np.linalg.norm(normals, axis=1, keepdims=True)
    t1, t2 = _tangents(normals)
    angles = 2 * np.pi * np.arange(n_edges) / n_edges
    forces = (normals[:, None, :]
              + mu * (np.cos(angles)[None, :, None] * t1[:, None, :]
                      + np.sin(angles)[None, :, None] * t2[:, None, :]))  # (K, E, 3)
    arms = points - np.asarray(center, dtype=float).reshape(3)
    torques = np.cross(arms[:, None, :], forces) / max_radius
    wrenches = [np.concatenate([forces, torques], axis=2).reshape(-1, 6)]
    if torsion > 0:
        base_torque = np.cross(arms, normals) / max_radius
        for sign in (1.0, -1.0):
            spin = base_torque + sign * torsion * normals / max_radius
            wrenches.append(np.concatenate([normals, spin], axis=1))
    return np.vstack(wrenches)


def hull_epsilon(wrenches: np.ndarray) -> tuple[float, float]:
    """(epsilon, volume) of the convex hull of points in any dimension; (-1, 0) if degenerate."""
    wrenches = np.asarray(wrenches, dtype=float)
    dim = wrenches.shape[1] if wrenches.ndim == 2 else 0
    if dim == 0 or len(wrenches) <= dim:
        return -1.0, 0.0
    try:
        hull = ConvexHull(wrenches)
    except (QhullError, ValueError):
        return -1.0, 0.0
    offsets = hull.equations[:, -1]  # inside: normal . x + offset <= 0, unit normals
    volume = float(hull.volume)
    if np.all(offsets < 0):
        return float(np.min(-offsets)), volume
    return -1.0, volume


def grasp_quality(points, normals, center, max_radius: float, mu: float, n_edges: int = 8,
                  torsion: float = 0.0) -> GraspQuality:
    """Epsilon, volume and force closure of contacts (normals pointing into the object)."""
    wrenches = contact_wrenches(points, normals, center, max_radius, mu, n_edges, torsion)
    epsilon, volume = hull_epsilon(wrenches)
    # a hull that touches the origin within round-off is not force closure
    closure = epsilon > 1e-9
    n_contacts = int(np.asarray(points, dtype=float).reshape(-1, 3).shape[0])
    return GraspQuality(epsilon=epsilon if closure else -1.0, volume=volume,
                        force_closure=bool(closure), n_contacts=n_contacts)
