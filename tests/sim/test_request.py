"""The trial request door: one parameter table, plan sources, world overrides, replay."""

import dataclasses
import json
import shlex

import pytest

from graspsim.cli import main
from graspsim.errors import GraspSimError, SpecError
from graspsim.sim.parameters import PARAMETERS, parse_assignment
from graspsim.sim.plan_file import load_plan, plan_path, record_from_plan, save_plan
from graspsim.sim.request import (
    PlanBook,
    TrialRequest,
    TrialRunner,
    WorldOverrides,
    case_seed,
    choose_plan,
)
from graspsim.sim.search import SearchConfig
from graspsim.sim.trial import TrialConfig

TINY = SearchConfig(budget=8, population=8, top_k=1, seeds=1)


def test_every_numeric_trial_field_is_declared_once_with_unit_and_range():
    numeric = {f.name for f in dataclasses.fields(TrialConfig) if f.type in ("float", "int")}
    trial = {n for n, p in PARAMETERS.items() if p.target == "trial"}
    assert numeric == trial
    world = {n for n, p in PARAMETERS.items() if p.target == "world"}
    assert world == {f.name for f in dataclasses.fields(WorldOverrides)}
    for name, p in PARAMETERS.items():
        default = getattr(TrialConfig() if p.target == "trial" else WorldOverrides(), name)
        assert p.low <= default <= p.high and p.unit, name


@pytest.mark.parametrize("name, value", [("lift_speed", 0.0), ("check_every", 0),
                                          ("hold_time", 1e9), ("accel", float("inf")),
                                          ("accel", 1e308), ("settle_steps", 2.5),
                                          ("friction_scale", 0.0), ("friction_scale", -1.0)])
def test_a_value_outside_its_range_is_refused_everywhere(name, value):
    with pytest.raises(GraspSimError, match=name):
        TrialRequest.with_values("bh3", "can_66", "power", 0, {name: value})
    with pytest.raises(GraspSimError, match=name):
        parse_assignment(f"{name}={value}")


def test_in_range_values_reach_the_config_and_the_world():
    request = TrialRequest.with_values("bh3", "can_66", "power", 0,
                                       {"accel": 4.9, "friction_scale": 0.5, "check_every": 4})
    assert request.config.accel == 4.9 and request.config.check_every == 4
    assert isinstance(request.config.check_every, int)
    assert request.world.friction_scale == 0.5
    assert request.values == {"accel": 4.9, "check_every": 4, "friction_scale": 0.5}


def test_set_names_an_unknown_parameter_and_a_bad_assignment():
    with pytest.raises(GraspSimError, match="unknown parameter 'gravity'"):
        parse_assignment("gravity=1")
    with pytest.raises(GraspSimError, match="NAME=VALUE"):
        parse_assignment("accel")
    with pytest.raises(GraspSimError, match="not a number"):
        parse_assignment("accel=fast")


def test_friction_override_is_applied_for_the_trial_only():
    with TrialRunner() as runner:
        request = TrialRequest.with_values("bh3", "can_66", "cylindrical", 0,
                                           {"friction_scale": 0.05}, plan="rule")
        world = runner.world(request)
        seen = []
        result = runner.run(request, observer=lambda w: seen.append(w.object_friction[0]))
        nominal = runner.object("can_66").friction
        assert world.object_friction == nominal
        assert seen and all(abs(f - 0.05 * nominal[0]) < 1e-9 for f in seen)
        assert not result.success  # as slippery as ice
        assert runner.run(dataclasses.replace(request, world=WorldOverrides())).success


def test_each_source_resolves_to_its_own_plan(tmp_path):
    with TrialRunner() as runner:
        base = TrialRequest("sah", "pen_cap", "chuck", 0)
        library = runner.resolve(base)
        rule = runner.resolve(dataclasses.replace(base, plan="rule"))
        assert library.source == "library" and library.path.endswith("pen_cap__chuck.json")
        assert rule.source == "rule" and rule.plan_id != library.plan_id
        # no shipped plan for this case: library falls back to the rule
        fallback = runner.resolve(TrialRequest("sah", "box_70", "chuck", 0))
        assert fallback.source == "rule"
        path = tmp_path / "p.json"
        save_plan(load_plan(library.path), path)
        from_file = runner.resolve(dataclasses.replace(base, plan=str(path)))
        assert from_file.source == "file"
        assert from_file.plan.palm_position == pytest.approx(library.plan.palm_position)
        assert from_file.plan.closed == library.plan.closed


def test_glove_postures_change_the_rule_plan_and_glove_needs_them():
    with TrialRunner() as runner:
        hand = runner.hand("bh3")
        closed = {j: 0.5 * v for j, v in hand.grasps["cylindrical"].closed.items()}
        plain = runner.resolve(TrialRequest("bh3", "can_66", "cylindrical", 0, plan="rule"))
        mapped = runner.resolve(TrialRequest("bh3", "can_66", "cylindrical", 0, plan="rule",
                                             preshape=hand.grasps["cylindrical"].preshape,
                                             closed=closed))
        assert mapped.plan.closed == pytest.approx(closed) and plain.plan_id != mapped.plan_id
    with pytest.raises(GraspSimError, match="glove"):
        TrialRequest("bh3", "can_66", "cylindrical", 0, plan="glove")


