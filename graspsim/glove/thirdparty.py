"""Write glove grasp sets the way other labs ship them (a stand-in for data nobody here wrote).

The format imitates a common third-party release: one grasp per file, a folder per class, a
23-sensor glove read as 0-1000 counts at 100 Hz, lines ``tick, time, s0, ..., s22, qw, qx, qy,
qz`` with ``", "`` separators and a header line, the sensor order *not* the CyberGlove's. The
hand motion comes from :mod:`graspsim.glove.synthetic` (subjects with habits, tremor, minimum-
jerk moves); what is new is everything that breaks a rest -> grasp -> release assumption:

* a ``rest`` class of still hands (some fidget a little) — a legitimate non-grasp class;
* grasp files that start mid-grasp (already closing or closed) and hold to the end;
* grasp files that end before the release is over;
* per-subject sensor gains and offsets, saturation at 0 and 1000, single-sample dropouts,
  timestamp jitter and an occasional dropped frame;
* the real-data :class:`Effects` (each scalable to zero, for ablations): sensor noise,
  sensor drift (the glove shifts between files and creeps within one), cross-talk between
  neighbouring sensors, slow grasps that creep into the hold, partial holds (short, not fully
  closed, re-gripping), and session variation (the glove taken off and put on again: new
  gains and offsets).

:func:`write_thirdparty_set` also writes the column map and a feature spec that read it.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, fields, replace
from pathlib import Path

import numpy as np
from scipy.signal import lfilter

from graspsim.glove.postures import OBJECTS_BY_TYPE, limits_for
from graspsim.glove.synthetic import (
    CHANNELS,
    _min_jerk,
    _tremor,
    hold_posture_deg,
    make_subject,
)
from graspsim.types import GRASP_TYPES

RATE_HZ = 100.0
N_SENSORS = 23
SENSOR_NAMES: tuple[str, ...] = tuple(f"s{i}" for i in range(N_SENSORS))
REST_CLASS = "rest"
#: Share of grasp files of each kind (the rest makes up "full" rest -> grasp -> release).
MID_GRASP_SHARE = 0.15
TRUNCATED_SHARE = 0.08


@dataclass(frozen=True)
class Effects:
    """Strengths of the real-data effects (1 = the default real-like amount, 0 = off)."""

    noise: float = 1.0  # white sensor noise 2 + 5x counts, plus 1/f-like wander
    drift: float = 1.0  # per-file offset (glove shifts) ~30x counts, in-file creep ~20x
    crosstalk: float = 1.0  # each sensor reads 10-25 % (x) of its two neighbours
    slow: float = 1.0  # share 0.3x of grasps close 3-5 times slower and creep into the hold
    partial: float = 1.0  # share 0.3x of holds: short, 75-95 % closed, re-gripping
    session: float = 1.0  # per session: gains x(1 +- 0.08x), offsets +- 40x counts

    def without(self, name: str) -> Effects:
        """These effects with one of them switched off."""
        if name not in {f.name for f in fields(self)}:
            raise ValueError(f"unknown effect {name!r}")
        return replace(self, **{name: 0.0})

    @classmethod
    def off(cls) -> Effects:
        """No real-data effect (the clean generator)."""
        return cls(**{f.name: 0.0 for f in fields(cls)})


EFFECT_NAMES: tuple[str, ...] = tuple(f.name for f in fields(Effects))


@dataclass(frozen=True)
class ThirdPartySet:
    """Where a written set is: its data folder, column map, feature spec and file kinds."""

    root: Path
    column_map: Path
    feature_spec: Path
    kinds: dict[str, str]  # file (relative to root) -> full | mid_grasp | truncated | still


def _sensor_map(rng: np.random.Generator) -> np.ndarray:
    """Which of the 22 joints each of the first 22 sensors reads (a fixed shuffled order)."""
    return rng.permutation(len(CHANNELS))


def _counts_per_degree(rng: np.random.Generator) -> np.ndarray:
    """Per-subject gains so a joint's physiological range spans most of 0-1000."""
    span = np.array([limits_for(c)[1] - limits_for(c)[0] for c in CHANNELS], dtype=float)
    return 850.0 / span * rng.uniform(0.9, 1.1, len(CHANNELS))


