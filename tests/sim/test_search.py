"""Grasp search: determinism, named score terms, rejection reasons, posture spaces, plans."""

import numpy as np
import pytest

from graspsim.hands import load_hand
from graspsim.scene import load_object
from graspsim.sim.bullet import pybullet
from graspsim.sim.search import (
    POSE_DIMS,
    SCORE_TERMS,
    SearchConfig,
    cross_entropy,
    posture_basis,
    stage1_scorer,
)
from graspsim.sim.stage1 import REJECT_START_OBJECT, REJECT_START_TABLE
from graspsim.sim.world import World

SMALL = SearchConfig(budget=72, population=24)


@pytest.fixture(scope="module")
def sah_pen():
    with World() as world:
        world.add_hand(load_hand("sah"))
        world.add_object(load_object("pen_cap"))
        yield world


def test_search_py_does_not_import_pybullet():
    import ast
    from pathlib import Path

    import graspsim.sim.search as search
    import graspsim.sim.stage1 as stage1

    for module, banned in ((search, {"pybullet", "graspsim.sim.bullet"}),
                           (stage1, {"pybullet", "graspsim.sim.bullet", "graspsim.sim.world"})):
        tree = ast.parse(Path(module.__file__).read_text())
        names = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
        names |= {n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
        assert not names & banned, module.__name__


def test_same_seed_same_candidates_other_seed_others(sah_pen):
    runs = []
    for seed in (3, 3, 4):
        scorer = stage1_scorer(sah_pen, "chuck", SMALL)
        ranked = cross_entropy(scorer, np.random.default_rng(seed))
        runs.append(([c.x for c in ranked], [c.score for c in ranked]))
        assert scorer.evaluations == SMALL.budget
    assert np.array_equal(np.array(runs[0][0]), np.array(runs[1][0]))
    assert runs[0][1] == runs[1][1]
    assert not np.array_equal(np.array(runs[0][0]), np.array(runs[2][0]))


def test_scores_are_the_weighted_sum_of_named_terms_and_rejections_say_why(sah_pen):
    cfg = SearchConfig(budget=96, population=24, weight_gap=7.0)
    scorer = stage1_scorer(sah_pen, "chuck", cfg)
    ranked = cross_entropy(scorer, np.random.default_rng(0))
    scored = [c for c in ranked if c.reason is None]
    assert scored and len(scored) < len(ranked)
    for c in scored:
        assert set(c.terms) == set(SCORE_TERMS) and c.plan is not None
        total = sum(s * getattr(cfg, w) * c.terms[t] for t, (w, s) in SCORE_TERMS.items())
        assert c.score == pytest.approx(total)
    for c in ranked:
        if c.reason is not None:
            assert c.plan is None and c.terms == {} and c.score == float("-inf")
    # the ranking is by score among the accepted (bounded ones only below the settled top)
    top = [c for c in ranked[:cfg.top_k * 3] if c.reason is None]
    assert all(not c.bounded for c in top)
    assert [c.score for c in top] == sorted((c.score for c in top), reverse=True)


def test_best_candidate_is_collision_free_open_and_touches_when_closed(sah_pen):
    scorer = stage1_scorer(sah_pen, "chuck", SMALL)
    ranked = cross_entropy(scorer, np.random.default_rng(0))
    best = ranked[0]
    assert best.plan is not None and len(best.touching) >= 1
    w, plan = sah_pen, best.plan
    w.teleport_hand(plan.palm_position, plan.palm_orientation)
    w.set_joint_positions(plan.preshape)
    cid = w.client
    assert not pybullet.getClosestPoints(w.hand_id, w.object_id, 0.0, physicsClientId=cid)
    assert not pybullet.getClosestPoints(w.hand_id, w.table_id, 0.0, physicsClientId=cid)
    # where the auto-grasp stopped, the touching fingers are within contact distance
    w.set_joint_positions(best.posture)
    pts = pybullet.getClosestPoints(w.hand_id, w.object_id, SMALL.contact_distance + 3e-4,
                                    physicsClientId=cid)
    touched = {w._link_name[p[3]] for p in pts}
    for finger in best.touching:
        links = {w.hand.joint(j).child for j in w.hand.fingers[
            [f.name for f in w.hand.fingers].index(finger)].joints}
        assert touched & links, finger
    w.reset()


def test_a_hand_placed_in_collision_is_rejected_with_its_reason(sah_pen):
    """With the cast starting 5 cm past the rule's palm pose (through the cap and into the
    table) the pre-shaped hand starts in collision: rejected, with the reason."""
    scorer = stage1_scorer(sah_pen, "chuck", SearchConfig(cast_back=-0.05))
    rejected = scorer.evaluate(np.zeros((1, scorer.dims)))[0]
    assert rejected.plan is None and rejected.reason in (REJECT_START_OBJECT,
                                                         REJECT_START_TABLE)
    # the collision test itself: the open hand around the cap's centre touches it, not the
    # table; lifted 30 cm it touches nothing
    com = sah_pen.object_com()
    rot, _, _, q_pre, _ = scorer.start(np.zeros((1, scorer.dims)))
    every = np.arange(len(scorer.model.cluster_shape))
    inside = scorer.link_frames(rot, com[None], q_pre)
    assert scorer.clearance(inside, every).min() < 0
    lifted = scorer.link_frames(rot, com[None] + [0, 0, 0.3], q_pre)
    assert scorer.clearance(lifted, every).min() > 0 and scorer.table_clearance(lifted)[0] > 0


def test_posture_basis_pmd_for_sah_pca_for_the_human_hand():
    sah = load_hand("sah")
    basis = posture_basis(sah, 3)
    assert basis.shape == (3, len(sah.independent_joints))
    unit = basis / np.linalg.norm(basis, axis=1, keepdims=True)
    assert np.allclose(unit @ unit.T, np.eye(3), atol=1e-6)  # PMDs are orthonormal
    human = load_hand("human")
    hb = posture_basis(human, 3)
    assert hb.shape == (3, len(human.independent_joints)) and np.all(np.isfinite(hb))
    assert POSE_DIMS == 6


def test_a_synergy_hands_basis_is_its_motors_each_searched_on_its_own():
    """sah_pmd3 / sah_pmd2: one search direction per motor, a quarter of its range a step,
    so a unit amplitude moves that motor's input alone by a quarter of its range."""
    for name, k in (("sah_pmd3", 3), ("sah_pmd2", 2)):
        hand = load_hand(name)
        syn = hand.synergies
        basis = posture_basis(hand, 3)
        assert basis.shape == (k, len(hand.independent_joints))
        inputs = basis @ np.linalg.pinv(syn.matrix)  # motor inputs of each direction
        assert np.allclose(inputs, np.diag((syn.upper - syn.lower) / 4.0), atol=1e-9)
        assert posture_basis(hand, 1).shape == (1, len(hand.independent_joints))


def test_same_seed_same_plan_through_both_stages_and_the_search_block():
    from graspsim.sim.library import plan_case

    hand, obj = load_hand("sah"), load_object("pen_cap")
    cfg = SearchConfig(budget=24, population=12, top_k=1, seeds=1)
    a, _ = plan_case(hand, obj, "chuck", cfg, seed=5)
    b, _ = plan_case(hand, obj, "chuck", cfg, seed=5)
    da, db = a.to_dict(), b.to_dict()
    for d in (da, db):
        d["search"] = {k: v for k, v in d["search"].items() if not k.endswith("_s")}
    assert da == db
    search = da["search"]
    assert search["source"] in ("search", "rule")
    if search["source"] == "search":
        assert set(search["terms"]) == set(SCORE_TERMS)
        assert search["weights"]["gap"] == cfg.weight_gap
    else:
        assert "terms" not in search and da["stage1_score"] == -100.0


def test_the_rule_plan_competes_as_a_marked_candidate():
    from graspsim.sim.request import trial_in
    from graspsim.sim.search import search_grasp

    heard = []
    with World() as world:
        world.add_hand(load_hand("sah"))
        world.add_object(load_object("pen_cap"))
        cfg = SearchConfig(budget=24, population=12, top_k=1, seeds=1)
        best, top, stats = search_grasp(
            world, "chuck", cfg, seed=2, progress=lambda *a: heard.append(a),
            trial=lambda plan, seed: trial_in(world, "chuck", plan, seed=seed))
    rule = [c for c in top if c.source == "rule"]
    assert len(rule) == 1 and rule[0].x is None and rule[0].plan is not None
    assert all(c.source == "search" and c.x is not None for c in top if c is not rule[0])
    assert heard[-1] == ("stage2", len(top), len(top)) and ("stage1", 72, 72) in heard
    assert stats["evaluations"] == 72  # 3 restarts of 24
    from graspsim.sim import stage1

    reasons = {v for k, v in vars(stage1).items() if k.startswith("REJECT_")}
    assert set(stats["rejected"]) <= reasons
    assert sum(stats["rejected"].values()) <= stats["evaluations"]


@pytest.fixture(scope="module")
def spaces():
    from graspsim.pmd.posture_space import (
        default_grasp_recordings,
        eigen_space,
        joint_space,
        posture_space,
    )

    sah = load_hand("sah")
    return {"pmd:3": posture_space(sah, "pmd:3"), "joints": joint_space(sah),
            "eigen:3": eigen_space(sah, 3, default_grasp_recordings()[::40])}


def _in_space(space, q, h) -> None:
    """h is the point q of the space: box-held, off the span only where a joint is at a limit."""
    assert np.all(q >= space.low - 1e-12) and np.all(q <= space.high + 1e-12)
    assert np.allclose(h, space.posture(q), rtol=0, atol=1e-12)
    off = np.abs(h - (space.origin + q @ space.directions)) > 1e-9
    at_limit = (np.isclose(h, space.joint_lower) | np.isclose(h, space.joint_upper))
    assert not np.any(off & ~at_limit)


@pytest.mark.parametrize("label", ["pmd:3", "eigen:3", "joints"])
def test_the_search_tries_only_postures_of_the_chosen_space(sah_pen, spaces, label):
    """closing space: pre-shape and closed posture are points of the space."""
    space = spaces[label]
    cfg = SearchConfig(budget=72, population=24, closing="space")
    scorer = stage1_scorer(sah_pen, "chuck", cfg, space)
    assert scorer.dims == POSE_DIMS + space.dim
    ranked = cross_entropy(scorer, np.random.default_rng(1))
    names = sah_pen.hand.independent_joints
    planned = 0
    for c in ranked:
        q_pre, q_closed = scorer.coordinates(c.x)
        pre, closed = scorer.postures(c.x)
        for q, h in ((q_pre, pre), (q_closed, closed)):
            _in_space(space, q, h)
        if c.plan is not None:  # the plan's pre-shape is the candidate's
            planned += 1
            assert np.allclose([c.plan.preshape[n] for n in names], pre)
    assert planned > 0
    sah_pen.reset()


@pytest.mark.parametrize("label", ["pmd:3", "joints"])
def test_closing_hand_searches_the_preshape_and_closes_along_the_grasp_types_motion(
        sah_pen, spaces, label):
    """closing hand (the default; GraspIt's eigengrasp planner): the amplitudes move only the
    pre-shape, a point of the space; the fingers close from it along the grasp type's own
    closing motion (closed - pre-shape), joint-limit clipped, out of the space."""
    space = spaces[label]
    hand = sah_pen.hand
    scorer = stage1_scorer(sah_pen, "chuck", SMALL, space)
    g = hand.grasps["chuck"]
    names = hand.independent_joints
    motion = np.array([g.closed.get(n, 0.0) - g.preshape.get(n, 0.0) for n in names])
    assert np.any(np.abs(motion) > 0.1)
    lo, hi = space.joint_lower, space.joint_upper
    rng = np.random.default_rng(2)
    xs = np.zeros((5, scorer.dims))
    xs[:, POSE_DIMS:] = rng.uniform(-2.0, 2.0, (5, space.dim))
    q_pre, q_closed = scorer.coordinates(xs)
    assert q_closed is None
    pre, closed = scorer.postures(xs)
    for k in range(len(xs)):
        _in_space(space, q_pre[k], pre[k])
        assert np.allclose(q_pre[k], space.clip(scorer.q_pre0 + space.scale * xs[k, POSE_DIMS:]))
        assert np.allclose(closed[k], np.clip(pre[k] + motion, lo, hi))
    # the same amplitudes with the space's own closed posture give another closing
    other = stage1_scorer(sah_pen, "chuck", SearchConfig(budget=72, closing="space"), space)
    assert not np.allclose(other.postures(xs)[1], closed)
    ranked = cross_entropy(scorer, np.random.default_rng(1))
    plans = [c for c in ranked if c.plan is not None]
    assert plans
    for c in plans[:10]:  # each finger's target lies on its pre-shape -> closed line
        pre_c, closed_c = scorer.postures(c.x)
        p = np.array([c.plan.preshape[n] for n in names])
        t = np.array([c.plan.closed[n] for n in names])
        assert np.allclose(p, pre_c)
        moving = np.abs(closed_c - pre_c) > 1e-9
        frac = (t - p)[moving] / (closed_c - pre_c)[moving]
        assert np.all(frac >= -1e-9) and np.all(frac <= 1 + 1e-9)
        assert np.allclose(t[~moving], p[~moving])
    sah_pen.reset()


def test_space_origin_grasp_translates_the_space_through_the_grasp_types_preshape(
        sah_pen, spaces):
    """space_origin grasp: same directions, box and steps; the origin moves by the
    pre-shape's part off the space, so amplitude 0 is the grasp type's own pre-shape."""
    space = spaces["pmd:3"]
    hand = sah_pen.hand
    pre0 = np.array([hand.grasps["chuck"].preshape.get(n, 0.0) for n in hand.independent_joints])
    own = stage1_scorer(sah_pen, "chuck", SMALL, space)
    moved = stage1_scorer(sah_pen, "chuck", SearchConfig(budget=72, space_origin="grasp"), space)
    for f in ("directions", "low", "high", "scale"):
        assert np.array_equal(getattr(moved.space, f), getattr(space, f))
    assert moved.space.label == "pmd:3@grasp"
    assert np.allclose((moved.space.origin - space.origin) @ space.directions.T, 0, atol=1e-12)
    x = np.zeros(moved.dims)
    assert np.allclose(moved.postures(x)[0], pre0, atol=1e-9)  # pen cap chuck: inside the box
    assert not np.allclose(own.postures(x)[0], pre0, atol=1e-3)  # the seed's space misses it
    assert np.allclose(moved.coordinates(x)[0], own.coordinates(x)[0])
    with pytest.raises(Exception, match="space_origin"):
        SearchConfig(space_origin="mode")


def test_unknown_closing_is_refused():
    from graspsim.errors import GraspSimError

    with pytest.raises(GraspSimError, match="closing"):
        SearchConfig(posture_space="pmd:3", closing="spaces")


def test_unknown_posture_space_is_refused():
    from graspsim.errors import GraspSimError

    with pytest.raises(GraspSimError, match="--posture-space"):
        SearchConfig(posture_space="synergies:3")


def test_same_seed_same_plan_in_pmd_space_and_no_rule_plan_outside_the_space(spaces):
    from graspsim.sim.library import plan_case

    hand, obj = load_hand("sah"), load_object("pen_cap")
    cfg = SearchConfig(budget=24, population=12, top_k=1, seeds=1, posture_space="pmd:3",
                       stage2_rounds=1)
    a, sa = plan_case(hand, obj, "chuck", cfg, seed=5)
    b, _ = plan_case(hand, obj, "chuck", cfg, seed=5, space=spaces["pmd:3"])
    c, _ = plan_case(hand, obj, "chuck", cfg, seed=6)
    da, db, dc = a.to_dict(), b.to_dict(), c.to_dict()
    for d in (da, db, dc):
        d["search"] = {k: v for k, v in d["search"].items() if not k.endswith("_s")}
    assert da == db and da["search"]["posture_space"] == "pmd:3"
    assert da["preshape"] != dc["preshape"]
    assert sa["verified"] == 1 and a.search["source"] == "search"  # the rule did not compete


def test_restarts_are_independent_searches_merged_turn_by_turn():
    from graspsim.sim.search import _interleave

    a, b = ["a1", "a2", "a3"], ["b1"]
    assert _interleave([a, b]) == ["a1", "b1", "a2", "a3"]
    assert _interleave([]) == []


def test_stage2_verifies_more_candidates_only_while_none_holds():
    """A second round of stage 2 runs when no verified candidate reaches stage2_target."""
    from graspsim.sim.request import trial_in
    from graspsim.sim.search import search_grasp

    def planned(obj, grasp, rounds):
        with World() as world:
            world.add_hand(load_hand("bh3"))
            world.add_object(load_object(obj))
            cfg = SearchConfig(budget=24, population=12, top_k=1, seeds=1, restarts=1,
                               stage2_rounds=rounds)
            _, top, _ = search_grasp(world, grasp, cfg, seed=3,
                                     trial=lambda plan, s: trial_in(world, grasp, plan, seed=s))
        return top

    held = planned("can_66", "cylindrical", 3)  # a wrap that holds at once: one round
    assert max(c.success for c in held[:2]) >= 0.5 and len(held) == 2
    slipping = planned("sphere_25", "chuck", 3)  # the BH3 cannot hold the marble
    assert len(slipping) == 4 and all(c.success == 0 for c in slipping)
    assert all(c.success >= 0 for c in slipping)  # every candidate in top was verified
    assert len(planned("sphere_25", "chuck", 1)) == 2


def test_stage2_tries_each_candidate_on_distinct_jitter_seeds():
    from graspsim.sim.request import trial_in
    from graspsim.sim.search import Candidate, verify

    with World() as world:
        world.add_hand(load_hand("bh3"))
        world.add_object(load_object("can_66"))
        from graspsim.sim.planner import rule_plan

        c = Candidate(None, 0.0, -1.0, (), rule_plan(world.hand, world.object, "cylindrical"),
                      source="rule")
        verify([c], 3, 7, lambda p, s: trial_in(world, "cylindrical", p, seed=s))
    assert [r.seed for r in c.outcomes] == [7000, 7001, 7002]
    assert len({r.lift_displacement for r in c.outcomes}) == 3  # three different jitters
    assert c.success == sum(r.success for r in c.outcomes) / 3


@pytest.mark.parametrize("hand, obj, grasp", [("sah", "can_66", "cylindrical"),
                                              ("bh3", "box_70", "power")])
def test_a_hand_starting_inside_the_object_is_rejected_for_it(hand, obj, grasp):
    """A side or top approach started 3 cm past the rule's palm pose: the open hand is inside
    the object, well above the table, so the reason is the object, and no plan is made."""
    with World() as world:
        world.add_hand(load_hand(hand))
        world.add_object(load_object(obj))
        scorer = stage1_scorer(world, grasp, SearchConfig(cast_back=-0.03))
        (candidate,) = scorer.evaluate(np.zeros((1, scorer.dims)))
    assert candidate.reason == REJECT_START_OBJECT and candidate.plan is None
    assert candidate.score == float("-inf")


def test_the_cross_entropy_steps_find_more_grasps_than_sampling_the_same_budget(sah_pen):
    """The search narrows onto poses the hand can close on: at the same budget (192) its
    batches of 24 yield well over 1.5x the accepted candidates of one batch of 192 drawn
    around the prior (measured 97/40, 111/37, 154/46 for seeds 0-2), and a best score at
    least as high."""
    for seed in (0, 1, 2):
        found = []
        for population in (24, 192):
            cfg = SearchConfig(budget=192, population=population)
            ranked = cross_entropy(stage1_scorer(sah_pen, "chuck", cfg),
                                   np.random.default_rng(seed))
            found.append([c.score for c in ranked if c.reason is None and c.source == "search"])
        stepped, sampled = found
        assert len(stepped) > 1.5 * len(sampled), (seed, len(stepped), len(sampled))
        assert max(stepped) >= max(sampled) - 0.01, seed


def test_searches_side_by_side_return_what_each_returns_alone(sah_pen):
    from graspsim.sim.search import cross_entropies

    streams = np.random.default_rng(7).spawn(3)
    together = cross_entropies(stage1_scorer(sah_pen, "chuck", SMALL), streams)
    alone = [cross_entropy(stage1_scorer(sah_pen, "chuck", SMALL), s)
             for s in np.random.default_rng(7).spawn(3)]
    assert len(together) == 3
    for a, b in zip(together, alone, strict=True):
        assert [c.score for c in a] == [c.score for c in b]
        assert np.array_equal(np.array([c.x for c in a]), np.array([c.x for c in b]))
    assert together[0][0].score != together[1][0].score or not np.array_equal(
        together[0][0].x, together[1][0].x)


def test_each_candidate_keeps_the_epsilon_of_its_own_contacts():
    """The bounds and the settled epsilons are those of the candidate's own contacts: the exact
    hull of the wrenches at its closed posture and palm pose gives its settled epsilon (-1
    without closure), and lies below a bound that was never settled."""
    from scipy.spatial.transform import Rotation

    from graspsim.sim.closure import exact_epsilon

    with World() as world:
        world.add_hand(load_hand("bh3"))
        world.add_object(load_object("box_70"))
        scorer = stage1_scorer(world, "power", SearchConfig(budget=96, population=48))
    ranked = cross_entropy(scorer, np.random.default_rng(0))
    placed = [c for c in ranked if c.reason is None]
    settled = bounded = 0
    for c in placed:
        rot = Rotation.from_quat(c.palm[1]).as_matrix()[None]
        frames = scorer.link_frames(rot, c.palm[0][None], c.posture[None])
        clear, centres = scorer._contacts(frames)
        _, sets = scorer._wrench_sets(clear, centres)
        exact = -1.0 if sets[0] is None else exact_epsilon(sets[0])
        if c.bounded:
            bounded += 1
            assert c.epsilon >= exact - 1e-9
        else:
            settled += exact > 0
            assert c.epsilon == pytest.approx(exact, abs=1e-7)
    assert settled >= 3 and bounded >= 3
