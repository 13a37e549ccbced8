"""Stage-1 grasp search: determinism, collision rejection, auto-grasp contacts, posture bases."""

import numpy as np
import pytest

from graspsim.hands import load_hand
from graspsim.scene import load_object
from graspsim.sim.bullet import pybullet
from graspsim.sim.search import (
    POSE_DIMS,
    KinematicScorer,
    SearchConfig,
    cross_entropy,
    posture_basis,
)
from graspsim.sim.world import World

SMALL = SearchConfig(budget=72, population=24)


@pytest.fixture(scope="module")
def sah_pen():
    with World() as world:
        world.add_hand(load_hand("sah"))
        world.add_object(load_object("pen_cap"))
        yield world


def test_same_seed_same_candidates_other_seed_others(sah_pen):
    runs = []
    for seed in (3, 3, 4):
        scorer = KinematicScorer(sah_pen, "chuck", SMALL)
        ranked = cross_entropy(scorer, np.random.default_rng(seed))
        runs.append(([c.x for c in ranked], [c.score for c in ranked]))
        assert scorer.evaluations == SMALL.budget
    assert np.array_equal(np.array(runs[0][0]), np.array(runs[1][0]))
    assert runs[0][1] == runs[1][1]
    assert not np.array_equal(np.array(runs[0][0]), np.array(runs[2][0]))


def test_best_candidate_is_collision_free_open_and_touches_when_closed(sah_pen):
    scorer = KinematicScorer(sah_pen, "chuck", SMALL)
    ranked = cross_entropy(scorer, np.random.default_rng(0))
    best = next(c for c in ranked if c.plan)
    assert best.score == max(c.score for c in ranked) and len(best.touching) >= 1
    w, plan = sah_pen, best.plan
    w.teleport_hand(plan.palm_position, plan.palm_orientation)
    w.set_joint_positions(plan.preshape)
    cid = w.client
    assert not pybullet.getClosestPoints(w.hand_id, w.object_id, 0.0, physicsClientId=cid)
    assert not pybullet.getClosestPoints(w.hand_id, w.table_id, 0.0, physicsClientId=cid)
    # re-evaluating leaves the touching fingers within contact distance of the surface
    scorer.evaluate(best.x)
    pts = pybullet.getClosestPoints(w.hand_id, w.object_id, SMALL.contact_distance,
                                    physicsClientId=cid)
    touched = {w._link_name[p[3]] for p in pts}
    for finger in best.touching:
        links = {w.hand.joint(j).child for j in w.hand.fingers[
            [f.name for f in w.hand.fingers].index(finger)].joints}
        assert touched & links, finger
    w.reset()


def test_a_hand_placed_in_collision_is_rejected(sah_pen):
    """With the cast starting at the rule's palm pose pushed 5 cm further in (through the cap
    and into the table) the pre-shaped hand starts in collision: rejected (-10, no plan)."""
    scorer = KinematicScorer(sah_pen, "chuck", SMALL)
    scorer.cfg = SearchConfig(cast_back=-0.05)
    rejected = scorer.evaluate(np.zeros(scorer.dims))
    assert rejected.plan is None and rejected.score == -10.0
    # the collision test itself: the open hand around the cap's centre touches it, not the
    # table; lifted 30 cm it touches nothing
    com = sah_pen.object_com()
    sah_pen.set_joint_positions(scorer.pre0)
    scorer._place(com, scorer.prior.palm_orientation)
    assert scorer._touches(table=False)
    scorer._place(com + [0, 0, 0.3], scorer.prior.palm_orientation)
    assert not scorer._touches()
    sah_pen.reset()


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


def test_same_seed_same_plan_through_both_stages():
    from graspsim.sim.library import plan_case

    hand, obj = load_hand("sah"), load_object("pen_cap")
    cfg = SearchConfig(budget=24, population=12, top_k=1, seeds=1)
    a, _ = plan_case(hand, obj, "chuck", cfg, seed=5)
    b, _ = plan_case(hand, obj, "chuck", cfg, seed=5)
    da, db = a.to_dict(), b.to_dict()
    for d in (da, db):
        d["search"] = {k: v for k, v in d["search"].items() if not k.endswith("_s")}
    assert da == db


@pytest.fixture(scope="module")
def spaces():
    from graspsim.mapping.posture_space import (
        default_grasp_recordings,
        eigen_space,
        joint_space,
        posture_space,
    )

    sah = load_hand("sah")
    return {"pmd:3": posture_space(sah, "pmd:3"), "joints": joint_space(sah),
            "eigen:3": eigen_space(sah, 3, default_grasp_recordings()[::40])}


@pytest.mark.parametrize("label", ["pmd:3", "eigen:3", "joints"])
def test_the_search_tries_only_postures_of_the_chosen_space(sah_pen, spaces, label):
    space = spaces[label]
    scorer = KinematicScorer(sah_pen, "chuck", SMALL, space)
    assert scorer.dims == POSE_DIMS + space.dim
    ranked = cross_entropy(scorer, np.random.default_rng(1))
    names = sah_pen.hand.independent_joints
    planned = 0
    for c in ranked:
        q_pre, q_closed = scorer.coordinates(c.x)
        pre, closed = scorer.postures(c.x)
        for q, h in ((q_pre, pre), (q_closed, closed)):
            assert np.all(q >= space.low - 1e-12) and np.all(q <= space.high + 1e-12)
            assert np.array_equal(h, space.posture(q))
            # off the span only where a joint sits at its limit
            off = np.abs(h - (space.origin + q @ space.directions)) > 1e-9
            at_limit = (np.isclose(h, space.joint_lower) | np.isclose(h, space.joint_upper))
            assert not np.any(off & ~at_limit)
        if c.plan is not None:  # the plan's pre-shape is the candidate's
            planned += 1
            assert np.allclose([c.plan.preshape[n] for n in names], pre)
    assert planned > 0
    sah_pen.reset()


def test_unknown_posture_space_is_refused():
    from graspsim.errors import GraspSimError

    with pytest.raises(GraspSimError, match="--posture-space"):
        SearchConfig(posture_space="synergies:3")


def test_same_seed_same_plan_in_pmd_space_and_no_rule_plan_outside_the_space(spaces):
    from graspsim.sim.library import plan_case

    hand, obj = load_hand("sah"), load_object("pen_cap")
    cfg = SearchConfig(budget=24, population=12, top_k=1, seeds=1, posture_space="pmd:3")
    a, sa = plan_case(hand, obj, "chuck", cfg, seed=5)
    b, _ = plan_case(hand, obj, "chuck", cfg, seed=5, space=spaces["pmd:3"])
    c, _ = plan_case(hand, obj, "chuck", cfg, seed=6)
    da, db, dc = a.to_dict(), b.to_dict(), c.to_dict()
    for d in (da, db, dc):
        d["search"] = {k: v for k, v in d["search"].items() if not k.endswith("_s")}
    assert da == db and da["search"]["posture_space"] == "pmd:3"
    assert da["preshape"] != dc["preshape"]
    assert sa["verified"] == 1 and a.search["source"] == "search"  # the rule did not compete
