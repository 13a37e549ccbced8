"""The shipped plan library: the issue-12 acceptance case and trial --plan reproducing it."""

import json

from graspsim.cli import main
from graspsim.hands import load_hand
from graspsim.scene import load_object
from graspsim.sim.plan_file import load_plan, plan_path
from graspsim.sim.trial import TrialRunner, run_trial
from graspsim.sim.world import World


def test_sah_pen_cap_chuck_plan_holds_nine_of_ten_seeds():
    """Before issue 12 no SAH chuck held (rule plan: 0/10); the shipped plan holds >= 9/10."""
    hand, obj = load_hand("sah"), load_object("pen_cap")
    record = load_plan(plan_path(hand, "pen_cap", "chuck"), hand)
    plan = record.to_plan(obj.rest_pose)
    with World() as world:
        world.add_hand(hand)
        world.add_object(obj)
        planned = [run_trial(world, "chuck", plan=plan, seed=s) for s in range(10)]
        rule = [run_trial(world, "chuck", seed=s) for s in range(3)]
    assert sum(r.success for r in planned) >= 9, [r.reason for r in planned]
    assert not any(r.success for r in rule)  # the negative control: the rule's pose fails
    assert all(r.lift_displacement < 0.02 for r in planned if r.success)


def test_trial_runner_and_cli_use_the_shipped_plan(tmp_path, capsys):
    hand, obj = load_hand("sah"), load_object("pen_cap")
    with TrialRunner() as runner:
        assert runner.library_plan(hand, obj, "chuck") is not None
        assert runner.run(hand, obj, "chuck", seed=0).success
    with TrialRunner(use_library=False) as runner:
        assert not runner.run(hand, obj, "chuck", seed=0).success
    path = plan_path(hand, "pen_cap", "chuck")
    assert main(["trial", "--plan", str(path), "--seed", "0", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["success"] and out["hand"] == "sah" and out["grasp_type"] == "chuck"
    assert main(["trial", "--plan", str(tmp_path / "none.json")]) == 2
