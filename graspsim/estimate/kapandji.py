"""A Kapandji-style opposition check on a personal FK hand (seed 001, modified test).

The thumb tip should reach the index and middle finger bones (DP, MP, PP midpoints): for each
target the ten joints are solved within their ranges (damped least squares) and the closest
approach is reported in mm. Points lie on the bone axes (no soft tissue). The stated check
(a test): the thumb tip comes within 2 mm of the index DP and MP midpoints and within 15 mm
of the middle DP midpoint; the proximal phalanges are usually out of reach of the model's
thumb (10-26 mm on synthetic hands), which the figures say rather than hide.
"""

from __future__ import annotations

import numpy as np
from scipy.optimize import least_squares

from graspsim.hands.hand10 import BONES, DEFAULT_DIP_RATIO, fingertip_positions

#: Joint ranges (deg) of the check, in STRETCH_JOINTS order (as the synthetic subjects').
RANGE_DEG = np.array([[-10, 45], [0, 55], [0, 60], [-5, 80], [-10, 90], [-15, 20], [0, 100],
                      [-10, 90], [-12, 12], [0, 100]], dtype=float)
TARGETS = tuple(f"{f}.{b}" for f in ("index", "middle") for b in ("dp", "mp", "pp"))
_B = {b: i for i, b in enumerate(BONES)}


def bone_midpoint(bones_mm, q: np.ndarray, target: str,
                  dip_ratio: float = DEFAULT_DIP_RATIO) -> np.ndarray:
    """Midpoint (mm) of an index / middle bone (``index.dp`` ...) at joint angles q (10,)."""
    finger, bone = target.split(".")
    b = np.array(bones_mm, float)
    short = b.copy()  # FK of a shortened finger: the chain up to the bone's middle
    order = ("pp", "mp", "dp")
    upto = order.index(bone)
    for k, name in enumerate(order):
        key = f"{finger}.{name}"
        short[_B[key]] = b[_B[key]] * (0.5 if k == upto else (1.0 if k < upto else 0.0))
    tip = 1 if finger == "index" else 2
    return fingertip_positions(short, 0.0, 0.0, q[None], dip_ratio)[0, tip]


def kapandji_distances(bones_mm, alpha: float, gamma: float,
                       targets: tuple[str, ...] = TARGETS,
                       starts: tuple[float, ...] = (0.3, 0.6)) -> dict[str, float]:
    """Closest thumb-tip approach (mm) to each index / middle bone midpoint in ``targets``."""
    lo, hi = np.deg2rad(RANGE_DEG[:, 0]), np.deg2rad(RANGE_DEG[:, 1])
    out = {}
    for target in targets:
        best = np.inf
        for start in starts:
            q0 = lo + start * (hi - lo)

            def resid(q, target=target, q0=q0):
                thumb = fingertip_positions(bones_mm, alpha, gamma, q[None])[0, 0]
                return np.concatenate([thumb - bone_midpoint(bones_mm, q, target),
                                       0.02 * (q - q0)])

            q = least_squares(resid, q0, bounds=(lo, hi)).x
            thumb = fingertip_positions(bones_mm, alpha, gamma, q[None])[0, 0]
            best = min(best, float(np.linalg.norm(thumb - bone_midpoint(bones_mm, q, target))))
        out[target] = best
    return out

