"""Feature vectors of a grasp: the hold key-frame posture minus the rest posture (seed 002).

A :class:`FeatureSpec` says which channels (by name, any layout), whether the key frame or a
window mean is taken, whether values are deltas from rest or absolute, whether calibrated
angles are used, and how segments are found. It round-trips through JSON for the manifest.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

import numpy as np

from graspsim.errors import RecordingError, SpecError
from graspsim.glove.angles import to_radians
from graspsim.types import FINGER15_CHANNELS, Recording

REDUCTIONS = ("keyframe", "window_mean")
REFERENCES = ("rest", "absolute")
SEGMENTATIONS = ("auto", "phases", "velocity", "steady", "whole", "peak")


@dataclass(frozen=True)
class FeatureSpec:
    """How a labelled grasp becomes a feature vector (serialisable, validated)."""

    channels: tuple[str, ...] = FINGER15_CHANNELS
    reduce: str = "keyframe"  # value at the key frame, or mean over the window ending there
    reference: str = "rest"  # "rest": deltas from the rest posture; "absolute": raw posture
    calibrate: bool = True  # calibrated angles when a calibration is available
    settle_s: float = 0.3  # key frame = hold onset + settle_s (clamped inside the hold)
    window_s: float = 0.2  # window length of "window_mean"
    rest_s: float = 0.5  # length of rest averaged into the reference posture
    # "phases" column, joint "velocity", "auto" (phases if present, else velocity), "steady"
    # (the steadiest steady_s window of the file: still or already-closed files), "whole"
    # (every frame of the file is the hold) or "peak" (any one-grasp file: the steadiest
    # window near the peak displacement; rest from the file, else the subject's rest)
    segmentation: str = "auto"
    smooth_s: float = 0.1  # velocity segmentation: moving-average length
    lag_s: float = 0.2  # velocity segmentation: speed = displacement over this lag
    min_quiet_s: float = 0.2  # velocity segmentation: quiet this long to count as still
    quiet_speed: float | None = None  # RMS speed (units/s) under which the hand is still
    min_displacement: float | None = None  # RMS distance from rest that makes a hold
    steady_s: float = 0.5  # "steady" segmentation (and the steady fallback): window length
    # "peak" segmentation: the rest posture for a file with no rest of its own when the set
    # gives none (a single file to predict); found from the training set by the trainer
    rest_posture: tuple[float, ...] | None = None

    def __post_init__(self):
        src = "feature spec"
        chans = tuple(self.channels)
        object.__setattr__(self, "channels", chans)
        if not chans or not all(isinstance(c, str) and c for c in chans):
            raise SpecError(src, "channels", "expected a non-empty list of channel names")
        if len(set(chans)) != len(chans):
            raise SpecError(src, "channels", "channel names must be unique")
        for name, allowed in (
            ("reduce", REDUCTIONS),
            ("reference", REFERENCES),
            ("segmentation", SEGMENTATIONS),
        ):
            if getattr(self, name) not in allowed:
                got = getattr(self, name)
                raise SpecError(src, name, f"expected one of {allowed}, got {got!r}")
        if not isinstance(self.calibrate, bool):
            raise SpecError(src, "calibrate", "expected true or false")
        for name in ("settle_s", "window_s", "rest_s", "smooth_s", "lag_s", "min_quiet_s",
                     "steady_s"):
            value = getattr(self, name)
            if (isinstance(value, bool) or not isinstance(value, (int, float))
                    or not (math.isfinite(value) and value > 0)):
                raise SpecError(src, name, f"expected a positive number, got {value!r}")
        for name in ("quiet_speed", "min_displacement"):
            value = getattr(self, name)
            if value is not None and not (
                isinstance(value, (int, float)) and math.isfinite(value) and value > 0
            ):
                raise SpecError(src, name, f"expected a positive number or null, got {value!r}")

        if self.rest_posture is not None:
            rest = tuple(self.rest_posture) if isinstance(self.rest_posture, (list, tuple)) \
                else None
            if rest is None or len(rest) != len(chans) or not all(
                    isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                    for v in rest):
                raise SpecError(src, "rest_posture", f"expected null or {len(chans)} finite "
                                "numbers (one per channel)")
            object.__setattr__(self, "rest_posture", tuple(float(v) for v in rest))

    def to_dict(self) -> dict:
        """Plain-JSON form (lists instead of tuples)."""
        d = asdict(self)
        d["channels"] = list(self.channels)
        if self.rest_posture is not None:
            d["rest_posture"] = list(self.rest_posture)
        return d

    @classmethod
    def from_dict(cls, data: dict, source: str = "feature spec") -> FeatureSpec:
        """Validated spec from a dict; unknown keys are refused."""
        if not isinstance(data, dict):
            raise SpecError(source, None, "feature spec must be a mapping")
        known = {f.name for f in fields(cls)}
        extra = sorted(set(data) - known)
        if extra:
            raise SpecError(source, extra[0], f"unknown feature-spec key (known: {sorted(known)})")
        try:
            return cls(**{k: (tuple(v) if k == "channels" else v) for k, v in data.items()})
        except SpecError as exc:
            raise SpecError(source, exc.field, str(exc).split(": ", 2)[-1]) from None
        except TypeError as exc:
            raise SpecError(source, None, str(exc)) from None

    @property
    def n_features(self) -> int:
        return len(self.channels)


def recording_angles(rec: Recording, spec: FeatureSpec, calibration=None,
                     in_place: bool = False) -> tuple[np.ndarray, str]:
    """The spec's channels over time, (frames, n_features), and their units.

    Calibrated radians when ``spec.calibrate`` and a calibration are given (or the recording
    is already in angles), otherwise the raw values. ``in_place`` converts block by block into
    the recording's own value buffer and returns a view of it (``rec.values`` is consumed:
    no second frames-sized array for a long recording).
    """
    cal = calibration if spec.calibrate else None
    units = "raw" if (rec.units == "raw" and cal is None) else "rad"
    channels = rec.channels
    missing = [c for c in spec.channels if c not in channels]
    if missing:
        raise RecordingError(
            f"{rec.source}: recording lacks feature channel(s) {missing} (has {list(channels)})"
        )
    index = [channels.index(c) for c in spec.channels]
    if not in_place:
        values = to_radians(rec.values, rec.units, channels, cal, strict=False, source=rec.source)
        return np.asarray(values, dtype=np.float64)[:, index], units
    buf, k = rec.values, len(index)
    for a in range(0, len(buf), _BLOCK):
        block = to_radians(buf[a : a + _BLOCK], rec.units, channels, cal, strict=False,
                           source=rec.source)  # a float64 copy: safe to overwrite its rows
        buf[a : a + _BLOCK, :k] = block[:, index]
    return buf[:, :k], units


#: Frames converted at a time by ``recording_angles(in_place=True)``.
_BLOCK = 65536


def feature_vector(values: np.ndarray, segment, spec: FeatureSpec) -> np.ndarray:
    """The feature vector of one segment of (frames, n_features) values."""
    key = segment.key
    if spec.reduce == "keyframe":
        x = np.array(values[key], dtype=np.float64)
    else:
        start = max(segment.hold_start, key - segment.window_frames + 1)
        x = values[start : key + 1].mean(axis=0, dtype=np.float64)
    if spec.reference == "rest" and segment.rest_posture is not None:
        x = x - np.asarray(segment.rest_posture, dtype=np.float64)
    elif spec.reference == "rest":
        if segment.rest_end <= segment.rest_start:
            raise RecordingError("this segment has no rest posture (a still or already-closed "
                                 "file): use reference: absolute in the feature spec")
        x = x - values[segment.rest_start : segment.rest_end].mean(axis=0, dtype=np.float64)
    return x
