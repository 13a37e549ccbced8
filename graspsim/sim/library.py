"""Planning many cases: one (hand, object, type), or the shipped library of plans.

``plan_case`` runs the two-stage search of ``sim/search.py`` and returns the PlanRecord;
``library_cases`` lists the shipped hands x shipped objects x the grasp types both the
object is suited to and the hand has postures for.
"""

from __future__ import annotations

from graspsim.sim.engine import DEFAULT_ENGINE
from graspsim.sim.engine import Engine as World
from graspsim.sim.plan_file import PlanRecord
from graspsim.sim.request import TrialRequest, search_case, stage2_trials
from graspsim.sim.search import SearchConfig
from graspsim.sim.trial import TrialConfig

#: the hands whose plans ship (the other models are variants of these)
LIBRARY_HANDS = ("human", "sah", "bh3")


def plan_case(hand, obj, grasp_type: str, config: SearchConfig | None = None,
              seed: int = 0, world: World | None = None, space=None,
              trial_config: TrialConfig | None = None,
              progress=None, engine: str = DEFAULT_ENGINE) -> tuple[PlanRecord, dict]:
    """Search one case; returns the record (palm pose in the object frame) and statistics.

    Stage 2 runs through the trial request (sim/request.py). ``space``: a built
    :class:`~graspsim.pmd.posture_space.PostureSpace` to search in (default:
    ``config.posture_space``). ``progress``: passed to ``search_grasp``. The record's
    ``search`` block holds the chosen candidate's ``source`` (``search``, ``rule``) and, for a
    searched one, its score ``terms`` and the ``weights`` they were summed with. ``engine``:
    the physics engine of stage 2 when no ``world`` is given.
    """
    cfg = config or SearchConfig()
    own = world is None
    if own:
        from graspsim.sim.engines import open_world

        world = open_world(engine)
        world.add_hand(hand)
        world.add_object(obj)
    try:
        request = TrialRequest(hand.name, obj.name, grasp_type, seed, plan="search",
                               config=trial_config or TrialConfig(), search=cfg, search_seed=seed,
                               engine=getattr(world, "engine", DEFAULT_ENGINE))
        return search_case(world, request, cfg, seed, stage2_trials(request, world), space,
                           progress)
    finally:
        if own:
            world.close()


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
