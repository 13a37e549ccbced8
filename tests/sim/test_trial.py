"""Trial protocol: grasps that hold, negative controls, determinism, result serialisation, CLI."""

import dataclasses
import json

import numpy as np
import pytest

from graspsim.cli import main
from graspsim.hands import load_hand
from graspsim.scene import load_object
from graspsim.sim.planner import plan_grasp
from graspsim.sim.results import FAILURE_REASONS, TrialResult
from graspsim.sim.trial import TrialConfig, run_trial
from graspsim.sim.world import World

#: (hand, grasp type, object) triples that must hold in physics: three grasp types per hand
#: (each held for seeds 0-9 when tuned, except bh3/hook/bag_handle 9 of 10)
HOLDING = [
    ("sah", "hook", "handle_bar"),
    ("sah", "power", "can_66"),
    ("sah", "power", "box_70"),
    ("sah", "power", "ball_80"),
    ("sah", "power", "bottle_60"),
    ("sah", "cylindrical", "can_66"),
    ("sah", "cylindrical", "bottle_60"),
    ("sah", "lateral_pinch", "card"),
    ("bh3", "hook", "bag_handle"),
    ("bh3", "power", "bottle_60"),
    ("bh3", "power", "ball_80"),
    ("bh3", "power", "box_70"),
    ("bh3", "cylindrical", "can_66"),
    ("human", "hook", "handle_bar"),
    ("human", "power", "can_66"),
    ("human", "power", "box_70"),
    ("human", "power", "ball_80"),
    ("human", "power", "bottle_60"),  # seeds 0-9: 7/10
    ("human", "cylindrical", "can_66"),
    ("human", "cylindrical", "bottle_60"),
    ("human", "lateral_pinch", "card"),
]


@pytest.fixture(scope="module")
def bh3_can():
    with World() as world:
        world.add_hand(load_hand("bh3"))
        world.add_object(load_object("can_66"))
        yield world


@pytest.mark.parametrize("hand, grasp, obj", HOLDING)
def test_matching_grasp_holds(hand, grasp, obj):
    with World() as world:
        world.add_hand(load_hand(hand))
        world.add_object(load_object(obj))
        result = run_trial(world, grasp, seed=0)
    assert result.success, (result.reason, result.detail)
    assert result.reason is None
    assert result.lift_displacement < 0.02 and result.lift_rotation < 15.0
    assert sum(result.contacts_per_link.values()) >= 2
    assert result.quality is not None and result.quality.n_contacts >= 2
    assert result.phases["hold"].steps == 120 and result.steps > 250
    if grasp == "hook":  # lift-and-hold only
        assert result.directions == {} and "disturbance" not in result.phases
    else:
        assert set(result.directions) == {"+x", "-x", "+y", "-y", "+z", "-z"}
        assert all(d.held and d.displacement < 0.02 and d.rotation < 15.0
                   for d in result.directions.values())
        assert result.phases["disturbance"].steps == 6 * 48


def test_a_weaker_push_moves_the_object_less():
    with World() as world:
        world.add_hand(load_hand("bh3"))
        world.add_object(load_object("can_66"))
        strong = run_trial(world, "cylindrical", seed=3)
        weak = run_trial(world, "cylindrical", seed=3, config=TrialConfig(accel=0.5))
    assert strong.success and weak.success
    push = [d.displacement for d in strong.directions.values()]
    assert sum(d.displacement for d in weak.directions.values()) < sum(push)


def test_hook_without_fingers_curling_slips():
    with World() as world:
        world.add_hand(load_hand("sah"))
        world.add_object(load_object("handle_bar"))
        plan = plan_grasp(world, "hook")
        result = run_trial(world, "hook", plan=dataclasses.replace(plan, closed=plan.preshape),
                           seed=0)
    assert not result.success and result.reason == "slipped_in_lift"


def test_zero_friction_slips_in_lift():
    with World() as world:
        world.add_hand(load_hand("bh3"))
        world.add_object(load_object("can_66"), friction=(0.0, 0.0, 0.0))
        result = run_trial(world, "cylindrical", seed=0)
    assert not result.success and result.reason == "slipped_in_lift"
    assert "disturbance" not in result.phases


def test_open_fingers_make_no_contact(bh3_can):
    plan = plan_grasp(bh3_can, "cylindrical")
    plan = dataclasses.replace(plan, closed=plan.preshape)
    result = run_trial(bh3_can, "cylindrical", plan=plan, seed=0)
    assert not result.success and result.reason == "no_contact"
    assert result.contacts_per_link == {} and "lift" not in result.phases


def test_weak_motors_fail(bh3_can):
    result = run_trial(bh3_can, "cylindrical", seed=0, config=TrialConfig(effort_scale=0.02))
    assert not result.success and result.reason in FAILURE_REASONS


def test_same_seed_same_result_across_reuse_and_worlds(bh3_can):
    first = run_trial(bh3_can, "cylindrical", seed=7)
    run_trial(bh3_can, "power", seed=1)  # something else in between
    again = run_trial(bh3_can, "cylindrical", seed=7)
    assert first == again
    with World() as fresh:
        fresh.add_hand(load_hand("bh3"))
        fresh.add_object(load_object("can_66"))
        assert run_trial(fresh, "cylindrical", seed=7) == first
    other = run_trial(bh3_can, "cylindrical", rng=np.random.default_rng(8), seed=8)
    assert other.lift_displacement != first.lift_displacement


def test_result_round_trips_through_json(bh3_can):
    result = run_trial(bh3_can, "cylindrical", seed=2, config=TrialConfig(accel=0.5))
    data = json.loads(result.to_json())
    assert data["accel"] == 0.5 and data["seed"] == 2 and data["steps"] == result.steps
    assert TrialResult.from_dict(data) == result


def test_cli_trial_json_and_errors(capsys):
    assert main(["trial", "--hand", "bh3", "--object", "can_66", "--grasp", "cylindrical",
                 "--seed", "1", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["success"] is True and data["hand"] == "bh3" and data["seed"] == 1
    for args in (["--hand", "nohand", "--object", "can_66", "--grasp", "power"],
                 ["--hand", "bh3", "--object", "noobject", "--grasp", "power"],
                 ["--hand", "bh3", "--object", "can_66", "--grasp", "fist"]):
        assert main(["trial", *args]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "unknown" in err
