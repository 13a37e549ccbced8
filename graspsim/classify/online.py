"""Online grasp recognition over a live glove stream, one frame at a time.

The same causal :class:`~graspsim.classify.segmentation.StreamSegmenter` as the offline
path finds each hold; at its key frame the latest window is turned into the same feature
vector and scored with the classifier's numpy path, so live and offline predictions agree.
"""

from __future__ import annotations

from collections import deque

import numpy as np

from graspsim.classify.features import FeatureSpec
from graspsim.classify.segmentation import StreamSegmenter
from graspsim.glove.angles import to_radians
from graspsim.types import GraspPrediction


class OnlineGraspClassifier:
    """Feed frames with :meth:`push`; get a :class:`GraspPrediction` at each hold's key frame."""

    def __init__(self, classifier, spec: FeatureSpec, rate_hz: float, channels: tuple[str, ...],
                 calibration=None, units: str = "raw"):
        self.classifier, self.spec = classifier, spec
        self.index = np.array([list(channels).index(c) for c in spec.channels])
        self.calibration = calibration if (spec.calibrate and units == "raw") else None
        self.channels = tuple(channels)
        self._units = units
        seg_units = "rad" if (self.calibration is not None or units in ("rad", "deg")) else units
        self.segmenter = StreamSegmenter(spec, rate_hz, seg_units)
        n = max(self.segmenter.n_window, 1)
        self._recent = deque(maxlen=n)
        self._classes = [str(c) for c in classifier.classes_]
        self.latest: GraspPrediction | None = None

    @classmethod
    def from_model(cls, model, rate_hz: float, channels, calibration=None, units: str = "raw"):
        """Build from a :class:`~graspsim.classify.store.StoredModel`."""
        return cls(model.classifier, model.spec, rate_hz, tuple(channels), calibration, units)

    def reset(self) -> None:
        """Start a new stream."""
        self.segmenter.reset()
        self._recent.clear()
        self.latest = None

    def features_of(self, values: np.ndarray) -> np.ndarray:
        """One raw frame (recording layout) -> the spec's channels in feature units."""
        return to_radians(values, self._units, self.channels, self.calibration,
                          strict=False)[self.index]

    def push(self, values: np.ndarray, time: float | None = None) -> GraspPrediction | None:
        """Feed one frame; returns a prediction on a hold's key frame, else None."""
        x = self.features_of(values)
        self._recent.append(x)
        seg = self.segmenter.push(x)
        if seg is None:
            return None
        return self._predict(seg, x, time)

    def _predict(self, seg, x: np.ndarray, time) -> GraspPrediction:
        if self.spec.reduce == "keyframe":
            f = x
        else:
            n = min(len(self._recent), seg.key - seg.hold_start + 1, seg.window_frames)
            f = np.mean(list(self._recent)[-n:], axis=0)
        if self.spec.reference == "rest":
            f = f - self.segmenter.rest_ref
        self.latest = self._prediction(self.classifier.score_one(f), time)
        return self.latest

    def _prediction(self, p: np.ndarray, time) -> GraspPrediction:
        probs = p.tolist()
        k = probs.index(max(probs))
        return GraspPrediction(self._classes[k], dict(zip(self._classes, probs, strict=True)), time)

    def current(self, time: float | None = None) -> GraspPrediction | None:
        """Prediction for the latest window against the last rest posture (any frame)."""
        if self.segmenter.rest_ref is None or not self._recent:
            return None
        if self.spec.reduce == "window_mean":
            x = np.mean(self._recent, axis=0)
        else:
            x = self._recent[-1]
        if self.spec.reference == "rest":
            x = x - self.segmenter.rest_ref
        return self._prediction(self.classifier.score_one(x), time)
