"""Still and already-closed files: steady/whole segmentation, --on-unsegmented, a rest class."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest

from graspsim.classify.dataset import load_dataset, segmentation_counts
from graspsim.classify.features import FeatureSpec, feature_vector
from graspsim.classify.segmentation import steady_segment, whole_segment
from graspsim.cli import main
from graspsim.errors import RecordingError, SpecError
from graspsim.glove.thirdparty import absolute_feature_spec, write_thirdparty_set
from graspsim.types import is_non_grasp

RATE = 100.0


@pytest.fixture(scope="module")
def tp_set(tmp_path_factory):
    """A small third-party-style set: 6 classes (incl. rest) x 3 subjects x 5 files."""
    root = tmp_path_factory.mktemp("thirdparty")
    tp = write_thirdparty_set(root, np.random.default_rng(7), n_subjects=3,
                              per_class_per_subject=5)
    # these tests are about the velocity segmenter's policies: the absolute velocity spec
    absolute = root / "absolute.json"
    absolute.write_text(json.dumps(absolute_feature_spec()))
    return replace(tp, feature_spec=absolute)


def _spec(tp) -> FeatureSpec:
    return FeatureSpec.from_dict(json.loads(tp.feature_spec.read_text()))


def test_steady_segment_finds_the_still_window_and_ignores_a_dropout():
    rng = np.random.default_rng(0)
    n = 300
    t = np.arange(n)
    values = np.column_stack([np.sin(t / 7.0), np.cos(t / 5.0)]) * 50.0
    values[180:250] = [10.0, 20.0]  # 0.7 s still, in the middle of motion
    values += rng.normal(0, 0.2, values.shape)
    values[200, 0] = 0.0  # a single-sample dropout inside the still part
    seg = steady_segment(values, RATE, FeatureSpec(steady_s=0.5))
    assert seg.window_frames == 50
    assert 180 <= seg.hold_start and seg.key < 250
    assert seg.rest_start == seg.rest_end  # no rest posture
    x = feature_vector(values, seg, FeatureSpec(steady_s=0.5, reference="absolute",
                                                reduce="window_mean", window_s=0.5))
    assert np.allclose(x, [10.0, 20.0], atol=1.5)


def test_whole_segment_is_every_frame():
    values = np.arange(40.0).reshape(20, 2)
    seg = whole_segment(values)
    assert (seg.hold_start, seg.key, seg.window_frames) == (0, 19, 20)
    x = feature_vector(values, seg, FeatureSpec(reference="absolute", reduce="window_mean",
                                                segmentation="whole"))
    assert np.allclose(x, values.mean(axis=0))


def test_a_rest_reference_needs_a_rest_window():
    values = np.ones((20, 2))
    with pytest.raises(RecordingError, match="reference: absolute"):
        feature_vector(values, whole_segment(values), FeatureSpec())


def test_spec_modes_validated():
    assert FeatureSpec(segmentation="steady").segmentation == "steady"
    with pytest.raises(SpecError, match="segmentation"):
        FeatureSpec(segmentation="stillness")
    for bad in (0, -1, float("nan"), True):
        with pytest.raises(SpecError, match="steady_s"):
            FeatureSpec(steady_s=bad)


def test_policy_error_names_the_file(tp_set):
    with pytest.raises(RecordingError, match=r"(rest|/).*\.txt: no grasp found"):
        load_dataset([tp_set.root], _spec(tp_set), column_map=tp_set.column_map)


def test_policies_skip_and_steady_report_each_file(tp_set):
    spec = _spec(tp_set)
    unseg = {k for k, v in tp_set.kinds.items() if v in ("still", "mid_grasp")}
    skip = load_dataset([tp_set.root], spec, column_map=tp_set.column_map,
                        on_unsegmented="skip")
    steady = load_dataset([tp_set.root], spec, column_map=tp_set.column_map,
                          on_unsegmented="steady")
    n = len(tp_set.kinds)
    skipped = {n_.source.split("data/")[-1] for n_ in skip.notes if n_.action == "skipped"}
    assert skipped == unseg  # exactly the still and mid-grasp files, every one of them
    assert len(skip.y) == n - len(unseg) and "rest" not in set(skip.y)
    assert len(steady.y) == n
    assert segmentation_counts(steady.notes) == {"steady": len(unseg),
                                                 "velocity": n - len(unseg)}
    # the steady features of a still file are its rest posture: far from any grasp posture
    rest = steady.X[steady.y == "rest"]
    power = steady.X[steady.y == "power"]
    assert np.linalg.norm(rest.mean(0) - power.mean(0)) > 5 * rest.std(0).mean()


def test_steady_with_rest_reference_is_refused(tp_set):
    spec = FeatureSpec.from_dict({**json.loads(tp_set.feature_spec.read_text()),
                                  "reference": "rest"})
    with pytest.raises(SpecError, match="reference"):
        load_dataset([tp_set.root], spec, column_map=tp_set.column_map,
                     on_unsegmented="steady")


def test_cli_eval_kfold_reaches_95_percent(tp_set, capsys):
    args = ["classify", "eval", "--model-type", "gmm", "--protocol", "kfold", "--data",
            str(tp_set.root), "--column-map", str(tp_set.column_map), "--features",
            str(tp_set.feature_spec)]
    assert main(args) == 2  # default policy: stop at the first still file, one line
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "no grasp found" in err
    assert main(args + ["--on-unsegmented", "steady", "--json"]) == 0
    out, err = capsys.readouterr()
    res = json.loads(out)  # stdout: JSON only; the per-file report goes to stderr
    n_unseg = sum(v in ("still", "mid_grasp") for v in tp_set.kinds.values())
    assert err.count("steady: ") == n_unseg and "segmentation: " in err
    assert res["accuracy"] >= 0.95
    assert res["per_class"]["rest"]["recall"] >= 0.9  # 14 of 15 at this seed
    assert res["segmentation"]["counts"]["steady"] == n_unseg


def test_cli_train_and_predict_a_still_file(tp_set, tmp_path, capsys):
    out = tmp_path / "model"
    assert main(["classify", "train", "--model", "gmm", "--data", str(tp_set.root),
                 "--column-map", str(tp_set.column_map), "--features", str(tp_set.feature_spec),
                 "--on-unsegmented", "steady", "--cv", "none", "-o", str(out), "--json"]) == 0
    summary = json.loads(capsys.readouterr().out)
    assert "rest" in summary["classes"]
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["feature_spec"]["quiet_speed"] > 0  # raw thresholds stored for predict
    still = next(tp_set.root / k for k, v in tp_set.kinds.items() if v == "still")
    assert main(["classify", "predict", "--model", str(out), str(still), "--column-map",
                 str(tp_set.column_map)]) == 2
    capsys.readouterr()
    assert main(["classify", "predict", "--model", str(out), str(still), "--column-map",
                 str(tp_set.column_map), "--on-unsegmented", "steady", "--json"]) == 0
    pred = json.loads(capsys.readouterr().out)
    assert pred[0]["label"] == "rest"
    assert main(["classify", "predict", "--model", str(out), str(still), "--column-map",
                 str(tp_set.column_map), "--on-unsegmented", "skip"]) == 1
    assert "skipped: " in capsys.readouterr().err


def test_non_grasp_names():
    assert is_non_grasp("rest") and is_non_grasp(" None ") and is_non_grasp("idle")
    assert not is_non_grasp("power") and not is_non_grasp("unknown")
