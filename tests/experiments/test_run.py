"""Running experiments: same results whatever else runs and however many workers; the store."""

import copy
import json
import os

import pandas as pd
import pytest
from experiment_helpers import stable

from graspsim.cli import main
from graspsim.errors import GraspSimError
from graspsim.experiments import executors
from graspsim.experiments.executors import DIED, make_chunks
from graspsim.experiments.runner import run_experiment
from graspsim.experiments.spec import TrialKey, expand, load_experiment
from graspsim.experiments.store import read_results, schema


def test_hand_results_do_not_depend_on_other_hands_workers_or_chunking(spec_file, tmp_path):
    alone = load_experiment(spec_file(name="alone"))
    both = load_experiment(spec_file(name="both", hands=["sah", "bh3"]))
    run_experiment(alone, tmp_path / "a", jobs=1, quiet=True)
    run_experiment(both, tmp_path / "b1", jobs=1, quiet=True)
    run_experiment(both, tmp_path / "b2", jobs=2, chunk_size=1, quiet=True)
    a, b1, b2 = (read_results(tmp_path / n) for n in ("a", "b1", "b2"))
    assert len(a) == 2 and len(b1) == len(b2) == 4
    assert (a["status"] == "ok").all() and a["steps"].gt(0).all()
    pd.testing.assert_frame_equal(stable(b1), stable(b2))
    pd.testing.assert_frame_equal(stable(a), stable(b1[b1["hand"] == "bh3"]))
    # two seeds are two different trials
    assert a["seed"].nunique() == 2 and a["lift_displacement_mm"].nunique() == 2


def test_store_is_plain_parquet_with_the_documented_schema(spec_file, tmp_path):
    spec = load_experiment(spec_file(seeds=1, sweep={"accel": [4.9, 9.81]}))
    summary = run_experiment(spec, tmp_path / "r", quiet=True)
    assert (summary.total, summary.ran, summary.failed) == (2, 2, 0)
    frame = pd.read_parquet(tmp_path / "r")  # the folder itself, as a user would read it
    assert list(frame.columns) == schema(("accel",)).names
    assert sorted(frame["param_accel"]) == sorted(frame["accel_m_s2"]) == [4.9, 9.81]
    row = frame.iloc[0]
    assert row["graspsim_version"] and row["spec_hash"] == spec.hash
    assert row["sim_time_s"] == pytest.approx(row["steps"] / 240.0)
    fingers = json.loads(row["contacts_per_finger"])
    assert sum(fingers.values()) >= row["contact_points"] > 0
    assert row["total_normal_force_n"] > 0


def test_rerun_skips_stored_keys_and_another_spec_needs_force(spec_file, tmp_path):
    out = tmp_path / "r"
    first = run_experiment(load_experiment(spec_file(seeds=1)), out, quiet=True)
    parts = sorted(p.name for p in out.glob("part-*.parquet"))
    other = load_experiment(spec_file(seeds=2, trial={"accel": 5.0}))  # not a grown spec
    with pytest.raises(GraspSimError, match="another experiment.*--force"):
        run_experiment(other, out, quiet=True)
    again = run_experiment(load_experiment(spec_file(seeds=1)), out, quiet=True)
    assert (first.ran, again.ran, again.skipped) == (1, 0, 1)
    assert sorted(p.name for p in out.glob("part-*.parquet")) == parts
    replaced = run_experiment(other, out, force=True, quiet=True)
    assert replaced.ran == 2 and len(read_results(out)) == 2


def test_one_writer_per_folder(spec_file, tmp_path):
    out = tmp_path / "r"
    out.mkdir()
    (out / ".lock").write_text(f"{os.getppid()} {os.uname().nodename}")  # a live process
    with pytest.raises(GraspSimError, match="another run"):
        run_experiment(load_experiment(spec_file(seeds=1)), out, quiet=True)
    (out / "notes.txt").write_text("mine")
    (out / ".lock").unlink()
    with pytest.raises(GraspSimError, match="not empty"):
        run_experiment(load_experiment(spec_file(seeds=1)), out, quiet=True)
    assert (out / "notes.txt").read_text() == "mine"


def test_raising_and_dying_trials_become_failed_rows(spec_file, tmp_path, monkeypatch):
    import graspsim.sim.trial as trial

    original = trial.run_trial

    def flaky(world, grasp_type, plan, *, seed=None, **kw):
        if seed == bad_seeds["raise"]:
            raise RuntimeError("solver exploded")
        if seed == bad_seeds["die"]:
            os._exit(3)  # the worker process dies
        return original(world, grasp_type, plan, seed=seed, **kw)

    spec = load_experiment(spec_file(seeds=4))
    keys = expand(spec)
    from graspsim.seeds import trial_seed

    bad_seeds = {"raise": trial_seed(keys[1]), "die": trial_seed(keys[2])}
    import graspsim.sim.request as request

    monkeypatch.setattr(request, "run_trial", flaky)  # forked workers inherit it
    summary = run_experiment(spec, tmp_path / "r", jobs=2, chunk_size=4, quiet=True)
    rows = read_results(tmp_path / "r").set_index("seed_index")
    assert summary.ran == 4 and summary.failed == 2
    assert rows.loc[1, "status"] == "failed" and "solver exploded" in rows.loc[1, "error"]
    assert rows.loc[2, "status"] == "failed" and rows.loc[2, "error"] == DIED
    assert list(rows.loc[[0, 3], "status"]) == ["ok", "ok"]


