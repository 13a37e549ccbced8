"""Find grasp segments (rest -> motion -> hold) in glove streams.

Two ways: from a recording's per-frame ``phase`` column, or from joint velocities with a
causal state machine (:class:`StreamSegmenter`) that sees one frame at a time — the offline
:func:`find_segments` runs the very same machine, so live and offline segments agree.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field

import numpy as np

from graspsim.classify.features import FeatureSpec
from graspsim.errors import RecordingError

#: Default thresholds for angle data (radians, RMS over the feature channels).
RAD_QUIET_SPEED = 0.2
RAD_MIN_DISPLACEMENT = 0.12


@dataclass(frozen=True)
class GraspSegment:
    """Frame indices of one grasp: rest window [rest_start, rest_end), hold onset, key frame."""

    rest_start: int
    rest_end: int
    hold_start: int
    key: int
    window_frames: int = 1
    hold_end: int | None = None
    #: the rest posture to subtract when the file has none of its own (the subject's rest)
    rest_posture: np.ndarray | None = field(default=None, compare=False, repr=False)


def frames(seconds: float, rate_hz: float) -> int:
    """A duration in whole frames (at least one)."""
    return max(1, int(round(seconds * rate_hz)))


def thresholds(spec: FeatureSpec, units: str) -> tuple[float, float]:
    """(quiet_speed, min_displacement) for the spec, defaulting for angle data."""
    if spec.quiet_speed is not None and spec.min_displacement is not None:
        return float(spec.quiet_speed), float(spec.min_displacement)
    if units not in ("rad", "deg"):
        raise RecordingError(
            "velocity segmentation of raw (uncalibrated) values needs quiet_speed and "
            "min_displacement in the feature spec (set from training data by the trainer)"
        )
    return (
        float(spec.quiet_speed or RAD_QUIET_SPEED),
        float(spec.min_displacement or RAD_MIN_DISPLACEMENT),
    )


def segment_by_phases(phases, rate_hz: float, spec: FeatureSpec, source: str = "") -> GraspSegment:
    """The grasp of a one-grasp recording from its ``phase`` column."""
    ph = phases if isinstance(phases, (tuple, list)) else tuple(phases)
    try:  # scanned up to the first hold only: a long stream is never copied into an array
        h0 = ph.index("hold")
    except ValueError:
        raise RecordingError(f"{source}: no 'hold' frames in the phase column") from None
    h1 = h0 + 1
    while h1 < len(ph) and ph[h1] == "hold":
        h1 += 1
    rest_end = next((i for i in range(h0) if ph[i] != "rest"), h0)
    if rest_end == 0:
        raise RecordingError(f"{source}: no 'rest' frames before the grasp")
    rest_start = max(0, rest_end - frames(spec.rest_s, rate_hz))
    key = min(h0 + frames(spec.settle_s, rate_hz), h1 - 1)
    return GraspSegment(rest_start, rest_end, h0, key, frames(spec.window_s, rate_hz), h1)


def _running_median(window) -> np.ndarray:
    """Per-channel median of the frames in ``window`` (three frames: four ufunc calls)."""
    if len(window) == 3:
        a, b, c = window
        return np.maximum(np.minimum(a, b), np.minimum(np.maximum(a, b), c))
    return np.median(window, axis=0)


class StreamSegmenter:
    """Causal rest/motion/hold detector over one frame at a time.

    ``push(x)`` returns a :class:`GraspSegment` (indices counted from the first frame pushed)
    on the frame that is the hold's key frame, else ``None``.
    """

    def __init__(self, spec: FeatureSpec, rate_hz: float, units: str = "rad"):
        self.spec, self.rate_hz = spec, float(rate_hz)
        self.quiet_speed, self.min_displacement = thresholds(spec, units)
        # a running median (odd, at least 3 frames) rejects single-sample sensor dropouts,
        # which a moving average turns into speed spikes that break up a rest or a hold
        self.n_smooth = max(3, frames(spec.smooth_s, rate_hz) | 1)
        self.n_lag = frames(spec.lag_s, rate_hz)
        self.n_quiet = frames(spec.min_quiet_s, rate_hz)
        self.n_settle = frames(spec.settle_s, rate_hz)
        self.n_rest = frames(spec.rest_s, rate_hz)
        self.n_window = frames(spec.window_s, rate_hz)
        self.reset()

    def reset(self) -> None:
        """Forget everything (a new stream)."""
        self.t = -1
        self.state = "init"
        self._raw = deque(maxlen=self.n_smooth)
        self._smooth = deque(maxlen=self.n_lag + 1)
        self._quiet_run = 0
        self.rest_ref: np.ndarray | None = None
        self.rest_span = (0, 0)
        self._rest_sum = None
        self._rest_frames = deque(maxlen=self.n_rest + self.n_lag)
        self.hold_start = -1
        self.speed = np.inf
        self._armed = False

    def _rms(self, v: np.ndarray) -> float:
        return float(np.sqrt(np.dot(v, v) / len(v)))

    def push(self, x: np.ndarray) -> GraspSegment | None:
        """Feed one frame (feature channels); return the segment when its key frame is reached."""
        self.t += 1
        self._raw.append(x)
        smooth = _running_median(self._raw) if len(self._raw) >= 3 else x
        self._smooth.append(smooth)
        if len(self._smooth) > self.n_lag:
            self.speed = self._rms(smooth - self._smooth[0]) * self.rate_hz / self.n_lag
        quiet = self.speed < self.quiet_speed
        self._quiet_run = self._quiet_run + 1 if quiet else 0
        state, t = self.state, self.t
        if state in ("init", "rest"):
            if quiet and self._quiet_run >= self.n_quiet:
                self.state = "rest"
                self._rest_frames.append((t, x))
            elif state == "rest" and not quiet:
                if self._rest_frames:
                    self._freeze_rest()
                    self._armed = True
                    self.state = "motion"
                elif self.rest_ref is not None:  # a brief rest: keep the last rest posture
                    self.state = "motion"
            return None
        if state == "motion":
            if self._quiet_run >= self.n_quiet:
                if self._rms(smooth - self.rest_ref) > self.min_displacement:
                    self.state = "hold"
                    self.hold_start = t - self._quiet_run + 1
                else:
                    self.state = "rest"
                    self._rest_frames.clear()
            return None
        # hold
        if not quiet:
            self.state = "motion"
            return None
        key = self.hold_start + self.n_settle
        if t == key and self._armed:
            self._armed = False  # one key frame per grasp: re-armed only by a new rest
            r0, r1 = self.rest_span
            return GraspSegment(r0, r1, self.hold_start, key, self.n_window)
        return None

    def _freeze_rest(self) -> None:
        # the speed lags motion onset by up to n_lag frames: leave those out of the rest posture
        kept = list(self._rest_frames)
        if len(kept) > self.n_lag:
            kept = kept[: len(kept) - self.n_lag]
        kept = kept[-self.n_rest :]
        ts = [t for t, _ in kept]
        self.rest_ref = np.mean([x for _, x in kept], axis=0)
        self.rest_span = (ts[0], ts[-1] + 1)
        self._rest_frames.clear()


def find_segments(values: np.ndarray, rate_hz: float, spec: FeatureSpec, units: str = "rad"):
    """All grasp segments of a continuous stream (frames, n_features), causally detected."""
    seg = StreamSegmenter(spec, rate_hz, units)
    found = []
    for x in values:  # one frame at a time: a float32 stream is never copied whole
        s = seg.push(np.asarray(x, dtype=np.float64))
        if s is not None:
            found.append(s)
    return found


def steady_segment(values: np.ndarray, rate_hz: float, spec: FeatureSpec) -> GraspSegment:
    """The steadiest ``spec.steady_s`` window of a file, as the hold of a still or closed hand.

    For files with no rest -> motion -> hold: a still hand (a "rest" class) or a recording that
    starts mid-grasp. Speed is the RMS frame-to-frame change after a 3-frame running median (so
    single-sample dropouts do not count); the window with the lowest mean speed wins (the
    earliest on ties). The segment has no rest window (``rest_start == rest_end``): features
    must use ``reference: absolute``.
    """
    v = np.asarray(values, dtype=np.float64)
    n_frames = len(v)
    if n_frames == 0:
        raise RecordingError("no frames to segment")
    n = min(frames(spec.steady_s, rate_hz), n_frames)
    if n_frames >= 3:
        med = np.median(np.stack([v[:-2], v[1:-1], v[2:]]), axis=0)
        smooth = np.concatenate([v[:1], med, v[-1:]])
    else:
        smooth = v
    step = np.sqrt(np.mean(np.diff(smooth, axis=0) ** 2, axis=1)) if n_frames > 1 else np.zeros(0)
    if n <= 1 or len(step) < n - 1:
        start = 0
    else:
        c = np.concatenate([[0.0], np.cumsum(step)])
        cost = c[n - 1 :] - c[: len(c) - n + 1]  # sum of the n-1 steps inside each window
        start = int(np.argmin(cost))
    return GraspSegment(start, start, start, start + n - 1, n, start + n)


def whole_segment(values: np.ndarray) -> GraspSegment:
    """Every frame of the file as the hold (key frame: the last frame; window: all frames)."""
    n = len(values)
    if n == 0:
        raise RecordingError("no frames to segment")
    return GraspSegment(0, 0, 0, n - 1, n, n)


#: A file's start or end counts as its own rest when it lies this many times nearer the
#: subject's rest posture than the file's hold does (else the subject's rest is used).
OWN_REST_RATIO = 0.5
#: Hold candidates: frames displaced at least this share of the file's peak from its rest.
PEAK_SHARE = 0.8


def smoothed(values: np.ndarray, n_smooth: int) -> np.ndarray:
    """A 3-frame running median (drops single-sample dropouts) then an ``n_smooth`` mean."""
    v = np.asarray(values, dtype=np.float64)
    if len(v) >= 3:
        med = np.median(np.stack([v[:-2], v[1:-1], v[2:]]), axis=0)
        v = np.concatenate([v[:1], med, v[-1:]])
    n = max(1, min(int(n_smooth), len(v)))
    if n == 1:
        return v
    c = np.cumsum(np.vstack([np.zeros((1, v.shape[1])), v]), axis=0)
    lo = np.clip(np.arange(len(v)) - n // 2, 0, len(v) - n)
    return (c[lo + n] - c[lo]) / n


def end_windows(values: np.ndarray, rate_hz: float, spec: FeatureSpec) -> np.ndarray:
    """The mean postures of a file's first and last ``rest_s`` (2, channels), smoothed."""
    s = smoothed(values, frames(spec.smooth_s, rate_hz))
    n = min(frames(spec.rest_s, rate_hz), max(1, len(s) // 4))
    return np.stack([s[:n].mean(axis=0), s[-n:].mean(axis=0)])


def rest_posture(candidates: np.ndarray) -> np.ndarray:
    """The rest posture of a subject from the start/end postures of their files (m, d).

    Rest windows repeat closely while holds spread over the classes, so the rest is the
    densest cluster: the candidate whose quarter-nearest neighbours lie closest, and the
    median of the candidates within that radius. No threshold; rests need not be a majority.
    """
    c = np.asarray(candidates, dtype=np.float64)
    if len(c) == 0:
        raise RecordingError("no postures to find a rest posture in")
    if len(c) <= 2:
        return np.median(c, axis=0)
    dist = np.sqrt(((c[:, None, :] - c[None, :, :]) ** 2).mean(axis=2))
    k = max(1, len(c) // 4)
    radius = np.sort(dist, axis=1)[:, k]  # column 0 is the candidate itself
    best = int(np.argmin(radius))
    return np.median(c[dist[best] <= radius[best]], axis=0)


def _rms_rows(d: np.ndarray) -> np.ndarray:
    return np.sqrt(np.mean(d * d, axis=-1))


def _steadiest_near_peak(s: np.ndarray, ref: np.ndarray, n_window: int) -> tuple[int, int]:
    """(start, end) of the steadiest ``n_window`` frames displaced >= PEAK_SHARE of the peak."""
    d = _rms_rows(s - ref)
    cand = d >= PEAK_SHARE * d.max()
    n = min(n_window, len(s))
    step = np.concatenate([[0.0], _rms_rows(np.diff(s, axis=0))]) if len(s) > 1 else np.zeros(1)
    cs_step = np.concatenate([[0.0], np.cumsum(step)])
    cs_cand = np.concatenate([[0], np.cumsum(cand)])
    starts = np.arange(len(s) - n + 1)
    full = (cs_cand[starts + n] - cs_cand[starts]) == n
    if not full.any():  # the displaced part is shorter than a window: centre on the peak
        a = int(np.clip(int(np.argmax(d)) - n // 2, 0, len(s) - n))
        return a, a + n
    cost = np.where(full, cs_step[starts + n] - cs_step[starts + 1], np.inf)
    a = int(np.argmin(cost))
    return a, a + n


def peak_segment(values: np.ndarray, rate_hz: float, spec: FeatureSpec,
                 subject_rest: np.ndarray | None = None) -> GraspSegment:
    """The hold of a one-grasp file of any kind: full, slow, partial, mid-grasp, or still.

    The hold is the steadiest ``window_s`` among the frames displaced at least 80 % of the
    file's peak distance from rest (smoothed; no speed threshold, so slow grasps and holds
    that keep moving are found). The rest is the file's own first (else last) ``rest_s`` when
    that lies at least twice as near the subject's rest posture as the hold does; otherwise
    (a still hand, a file that starts mid-grasp or ends holding) the subject's rest posture
    is carried in the segment. Without ``subject_rest`` the file's start is the rest.
    """
    v = np.asarray(values, dtype=np.float64)
    if len(v) == 0:
        raise RecordingError("no frames to segment")
    s = smoothed(v, frames(spec.smooth_s, rate_hz))
    n_rest = min(frames(spec.rest_s, rate_hz), max(1, len(s) // 4))
    n_win = frames(spec.window_s, rate_hz)
    spans = ((0, n_rest), (len(s) - n_rest, len(s)))
    if subject_rest is None:
        a, b = _steadiest_near_peak(s, s[:n_rest].mean(axis=0), n_win)
        return GraspSegment(0, n_rest, a, b - 1, b - a, b)
    ref = np.asarray(subject_rest, dtype=np.float64)
    a, b = _steadiest_near_peak(s, ref, n_win)
    hold = s[a:b].mean(axis=0)
    for r0, r1 in spans:
        own = s[r0:r1].mean(axis=0)
        if (r1 <= a or r0 >= b) and (
                _rms_rows(own - ref) < OWN_REST_RATIO * _rms_rows(own - hold)):
            a, b = _steadiest_near_peak(s, own, n_win)  # the hold seen from the file's rest
            if r1 <= a or r0 >= b:
                return GraspSegment(r0, r1, a, b - 1, b - a, b)
    return GraspSegment(0, 0, a, b - 1, b - a, b, rest_posture=ref)
