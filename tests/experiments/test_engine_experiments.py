"""Experiments over physics engines: the spec's engine field, keys, rows and the agreement."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from graspsim.errors import SpecError
from graspsim.experiments.agreement import engine_agreement, verdict
from graspsim.experiments.spec import TrialKey, expand, load_experiment
from graspsim.seeds import trial_seed


def test_a_spec_without_engine_keeps_its_keys_and_hash(spec_file):
    spec = load_experiment(spec_file())
    assert spec.engines == ("pybullet",) and not spec.engine_column
    assert "engine" not in spec.to_dict()
    assert json.loads(expand(spec)[0].id) == ["bh3", "can_66", "cylindrical", 0, []]


@pytest.mark.parametrize("fields", [{"engine": ["pybullet", "mujoco"]},
                                    {"sweep": {"engine": ["pybullet", "mujoco"]}}])
def test_engine_list_runs_every_key_in_each_engine_with_the_same_seed(spec_file, fields):
    spec = load_experiment(spec_file(**fields))
    keys = expand(spec)
    assert len(keys) == 2 * 2 and spec.engine_column
    assert {k.engine for k in keys} == {"pybullet", "mujoco"}
    assert len({k.id for k in keys}) == 4
    by = {}
    for k in keys:
        by.setdefault(k.seed_index, set()).add(trial_seed(k))
    assert all(len(seeds) == 1 for seeds in by.values())  # one seed per trial, every engine
    assert spec.sweep == {}


@pytest.mark.parametrize("value,match", [("physx", "unknown physics engine"),
                                         ([], "expected an engine name"),
                                         (["mujoco", "mujoco"], "listed twice")])
def test_bad_engines_name_the_field(spec_file, value, match):
    with pytest.raises(SpecError, match=match) as err:
        load_experiment(spec_file(engine=value))
    assert "engine" in str(err.value)


def _row(key: TrialKey, success: bool, reason: str = "") -> dict:
    return {"key": key.id, "hand": key.hand, "object": key.object,
            "grasp_type": key.grasp_type, "status": "ok", "success": success,
            "reason": reason or None}


def test_agreement_pairs_the_same_trial_across_engines():
    rows = []
    outcomes = [  # (hand, seed, pybullet, mujoco)
        ("bh3", 0, "held", "held"), ("bh3", 1, "held", "slipped_in_lift"),
        ("bh3", 2, "slipped_in_lift", "no_contact"),
        ("sah", 0, "no_contact", "no_contact"), ("sah", 1, "held", "held"),
        ("sah", 2, "lost_under_+x", "held")]
    for hand, seed, a, b in outcomes:
        for engine, v in (("pybullet", a), ("mujoco", b)):
            key = TrialKey(hand, "can_66", "cylindrical", seed, (), engine)
            rows.append(_row(key, v == "held", "" if v == "held" else v))
    rows.append(_row(TrialKey("sah", "can_66", "cylindrical", 9, (), "mujoco"), True))  # alone
    a = engine_agreement(pd.DataFrame(rows))
    assert a.engines == ("pybullet", "mujoco")
    assert a.trials == 6 and a.agree == 3 and a.success_agree == 4
    assert a.confusion[("held", "slipped_in_lift")] == 1
    assert a.confusion[("lost_under_+x", "held")] == 1
    assert a.successes["pybullet"] == {"bh3": (2, 3), "sah": (1, 3)}
    assert a.successes["mujoco"] == {"bh3": (1, 3), "sah": (2, 3)}
    assert a.rankings == {"pybullet": ["bh3", "sah"], "mujoco": ["sah", "bh3"]}
    assert not a.same_ranking
    assert a.cases == [("bh3", "can_66", "cylindrical", 2, 3), ("sah", "can_66", "cylindrical",
                                                                 1, 3)]


def test_agreement_needs_two_engines():
    rows = [_row(TrialKey("bh3", "can_66", "cylindrical", 0), True)]
    assert engine_agreement(pd.DataFrame(rows)) is None
    assert verdict(False, "no_contact") == "no_contact" and verdict(True, None) == "held"


def test_an_experiment_on_two_engines_stores_and_reports_both(spec_file, tmp_path):
    pytest.importorskip("mujoco")
    from graspsim.experiments.report import write_report
    from graspsim.experiments.runner import run_experiment
    from graspsim.experiments.store import read_results

    spec = load_experiment(spec_file(seeds=1, plan="library", engine=["pybullet", "mujoco"]))
    run_experiment(spec, tmp_path / "res", jobs=1, quiet=True)
    frame = read_results(tmp_path / "res")
    assert sorted(frame["engine"]) == ["mujoco", "pybullet"]
    assert len(set(frame["seed"])) == 1  # the same trial in both engines
    assert frame.loc[frame["engine"] == "mujoco", "replay"].str.contains("--engine mujoco").all()
    report = write_report(tmp_path / "res", tmp_path / "rep")
    titles = [s.title for s in report.sections]
    assert "Engines: pybullet vs mujoco" in titles
