"""Planning many cases: one (hand, object, type), or the shipped library of plans.

``plan_case`` runs the two-stage search of ``sim/search.py`` and returns the PlanRecord;
``library_cases`` lists the shipped hands x shipped objects x the grasp types both the
object is suited to and the hand has postures for.
"""

from __future__ import annotations

from graspsim.sim.plan_file import PlanRecord, record_from_plan
from graspsim.sim.search import SCORE_TERMS, SearchConfig, search_grasp
from graspsim.sim.world import World

#: the hands whose plans ship (the other models are variants of these)
LIBRARY_HANDS = ("human", "sah", "bh3")
#: stage1_score written for a plan whose source is the rule (it has no stage-1 score)
RULE_STAGE1_SCORE = -100.0


def plan_case(hand, obj, grasp_type: str, config: SearchConfig | None = None,
              seed: int = 0, world: World | None = None,
              space=None, progress=None) -> tuple[PlanRecord, dict]:
    """Search one case; returns the record (palm pose in the object frame) and statistics.

    ``space``: a built :class:`~graspsim.mapping.posture_space.PostureSpace` to search in
    (default: ``config.posture_space``). ``progress``: passed to ``search_grasp``. The record's
    ``search`` block holds the chosen candidate's ``source`` (``search`` or ``rule``) and, for
    a searched one, its score ``terms`` and the ``weights`` they were summed with.
    """
    cfg = config or SearchConfig()
    own = world is None
    if own:
        world = World()
        world.add_hand(hand)
        world.add_object(obj)
    try:
        best, top, stats = search_grasp(world, grasp_type, cfg, seed=seed, space=space,
                                        progress=progress)
    finally:
        if own:
            world.close()
    info = {"seed": seed, "budget": cfg.budget, "top_k": cfg.top_k,
            "stage1_s": round(stats["stage1_s"], 3), "stage2_s": round(stats["stage2_s"], 3),
            "candidates": [round(c.success, 3) for c in top],
            "source": best.source}
    if best.source == "search":
        info["terms"] = {k: round(float(v), 6) for k, v in best.terms.items()}
        info["weights"] = {k: getattr(cfg, w) for k, (w, _) in SCORE_TERMS.items()}
        info["friction_edges"] = cfg.friction_edges
    if stats["posture_space"] != "rule":  # rule-space records stay as issue 12 wrote them
        info["posture_space"] = stats["posture_space"]
    # the rule's plan has no stage-1 score: its record keeps the file format's -100
    score = round(best.score, 6) if best.source == "search" else RULE_STAGE1_SCORE
    record = record_from_plan(best.plan, hand.name, obj.name, grasp_type, obj.rest_pose,
                              stage1_score=score, epsilon=round(best.epsilon, 6),
                              touching=best.touching, success=best.success, seeds=cfg.seeds,
                              search=info)
    return record, stats


def library_cases(hands=LIBRARY_HANDS) -> list[tuple[str, str, str]]:
    """(hand, object, grasp type) of every shipped case, sorted."""
    from graspsim.hands import load_hand
    from graspsim.scene import list_objects, load_object

    cases = []
    for h in hands:
        hand = load_hand(h)
        for o in list_objects():
            obj = load_object(o)
            for g in obj.grasp_types:
                if g in hand.grasps:
                    cases.append((h, o, g))
    return sorted(cases)
