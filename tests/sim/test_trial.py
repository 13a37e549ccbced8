"""Trial protocol: grasps that hold, negative controls, determinism, result serialisation, CLI."""

import dataclasses
import json

import pytest

from graspsim.cli import main
from graspsim.hands import load_hand
from graspsim.scene import load_object
from graspsim.sim.planner import plan_grasp
from graspsim.sim.request import trial_in
from graspsim.sim.results import FAILURE_REASONS, TrialResult
from graspsim.sim.trial import TrialConfig
from graspsim.sim.world import World

#: (hand, grasp type, object) triples that must hold in physics at seed 0 (each held for seeds
#: 0-9 when tuned), with every part of the result contract checked. The other cases the hands
#: were tuned for run in the golden demo (tests/test_demo.py); HOLD_RATES below run ten seeds.
HOLDING = [
    ("sah", "power", "can_66"),
    ("sah", "power", "bottle_60"),
    ("sah", "lateral_pinch", "card"),
    ("bh3", "power", "bottle_60"),
    ("human", "hook", "handle_bar"),
    ("human", "power", "can_66"),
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
        result = trial_in(world, grasp, "rule", seed=0)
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


#: (hand, grasp type, object, seeds of 0-9 that held when measured, floor): a case whose rate
#: falls below its floor has regressed; one flaky seed more than measured is tolerated
HOLD_RATES = [
    ("bh3", "cylindrical", "can_66", 10, 9),
    ("sah", "cylindrical", "can_66", 10, 9),
    # seeds 0, 2, 4, 6 slip 21-25 mm (marginal: 9/10 before issue 12 gave the fingertip pads
    # torsional friction, which changes how the handle slides along the hook)
    ("bh3", "hook", "bag_handle", 6, 5),
    ("human", "power", "bottle_60", 7, 6),  # seeds 2, 3, 8 tip the tall bottle over
]


def _outcomes(hand, obj, grasp, seeds=range(10), friction=None, open_fingers=False,
              **config):
    """Results of one case over several seeds in one world."""
    with World() as world:
        world.add_hand(load_hand(hand))
        world.add_object(load_object(obj), friction=friction)
        plan = "rule"
        if open_fingers:
            plan = plan_grasp(world, grasp)
            plan = dataclasses.replace(plan, closed=plan.preshape)
        return [trial_in(world, grasp, plan, seed=s, config=TrialConfig(**config))
                for s in seeds]


@pytest.mark.parametrize("hand, grasp, obj, measured, floor", HOLD_RATES)
def test_hold_rate_over_ten_seeds(hand, grasp, obj, measured, floor):
    results = _outcomes(hand, obj, grasp)
    held = [r for r in results if r.success]
    assert len(held) >= floor, [r.reason for r in results]
    for r in held:
        assert r.lift_displacement < 0.02 and r.lift_rotation < 15.0
        assert grasp == "hook" or all(d.held for d in r.directions.values())
    for r in results:
        assert r.success == (r.reason is None)


def test_zero_friction_always_slips_in_lift():
    results = _outcomes("bh3", "can_66", "cylindrical", friction=(0.0, 0.0, 0.0))
    assert [r.reason for r in results] == ["slipped_in_lift"] * 10
    assert all("disturbance" not in r.phases and r.lift_displacement > 0.2 for r in results)


def test_open_fingers_never_touch():
    results = _outcomes("bh3", "can_66", "cylindrical", open_fingers=True)
    assert [r.reason for r in results] == ["no_contact"] * 10
    assert all(r.contacts_per_link == {} and "lift" not in r.phases for r in results)


def test_an_object_sliding_a_few_centimetres_in_contact_has_slipped():
    """A can at 20 % of its friction slides ~8 cm down the SAH's fingers in the lift, barely
    turning: the displacement limit alone decides (seeds 0-9: all slide; with a 20 cm limit
    those that still touch, four of the ten, pass the lift and go on to the disturbances)."""
    low = (0.16, 0.002, 0.0001)
    slid = _outcomes("sah", "can_66", "cylindrical", friction=low)
    loose = _outcomes("sah", "can_66", "cylindrical", friction=low, max_displacement=0.2)
    sliding = [i for i, r in enumerate(slid)
               if 0.02 < r.lift_displacement < 0.2 and r.lift_rotation < 15.0]
    assert len(sliding) == 10, [(r.reason, r.lift_displacement) for r in slid]
    assert all(r.reason == "slipped_in_lift" for r in slid)
    passed_lift = [i for i in sliding if loose[i].reason != "slipped_in_lift"]
    assert len(passed_lift) >= 3, [r.reason for r in loose]
    for i in passed_lift:  # the same motion, under a 20 cm limit, counts as held in the lift
        assert "disturbance" in loose[i].phases


def test_a_weaker_push_moves_the_object_less():
    with World() as world:
        world.add_hand(load_hand("bh3"))
        world.add_object(load_object("can_66"))
        # 60 m/s^2 (six g): at 9.81 the push moves the firmly held can no more than the
        # sub-millimetre settling every direction shares
        strong = trial_in(world, "cylindrical", "rule", seed=3, config=TrialConfig(accel=60.0))
        weak = trial_in(world, "cylindrical", "rule", seed=3, config=TrialConfig(accel=0.5))
    assert strong.success and weak.success
    push = [d.displacement for d in strong.directions.values()]
    assert sum(d.displacement for d in weak.directions.values()) < sum(push)


def test_weak_motors_fail(bh3_can):
    result = trial_in(bh3_can, "cylindrical", "rule", seed=0, config=TrialConfig(effort_scale=0.02))
    assert not result.success and result.reason in FAILURE_REASONS


def test_effort_scale_limits_every_motor_command_of_the_trial(bh3_can):
    """From the pre-shape to the last push, no motor is allowed more than scale x its limit."""
    full = trial_in(bh3_can, "cylindrical", "rule", seed=0)  # sends the hand's own limits
    limit = bh3_can.joint_forces.copy()
    seen = []
    bh3_can.on_step = lambda world: seen.append(world.joint_forces.max() / limit.max())
    try:
        weak = trial_in(bh3_can, "cylindrical", "rule", seed=0,
                        config=TrialConfig(effort_scale=0.2))
    finally:
        bh3_can.on_step = None
    assert full.success and len(seen) >= 20  # once per batch of steps
    assert max(seen) == pytest.approx(0.2)
    assert sum(weak.normal_force_per_link.values()) < 0.5 * sum(
        full.normal_force_per_link.values())


def test_same_seed_same_result_across_reuse_and_worlds(bh3_can):
    first = trial_in(bh3_can, "cylindrical", "rule", seed=7)
    trial_in(bh3_can, "power", "rule", seed=1)  # something else in between
    again = trial_in(bh3_can, "cylindrical", "rule", seed=7)
    assert first == again
    with World() as fresh:
        fresh.add_hand(load_hand("bh3"))
        fresh.add_object(load_object("can_66"))
        assert trial_in(fresh, "cylindrical", "rule", seed=7) == first
    other = trial_in(bh3_can, "cylindrical", "rule", seed=8)
    assert other.lift_displacement != first.lift_displacement


def test_result_round_trips_through_json(bh3_can):
    result = trial_in(bh3_can, "cylindrical", "rule", seed=2, config=TrialConfig(accel=0.5))
    data = json.loads(result.to_json())
    assert data["accel"] == 0.5 and data["seed"] == 2 and data["steps"] == result.steps
    assert TrialResult.from_dict(data) == result


def test_cli_trial_json_and_errors(capsys):
    assert main(["trial", "--hand", "bh3", "--object", "can_66", "--grasp", "cylindrical",
                 "--seed", "1", "--plan", "rule", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["success"] is True and data["hand"] == "bh3" and data["seed"] == 1
    for args in (["--hand", "nohand", "--object", "can_66", "--grasp", "power"],
                 ["--hand", "bh3", "--object", "noobject", "--grasp", "power"],
                 ["--hand", "bh3", "--object", "can_66", "--grasp", "fist"]):
        assert main(["trial", *args]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "unknown" in err
