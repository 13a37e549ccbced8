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
  timestamp jitter and an occasional dropped frame.

:func:`write_thirdparty_set` also writes the column map and a feature spec that read it.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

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


def _to_counts(angles_deg: np.ndarray, order: np.ndarray, gain: np.ndarray, offset: np.ndarray,
               extra: np.ndarray, rng: np.random.Generator) -> np.ndarray:
    """(frames, 23) integer counts 0-1000: 22 joint sensors in the glove's order + one extra."""
    lo = np.array([limits_for(c)[0] for c in CHANNELS])
    raw = offset + (angles_deg - lo) * gain
    raw = raw[:, order]
    raw = np.concatenate([raw, extra[:, None]], axis=1)
    raw += rng.normal(0.0, 2.0, raw.shape)
    n = len(raw)
    for i in np.flatnonzero(rng.random(n) < 0.004):  # single-sample dropouts to 0
        raw[i, rng.integers(N_SENSORS)] = 0.0
    return np.clip(np.rint(raw), 0, 1000)


def _grasp_angles(subject, grasp_type: str, rng: np.random.Generator, kind: str) -> np.ndarray:
    """True angles (deg) of one grasp file of the given kind, tremor included."""
    obj = OBJECTS_BY_TYPE[grasp_type][int(rng.integers(2))]
    hold = hold_posture_deg(subject, grasp_type, obj, rng)
    rest = subject.rest_deg + rng.normal(0.0, 1.5, len(CHANNELS))
    pre = rest + rng.uniform(0.25, 0.4) * (hold - rest)
    n = {k: int(round(v * RATE_HZ)) for k, v in {
        "rest": rng.uniform(0.8, 1.5), "reach": rng.uniform(0.6, 0.9) / subject.speed,
        "close": rng.uniform(0.3, 0.5) / subject.speed, "hold": rng.uniform(1.2, 2.0),
        "release": rng.uniform(0.5, 0.7) / subject.speed, "after": rng.uniform(0.5, 1.0)}.items()}
    parts = [np.repeat(rest[None], n["rest"], 0), _min_jerk(rest, pre, n["reach"]),
             _min_jerk(pre, hold, n["close"]), np.repeat(hold[None], n["hold"], 0),
             _min_jerk(hold, rest, n["release"]), np.repeat(rest[None], n["after"], 0)]
    lengths = np.cumsum([len(p) for p in parts])
    angles = np.vstack(parts)
    if kind == "mid_grasp":  # recording started late: somewhere in the close or early hold
        start = int(rng.integers(lengths[1] + n["close"] // 2, lengths[2] + n["hold"] // 3))
        angles = angles[start : lengths[3]]
    elif kind == "truncated":  # stopped during the release
        angles = angles[: lengths[3] + int(rng.integers(1, max(2, n["release"] // 2)))]
    return angles + _tremor(rng, len(angles), RATE_HZ)


def _still_angles(subject, rng: np.random.Generator) -> np.ndarray:
    """A still hand (the rest class): its rest posture, tremor, and now and then a fidget."""
    n = int(round(rng.uniform(2.5, 4.5) * RATE_HZ))
    rest = subject.rest_deg + rng.normal(0.0, 2.5, len(CHANNELS))
    angles = np.repeat(rest[None], n, 0)
    if rng.random() < 0.4:  # a small fidget of a few degrees somewhere in the file
        k = int(rng.integers(20, n - 60))
        bump = rng.normal(0.0, 4.0, len(CHANNELS))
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
    """A feature spec for such a set: every sensor, absolute hold posture (no rest needed)."""
    return {"channels": list(SENSOR_NAMES), "reference": "absolute", "reduce": "window_mean",
            "window_s": 0.3, "calibrate": False, "segmentation": "velocity", "steady_s": 0.5}


def write_thirdparty_set(root: str | Path, rng: np.random.Generator, n_subjects: int = 6,
                         per_class_per_subject: int = 10,
                         classes: tuple[str, ...] = (*GRASP_TYPES, REST_CLASS)) -> ThirdPartySet:
    """Write ``root/<class>/<subject>_<trial>.txt`` plus ``columns.yaml`` and ``features.json``.

    Every class gets ``n_subjects * per_class_per_subject`` files; grasp files are a mix of
    full, mid-grasp and truncated recordings, the rest class is still hands.
    """
    root = Path(root)
    data = root / "data"
    order = _sensor_map(rng)
    kinds: dict[str, str] = {}
    for s in range(n_subjects):
        subject = make_subject(f"p{s + 1:02d}", rng)
        gain = _counts_per_degree(rng)
        offset = rng.uniform(20, 90, len(CHANNELS))
        for label in classes:
            folder = data / label
            folder.mkdir(parents=True, exist_ok=True)
            for trial in range(per_class_per_subject):
                if label == REST_CLASS:
                    kind, angles = "still", _still_angles(subject, rng)
                else:
                    u = rng.random()
                    kind = ("mid_grasp" if u < MID_GRASP_SHARE else "truncated"
                            if u < MID_GRASP_SHARE + TRUNCATED_SHARE else "full")
                    angles = _grasp_angles(subject, label, rng, kind)
                extra = 500 + 30 * np.sin(np.arange(len(angles)) / 80.0 + rng.uniform(0, 6))
                counts = _to_counts(angles, order, gain, offset, extra, rng)
                name = f"{subject.name}_{trial:03d}.txt"
                _write_file(folder / name, counts, rng)
                kinds[f"{label}/{name}"] = kind
    cmap = root / "columns.yaml"
    cmap.write_text(column_map_yaml())
    spec = root / "features.json"
    spec.write_text(json.dumps(feature_spec(), indent=1) + "\n")
    return ThirdPartySet(data, cmap, spec, kinds)