def test_a_plan_file_of_another_object_or_type_is_refused(tmp_path):
    with TrialRunner() as runner:
        record = load_plan(plan_path(runner.hand("sah"), "pen_cap", "chuck"))
        path = save_plan(record, tmp_path / "p.json")
        for obj, grasp, field in (("sphere_25", "chuck", "object"),
                                  ("pen_cap", "lateral_pinch", "grasp_type")):
            request = TrialRequest("sah", obj, grasp, 0, plan=str(path))
            with pytest.raises(SpecError, match=field):
                runner.resolve(request)
    with pytest.raises(GraspSimError, match="neither a plan source"):
        TrialRunner().resolve(TrialRequest("sah", "pen_cap", "chuck", 0, plan="searched"))


def test_a_searched_plan_is_kept_in_the_book_folder_and_reused(tmp_path):
    book = PlanBook(tmp_path / "plans")
    request = TrialRequest("bh3", "can_66", "cylindrical", 0, plan="search", search=TINY)
    with TrialRunner(book=book) as runner:
        first = runner.resolve(request)
    path = tmp_path / "plans" / "bh3__can_66__cylindrical.json"
    assert first.source == "search" and first.path == str(path) and path.exists()
    data = json.loads(path.read_text())
    assert data["search"]["seed"] == case_seed("bh3", "can_66", "cylindrical")
    assert data["search"]["evaluations"] == TINY.budget * TINY.restarts
    stamp = path.stat().st_mtime_ns
    reader = PlanBook(tmp_path / "plans", search=False)  # a new process: reads, never searches
    with TrialRunner(book=reader) as runner:
        again = runner.resolve(dataclasses.replace(request, seed=5))
    assert again.plan_id == first.plan_id and path.stat().st_mtime_ns == stamp
    with TrialRunner(book=PlanBook(tmp_path / "none", search=False)) as runner:
        with pytest.raises(GraspSimError, match="plan the case first"):
            runner.resolve(request)


def test_same_case_same_search_seed_same_plan():
    def searched():
        with TrialRunner() as runner:
            return runner.resolve(TrialRequest("bh3", "can_66", "cylindrical", 0,
                                               plan="search", search=TINY))

    assert searched().plan_id == searched().plan_id


def test_the_replay_command_reruns_the_request_exactly(tmp_path, capsys):
    with TrialRunner() as runner:
        world = runner.world(TrialRequest("bh3", "can_66", "cylindrical", 0))
        plan = runner.resolve(TrialRequest("bh3", "can_66", "cylindrical", 0, plan="rule")).plan
        record = record_from_plan(plan, "bh3", "can_66", "cylindrical",
                                  world.object.rest_pose, stage1_score=0.0, epsilon=0.0,
                                  touching=(), success=0.0, seeds=0)
        path = save_plan(record, tmp_path / "rule.json")
        for source in ("rule", "library", str(path)):
            request = TrialRequest.with_values("bh3", "can_66", "cylindrical", 11,
                                               {"friction_scale": 0.4, "accel": 19.62},
                                               plan=source)
            expected = runner.run(request)
            words = shlex.split(request.replay_command())
            assert words[:2] == ["graspsim", "trial"]
            assert main([*words[1:], "--json"]) == 0
            got = json.loads(capsys.readouterr().out)
            assert got["success"] == expected.success and got["reason"] == expected.reason
            assert got["lift_displacement"] == expected.lift_displacement
            assert got["plan_id"] == expected.plan_id and got["accel"] == 19.62


def test_trial_cli_plan_sources_and_set(capsys):
    args = ["trial", "--hand", "sah", "--object", "pen_cap", "--grasp", "chuck", "--json"]
    assert main([*args, "--plan", "rule"]) == 0
    rule = json.loads(capsys.readouterr().out)
    assert main(args) == 0
    library = json.loads(capsys.readouterr().out)
    assert (rule["plan_source"], library["plan_source"]) == ("rule", "library")
    assert library["success"] and not rule["success"]
    assert main([*args, "--set", "lift_speed=0"]) == 2
    assert "lift_speed" in capsys.readouterr().err
    assert main(["trial", "--parameters"]) == 0
    table = capsys.readouterr().out
    assert all(name in table for name in PARAMETERS) and "m/s²" in table


def test_choose_plan_refuses_a_type_the_hand_lacks():
    with TrialRunner() as runner:
        request = TrialRequest("bh3", "can_66", "hook", 0)
        world = runner.world(request)
        grasps = dict(world.hand.grasps)
        del grasps["hook"]
        world.hand = dataclasses.replace(world.hand, grasps=grasps)
        with pytest.raises(GraspSimError, match="unknown grasp type of hand bh3"):
            choose_plan(request, world)


def test_a_plan_posture_outside_the_joint_limits_is_refused(tmp_path):
    with TrialRunner() as runner:
        hand = runner.hand("sah")
        record = load_plan(plan_path(hand, "pen_cap", "chuck"))
        name = next(iter(record.closed))
        bad = dataclasses.replace(record, closed={**record.closed, name: 50.0})
        path = save_plan(bad, tmp_path / "bad.json")
        with pytest.raises(SpecError, match=f"closed.{name}.*outside the joint's limits"):
            load_plan(path, hand)
        ok = dataclasses.replace(record, closed={**record.closed,
                                                 name: hand.joint(name).upper})
        assert load_plan(save_plan(ok, tmp_path / "ok.json"), hand).closed[name] == ok.closed[name]


def test_trial_plan_of_a_binary_file_or_a_folder_is_one_line(tmp_path, capsys):
    binary = tmp_path / "bin.json"
    binary.write_bytes(bytes(range(128, 256)) * 3)
    for plan in (binary, tmp_path):
        assert main(["trial", "--plan", str(plan)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and str(plan) in err and "Traceback" not in err
