"""Grasp postures of an imported hand found with the planner in joint space.

For each grasp type, the two-stage search (``sim/search.py`` through the trial door,
``sim/request.py``; posture space ``joints``) plans the hand on each reference object of that
type (the shipped objects whose ``grasp_types`` name it), centred on the first guess of
``postures.py``. Every searched posture and the first guess are then tried as the type's
posture on every reference object (rule plans, a few seeds each), and the one holding most
often is kept (ties: the earlier candidate, the first guess first): a type has one posture
for all its objects.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from graspsim.errors import GraspSimError
from graspsim.handimport.writer import GraspEntry


@dataclass(frozen=True)
class RefineConfig:
    """Budgets of the posture search (small: an import should take minutes, not hours)."""

    budget: int = 96  # stage-1 candidates per search
    search_seeds: int = 2  # stage-2 seeds per verified candidate
    trial_seeds: int = 2  # seeds per (candidate posture, object) in the final choice
    max_objects: int = 4  # reference objects per grasp type
    seed: int = 0


def reference_objects(grasp_type: str, limit: int) -> list[str]:
    """Shipped objects whose grasp types include ``grasp_type`` (sorted, at most ``limit``)."""
    from graspsim.scene import list_objects, load_object

    return [n for n in list_objects() if grasp_type in load_object(n).grasp_types][:limit]


def refine_postures(folder: Path, guesses: dict[str, tuple[dict, dict]], config: RefineConfig,
                    progress: Callable[[str], None] | None = None) -> dict[str, GraspEntry]:
    """The kept posture of each grasp type, with how it was found (the hand at ``folder``
    must load, holding the first guesses as its grasp postures)."""
    from graspsim.sim.request import TrialRequest, TrialRunner
    from graspsim.sim.search import SearchConfig

    cfg = SearchConfig(budget=config.budget, population=min(48, config.budget), top_k=2,
                       seeds=config.search_seeds, restarts=1, stage2_rounds=1,
                       posture_space="joints")
    hand = str(folder)
    out: dict[str, GraspEntry] = {}
    with TrialRunner() as runner:
        for gtype, (pre, closed) in guesses.items():
            objects = reference_objects(gtype, config.max_objects)
            if not objects:
                out[gtype] = GraspEntry(pre, closed, "first guess from the joint roles (no "
                                                     "shipped object of this type to plan on)")
                continue
            candidates = [("the first guess from the joint roles", pre, closed)]
            for obj in objects:
                request = TrialRequest(hand, obj, gtype, 0, plan="search", search=cfg,
                                       search_seed=config.seed)
                try:
                    plan = runner.resolve(request).plan
                except GraspSimError as exc:  # a case the search cannot place the hand in
                    if progress:
                        progress(f"{gtype} on {obj}: no plan ({exc})")
                    continue
                candidates.append((f"the planner's joint-space search on {obj}",
                                   dict(plan.preshape), dict(plan.closed)))
            scores = []
            for _, p, c in candidates:
                held = 0
                for obj in objects:
                    for s in range(config.trial_seeds):
                        r = runner.run(TrialRequest(hand, obj, gtype, s, plan="rule",
                                                    preshape=p, closed=c))
                        held += bool(r.success)
                scores.append(held)
            k = max(range(len(candidates)), key=lambda i: (scores[i], -i))
            total = len(objects) * config.trial_seeds
            tried = ", ".join(f"{s}/{total}" for s in scores)
            how, p, c = candidates[k]
            out[gtype] = GraspEntry(p, c, f"{how}; held {scores[k]}/{total} rule trials on "
                                          f"{', '.join(objects)} (candidates: {tried})")
            if progress:
                progress(f"{gtype}: {out[gtype].how}")
    return out
