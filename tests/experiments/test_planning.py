"""Planning in experiments: plan once per case, keep plans in the folder, replay every row."""

import json
import os
import shlex
import signal

import pytest
from experiment_helpers import start_held, wait_held

from graspsim.cli import main
from graspsim.errors import SpecError
from graspsim.experiments.report import write_report
from graspsim.experiments.runner import run_experiment
from graspsim.experiments.spec import load_experiment
from graspsim.experiments.store import read_results

TINY = {"budget": 8, "population": 8, "top_k": 1, "seeds": 1}


def test_search_plans_each_case_once_and_every_row_uses_it(spec_file, tmp_path):
    spec = load_experiment(spec_file(plan="search", search=TINY,
                                     sweep={"friction_scale": [0.5, 1.0]}))
    out = tmp_path / "r"
    summary = run_experiment(spec, out, quiet=True)
    assert summary.planned == 1 and summary.plan_failed == 0 and summary.ran == 4
    assert "1 cases planned" in summary.text()
    plans = sorted((out / "_plans").glob("*.json"))
    assert [p.name for p in plans] == ["bh3__can_66__cylindrical.json"]
    rows = read_results(out)
    assert set(rows["plan_source"]) == {"search"}
    assert set(rows["plan_file"]) == {str(plans[0])} and rows["plan_id"].nunique() == 1
    again = run_experiment(spec, out, quiet=True)
    assert again.planned == 0 and again.ran == 0
    report = write_report(out, tmp_path / "rep")
    text = (tmp_path / "rep" / "report.md").read_text()
    assert "## Plans" in text and "search plans" in text
    assert report.name == "tiny"


def test_library_plus_search_searches_only_where_no_shipped_plan_exists(spec_file, tmp_path):
    spec = load_experiment(spec_file(hands=["sah"], objects=["pen_cap", "box_70"],
                                     grasp_types=["chuck"], seeds=1, plan="library+search",
                                     search=TINY))
    from graspsim.hands import load_hand
    from graspsim.sim.plan_file import plan_path

    shipped = {o: plan_path(load_hand("sah"), o, "chuck").exists() for o in ("pen_cap", "box_70")}
    assert shipped == {"pen_cap": True, "box_70": False}
    out = tmp_path / "r"
    summary = run_experiment(spec, out, quiet=True)
    assert summary.planned == sum(not v for v in shipped.values())
    rows = read_results(out).set_index("object")
    for obj, has in shipped.items():
        assert rows.loc[obj, "plan_source"] == ("library" if has else "search")


def test_rows_of_every_plan_source_replay_with_their_command(spec_file, tmp_path, capsys):
    """Issue 20 item 4: same verdict and lift displacement from each row's one command."""
    checked = 0
    for source in ("rule", "library", "search"):
        spec = load_experiment(spec_file(name=f"e_{source.replace('+', '_')}", plan=source,
                                         search=TINY, seeds=1,
                                         sweep={"friction_scale": [0.3, 1.0]},
                                         trial={"accel": 19.62}))
        out = tmp_path / source
        run_experiment(spec, out, quiet=True)
        for _, row in read_results(out).iterrows():
            words = shlex.split(row["replay"])
            assert words[:2] == ["graspsim", "trial"] and "--set" in words
            assert main([*words[1:], "--json"]) == 0
            got = json.loads(capsys.readouterr().out)
            assert got["success"] == row["success"], (source, row["replay"])
            assert (got["reason"] or "") == row["reason"]
            assert abs(got["lift_displacement"] * 1000 - row["lift_displacement_mm"]) < 1e-9
            assert got["plan_id"] == row["plan_id"]
            checked += 1
    assert checked == 6


def test_a_failing_row_command_is_in_the_report(spec_file, tmp_path):
    spec = load_experiment(spec_file(seeds=1, sweep={"friction_scale": [0.05]}))
    out = tmp_path / "r"
    run_experiment(spec, out, quiet=True)
    row = read_results(out).iloc[0]
    assert not row["success"]
    write_report(out, tmp_path / "rep")
    text = (tmp_path / "rep" / "report.md").read_text()
    assert "## Replaying failing trials" in text and row["replay"] in text


