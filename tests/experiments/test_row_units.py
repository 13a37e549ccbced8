"""A stored row says what its trial did, in the units its columns name.

Each row's replay command, run through ``graspsim trial --json``, gives the trial again: its
``_mm`` columns are that trial's displacements (metres) times 1000, its ``_deg`` columns its
rotations (degrees), ``epsilon`` is only there with force closure.
"""

import json
import math
import shlex

import pytest

from graspsim.cli import main
from graspsim.experiments.runner import run_experiment
from graspsim.experiments.spec import expand, load_experiment
from graspsim.experiments.store import DIRECTION_COLUMNS, read_results, result_row
from graspsim.hands import load_hand
from graspsim.seeds import trial_seed
from graspsim.sim.results import Quality, TrialResult


def test_a_rows_columns_are_its_replayed_trial_in_the_named_units(spec_file, tmp_path, capsys):
    spec = load_experiment(spec_file(seeds=2))
    run_experiment(spec, tmp_path / "r", quiet=True)
    frame = read_results(tmp_path / "r")
    assert len(frame) == 2
    for row in frame.to_dict("records"):
        argv = shlex.split(row["replay"])
        assert argv[:2] == ["graspsim", "trial"]
        capsys.readouterr()
        assert main([*argv[1:], "--json"]) == 0
        trial = json.loads(capsys.readouterr().out)
        assert row["success"] == trial["success"] and row["seed"] == trial["seed"]
        assert row["lift_displacement_mm"] == pytest.approx(1000 * trial["lift_displacement"])
        assert row["lift_rotation_deg"] == pytest.approx(trial["lift_rotation"])
        assert 0 < row["lift_displacement_mm"] < 20  # held: under the 2 cm limit, in mm
        for direction, col in DIRECTION_COLUMNS.items():
            d = trial["directions"][direction]
            assert row[f"{col}_displacement_mm"] == pytest.approx(1000 * d["displacement"])
            assert row[f"{col}_rotation_deg"] == pytest.approx(d["rotation"])
            assert bool(row[f"{col}_held"]) == d["held"]
        q = trial["quality"]
        assert q["force_closure"] and row["epsilon"] == pytest.approx(q["epsilon"])
        assert row["total_normal_force_n"] == pytest.approx(
            sum(trial["normal_force_per_link"].values()))


def test_a_grasp_without_force_closure_stores_no_epsilon(spec_file):
    spec = load_experiment(spec_file(seeds=1))
    key = expand(spec)[0]
    hand = load_hand("bh3")
    result = TrialResult(
        hand="bh3", object="can_66", grasp_type="cylindrical", seed=trial_seed(key),
        success=False, reason="slipped_in_lift", lift_displacement=0.031, lift_rotation=4.0,
        directions={}, contacts_per_link={}, normal_force_per_link={"palm": 2.5},
        quality=Quality(epsilon=0.0, volume=0.01, force_closure=False, n_contacts=2),
        phases={}, accel=9.81)
    row = result_row(key, trial_seed(key), {"experiment": spec.name, "spec_hash": spec.hash},
                     result, hand, 0.1, 0.002)
    assert row["epsilon"] is None and row["force_closure"] is False
    assert row["contact_points"] == 2 and row["gws_volume"] == pytest.approx(0.01)
    assert row["lift_displacement_mm"] == pytest.approx(31.0)
    assert all(row[f"{c}_displacement_mm"] is None for c in DIRECTION_COLUMNS.values())
    assert not math.isnan(row["total_normal_force_n"])
