"""Grasp postures of an imported hand found with the planner in joint space.

For each grasp type, the two-stage search (``sim/search.py`` through the trial door,
``sim/request.py``; posture space ``joints``) plans the hand on each reference object of that
type (the shipped objects whose ``grasp_types`` name it), centred on the first guess of
``postures.py``. Every searched posture and the first guesses are then tried as the type's
posture on every reference object (rule plans, a few seeds each), and the one holding most
often is kept (ties: the earlier candidate, the first guesses first): a type has one posture
for all its objects. Last, a few variants of the planner's approach rule (``APPROACH_VARIANTS``:
the hand flipped about the approach, pitched 17 deg either way; a hook from below; a key
pinch with the finger bases along the plate's thin side) are tried
with the kept posture the same way, and one is kept only when it holds more often than the
default rule.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

from graspsim.errors import GraspSimError
from graspsim.handimport.writer import GraspEntry

#: grasp type -> approach-rule overrides tried with the kept posture (hand.yaml ``approach:``)
_TURNS = ({"flip": True}, {"tilt": 0.3}, {"tilt": -0.3}, {"flip": True, "tilt": 0.3},
          {"flip": True, "tilt": -0.3})
APPROACH_VARIANTS: dict[str, tuple[dict, ...]] = {
    "hook": ({"orient": "palm_up", "move": "fingers", "standoff": 0.08},),
    "power": _TURNS, "cylindrical": _TURNS,
    "lateral_pinch": ({"flip": True}, {"orient": "spread_thin"},
                      {"orient": "spread_thin", "flip": True}),
    "chuck": ({"flip": True},),
}


@dataclass(frozen=True)
class RefineConfig:
    """Budgets of the posture search (small: an import should take minutes, not hours)."""

    budget: int = 96  # stage-1 candidates per search
    search_seeds: int = 2  # stage-2 seeds per verified candidate
    trial_seeds: int = 2  # seeds per (candidate posture, object) in the final choice
    max_objects: int = 4  # reference objects per grasp type
    seed: int = 0
    approach_variants: bool = True  # also try APPROACH_VARIANTS with the kept posture


def reference_objects(grasp_type: str, limit: int) -> list[str]:
    """Shipped objects whose grasp types include ``grasp_type`` (sorted, at most ``limit``)."""
    from graspsim.scene import list_objects, load_object

    return [n for n in list_objects() if grasp_type in load_object(n).grasp_types][:limit]


def refine_postures(folder: Path, guesses: dict[str, tuple[dict, dict]], config: RefineConfig,
                    progress: Callable[[str], None] | None = None,
                    others: dict[str, list[tuple[str, dict, dict]]] | None = None,
                    ) -> dict[str, GraspEntry]:
    """The kept posture of each grasp type, with how it was found (the hand at ``folder``
    must load, holding the first guesses as its grasp postures); ``others`` adds labelled
    alternative first guesses per type (``postures.alternatives``)."""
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
            candidates = [("the first guess from the joint roles", pre, closed),
                          *((others or {}).get(gtype, []))]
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
            entry = GraspEntry(p, c, f"{how}; held {scores[k]}/{total} rule trials on "
                                     f"{', '.join(objects)} (candidates: {tried})")
            if config.approach_variants:
                entry = _best_approach(runner, hand, gtype, objects, entry, scores[k], config)
            out[gtype] = entry
            if progress:
                progress(f"{gtype}: {out[gtype].how}")
    return out


def _best_approach(runner, hand: str, gtype: str, objects: list[str], entry: GraspEntry,
                   held: int, config: RefineConfig) -> GraspEntry:
    """The entry with the approach variant that holds most often, if any beats the default."""
    from graspsim.hands.spec import GraspPosture
    from graspsim.sim.planner import rule_plan
    from graspsim.sim.request import TrialRequest

    spec = runner.hand(hand)
    best, best_held, results = None, held, []
    for variant in APPROACH_VARIANTS.get(gtype, ()):
        grasps = dict(spec.grasps)
        grasps[gtype] = GraspPosture(entry.preshape, entry.closed, dict(variant))
        turned = replace(spec, grasps=grasps)
        count = 0
        for obj in objects:
            plan = rule_plan(turned, runner.object(obj), gtype, entry.preshape, entry.closed)
            for s in range(config.trial_seeds):
                count += bool(runner.run(TrialRequest(hand, obj, gtype, s, plan=plan)).success)
        results.append(f"{_label(variant)} {count}")
        if count > best_held:
            best, best_held = variant, count
    if not results:
        return entry
    total = len(objects) * config.trial_seeds
    tried = ", ".join(results)
    if best is None:
        return replace(entry, how=f"{entry.how}; approach: the planner's default rule (variants "
                                  f"held no more: {tried} of {total})")
    return replace(entry, approach=dict(best),
                   how=f"{entry.how}; approach {_label(best)}: held {best_held}/{total} "
                       f"(variants: {tried})")


def _label(variant: dict) -> str:
    return "+".join(f"{k}={v}" for k, v in variant.items())
