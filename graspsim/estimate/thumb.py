"""Thumb anatomy offsets by the seed's sweep (Eqs. 2-5): alpha_abd, then gamma_roll.

Input: motion-capture rotations of the thumb metacarpal during CMC flexion and of the proximal
phalanx during MCP flexion, each relative to its rotation at the zero pose. For a trial offset
the assigned bone frame is decomposed as YZX (metacarpal) or, after removing R_Y(alpha), XZY
(proximal) Euler angles; the true offset is the one whose third angle vanishes over the motion.
A coarse grid is followed by a fine one around the best value.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial.transform import Rotation

from graspsim.hands.hand10 import rot_x, rot_y


def _sweep(cost, lo: float, hi: float, coarse: float, fine: float) -> float:
    grid = np.arange(lo, hi + coarse / 2, coarse)
    best = grid[int(np.argmin([cost(a) for a in grid]))]
    grid = np.arange(best - coarse, best + coarse + fine / 2, fine)
    return float(grid[int(np.argmin([cost(a) for a in grid]))])


def third_angle_cost_alpha(rel_meta: np.ndarray, alpha: float) -> float:
    """Mean squared YZX third angle of R_rel R_Y(alpha) over the samples (Eqs. 2-3)."""
    R = rel_meta @ rot_y(alpha)
    th3 = Rotation.from_matrix(R).as_euler("YZX")[:, 2]
    return float(np.mean(th3 ** 2))


def third_angle_cost_gamma(rel_prox: np.ndarray, alpha: float, gamma: float) -> float:
    """Mean squared XZY third angle of R_Y(alpha)^T R_rel R_Y(alpha) R_X(gamma) (Eqs. 4-5)."""
    ra = rot_y(alpha)
    R = ra.T @ rel_prox @ ra @ rot_x(gamma)
    th3 = Rotation.from_matrix(R).as_euler("XZY")[:, 2]
    return float(np.mean(th3 ** 2))


def identify_offsets(rel_meta: np.ndarray, rel_prox: np.ndarray,
                     coarse_deg: float = 1.0, fine_deg: float = 0.02) -> tuple[float, float]:
    """(alpha_abd, gamma_roll) in rad from relative bone rotations (n, 3, 3) each."""
    c, f = np.deg2rad(coarse_deg), np.deg2rad(fine_deg)
    alpha = _sweep(lambda a: third_angle_cost_alpha(rel_meta, a), -np.pi / 2, np.pi / 2, c, f)
    gamma = _sweep(lambda g: third_angle_cost_gamma(rel_prox, alpha, g), -np.pi, np.pi, c, f)
    # gamma and gamma + pi both zero the third angle (the flexion axis flips sign): keep the
    # one under which flexion turns the bone about -z, the model's flexion direction
    if _mean_flexion_angle(rel_prox, alpha, gamma) > 0:
        gamma = float(np.angle(np.exp(1j * (gamma + np.pi))))
    return alpha, gamma


def _mean_flexion_angle(rel_prox: np.ndarray, alpha: float, gamma: float) -> float:
    ra = rot_y(alpha)
    R = ra.T @ rel_prox @ ra @ rot_x(gamma)
    return float(np.mean(Rotation.from_matrix(R).as_euler("XZY")[:, 1]))
