"""Grasp search: stage 1 kinematic (auto-grasp + epsilon, cross-entropy) and stage 2 physics.

Stage 1 places the hand without the physics engine (``sim/stage1.py``: numpy kinematics, the
hand's collision spheres and the object's distance field). A candidate is a vector

    x = (tilt_1, tilt_2, roll, lateral_1, lateral_2, back_off, a_1 .. a_m)

around the rule-based plan of ``sim/planner.py`` (the prior mean, not a constraint): the
approach direction tilted by (tilt_1, tilt_2) rad, the hand rolled about it, the approach
line shifted sideways (m); the hand, pre-shaped, is cast along the approach until it first
touches the object or the table and backed off by ``back_off`` (m). The synergy amplitudes
``a`` move the pre-shape (half as much) and the closed posture along the hand's posture
basis (a synergy hand's motors; else its PMD basis when it has one, else the PCA of its own
grasp postures). Then each finger closes alone along its pre-shape -> closed line until it
touches (GraspIt's auto-grasp), and the contacts are scored by named terms
(``stage1.SCORE_TERMS``: epsilon of ``sim/quality.py`` with soft-finger torsion, force
closure, fingers in contact, the gap of fingers that do not touch, penetration, joint-limit
margin, back-off), each weighted by a ``SearchConfig`` field. The cross-entropy method
(explicit Generator) searches x, scoring a whole population per batch.

``SearchConfig.posture_space`` chooses what the amplitudes ``a`` move (seed 000 §IV.A):
``rule`` (the default, as the shipped plans were made) offsets the rule's postures along the
basis above; ``joints``, ``pmd:M`` and ``eigen:M`` (``pmd/posture_space.py``) search
inside that space, the rule's pre-shape projected into it (coordinates held in its box).
``SearchConfig.closing`` says what the space restricts. ``hand`` (the default; GraspIt's
eigengrasp planner, Ciocarlie & Allen, seed 000's ref. [8]): ``a`` moves the pre-shape's
coordinates by ``a`` steps, so every pre-shape tried is a point of the space, and the
fingers close from it along the grasp type's own closing motion (its closed posture minus
its pre-shape, in joint space, clipped to the limits) until they touch: the space holds
the pre-grasp posture, not the closing. ``space``: the closed posture is projected too and
``a`` moves its coordinates by ``a`` steps and the pre-shape's by half, so the closing line
lies in the space; only the per-finger stop points leave it.

Stage 2 runs the best distinct candidates through the full trial protocol on jittered seeds;
the plan is the candidate with the highest success rate (ties: epsilon).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from threadpoolctl import ThreadpoolController

from graspsim.errors import SimulationError
from graspsim.pmd.posture_space import PostureSpace
from graspsim.sim.engine import Engine as World
from graspsim.sim.planner import GraspPlan, rule_plan
from graspsim.sim.search_config import SearchConfig
from graspsim.sim.stage1 import (
    POSE_DIMS,
    PRECISION,
    SCORE_TERMS,
    BatchScorer,
    Candidate,
    posture_basis,
)

__all__ = ["POSE_DIMS", "PRECISION", "SCORE_TERMS", "BatchScorer", "Candidate", "SearchConfig",
           "cross_entropies", "cross_entropy", "posture_basis", "search_grasp", "stage1_scorer",
           "verify"]

#: prior standard deviation of the pose part of x (rad, rad, rad, m, m, m)
POSE_SIGMA = np.array([0.25, 0.25, 0.5, 0.012, 0.012, 0.006])
POSE_LOW = np.array([-0.8, -0.8, -np.pi, -0.04, -0.04, 0.0])
POSE_HIGH = np.array([0.8, 0.8, np.pi, 0.04, 0.04, 0.03])
#: the final ranking settles (exact epsilon) this many times top_k candidates, so that
#: near-duplicates skipped by stage 2's distinctness test still leave top_k exact ones
SETTLE_FACTOR = 3


def stage1_scorer(world: World, grasp_type: str, config: SearchConfig,
                  space: PostureSpace | None = None,
                  prior: tuple[dict, dict] | None = None) -> BatchScorer:
    """The stage-1 scorer of the world's hand and object around the rule's plan (the prior).

    ``prior`` (pre-shape, closed) replaces the grasp type's postures as the centre (a glove
    grasp). The world's physics state is not touched (the rule plan is numpy kinematics).
    """
    hand, obj = world.hand, world.object
    pre, closed = prior if prior is not None else (None, None)
    plan = rule_plan(hand, obj, grasp_type, pre, closed)
    mu = obj.friction[0] * world.settings.hand_friction
    return BatchScorer(hand, obj, grasp_type, config, plan, mu, space, centre=prior)


def cross_entropy(scorer: BatchScorer, rng: np.random.Generator,
                  progress: Callable[[int, int], None] | None = None) -> list[Candidate]:
    """Cross-entropy search over x; returns every evaluated candidate, best first.

    Each population is scored as one batch; ``progress(done, budget)`` after each batch.
    """
    return cross_entropies(scorer, [rng], progress)[0]


def cross_entropies(scorer: BatchScorer, rngs: list[np.random.Generator],
                    progress: Callable[[int, int], None] | None = None,
                    ) -> list[list[Candidate]]:
    """Independent cross-entropy searches, one per Generator, run side by side: every
    search's population of a generation is scored in one batch (a candidate's score does not
    depend on its batch), so each returns what it would alone, in a fraction of the time.

    ``progress(done, total)`` after each generation, over all searches. BLAS runs on one
    thread meanwhile: stage 1's matrices are small, and threads only cost (measured: 1.3-2x
    slower with two threads on a shared two-core machine), and one thread sums in the same
    order everywhere.
    """
    with _blas().limit(limits=1, user_api="blas"):
        return _cross_entropies(scorer, rngs, progress)


_CONTROLLER: list[ThreadpoolController] = []


def _blas() -> ThreadpoolController:
    """The process's thread-pool controller, made once: making one scans every loaded library
    (about 20 ms, measured: 2 % of a case's stage 1)."""
    if not _CONTROLLER:
        _CONTROLLER.append(ThreadpoolController())
    return _CONTROLLER[0]


class _Search:
    """The state of one cross-entropy search: its Generator, distribution and candidates."""

    def __init__(self, scorer: BatchScorer, rng: np.random.Generator):
        m = scorer.dims - POSE_DIMS
        self.rng = rng
        self.mean = np.zeros(scorer.dims)
        self.sigma = np.concatenate([POSE_SIGMA, np.full(m, 0.8)])
        self.low = np.concatenate([POSE_LOW, np.full(m, -2.5)])
        self.high = np.concatenate([POSE_HIGH, np.full(m, 2.5)])
        self.everything: list[Candidate] = []

    def population(self, n: int) -> np.ndarray:
        """The next n candidates drawn from the search's distribution."""
        return np.clip(self.mean + self.sigma * self.rng.standard_normal((n, len(self.mean))),
                       self.low, self.high)

    def update(self, elite: list[Candidate]) -> None:
        """Move the distribution towards the elite (smoothed)."""
        ex = np.array([c.x for c in elite])
        self.mean = 0.7 * ex.mean(axis=0) + 0.3 * self.mean
        self.sigma = np.maximum(0.7 * ex.std(axis=0) + 0.3 * self.sigma,
                                0.05 * self.sigma + 1e-4)


def _cross_entropies(scorer: BatchScorer, rngs, progress) -> list[list[Candidate]]:
    cfg = scorer.cfg
    searches = [_Search(scorer, rng) for rng in rngs]
    n_elite = max(2, int(round(cfg.elite_fraction * cfg.population)))
    total = cfg.budget * len(searches)

    def scored(batches: list[np.ndarray]) -> None:
        out = scorer.evaluate(np.concatenate(batches))
        at = 0
        for search, xs in zip(searches, batches, strict=True):
            search.everything.extend(out[at:at + len(xs)])
            at += len(xs)
        if progress is not None:
            progress(sum(len(s.everything) for s in searches), total)

    scored([np.clip(s.mean, s.low, s.high)[None] for s in searches])  # the prior
    while len(searches[0].everything) < cfg.budget:
        n = min(cfg.population, cfg.budget - len(searches[0].everything))
        scored([s.population(n) for s in searches])
        for s in searches:
            s.update(scorer.settle_top(s.everything, n_elite)[:n_elite])
    k = max(n_elite, cfg.top_k * SETTLE_FACTOR)
    return [scorer.settle_top(s.everything, k) for s in searches]


def verify(candidates: list[Candidate], seeds: int, seed: int,
           trial: Callable[[GraspPlan, int], object]) -> list[Candidate]:
    """Stage 2: run each candidate's plan on ``seeds`` seeds through ``trial(plan, seed)``
    (the trial request's door, sim/request.py)."""
    for c in candidates:
        if c.plan is None:
            continue
        c.outcomes = [trial(c.plan, seed * 1000 + s) for s in range(seeds)]
        c.success = sum(r.success for r in c.outcomes) / seeds
    return candidates


def search_grasp(world: World, grasp_type: str, config: SearchConfig | None = None,
                 seed: int = 0, *, trial: Callable[[GraspPlan, int], object],
                 space: PostureSpace | None = None, prior: tuple[dict, dict] | None = None,
                 extra: tuple[tuple[str, GraspPlan], ...] = (),
                 progress: Callable[[str, int, int], None] | None = None,
                 ) -> tuple[Candidate, list[Candidate], dict]:
    """Plan one (hand, object, grasp type): stage 1 then stage 2; same seed, same plan.

    Returns the chosen candidate, the verified ones and statistics (evaluations, seconds).
    ``trial(plan, seed)`` runs one stage-2 trial (the request door). ``space`` overrides
    ``config.posture_space`` with a built space; ``prior`` (pre-shape, closed) replaces the
    grasp type's postures as the search's centre (a glove-mapped grasp); ``extra`` (source,
    plan) pairs compete in stage 2 as they are (a shipped plan of the case). The rule's own
    plan competes in stage 2 only when its postures lie in the space (``rule`` and ``joints``).
    ``progress(stage, done, total)``, when given, hears ``stage1`` after each population and
    ``stage2`` after each verified candidate.
    """
    import time

    cfg = config or SearchConfig()
    rng = np.random.default_rng(seed)
    t0 = time.perf_counter()
    scorer = stage1_scorer(world, grasp_type, cfg, space, prior)
    # independent, seeded searches, side by side
    runs = cross_entropies(scorer, rng.spawn(cfg.restarts), None if progress is None else (
        lambda done, total: progress("stage1", done, total)))
    ranked = _interleave(runs)
    t1 = time.perf_counter()
    distinct = _distinct(ranked, scorer)
    top: list[Candidate] = [c for _, c in zip(range(cfg.top_k), distinct, strict=False)]
    in_space = scorer.space is None or scorer.space.kind == "joints"
    # the rule's own plan competes too: a plan is never worse than it
    if cfg.include_rule and in_space:
        top.append(Candidate(None, float("-inf"), -1.0, (), scorer.prior, source="rule"))
    for label, plan in extra:
        top.append(Candidate(None, float("-inf"), -1.0, (), plan, source=label))
    if not top:
        reasons = sorted({c.reason for c in ranked if c.reason})
        raise SimulationError(f"no collision-free candidate for {world.hand.name} "
                              f"{grasp_type} on {world.object.name} (" + "; ".join(reasons) + ")")
    done = 0
    for round_ in range(cfg.stage2_rounds):
        for c in top[done:]:
            verify([c], cfg.seeds, seed, trial)
            done += 1
            if progress is not None:
                progress("stage2", done, len(top))
        # nothing holds well enough yet: the next best distinct stage-1 candidates get a turn
        if max(c.success for c in top) >= cfg.stage2_target or round_ + 1 == cfg.stage2_rounds:
            break
        more = [c for _, c in zip(range(cfg.top_k), distinct, strict=False)]
        if not more:
            break
        top.extend(more)
    t2 = time.perf_counter()
    best = max(top, key=lambda c: (c.success, c.epsilon, c.score))
    stats = {"evaluations": scorer.evaluations, "stage1_s": t1 - t0, "stage2_s": t2 - t1,
             "candidates_per_s": scorer.evaluations / max(t1 - t0, 1e-9),
             "verified": sum(c.plan is not None for c in top),
             "rejected": _reasons(ranked),
             "posture_space": scorer.space.label if scorer.space else "rule"}
    return best, top, stats


def _interleave(runs: list[list[Candidate]]) -> list[Candidate]:
    """The runs' rankings merged turn by turn (best of each run, then second of each, ...),
    so stage 2 sees the best of every restart before the second best of any."""
    merged = []
    for rank in range(max((len(r) for r in runs), default=0)):
        merged.extend(r[rank] for r in runs if rank < len(r))
    return merged


def _distinct(ranked: list[Candidate], scorer: BatchScorer):
    """Stage-1 candidates in rank order, placed and distinct, each with its exact epsilon."""
    seen: list[Candidate] = []
    for c in ranked:
        if c.plan is None or any(np.linalg.norm(c.x - t.x) < 1e-6 for t in seen):
            continue
        scorer.settle(c)  # exact epsilon for every candidate stage 2 sees
        seen.append(c)
        yield c


def _reasons(ranked: list[Candidate]) -> dict[str, int]:
    out: dict[str, int] = {}
    for c in ranked:
        if c.reason:
            out[c.reason] = out.get(c.reason, 0) + 1
    return dict(sorted(out.items()))
