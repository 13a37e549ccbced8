import numpy as np
import pytest
from conftest import CLASSES, RATE, class_postures, make_recording

from graspsim.classify.features import FeatureSpec, feature_vector, recording_angles
from graspsim.classify.gmm import GMMGraspClassifier
from graspsim.classify.online import OnlineGraspClassifier
from graspsim.classify.segmentation import find_segments, segment_by_phases
from graspsim.errors import RecordingError, SpecError
from graspsim.types import Recording


def _stream(seed=5, n=9):
    """One continuous recording of n grasps (rest between them) and the true labels."""
    rng = np.random.default_rng(seed)
    postures = class_postures(np.random.default_rng(7))
    recs, labels = [], []
    for i in range(n):
        k = i % len(CLASSES)
        recs.append(make_recording(rng, CLASSES[k], postures[k], "s09", i))
        labels.append(CLASSES[k])
    values = np.concatenate([r.values for r in recs])
    phases = sum((list(r.phases) for r in recs), [])
    times = np.arange(len(values)) / RATE
    rec = Recording(times, values, recs[0].channels, "rad", "cyberglove22", RATE,
                    phases=tuple(phases))
    return rec, labels


def test_velocity_segments_fall_inside_the_labelled_holds():
    rec, labels = _stream()
    spec = FeatureSpec()
    values, units = recording_angles(rec, spec)
    segs = find_segments(values, RATE, spec, units)
    assert len(segs) == len(labels)
    phases = np.array(rec.phases)
    for s in segs:
        assert phases[s.key] == "hold"
        assert np.all(phases[s.rest_start:s.rest_end] == "rest")


def test_phase_segmentation_of_one_grasp():
    rng = np.random.default_rng(0)
    rec = make_recording(rng, "alpha", class_postures(rng)[0], "s01", 0)
    seg = segment_by_phases(rec.phases, RATE, FeatureSpec(), "x")
    assert rec.phases[seg.key] == "hold" and rec.phases[seg.rest_end - 1] == "rest"
    assert seg.key == seg.hold_start + 30  # settle 0.3 s at 100 Hz
    with pytest.raises(RecordingError, match="hold"):
        segment_by_phases(["rest"] * 10, RATE, FeatureSpec(), "x")


@pytest.mark.parametrize("reduce", ["keyframe", "window_mean"])
def test_online_predictions_agree_with_offline(synth_data, reduce):
    spec = FeatureSpec(reduce=reduce)
    from graspsim.classify.dataset import load_dataset

    data = synth_data if reduce == "keyframe" else load_dataset(
        sorted({str(s) for s in synth_data.sources}), spec)
    clf = GMMGraspClassifier(random_state=0).fit(data.X, data.y)
    rec, labels = _stream()
    # offline: segment the whole stream, features of each segment, batch predict_proba
    values, units = recording_angles(rec, spec)
    segs = find_segments(values, RATE, spec, units)
    X = np.array([feature_vector(values, s, spec) for s in segs])
    offline = clf.predict_proba(X)
    # online: one frame at a time
    online = OnlineGraspClassifier(clf, spec, RATE, rec.channels, units="rad")
    preds = [(i, p) for i, v in enumerate(rec.values) if (p := online.push(v)) is not None]
    assert [i for i, _ in preds] == [s.key for s in segs]
    got = np.array([[p.probabilities[c] for c in clf.classes_] for _, p in preds])
    np.testing.assert_allclose(got, offline, rtol=1e-6, atol=1e-9)
    assert [p.label for _, p in preds] == labels


def test_feature_spec_json_round_trip_and_validation():
    spec = FeatureSpec(channels=("index.mcp", "thumb.ip"), reduce="window_mean",
                       reference="absolute", calibrate=False, quiet_speed=3.0,
                       min_displacement=2.0)
    assert FeatureSpec.from_dict(spec.to_dict()) == spec
    with pytest.raises(SpecError, match="reduce"):
        FeatureSpec.from_dict({"reduce": "median"})
    with pytest.raises(SpecError, match="channels"):
        FeatureSpec(channels=())
    with pytest.raises(SpecError, match="settle_s"):
        FeatureSpec(settle_s=-1)


def test_missing_channel_names_the_recording():
    rng = np.random.default_rng(0)
    rec = make_recording(rng, "alpha", class_postures(rng)[0], "s01", 0)
    with pytest.raises(RecordingError, match="wrist.roll"):
        recording_angles(rec, FeatureSpec(channels=("wrist.roll",)))
