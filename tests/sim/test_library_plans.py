"""The shipped plan library: the issue-12 acceptance case and trial --plan reproducing it."""

import json

from graspsim.cli import main
from graspsim.hands import load_hand
from graspsim.scene import load_object
from graspsim.sim.plan_file import load_plan, plan_path
from graspsim.sim.request import TrialRequest, TrialRunner, trial_in
from graspsim.sim.world import World


def _outcome(r):
    return r.success, r.reason, r.lift_displacement, r.lift_rotation


def test_sah_pen_cap_chuck_plan_holds_nine_of_ten_seeds():
    """Before issue 12 no SAH chuck held (rule plan: 0/10); the shipped plan holds 10/10.

    The figure is deterministic (same seeds, same results: checked below in a second world,
    seeds in another order, after a rule trial; also the same with PYTHONHASHSEED, BLAS
    thread counts and one CPU, measured), so it is asserted exactly: 9/10 would pass the
    acceptance figure but means the grip or the plan changed (a finger's grip force not
    shared between its contact points gives 9/10).
    """
    hand, obj = load_hand("sah"), load_object("pen_cap")
    record = load_plan(plan_path(hand, "pen_cap", "chuck"), hand)
    plan = record.to_plan(obj.rest_pose)
    with World() as world:
        world.add_hand(hand)
        world.add_object(obj)
        planned = [trial_in(world, "chuck", plan, seed=s) for s in range(10)]
        rule = [trial_in(world, "chuck", "rule", seed=s) for s in range(3)]
    with World() as world:  # a fresh world, another order, after another plan's trial
        world.add_hand(hand)
        world.add_object(obj)
        trial_in(world, "chuck", "rule", seed=5)
        again = {s: trial_in(world, "chuck", plan, seed=s) for s in (7, 3, 0)}
    assert {s: _outcome(r) for s, r in again.items()} == {s: _outcome(planned[s]) for s in again}
    assert sum(r.success for r in planned) == 10, [r.reason for r in planned]
    assert not any(r.success for r in rule)  # the negative control: the rule's pose fails
    assert max(r.lift_displacement for r in planned) < 0.01  # measured 6.4 mm at worst


def test_trial_runner_and_cli_use_the_shipped_plan(tmp_path, capsys):
    hand = load_hand("sah")
    with TrialRunner() as runner:
        library = runner.run(TrialRequest("sah", "pen_cap", "chuck", 0, plan="library"))
        assert library.success and library.plan_source == "library"
        rule = runner.run(TrialRequest("sah", "pen_cap", "chuck", 0, plan="rule"))
        assert not rule.success and rule.plan_source == "rule"
    path = plan_path(hand, "pen_cap", "chuck")
    assert main(["trial", "--plan", str(path), "--seed", "0", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["success"] and out["hand"] == "sah" and out["grasp_type"] == "chuck"
    assert main(["trial", "--plan", str(tmp_path / "none.json")]) == 2
