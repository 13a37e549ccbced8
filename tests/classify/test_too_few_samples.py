"""Too few recordings of a class for a GMM (or a fold without a class): one line, exit 2."""

from __future__ import annotations

import shutil

from graspsim.assets import data_dir
from graspsim.cli import main

S01 = data_dir("recordings") / "synthetic" / "s01"


def _set(tmp_path, per_class: dict[str, int]):
    folder = tmp_path / "data"
    folder.mkdir()
    for g, n in per_class.items():
        for k in range(1, n + 1):
            shutil.copy(S01 / f"{g}_{k:02d}.csv", folder)
    shutil.copy(S01 / "calibration.yaml", folder)
    return folder


def test_eval_with_too_many_folds_is_one_line(tmp_path, capsys):
    data = _set(tmp_path, {"chuck": 2, "hook": 2, "power": 2})
    code = main(["classify", "eval", "--model", str(data_dir("classifiers") / "default"),
                 "--data", str(data), "--protocol", "kfold", "--folds", "2"])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1 and "Traceback" not in err
    assert "kfold split 1: class 'chuck' has 1 sample(s)" in err and "fewer folds" in err


def test_train_gmm_on_one_recording_of_a_class_is_one_line(tmp_path, capsys):
    data = _set(tmp_path, {"chuck": 1, "hook": 3})
    code = main(["classify", "train", "--data", str(data), "--model", "gmm", "--cv", "none",
                 "-o", str(tmp_path / "m")])
    err = capsys.readouterr().err
    assert code == 2 and err.count("\n") == 1
    assert "class 'chuck' has 1 sample(s)" in err
    assert not (tmp_path / "m" / "manifest.json").exists()