def _crosstalk(angles_deg: np.ndarray, strength: float,
               rng: np.random.Generator) -> np.ndarray:
    """Each sensor also reads a share of its two neighbours on the glove (hand order)."""
    if strength <= 0:
        return angles_deg
    k = len(CHANNELS)
    mix = np.eye(k)
    share = strength * rng.uniform(0.10, 0.25, k)
    for j in range(k):
        for n in (j - 1, j + 1):
            if 0 <= n < k:
                mix[j, n] += share[j] / 2
    return angles_deg @ mix.T


def _to_counts(angles_deg: np.ndarray, order: np.ndarray, gain: np.ndarray, offset: np.ndarray,
               extra: np.ndarray, rng: np.random.Generator,
               effects: Effects | None = None) -> np.ndarray:
    """(frames, 23) integer counts 0-1000: 22 joint sensors in the glove's order + one extra.

    ``effects`` adds white and wandering sensor noise and a slow in-file creep (the per-file
    and per-session shifts are in ``offset`` and ``gain``).
    """
    fx = effects or Effects.off()
    lo = np.array([limits_for(c)[0] for c in CHANNELS])
    raw = offset + (angles_deg - lo) * gain
    raw = raw[:, order]
    raw = np.concatenate([raw, extra[:, None]], axis=1)
    n = len(raw)
    raw += rng.normal(0.0, 2.0 + 5.0 * fx.noise, raw.shape)
    if fx.noise > 0:  # slow sensor wander (a random walk pulled back, ~6 counts)
        alpha = np.exp(-1.0 / (0.5 * RATE_HZ))
        kicks = rng.normal(0.0, 6.0 * fx.noise * np.sqrt(1 - alpha**2), raw.shape)
        raw += lfilter([1.0], [1.0, -alpha], kicks, axis=0)
    if fx.drift > 0:  # the sensors creep during the file
        raw += np.linspace(0.0, 1.0, n)[:, None] * rng.normal(0.0, 20.0 * fx.drift, N_SENSORS)
    for i in np.flatnonzero(rng.random(n) < 0.004):  # single-sample dropouts to 0
        raw[i, rng.integers(N_SENSORS)] = 0.0
    return np.clip(np.rint(raw), 0, 1000)


