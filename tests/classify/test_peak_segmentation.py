"""Peak segmentation: the hold of full, slow, partial, mid-grasp and still files, with the
file's own rest or the subject's, and the subject's rest found without labels."""

from __future__ import annotations

import json

import numpy as np
import pytest

from graspsim.classify.dataset import load_dataset, segmentation_counts
from graspsim.classify.evaluate import evaluate, splits_for
from graspsim.classify.features import FeatureSpec, feature_vector
from graspsim.classify.gmm import GMMGraspClassifier
from graspsim.classify.segmentation import peak_segment, rest_posture
from graspsim.cli import main
from graspsim.errors import SpecError
from graspsim.glove.thirdparty import Effects, absolute_feature_spec, write_thirdparty_set

RATE = 100.0
SPEC = FeatureSpec(channels=("a", "b", "c"), segmentation="peak", reduce="window_mean",
                   window_s=0.3, calibrate=False)
REST = np.array([100.0, 200.0, 300.0])
HOLD = np.array([400.0, 250.0, 600.0])


def _ramp(a, b, n):
    s = np.linspace(0, 1, n)[:, None]
    return a + (b - a) * (10 * s**3 - 15 * s**4 + 6 * s**5)


def _trace(rng, parts):
    v = np.vstack(parts)
    return v + rng.normal(0, 2.0, v.shape)


def test_full_grasp_uses_its_own_rest_and_finds_the_hold():
    rng = np.random.default_rng(0)
    drift = np.array([30.0, -20.0, 25.0])  # this file's glove offset
    v = _trace(rng, [np.repeat([REST + drift], 100, 0), _ramp(REST, HOLD, 50) + drift,
                     np.repeat([HOLD + drift], 150, 0), _ramp(HOLD, REST, 50) + drift,
                     np.repeat([REST + drift], 80, 0)])
    seg = peak_segment(v, RATE, SPEC, REST)
    assert seg.rest_posture is None and (seg.rest_start, seg.rest_end) == (0, 50)
    assert 150 <= seg.hold_start and seg.key < 300 and seg.window_frames == 30
    x = feature_vector(v, seg, SPEC)
    assert np.allclose(x, HOLD - REST, atol=3.0)  # the offset cancels


def test_mid_grasp_and_still_files_use_the_subject_rest():
    rng = np.random.default_rng(1)
    mid = _trace(rng, [_ramp(0.6 * HOLD + 0.4 * REST, HOLD, 30), np.repeat([HOLD], 120, 0)])
    seg = peak_segment(mid, RATE, SPEC, REST)
    assert seg.rest_posture is not None and seg.hold_start >= 30
    assert np.allclose(feature_vector(mid, seg, SPEC), HOLD - REST, atol=3.0)
    still = _trace(rng, [np.repeat([REST + 5.0], 300, 0)])
    x = feature_vector(still, peak_segment(still, RATE, SPEC, REST), SPEC)
    assert np.sqrt(np.mean(x**2)) < 10.0  # a still hand stays near its rest


def test_slow_grasp_that_never_stops_is_held_at_its_extent():
    rng = np.random.default_rng(2)
    # a 4 s close with no still spell: the speed never falls below a velocity threshold
    slow = _trace(rng, [np.repeat([REST], 80, 0), _ramp(REST, HOLD, 400),
                        np.repeat([HOLD], 15, 0), _ramp(HOLD, REST, 40)])
    seg = peak_segment(slow, RATE, SPEC, REST)
    x = feature_vector(slow, seg, SPEC)
    assert np.allclose(x, HOLD - REST, atol=0.1 * np.abs(HOLD - REST).max())
    assert seg.rest_posture is None


def test_rest_posture_is_the_densest_cluster_not_the_majority():
    rng = np.random.default_rng(3)
    rests = REST + rng.normal(0, 3.0, (30, 3))
    holds = rng.uniform(0, 900, (70, 3))  # spread over many grasps
    est = rest_posture(np.vstack([holds, rests]))
    assert np.abs(est - REST).max() < 5.0
    assert np.abs(np.median(np.vstack([holds, rests]), axis=0) - REST).max() > 50  # median fails


def test_rest_posture_spec_field_round_trips_and_is_checked():
    spec = FeatureSpec(channels=("a", "b"), rest_posture=[1, 2.5])
    assert spec.rest_posture == (1.0, 2.5)
    assert FeatureSpec.from_dict(json.loads(json.dumps(spec.to_dict()))) == spec
    for bad in ([1.0], [1.0, float("nan")], "12", [True, 1.0]):
        with pytest.raises(SpecError, match="rest_posture"):
            FeatureSpec(channels=("a", "b"), rest_posture=bad)


@pytest.fixture(scope="module")
def real_like(tmp_path_factory):
    """One subject, 6 classes x 12 files over 2 sessions, every real-data effect on."""
    root = tmp_path_factory.mktemp("reallike")
    return write_thirdparty_set(root, np.random.default_rng(11), n_subjects=1,
                                per_class_per_subject=12, effects=Effects(), sessions=2)


def _kfold_gmm(tp, spec: dict, on_unsegmented: str = "error") -> float:
    data = load_dataset([tp.root], FeatureSpec.from_dict(spec), column_map=tp.column_map,
                        on_unsegmented=on_unsegmented)
    splits = splits_for("kfold", data.y, data.groups, np.random.default_rng(0), folds=4)
    return evaluate(lambda i: GMMGraspClassifier(random_state=i), data.X, data.y,
                    splits).accuracy


def test_peak_spec_reads_every_kind_of_file_and_beats_the_absolute_spec(real_like):
    spec = json.loads(real_like.feature_spec.read_text())
    data = load_dataset([real_like.root], FeatureSpec.from_dict(spec),
                        column_map=real_like.column_map)  # no --on-unsegmented needed
    assert segmentation_counts(data.notes) == {"peak": len(real_like.kinds)}
    assert len(data.spec.rest_posture) == 23  # the set's rest, kept for single-file predict
    new = _kfold_gmm(real_like, spec)
    old = _kfold_gmm(real_like, absolute_feature_spec(), "steady")
    assert new >= 0.9 and new >= old + 0.05, (new, old)


def test_cli_train_and_predict_with_the_peak_spec(real_like, tmp_path, capsys):
    out = tmp_path / "model"
    assert main(["classify", "train", "--model", "gmm", "--data", str(real_like.root),
                 "--column-map", str(real_like.column_map), "--features",
                 str(real_like.feature_spec), "--cv", "none", "-o", str(out), "--json"]) == 0
    capsys.readouterr()
    manifest = json.loads((out / "manifest.json").read_text())
    assert len(manifest["feature_spec"]["rest_posture"]) == 23
    hits = 0
    stills = [k for k, v in real_like.kinds.items() if v == "still"][:3]
    mids = [k for k, v in real_like.kinds.items() if v == "mid_grasp"][:3]
    for rel in stills + mids:
        assert main(["classify", "predict", "--model", str(out), str(real_like.root / rel),
                     "--column-map", str(real_like.column_map), "--json"]) == 0
        label = json.loads(capsys.readouterr().out)[0]["label"]
        hits += label == rel.split("/")[0]
    assert hits >= len(stills + mids) - 1
