"""Contract tests over every shipped classifier in classifiers/ on the shipped recordings."""

import json

import numpy as np
import pytest

from graspsim.assets import data_dir, list_names
from graspsim.classify.dataset import load_dataset, read_recording
from graspsim.classify.online import OnlineGraspClassifier
from graspsim.classify.store import load_model
from graspsim.glove.calibration import Calibration
from graspsim.glove.loading import find_calibration
from graspsim.glove.rate import sample_rate
from graspsim.types import GRASP_TYPES

SHIPPED = list_names("classifiers", "manifest.json")
SUBJECT = data_dir("recordings") / "synthetic" / "s03"


def test_default_models_are_shipped():
    assert {"default", "default-mlp"} <= set(SHIPPED)


@pytest.fixture(scope="module")
def subject_data():
    return load_dataset([SUBJECT])


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_model_loads_and_recognises_the_shipped_recordings(name, subject_data):
    if load_model(name).manifest["model_type"] == "mlp":
        pytest.importorskip("torch")
    stored = load_model(name)
    assert stored.classes == tuple(sorted(GRASP_TYPES))
    assert stored.manifest["training_data"]["n_samples"] == 400
    # one subject's 50 trials (seen in training): a broken or shuffled model stays near 20 %
    acc = np.mean(stored.classifier.predict(subject_data.X) == subject_data.y)
    assert acc >= 0.9
    cv = stored.manifest["metrics"]["cv"]
    assert cv["protocol"] == "loso" and cv["accuracy"] > 0.85


def test_default_model_online_over_a_continuous_stream():
    """Ten recordings back to back, fed frame by frame, recognised as they happen."""
    stored = load_model("default")
    files = sorted(SUBJECT.glob("*_0[12].csv"))
    recs = [read_recording(f) for f in files]
    cal = Calibration.load(find_calibration(files[0]))
    online = OnlineGraspClassifier.from_model(stored, sample_rate(recs[0]), recs[0].channels, cal)
    got = []
    for rec in recs:
        for v in rec.values:
            p = online.push(v)
            if p is not None:
                got.append(p.label)
    truth = [r.meta["grasp_type"] for r in recs]
    assert len(got) == len(truth)
    assert np.mean(np.array(got) == np.array(truth)) >= 0.8


@pytest.mark.parametrize("name", SHIPPED)
def test_shipped_models_are_trained_on_the_current_recordings(name, shipped_data):
    path = data_dir("classifiers") / name / "manifest.json"
    manifest = json.loads(path.read_text())
    assert manifest["training_data"]["sha256"] == shipped_data.sha256(), (
        "recordings/ changed since this model was trained: run sh classifiers/retrain.sh")


def test_raw_uncalibrated_model_gets_stream_thresholds_from_its_data(tmp_path, capsys):
    """Without calibration the velocity thresholds are in raw counts, set by the trainer."""
    from graspsim.cli import main

    spec = tmp_path / "raw.json"
    spec.write_text('{"calibrate": false}')
    rec_dir = data_dir("recordings") / "synthetic"
    out = tmp_path / "raw"
    assert main(["classify", "train", "--data", str(rec_dir / "s01"), str(rec_dir / "s02"),
                 "--features", str(spec), "--model", "gmm", "-o", str(out), "--cv", "none"]) == 0
    stored = load_model(out)
    assert stored.spec.calibrate is False and stored.spec.quiet_speed > 1.0
    capsys.readouterr()
    assert main(["classify", "predict", "--model", str(out), "--stream", "--json",
                 str(rec_dir / "s04" / "hook_03.csv")]) == 0
    preds = json.loads(capsys.readouterr().out)
    assert [p["label"] for p in preds] == ["hook"]
