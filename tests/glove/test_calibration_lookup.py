"""Which calibration a raw recording is read with: the one given, else the nearest found
beside the file or up to two folders up (a subject's folder above its sessions)."""

import shutil

import numpy as np
import pytest

from graspsim.assets import data_dir
from graspsim.errors import RecordingError
from graspsim.glove.calibration import Calibration
from graspsim.glove.loading import load_recording_with_calibration

S01 = data_dir("recordings") / "synthetic" / "s01"


def _take(folder):
    folder.mkdir(parents=True, exist_ok=True)
    return shutil.copy(S01 / "chuck_01.csv", folder / "take.csv")


def test_a_subjects_calibration_two_folders_up_is_found_three_is_not(tmp_path):
    shutil.copy(S01 / "calibration.yaml", tmp_path / "calibration.yaml")
    take = _take(tmp_path / "day1" / "glove")  # tmp/day1/glove/take.csv: calibration two up
    rec, cal = load_recording_with_calibration(take)
    assert rec.units == "raw" and cal is not None
    assert np.array_equal(cal.gain, Calibration.load(S01 / "calibration.yaml").gain)
    deeper = _take(tmp_path / "day1" / "glove" / "left")
    with pytest.raises(RecordingError, match="no calibration.yaml beside it or up to two"):
        load_recording_with_calibration(deeper)


def test_the_calibration_given_wins_over_the_one_beside_the_file(tmp_path):
    take = _take(tmp_path / "s")
    shutil.copy(S01 / "calibration.yaml", tmp_path / "s" / "calibration.yaml")
    beside = Calibration.load(tmp_path / "s" / "calibration.yaml")
    mine = tmp_path / "mine.yaml"
    Calibration(beside.channels, beside.gain * 1.5, beside.offset, beside.coupling).save(mine)
    _, cal = load_recording_with_calibration(take, calibration_path=mine)
    assert np.allclose(cal.gain, beside.gain * 1.5)
    with pytest.raises(RecordingError, match="missing.yaml"):
        load_recording_with_calibration(take, calibration_path=tmp_path / "missing.yaml")