def test_hand_without_the_grasp_type_gives_not_supported(spec_file):
    from graspsim.hands import load_hand

    hand = copy.copy(load_hand("bh3"))
    hand.grasps = {k: v for k, v in hand.grasps.items() if k != "hook"}
    key = TrialKey("bh3", "handle_bar", "hook", 0)
    from graspsim.sim.request import TrialRunner

    runner = TrialRunner()
    runner.adopt(hand)
    row = executors.run_key(runner, _chunk("bh3", "handle_bar", key), key)
    assert (row["status"], row["reason"], row["success"]) == ("not_supported", "not_supported",
                                                              False)


def test_chunks_keep_one_pair_each(spec_file):
    spec = load_experiment(spec_file(hands=["bh3", "sah"], seeds=5))
    chunks = make_chunks(spec, expand(spec), size=2)
    assert [len(c.keys) for c in chunks] == [2, 2, 1, 2, 2, 1]
    assert all(len({(k.hand, k.object) for k in c.keys}) == 1 for c in chunks)


def test_cli_run_json_and_errors(spec_file, tmp_path, capsys):
    path = spec_file(seeds=1)
    assert main(["experiment", "run", str(path), "-o", str(tmp_path / "r"), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["ran"] == 1 and out["total"] == 1
    with pytest.raises(SystemExit) as refused:  # argparse refuses it before anything runs
        main(["experiment", "run", str(path), "-o", str(tmp_path / "r2"), "--jobs", "0"])
    assert refused.value.code == 2 and "--jobs" in capsys.readouterr().err
    assert not (tmp_path / "r2").exists()


def test_experiment_reports_not_supported_for_a_hand_without_the_type(spec_file, tmp_path):
    import yaml

    from graspsim.assets import data_dir

    folder = tmp_path / "gripper"
    folder.mkdir()
    data = yaml.safe_load((data_dir("models") / "bh3" / "hand.yaml").read_text())
    data["name"] = "gripper"
    data["grasps"].pop("hook")
    (folder / "hand.yaml").write_text(yaml.safe_dump(data, sort_keys=False))
    spec = load_experiment(spec_file(hands=[str(folder)], objects=["handle_bar"],
                                     grasp_types=["hook"], seeds=2))
    assert list(spec.hands) == ["gripper"]
    summary = run_experiment(spec, tmp_path / "r", quiet=True)
    rows = read_results(tmp_path / "r")
    assert summary.ran == 2 and set(rows["status"]) == {"not_supported"}
    assert rows["steps"].isna().all()  # nothing was simulated


def _chunk(hand, obj, key, plan="rule"):
    return executors.Chunk(hand, obj, (key,), (), (("experiment", "e"), ("spec_hash", "h")),
                           plan)


def test_friction_scale_reaches_the_object_and_is_undone():
    from graspsim.sim.request import TrialRunner

    rows = {}
    with TrialRunner() as runner:
        for scale in (0.05, 1.0):
            key = TrialKey("bh3", "can_66", "cylindrical", 0, (("friction_scale", scale),))
            rows[scale] = executors.run_key(runner, _chunk("bh3", "can_66", key), key)
            world = runner._worlds[next(iter(runner._worlds))]
            assert world.object_friction == runner.object("can_66").friction
    assert rows[1.0]["status"] == rows[0.05]["status"] == "ok"
    assert rows[1.0]["success"] and not rows[0.05]["success"]  # a can as slippery as ice
    assert "--set friction_scale=0.05" in rows[0.05]["replay"]


def test_library_plan_source_takes_the_shipped_plan_and_rule_the_rule():
    """sah pen_cap chuck: the shipped plan holds where the rule plan does not (issue 12)."""
    from graspsim.sim.request import TrialRunner

    key = TrialKey("sah", "pen_cap", "chuck", 0)
    with TrialRunner() as runner:
        rows = {p: executors.run_key(runner, _chunk("sah", "pen_cap", key, p), key)
                for p in ("rule", "library")}
    assert rows["library"]["status"] == rows["rule"]["status"] == "ok"
    assert rows["library"]["success"] and not rows["rule"]["success"], rows
    assert rows["library"]["plan_source"] == "library" and rows["rule"]["plan_source"] == "rule"
    assert rows["library"]["plan_file"].endswith("pen_cap__chuck.json")


def test_spec_plan_reaches_every_chunk(spec_file):
    spec = load_experiment(spec_file(plan="library"))
    chunks = make_chunks(spec, expand(spec), size=2)
    assert {c.plan for c in chunks} == {"library"}
    assert {c.plan for c in chunks[0].split()} == {"library"}