@pytest.mark.parametrize("plan, message", [("default", "now called 'rule'"),
                                           ("glove", "unknown plan source")])
def test_spec_plan_vocabulary(spec_file, plan, message):
    with pytest.raises(SpecError, match=message):
        load_experiment(spec_file(plan=plan))


def test_spec_search_block_is_checked(spec_file):
    with pytest.raises(SpecError, match="search.budget"):
        load_experiment(spec_file(plan="search", search={"budget": 0}))
    with pytest.raises(SpecError, match="search.speed"):
        load_experiment(spec_file(plan="search", search={"speed": 1}))
    a = load_experiment(spec_file(plan="search", search={"budget": 8}))
    b = load_experiment(spec_file(plan="search", search={"budget": 16}))
    assert a.hash != b.hash and a.search_config().budget == 8


def test_planning_resumes_after_kill_without_replanning_finished_cases(spec_file, tmp_path):
    path = spec_file(objects=["can_66", "bottle_60", "box_70"], grasp_types=["power"],
                     seeds=1, plan="search", search={**TINY, "budget": 16})
    out = tmp_path / "r"
    # one worker, held as it starts its second case: exactly one case is planned when killed
    proc = start_held(path, out, after=1, where="graspsim.experiments.planning:PlanChunk.run")
    plans = out / "_plans"
    try:
        wait_held(proc)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
    kept = {p.name: p.stat().st_mtime_ns for p in plans.glob("*.json")}
    assert len(kept) == 1
    summary = run_experiment(load_experiment(path), out, quiet=True)
    assert summary.planned == 3 - len(kept)
    assert {p.name: p.stat().st_mtime_ns for p in plans.glob("*.json") if p.name in kept} == kept
    assert len(list(plans.glob("*.json"))) == 3 and summary.stored == 3


def test_a_spec_over_the_size_limit_asks_for_yes(spec_file, tmp_path, capsys):
    from graspsim.experiments.spec import trial_count

    path = spec_file(seeds=100_000, sweep={"accel": [1.0, 2.0]})
    assert trial_count(load_experiment(path)) == 200_000
    assert main(["experiment", "run", str(path), "-o", str(tmp_path / "r"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "200,000 trials" in err and "--yes" in err and err.count("\n") == 1
    assert not (tmp_path / "r").exists() or not list((tmp_path / "r").glob("part-*"))


def test_experiment_show_counts_a_huge_spec_without_listing_it(spec_file, capsys):
    path = spec_file(seeds=100_000, sweep={"accel": [1.0, 2.0, 3.0], "hold_time": [0.1, 0.2]})
    assert main(["experiment", "show", str(path)]) == 0
    out = capsys.readouterr().out
    assert "600,000 trials" in out and "--yes" in out


@pytest.mark.parametrize("block, where", [
    ({"trial": {"lift_speed": 0}}, "trial.lift_speed"),
    ({"trial": {"check_every": 0}}, "trial.check_every"),
    ({"trial": {"hold_time": 1e9}}, "trial.hold_time"),
    ({"sweep": {"accel": [float("inf"), 1e308]}}, "sweep.accel[0]"),
    ({"sweep": {"friction_scale": [0.0]}}, "sweep.friction_scale[0]")])
def test_a_spec_value_outside_its_declared_range_is_refused(spec_file, block, where):
    with pytest.raises(SpecError) as err:
        load_experiment(spec_file(**block))
    assert err.value.field == where and "expected" in str(err.value)


def test_a_trial_without_force_closure_stores_no_epsilon(spec_file, tmp_path):
    """Issue 22: epsilon was -1.0 (the quality code's sentinel) where there is none (a bh3
    hook holds the bar on two fingers' inner links, no force closure)."""
    spec = load_experiment(spec_file(seeds=2, plan="library", objects=["handle_bar"],
                                     grasp_types=["hook"]))
    run_experiment(spec, tmp_path / "r", quiet=True)
    rows = read_results(tmp_path / "r")
    open_grasps = rows[rows["force_closure"] == False]  # noqa: E712 - contacts, no closure
    assert len(open_grasps) >= 1
    assert open_grasps["epsilon"].isna().all()
    assert not (rows["epsilon"] == -1.0).any()