def _grasp_angles(subject, grasp_type: str, rng: np.random.Generator, kind: str,
                  effects: Effects | None = None) -> np.ndarray:
    """True angles (deg) of one grasp file of the given kind, tremor included.

    With ``effects``, some grasps are slow (a 3-5 times longer close that creeps into the
    hold) and some holds partial (short, 75-95 % closed, with a re-grip).
    """
    fx = effects or Effects.off()
    obj = OBJECTS_BY_TYPE[grasp_type][int(rng.integers(2))]
    hold = hold_posture_deg(subject, grasp_type, obj, rng)
    rest = subject.rest_deg + rng.normal(0.0, 1.5, len(CHANNELS))
    slow = rng.random() < 0.3 * fx.slow
    partial = rng.random() < 0.3 * fx.partial
    if partial:
        hold = rest + rng.uniform(0.75, 0.95) * (hold - rest)
    pre = rest + rng.uniform(0.25, 0.4) * (hold - rest)
    durations = {
        "rest": rng.uniform(0.8, 1.5), "reach": rng.uniform(0.6, 0.9) / subject.speed,
        "close": rng.uniform(0.3, 0.5) / subject.speed, "hold": rng.uniform(1.2, 2.0),
        "release": rng.uniform(0.5, 0.7) / subject.speed, "after": rng.uniform(0.5, 1.0)}
    if slow:
        durations["reach"] *= rng.uniform(1.5, 2.5)
        durations["close"] *= rng.uniform(3.0, 5.0)
    if partial:
        durations["hold"] = rng.uniform(0.25, 0.5)
    n = {k: int(round(v * RATE_HZ)) for k, v in durations.items()}
    if slow:  # the close stops at ~85 % and creeps the rest of the way during the hold
        near = pre + 0.85 * (hold - pre)
        creep = near + (hold - near) * (1 - np.exp(-np.arange(1, n["hold"] + 1)
                                                  / (0.4 * n["hold"])))[:, None]
        closing = [_min_jerk(pre, near, n["close"]), creep]
    else:
        closing = [_min_jerk(pre, hold, n["close"]), np.repeat(hold[None], n["hold"], 0)]
    if partial:  # a re-grip: a small open-close wobble during the short hold
        bump = rng.normal(0.0, 3.0, len(CHANNELS))
        closing[1] = closing[1] + np.sin(np.linspace(0, np.pi, n["hold"]))[:, None] * bump
    end = closing[1][-1] if len(closing[1]) else hold
    parts = [np.repeat(rest[None], n["rest"], 0), _min_jerk(rest, pre, n["reach"]),
             *closing, _min_jerk(end, rest, n["release"]), np.repeat(rest[None], n["after"], 0)]
    lengths = np.cumsum([len(p) for p in parts])
    angles = np.vstack(parts)
    if kind == "mid_grasp":  # recording started late: somewhere in the close or early hold
        start = int(rng.integers(lengths[1] + n["close"] // 2, lengths[2] + n["hold"] // 3 + 1))
        angles = angles[start : lengths[3]]
    elif kind == "truncated":  # stopped during the release
        angles = angles[: lengths[3] + int(rng.integers(1, max(2, n["release"] // 2)))]
    return angles + _tremor(rng, len(angles), RATE_HZ)


def _still_angles(subject, rng: np.random.Generator, effects: Effects | None = None) -> np.ndarray:
    """A still hand (the rest class): its rest posture, tremor, and now and then a fidget."""
    fx = effects or Effects.off()
    n = int(round(rng.uniform(2.5, 4.5) * RATE_HZ))
    rest = subject.rest_deg + rng.normal(0.0, 2.5, len(CHANNELS))
    angles = np.repeat(rest[None], n, 0)
    if rng.random() < 0.4:  # a small fidget of a few degrees somewhere in the file
        k = int(rng.integers(20, n - 60))
        # partial-hold effect: real rest files hold bigger shifts of the hand too
        bump = rng.normal(0.0, 4.0 + 4.0 * fx.partial, len(CHANNELS))
        up = _min_jerk(np.zeros_like(bump), bump, 25)
        angles[k : k + 25] += up
        angles[k + 25 : k + 50] += up[::-1]
    return angles + _tremor(rng, n, RATE_HZ)


def _quaternions(rng: np.random.Generator, n: int) -> np.ndarray:
    """A slowly wandering wrist orientation (w, x, y, z), unit norm."""
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    angle = rng.uniform(0, 0.6) + np.cumsum(rng.normal(0, 0.002, n))
    q = np.column_stack([np.cos(angle / 2), np.sin(angle / 2)[:, None] * axis])
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def _write_file(path: Path, counts: np.ndarray, rng: np.random.Generator) -> None:
    n = len(counts)
    keep = np.ones(n, dtype=bool)
    keep[1:-1] = rng.random(n - 2) >= 0.002  # the odd frame lost on the link
    t = np.arange(n) / RATE_HZ + rng.normal(0, 0.0008, n)
    t = np.maximum.accumulate(np.round(t - t[0], 4))
    tick0 = int(rng.integers(10_000, 10_000_000))
    quat = _quaternions(rng, n)
    header = ", ".join(["tick", "time", *SENSOR_NAMES, "qw", "qx", "qy", "qz"])
    lines = [header]
    for i in np.flatnonzero(keep):
        vals = ", ".join(str(int(v)) for v in counts[i])
        q = ", ".join(f"{v:.5f}" for v in quat[i])
        lines.append(f"{tick0 + int(round(t[i] * 1000))}, {t[i]:.4f}, {vals}, {q}")
    path.write_text("\n".join(lines) + "\n")


def column_map_yaml() -> str:
    """The column map that reads these files (header names, seconds in ``time``)."""
    names = ", ".join(SENSOR_NAMES)
    return ("# third-party 23-sensor glove: tick, time, s0..s22, quaternion\n"
            "delimiter: \",\"\nheader: true\ntime:\n  column: time\n"
            f"channel_names: [{names}]\nchannels: [{names}]\nunits: raw\n"
            "ignore: [tick, qw, qx, qy, qz]\n")


def feature_spec() -> dict:
    """The feature spec for such a set: every sensor, the hold minus rest by ``peak``
    segmentation (the file's own rest, else the subject's: still, mid-grasp and truncated
    files need no option)."""
    return {"channels": list(SENSOR_NAMES), "reference": "rest", "reduce": "window_mean",
            "window_s": 0.3, "calibrate": False, "segmentation": "peak"}


def absolute_feature_spec() -> dict:
    """The former spec (absolute hold posture, velocity segmentation with the steady
    fallback ``--on-unsegmented steady``), kept to measure what the rest reference buys."""
    return {"channels": list(SENSOR_NAMES), "reference": "absolute", "reduce": "window_mean",
            "window_s": 0.3, "calibrate": False, "segmentation": "velocity", "steady_s": 0.5}


def write_thirdparty_set(root: str | Path, rng: np.random.Generator, n_subjects: int = 6,
                         per_class_per_subject: int = 10,
                         classes: tuple[str, ...] = (*GRASP_TYPES, REST_CLASS),
                         effects: Effects | None = None, sessions: int = 1) -> ThirdPartySet:
    """Write ``root/<class>/<subject>_<trial>.txt`` plus ``columns.yaml`` and ``features.json``.

    Every class gets ``n_subjects * per_class_per_subject`` files; grasp files are a mix of
    full, mid-grasp and truncated recordings, the rest class is still hands. ``effects``
    (default none: the clean generator) adds the real-data effects; each subject's files are
    recorded in ``sessions`` sessions (trial t in session t * sessions // per_class), each
    with its own glove fit when ``effects.session`` > 0.
    """
    fx = effects or Effects.off()
    root = Path(root)
    data = root / "data"
    order = _sensor_map(rng)
    kinds: dict[str, str] = {}
    for s in range(n_subjects):
        subject = make_subject(f"p{s + 1:02d}", rng)
        gain0 = _counts_per_degree(rng)
        offset0 = rng.uniform(20, 90, len(CHANNELS))
        fits = [(gain0 * (1 + 0.08 * fx.session * rng.uniform(-1, 1, len(CHANNELS))),
                 offset0 + rng.normal(0.0, 40.0 * fx.session, len(CHANNELS)))
                for _ in range(max(1, sessions))]
        for label in classes:
            folder = data / label
            folder.mkdir(parents=True, exist_ok=True)
            for trial in range(per_class_per_subject):
                gain, offset = fits[trial * len(fits) // per_class_per_subject]
                offset = offset + rng.normal(0.0, 30.0 * fx.drift, len(CHANNELS))
                if label == REST_CLASS:
                    kind, angles = "still", _still_angles(subject, rng, fx)
                else:
                    u = rng.random()
                    kind = ("mid_grasp" if u < MID_GRASP_SHARE else "truncated"
                            if u < MID_GRASP_SHARE + TRUNCATED_SHARE else "full")
                    angles = _grasp_angles(subject, label, rng, kind, fx)
                angles = _crosstalk(angles, fx.crosstalk, rng)
                extra = 500 + 30 * np.sin(np.arange(len(angles)) / 80.0 + rng.uniform(0, 6))
                counts = _to_counts(angles, order, gain, offset, extra, rng, fx)
                name = f"{subject.name}_{trial:03d}.txt"
                _write_file(folder / name, counts, rng)
                kinds[f"{label}/{name}"] = kind
    cmap = root / "columns.yaml"
    cmap.write_text(column_map_yaml())
    spec = root / "features.json"
    spec.write_text(json.dumps(feature_spec(), indent=1) + "\n")
    return ThirdPartySet(data, cmap, spec, kinds)
