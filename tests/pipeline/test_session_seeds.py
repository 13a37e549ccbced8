"""A session's trial seeds: a hand's results never depend on the other hands or recordings."""

import csv

import pytest

from graspsim.assets import data_dir
from graspsim.classify.store import load_model
from graspsim.cli import main
from graspsim.pipeline import Session, SessionConfig
from graspsim.pipeline.session import recording_key
from graspsim.pipeline.sources import replay_source
from graspsim.seeds import session_trial_seed

RECORDINGS = data_dir("recordings") / "demo"


def _bh3_results(hands, files, seed=0):
    with Session(SessionConfig(hands=hands, seed=seed), load_model("default")) as session:
        for f in files:
            session.run_source(replay_source(f))
        return [o.result for e in session.events for o in e.outcomes if o.hand == "bh3"]


def test_a_hands_trials_do_not_change_when_other_hands_or_recordings_join():
    one = RECORDINGS / "demo01" / "cylindrical_01.csv"
    other = RECORDINGS / "demo02" / "power_01.csv"
    alone = _bh3_results(("bh3",), [one])
    crowded = _bh3_results(("human", "bh3", "sah"), [other, one])
    assert len(alone) == 1 and len(crowded) == 2
    assert crowded[1] == alone[0]  # equal results (wall times take no part in equality)
    assert alone[0].seed == session_trial_seed(0, "demo01/cylindrical_01.csv", 0, "bh3")
    assert _bh3_results(("bh3",), [one], seed=1)[0].seed != alone[0].seed


def test_recording_key_is_folder_and_file():
    assert recording_key("/x/y/recordings/demo/demo01/hook_01.csv") == "demo01/hook_01.csv"
    assert recording_key("") == ""


@pytest.mark.parametrize("seed", [7])
def test_demo_writes_the_seed_it_used(tmp_path, seed):
    args = ["demo", "--out", str(tmp_path), "--quiet", "--no-rrd", "--per-type", "1",
            "--hands", "bh3", "--seed", str(seed)]
    assert main(args) == 0
    with open(tmp_path / "results.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 5
    for row in rows:
        expected = session_trial_seed(seed, recording_key(row["source"]), 0, "bh3")
        assert int(row["seed"]) == expected
