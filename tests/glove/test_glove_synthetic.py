"""Synthetic subjects: determinism, trial structure, and the shipped recordings' contract."""

import numpy as np
import pytest

from graspsim.assets import data_dir
from graspsim.glove.calibration import Calibration
from graspsim.glove.postures import OBJECTS_BY_TYPE
from graspsim.glove.recording_io import read_recording
from graspsim.glove.synthetic import make_subject, synthesize_trial, write_synthetic_set
from graspsim.types import CYBERGLOVE22_CHANNELS, GRASP_PHASES, GRASP_TYPES


def test_same_seed_same_recording_different_seed_different():
    def trial(seed):
        rng = np.random.default_rng(seed)
        return synthesize_trial(make_subject("s", rng), "chuck", "pen_cap", 1, rng)

    a, b, c = trial(5), trial(5), trial(6)
    assert np.array_equal(a.values, b.values) and a.phases == b.phases
    assert not np.array_equal(a.values[:50], c.values[:50])


def test_trial_structure():
    rng = np.random.default_rng(9)
    rec = synthesize_trial(make_subject("s", rng), "hook", "handle_bar", 2, rng, rate_hz=50)
    assert rec.channels == CYBERGLOVE22_CHANNELS and rec.units == "raw"
    assert rec.values.min() >= 1 and rec.values.max() <= 254
    assert np.all(rec.values == np.rint(rec.values))
    order = [p for i, p in enumerate(rec.phases) if i == 0 or rec.phases[i - 1] != p]
    assert order == list(GRASP_PHASES)
    assert 0.8 <= rec.phases.count("rest") / 50 <= 1.2
    assert 0.8 <= rec.phases.count("hold") / 50 <= 1.2
    assert set(rec.labels) == {"hook"}


def test_write_set_is_deterministic(tmp_path):
    write_synthetic_set(tmp_path / "a", 1, 1, seed=3)
    write_synthetic_set(tmp_path / "b", 1, 1, seed=3)
    files = sorted(p.relative_to(tmp_path / "a") for p in (tmp_path / "a").rglob("*.*"))
    assert len(files) == 5 + 2
    for f in files:
        assert (tmp_path / "a" / f).read_bytes() == (tmp_path / "b" / f).read_bytes()


SHIPPED = data_dir("recordings") / "synthetic"


@pytest.mark.skipif(not SHIPPED.is_dir(), reason="no shipped recordings")
def test_shipped_set_contract():
    subjects = sorted(p for p in SHIPPED.iterdir() if p.is_dir())
    assert len(subjects) >= 8
    total = sum(p.stat().st_size for p in SHIPPED.parent.rglob("*") if p.is_file())
    assert total < 10 * 2**20
    for folder in subjects:
        Calibration.load(folder / "calibration.yaml")
        assert read_recording(folder / "calibration.csv").labels is not None
        for gtype in GRASP_TYPES:
            assert len(list(folder.glob(f"{gtype}_[0-9][0-9].csv"))) >= 10
    rec = read_recording(subjects[0] / "lateral_pinch_03.csv")
    assert rec.meta["subject"] == subjects[0].name and rec.meta["grasp_type"] == "lateral_pinch"
    assert rec.meta["object"] in OBJECTS_BY_TYPE["lateral_pinch"] and rec.meta["trial"] == 3
    assert rec.layout == "cyberglove22" and rec.units == "raw"
    assert set(rec.labels) == {"lateral_pinch"} and set(rec.phases) == set(GRASP_PHASES)
