"""Streaming the shipped recordings frame by frame: exactly one hold key frame per grasp."""

import pytest

from graspsim.assets import data_dir
from graspsim.classify.online import OnlineGraspClassifier
from graspsim.classify.store import load_model
from graspsim.glove import read_recording
from graspsim.glove.calibration import Calibration

ROOT = data_dir("recordings") / "synthetic"
FILES = sorted(ROOT.glob("s0[1-8]/*_0[5-6].csv"))


@pytest.fixture(scope="module")
def model():
    return load_model("default")


def test_every_shipped_grasp_gives_one_prediction(model):
    assert len(FILES) == 80
    counts = []
    for path in FILES:
        rec = read_recording(path)
        angles = Calibration.load(path.parent / "calibration.yaml").apply(rec.values,
                                                                          rec.channels)
        online = OnlineGraspClassifier.from_model(model, rec.rate_hz, rec.channels, None, "rad")
        preds = [p for p in (online.push(a, t) for a, t in zip(angles, rec.times, strict=True))
                 if p is not None]
        counts.append(len(preds))
    missed = [str(p.relative_to(ROOT)) for p, c in zip(FILES, counts, strict=True) if c != 1]
    assert not missed, (missed, counts)


def test_a_brief_rest_between_motions_does_not_crash(model):
    import numpy as np

    spec = model.spec
    from graspsim.classify.segmentation import StreamSegmenter

    seg = StreamSegmenter(spec, 50.0, "rad")
    rng = np.random.default_rng(0)
    x = np.zeros(len(spec.channels))
    # rest, move, pause just long enough to look like rest, move again, hold
    for n, step in ((40, 0.0), (10, 0.05), (9, 0.0), (10, 0.05), (40, 0.0)):
        for _ in range(n):
            x = x + step + rng.normal(0, 1e-4, x.shape)
            seg.push(x)
    assert seg.state in ("hold", "motion", "rest")


def test_running_median_of_three_matches_numpy():
    import numpy as np

    from graspsim.classify.segmentation import _running_median

    rng = np.random.default_rng(5)
    for _ in range(50):
        window = [rng.normal(size=15) for _ in range(3)]
        np.testing.assert_allclose(_running_median(window), np.median(window, axis=0))
    five = [rng.normal(size=4) for _ in range(5)]
    np.testing.assert_allclose(_running_median(five), np.median(five, axis=0))
