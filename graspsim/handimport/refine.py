"""Grasp postures of an imported hand found with the planner in joint space.

For each grasp type, the two-stage search (``sim/search.py`` through the trial door,
``sim/request.py``; posture space ``joints``) plans the hand on each reference object of that
type (the shipped objects whose ``grasp_types`` name it), centred on the first guess of
``postures.py``. Every searched posture and the first guesses are then tried as the type's
posture on every reference object (rule plans, a few seeds each), and the one holding most
often is kept (ties: the earlier candidate, the first guesses first): a type has one posture
for all its objects. A wrap grasp (power, cylindrical) also has the other wrap types' first
guesses as candidates, and where no candidate's rule plan holds some reference object (the rule
trials are blind there) its posture is chosen by planned trials instead (``choice.py``: the
experiment's search, one restart, centred on each candidate of a small pool). Then,
for a wrap grasp (power, cylindrical), the approach offset inferred
from the kept posture (``offsets.wrap_offset``: the object's centre where the closed
fingertips meet) is tried the same way and kept when it holds more often than the default
rule. Last, a few variants of the planner's approach rule (``APPROACH_VARIANTS``: the hand
flipped about the approach, pitched 17 deg either way; a hook from below; a key pinch with
the finger bases along the plate's thin side) are tried on top of that with the kept posture,
and one is kept only when it holds more often.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace
from pathlib import Path

from graspsim.errors import GraspSimError
from graspsim.handimport.choice import POOL, choose_posture
from graspsim.handimport.offsets import OFFSET_HOW, WRAP_TYPES, wrap_offset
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
    planned_pool: int = POOL  # candidates planned when a wrap type's rule trials are blind
    #: the planned trials' search: the experiment's (SearchConfig()), one restart, one try
    #: (penta5 power on the can: a 96-candidate search held 0/4 where this held 3/4 and the
    #: experiment's full search 4/4)
    planned_restarts: int = 1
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
    current = dict(guesses)  # each type's posture so far: kept, else its first guess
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
            firsts = [0]
            others_wrap = [t for t in WRAP_TYPES if gtype in WRAP_TYPES and t != gtype]
            for t in others_wrap:  # a wrap posture may serve another wrap type
                if t in guesses:
                    firsts.append(len(candidates))
                    candidates.append((f"the first guess of the {t} grasp", *guesses[t]))
            held = [[sum(bool(runner.run(TrialRequest(hand, obj, gtype, s, plan="rule",
                                                      preshape=p, closed=c)).success)
                         for s in range(config.trial_seeds)) for obj in objects]
                    for _, p, c in candidates]
            scores = [sum(row) for row in held]

            def planned(i: int, gtype=gtype, objects=objects, candidates=candidates) -> int:
                _, p, c = candidates[i]
                postures = {**current, gtype: (p, c)}
                return planned_held(runner, hand, gtype, objects, postures, config)

            choice = choose_posture(gtype, held, firsts, planned, config.planned_pool)
            k = choice.index
            total = len(objects) * config.trial_seeds
            tried = ", ".join(f"{s}/{total}" for s in scores)
            how, p, c = candidates[k]
            how = (f"{how}; held {scores[k]}/{total} rule trials on {', '.join(objects)} "
                   f"(candidates: {tried})")
            if choice.by_plans:
                blind = ", ".join(objects[j] for j in choice.blind)
                how += (f"; chosen by planned trials, the rule trials being blind on {blind}: "
                        f"held {choice.planned[k]}/{total} searched trials (candidates "
                        + ", ".join(f"{i + 1}: {n}" for i, n in choice.planned.items()) + ")")
            entry = GraspEntry(p, c, how)
            if config.approach_variants:
                entry = _best_approach(runner, hand, gtype, objects, entry, scores[k], config)
            out[gtype] = entry
            current[gtype] = (entry.preshape, entry.closed)
            if progress:
                progress(f"{gtype}: {out[gtype].how}")
    return out


#: first trial seed of the planned trials (apart from the search's own stage-2 seeds)
PLANNED_SEED = 100


def planned_held(runner, hand: str, gtype: str, objects: list[str],
                 postures: dict[str, tuple[dict, dict]], config: RefineConfig) -> int:
    """Planned trials held by the hand with ``postures`` (type -> pre-shape, closed) as its
    grasp postures: on each object the experiment's search of ``gtype`` (its posture space and
    budget, ``config.planned_restarts`` restarts, one try), its plan then tried
    ``config.trial_seeds`` seeds; a case the search cannot place holds none. The hand carries
    every type's posture, not only ``gtype``'s: the search's posture basis is the principal
    directions of them all (``sim/stage1.posture_basis``), as in the written hand."""
    from graspsim.errors import SimulationError
    from graspsim.hands.spec import GraspPosture
    from graspsim.sim.request import TrialRequest, stage2_trials
    from graspsim.sim.search import SearchConfig, search_grasp

    cfg = SearchConfig(restarts=config.planned_restarts, tries=1)
    spec = runner.hand(hand)
    posed = replace(spec, grasps={t: GraspPosture(dict(p), dict(c), {})
                                  for t, (p, c) in postures.items()})
    held = 0
    for obj in objects:
        request = TrialRequest(hand, obj, gtype, 0, plan="search", search=cfg)
        world = runner.world(request)
        world.hand = posed  # the same bodies; the postures searched around and their basis
        try:
            best, _, _ = search_grasp(world, gtype, cfg, seed=config.seed,
                                      trial=stage2_trials(request, world))
        except SimulationError:
            continue
        finally:
            world.hand = spec
        for s in range(config.trial_seeds):
            held += bool(runner.run(TrialRequest(hand, obj, gtype, PLANNED_SEED + s,
                                                 plan=best.plan)).success)
    return held


def _best_approach(runner, hand: str, gtype: str, objects: list[str], entry: GraspEntry,
                   held: int, config: RefineConfig) -> GraspEntry:
    """The entry with the approach that holds most often: for a wrap grasp first the inferred
    offset (``offsets.wrap_offset``) against the default rule, then each variant of
    ``APPROACH_VARIANTS`` on top of the better of the two; a change is kept only when it holds
    more often than what it would replace."""
    from graspsim.hands.spec import GraspPosture
    from graspsim.sim.planner import rule_plan
    from graspsim.sim.request import TrialRequest

    spec = runner.hand(hand)

    def count(variant: dict) -> int:
        grasps = dict(spec.grasps)
        grasps[gtype] = GraspPosture(entry.preshape, entry.closed, dict(variant))
        turned = replace(spec, grasps=grasps)
        n = 0
        for obj in objects:
            plan = rule_plan(turned, runner.object(obj), gtype, entry.preshape, entry.closed)
            for s in range(config.trial_seeds):
                n += bool(runner.run(TrialRequest(hand, obj, gtype, s, plan=plan)).success)
        return n

    return choose_approach(gtype, entry, held, len(objects) * config.trial_seeds, count,
                           wrap_offset(spec, entry.preshape, entry.closed))


def choose_approach(gtype: str, entry: GraspEntry, held: int, total: int,
                    count: Callable[[dict], int], offset: tuple[float, float, float]
                    ) -> GraspEntry:
    """The entry with its approach chosen by ``count(variant)`` (rule trials held of
    ``total``; ``held``: the default rule's): for a wrap grasp the inferred ``offset`` first,
    kept when it holds more often, then each of ``APPROACH_VARIANTS`` on top of what was kept,
    one kept when it holds more often still."""
    base: dict = {}
    notes = []
    if gtype in WRAP_TYPES:
        n = count({"offset": offset})
        kept = n > held
        notes.append(f"{OFFSET_HOW}, {_vec(offset)}: held {n}/{total} against the default "
                     f"rule's {held}/{total}" + ("" if kept else ", not kept"))
        if kept:
            base, held = {"offset": offset}, n
    best, best_held, results = None, held, []
    for turn in APPROACH_VARIANTS.get(gtype, ()):
        variant = {**base, **turn}
        n = count(variant)
        results.append(f"{_label(turn)} {n}")
        if n > best_held:
            best, best_held = variant, n
    if not results and not notes:
        return entry
    how = entry.how + "".join(f"; {n}" for n in notes)
    tried = ", ".join(results)
    if best is None:
        keep = "the inferred offset" if base else "the planner's default rule"
        more = f" (variants held no more: {tried} of {total})" if results else ""
        return replace(entry, approach=dict(base), how=f"{how}; approach: {keep}{more}")
    return replace(entry, approach=dict(best),
                   how=f"{how}; approach {_label(best)}: held {best_held}/{total} "
                       f"(variants: {tried})")


def _vec(values) -> str:
    return "(" + ", ".join(f"{v:g}" for v in values) + ")"


def _label(variant: dict) -> str:
    return "+".join("offset" if k == "offset" else f"{k}={v}" for k, v in variant.items())
