"""A cheap certificate that contacts do not reach force closure, before the exact 6-D hull.

The exact epsilon (``sim/quality.py``, a 6-D Qhull of the primitive wrenches) costs about a
millisecond per grasp, more than placing and closing the hand (``exact_epsilon`` here is the
same hull with joggled input, twice as fast). When some unit direction u
sees every primitive wrench on its far side (``max_i u . w_i <= 0``) the origin is outside
their hull: no force closure, epsilon -1, and no hull is needed. This module tries a fixed set
of directions (random ones and the 12 signed axes); ``min_u max_i u . w_i`` over them is also
an upper bound of epsilon. ``epsilon_upper_bounds`` does it for many grasps in one product.
``separation_bounds`` tries the directions away from Frank-Wolfe iterates towards the hull's
point nearest the origin, which find the separating direction of most grasps without closure
that the fixed set misses (measured on stage 1: 391 -> 56 bounds refined and 61 -> 45 hulls
on the SAH's can_66 cylindrical grasp); ``refined_upper_bounds`` lowers a bound by a local
search. Every bound is an upper bound, so the exact top of a ranking does not depend on them.
"""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull, QhullError

#: directions tried (a fixed set drawn once from a constant seed: not a stochastic step)
N_DIRECTIONS = 256
_U = np.random.default_rng(20261216).standard_normal((N_DIRECTIONS, 6))
_U /= np.linalg.norm(_U, axis=1, keepdims=True)
_U = np.vstack([_U, np.eye(6), -np.eye(6)])
#: Frank-Wolfe steps of ``separation_bounds``
SEPARATION_ITERATIONS = 40


def epsilon_upper_bound(wrenches: np.ndarray) -> float:
    """min over the tried unit directions of the wrench hull's support (<= 0: no closure)."""
    w = np.asarray(wrenches, dtype=float).reshape(-1, 6)
    if len(w) == 0:
        return -np.inf
    return float((w @ _U.T).max(axis=0).min())


def epsilon_upper_bounds(wrenches: np.ndarray, starts: np.ndarray) -> np.ndarray:
    """The bound of each of several grasps whose wrenches (R, 6) are stacked, grasp g's rows
    from ``starts[g]`` (ascending, each grasp at least one row)."""
    w = np.asarray(wrenches, dtype=float).reshape(-1, 6)
    if len(starts) == 0:
        return np.zeros(0)
    support = np.maximum.reduceat(w @ _U.T, np.asarray(starts, dtype=int), axis=0)
    return support.min(axis=1)


def separation_bounds(sets: list[np.ndarray], iterations: int = SEPARATION_ITERATIONS
                      ) -> np.ndarray:
    """Upper bounds of epsilon from the directions away from the wrench hull's point nearest
    the origin (Frank-Wolfe steps towards it, all sets at once): where the origin lies
    outside the hull, ``-x / |x|`` of an iterate x near that point sees every wrench on its
    far side (bound <= 0: no force closure, without the hull). Each set's bound is the least
    ``max_i u . w_i`` over the iterates' directions u (inf for none)."""
    if not sets:
        return np.zeros(0)
    w = _padded(sets)  # (C, R, 6)
    c = len(w)
    rows = np.arange(c)
    x = w[rows, np.argmin(np.einsum("crk,crk->cr", w, w), axis=1)]
    best = np.full(c, np.inf)
    for _ in range(iterations):
        g = np.einsum("crk,ck->cr", w, x)  # w_i . x
        s = np.argmin(g, axis=1)
        norm = np.sqrt(np.einsum("ck,ck->c", x, x))
        ok = norm > 1e-12
        # h(-x/|x|) = max_i -w_i . x / |x| = -min_i w_i . x / |x|
        h = np.where(ok, -g[rows, s] / np.maximum(norm, 1e-300), np.inf)
        best = np.minimum(best, h)
        d = w[rows, s] - x
        dd = np.einsum("ck,ck->c", d, d)
        gamma = np.clip(-np.einsum("ck,ck->c", x, d) / np.maximum(dd, 1e-300), 0.0, 1.0)
        x = x + gamma[:, None] * d
    return best


def _padded(sets: list[np.ndarray]) -> np.ndarray:
    """Wrench sets stacked (C, R, 6), each padded with copies of its last row (the max over
    rows, hence the hull, does not change)."""
    rows = max(len(w) for w in sets)
    return np.stack([np.vstack([s, np.repeat(s[-1:], rows - len(s), axis=0)])
                     for s in (np.asarray(x, dtype=float).reshape(-1, 6) for x in sets)])


def refined_upper_bound(wrenches: np.ndarray, levels: int = 6) -> float:
    """A tighter upper bound: a pattern search on the sphere from the best tried direction
    (each level tries the 12 signed axis steps, then halves the step)."""
    w = np.asarray(wrenches, dtype=float).reshape(-1, 6)
    support = (w @ _U.T).max(axis=0)
    k = int(np.argmin(support))
    u, best, step = _U[k], float(support[k]), 0.3
    steps = np.vstack([np.eye(6), -np.eye(6)])
    for _ in range(levels):
        improved = True
        while improved:
            probes = u + step * steps
            probes /= np.linalg.norm(probes, axis=1, keepdims=True)
            h = (w @ probes.T).max(axis=0)
            j = int(np.argmin(h))
            improved = h[j] < best - 1e-12
            if improved:
                u, best = probes[j], float(h[j])
        step *= 0.5
    return best


def refined_upper_bounds(sets: list[np.ndarray], levels: int = 6) -> np.ndarray:
    """``refined_upper_bound`` of several wrench sets at once, step for step the same search
    (a set that stopped improving at a level waits while the others go on)."""
    if not sets:
        return np.zeros(0)
    w = _padded(sets)
    support = (w @ _U.T).max(axis=1)  # (C, directions)
    k = np.argmin(support, axis=1)
    u, best = _U[k], support[np.arange(len(sets)), k]
    steps = np.vstack([np.eye(6), -np.eye(6)])
    step = 0.3
    for _ in range(levels):
        active = np.ones(len(sets), dtype=bool)
        while active.any():
            idx = np.nonzero(active)[0]
            probes = u[idx, None, :] + step * steps  # (A, 12, 6)
            probes /= np.linalg.norm(probes, axis=2, keepdims=True)
            h = (w[idx] @ probes.transpose(0, 2, 1)).max(axis=1)  # (A, 12)
            j = np.argmin(h, axis=1)
            hj = h[np.arange(len(idx)), j]
            better = hj < best[idx] - 1e-12
            won = idx[better]
            u[won], best[won] = probes[better, j[better]], hj[better]
            active[idx[~better]] = False
        step *= 0.5
    return best


def exact_epsilon(wrenches: np.ndarray) -> float:
    """Epsilon of the wrench hull (as ``sim/quality.hull_epsilon``; -1 without closure).

    Qhull runs with joggled input (``QJ``): half the time of the default merging on these
    hulls, within 1e-10 of its value, and deterministic (Qhull's joggle has a fixed seed).
    """
    w = np.asarray(wrenches, dtype=float).reshape(-1, 6)
    if len(w) <= 6:
        return -1.0
    try:
        offsets = ConvexHull(w, qhull_options="QJ").equations[:, -1]
    except (QhullError, ValueError):
        return -1.0
    epsilon = float(np.min(-offsets)) if np.all(offsets < 0) else -1.0
    return epsilon if epsilon > 1e-9 else -1.0
