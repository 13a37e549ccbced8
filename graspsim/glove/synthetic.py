"""Synthetic glove subjects: seeded, realistic raw CyberGlove-22 recordings of grasp trials.

A ``Subject`` has a hand (length), habits (a personal offset along each grasp type's
characteristic modes, a flexion bias, a rest posture, speed) and a glove sensor model (gain,
offset, thumb cross-talk, noise, 8-bit quantisation to 1..254, rare dropouts). A trial is
rest -> reach with pre-shape -> close -> hold -> release, with per-frame label and phase.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from graspsim.errors import UnknownNameError
from graspsim.glove.calibration import CALIBRATION_POSES, REFERENCE_POSES_DEG, Calibration
from graspsim.glove.postures import (
    FINGERS,
    OBJECT_SIZE_M,
    OBJECTS_BY_TYPE,
    POSTURES,
    REST_DEG,
    limits_for,
)
from graspsim.glove.recording_io import write_recording
from graspsim.types import CYBERGLOVE22_CHANNELS, GRASP_TYPES, Recording

CHANNELS = CYBERGLOVE22_CHANNELS
_IDX = {c: i for i, c in enumerate(CHANNELS)}
_LO = np.array([limits_for(c)[0] for c in CHANNELS])
_HI = np.array([limits_for(c)[1] for c in CHANNELS])
_FLEX = np.array([c.endswith((".mcp", ".pip", ".dip")) and not c.startswith("thumb")
                  for c in CHANNELS])
_OPENING = np.array(["abduction" in c for c in CHANNELS])
REFERENCE_HAND_LENGTH_M = 0.185
#: Spreads (deg) of between-subject and trial-to-trial variation; see docs/recordings.md.
HABIT_IID_DEG = 1.5  # personal offset per joint and grasp type
HABIT_MODE_SCALE = 0.6  # personal position along each type's modes, in units of the mode std
FLEXION_BIAS_DEG = 3.0  # some people squeeze every grasp harder
TRIAL_IID_DEG = 1.5  # trial-to-trial joint noise (neighbouring fingers correlated)


def _vec(d: dict[str, float]) -> np.ndarray:
    v = np.zeros(len(CHANNELS))
    for k, x in d.items():
        v[_IDX[k]] = x
    return v


@dataclass(frozen=True)
class SensorModel:
    """A glove on one hand: raw = offset + (angle_deg + crosstalk) / deg_per_count + noise."""

    deg_per_count: np.ndarray
    offset: np.ndarray
    thumb_crosstalk: float  # thumb.rotation sensor picks up this fraction of thumb abduction
    noise_counts: float
    dropout_rate: float  # per frame: probability that one sensor drops to 1 for a few frames

    def true_calibration(self) -> Calibration:
        """The exact raw -> radians calibration of this sensor model."""
        gain = np.deg2rad(self.deg_per_count)
        k = -self.thumb_crosstalk * gain[_IDX["thumb_index.abduction"]]
        return Calibration(CHANNELS, gain, self.offset.copy(),
                           (("thumb.rotation", "thumb_index.abduction", float(k)),),
                           {"kind": "true"})

    def to_raw(self, angles_deg: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Quantised raw readings (frames, 22) in 1..254 from true angles in degrees."""
        ang = np.array(angles_deg, dtype=float)
        ang[:, _IDX["thumb.rotation"]] += self.thumb_crosstalk * ang[:, _IDX[
            "thumb_index.abduction"]]
        raw = self.offset + ang / self.deg_per_count
        raw += rng.normal(0.0, self.noise_counts, raw.shape)
        raw = np.clip(np.rint(raw), 1, 254)
        n = raw.shape[0]
        for start in np.flatnonzero(rng.random(n) < self.dropout_rate):
            raw[start:start + int(rng.integers(1, 4)), rng.integers(len(CHANNELS))] = 1
        return raw


@dataclass(frozen=True)
class Subject:
    """A virtual person wearing a glove."""

    name: str
    hand_length_m: float
    speed: float  # >1 = faster movements
    flexion_bias_deg: float
    rest_deg: np.ndarray
    habits: dict[str, np.ndarray]  # per grasp type: personal posture offset (deg, 22)
    sensor: SensorModel


def make_subject(name: str, rng: np.random.Generator) -> Subject:
    """Draw a subject: hand size, habits and glove sensor model."""
    hand = float(np.clip(rng.normal(REFERENCE_HAND_LENGTH_M, 0.011), 0.16, 0.21))
    speed = float(rng.uniform(0.75, 1.35))
    bias = float(rng.normal(0.0, FLEXION_BIAS_DEG))
    rest = _vec(REST_DEG) + rng.normal(0.0, 3.0, len(CHANNELS))
    habits = {}
    for gtype in GRASP_TYPES:
        posture = POSTURES[gtype]
        h = rng.normal(0.0, HABIT_IID_DEG, len(CHANNELS))
        for std, weights in posture.modes:
            h += HABIT_MODE_SCALE * std * rng.normal() * _vec(weights)
        habits[gtype] = h
    base_dpc = np.array([0.40 if "abduction" in c else 0.5 if c == "palm.arch" else 0.62
                         for c in CHANNELS])
    dpc = base_dpc * rng.uniform(0.85, 1.15, len(CHANNELS))
    offset = np.array([rng.uniform(110, 145) if ("abduction" in c and not c.startswith("thumb"))
                       or c.startswith("wrist") else rng.uniform(35, 75) for c in CHANNELS])
    sensor = SensorModel(dpc, offset, float(rng.uniform(0.1, 0.3)),
                         float(rng.uniform(0.3, 0.8)), 0.002)
    return Subject(name, hand, speed, bias, rest, habits, sensor)


def hold_posture_deg(subject: Subject, grasp_type: str, obj: str,
                     rng: np.random.Generator) -> np.ndarray:
    """True hold angles (deg, 22) of one trial: type posture + size + habit + variation."""
    if grasp_type not in POSTURES:
        raise UnknownNameError("grasp type", grasp_type, GRASP_TYPES)
    posture = POSTURES[grasp_type]
    size = OBJECT_SIZE_M.get(obj, posture.ref_size_m)
    size_eff = size * REFERENCE_HAND_LENGTH_M / subject.hand_length_m
    q = _vec(posture.base) + _vec(posture.slope_per_cm) * (size_eff - posture.ref_size_m) * 100
    q += _vec(posture.object_adjust.get(obj, {}))
    q += subject.habits[grasp_type] + subject.flexion_bias_deg * _FLEX
    for std, weights in posture.modes:
        q += std * rng.normal() * _vec(weights)
    q += _neighbour_noise(rng, TRIAL_IID_DEG)
    return _couple_and_clip(q, rng)


def _neighbour_noise(rng: np.random.Generator, std: float) -> np.ndarray:
    """Joint noise where neighbouring fingers move together (correlation 0.6 per step)."""
    noise = rng.normal(0.0, std, len(CHANNELS))
    corr = 0.6 ** np.abs(np.subtract.outer(np.arange(4), np.arange(4)))
    chol = np.linalg.cholesky(corr)
    for joint in ("mcp", "pip"):
        idx = [_IDX[f"{f}.{joint}"] for f in FINGERS]
        noise[idx] = chol @ rng.normal(0.0, std, 4)
    return noise


def _couple_and_clip(q: np.ndarray, rng: np.random.Generator | None) -> np.ndarray:
    q = q.copy()
    for f in FINGERS:
        jitter = rng.normal(0.0, 3.0) if rng is not None else 0.0
        q[_IDX[f"{f}.dip"]] = 2.0 / 3.0 * q[_IDX[f"{f}.pip"]] + jitter
    return np.clip(q, _LO, _HI)


def _min_jerk(a: np.ndarray, b: np.ndarray, n: int) -> np.ndarray:
    s = np.linspace(0.0, 1.0, n + 1)[1:, None] if n > 0 else np.zeros((0, 1))
    return a + (b - a) * (10 * s**3 - 15 * s**4 + 6 * s**5)


def _tremor(rng: np.random.Generator, n: int, rate_hz: float) -> np.ndarray:
    """Physiological tremor (~0.3 deg) plus slow drift (~0.8 deg), per channel."""
    alpha = np.exp(-1.0 / (0.4 * rate_hz))
    drift = np.zeros((n, len(CHANNELS)))
    state = rng.normal(0.0, 0.8, len(CHANNELS))
    kicks = rng.normal(0.0, 0.8 * np.sqrt(1 - alpha**2), (n, len(CHANNELS)))
    for i in range(n):
        state = alpha * state + kicks[i]
        drift[i] = state
    return drift + rng.normal(0.0, 0.3, (n, len(CHANNELS)))


def synthesize_trial(subject: Subject, grasp_type: str, obj: str, trial: int,
                     rng: np.random.Generator, rate_hz: float = 50.0) -> Recording:
    """One raw CyberGlove-22 recording: rest, reach with pre-shape, close, hold, release."""
    hold = hold_posture_deg(subject, grasp_type, obj, rng)
    rest = np.clip(subject.rest_deg + rng.normal(0.0, 1.5, len(CHANNELS)), _LO, _HI)
    # Pre-shape: flexion about a third of the way to the hold, hand opened wider than needed.
    pre = rest + rng.uniform(0.25, 0.4) * (hold - rest)
    pre[_OPENING] = np.maximum(hold, rest)[_OPENING] + rng.uniform(3, 8)
    pre[_IDX["thumb_index.abduction"]] = max(hold[_IDX["thumb_index.abduction"]],
                                             rest[_IDX["thumb_index.abduction"]]) + 10
    pre = np.clip(pre, _LO, _HI)
    squeeze = hold + _FLEX * rng.uniform(0.5, 2.0)  # grip tightens a little while holding
    end = np.clip(rest + rng.normal(0.0, 2.0, len(CHANNELS)), _LO, _HI)
    s = subject.speed
    durations = {"rest": rng.uniform(0.9, 1.1), "reach": rng.uniform(0.6, 0.9) / s,
                 "close": rng.uniform(0.3, 0.5) / s, "hold": rng.uniform(0.9, 1.1),
                 "release": rng.uniform(0.5, 0.7) / s}
    counts = {k: max(2, int(round(v * rate_hz))) for k, v in durations.items()}
    segments = [
        np.repeat(rest[None], counts["rest"], axis=0),
        _min_jerk(rest, pre, counts["reach"]),
        _min_jerk(pre, hold, counts["close"]),
        _min_jerk(hold, squeeze, counts["hold"]),
        _min_jerk(squeeze, end, counts["release"]),
    ]
    angles = np.vstack(segments)
    n = angles.shape[0]
    angles = np.clip(angles + _tremor(rng, n, rate_hz), _LO, _HI)
    phases = tuple(p for p in ("rest", "reach", "close", "hold", "release")
                   for _ in range(counts[p]))
    raw = subject.sensor.to_raw(angles, rng)
    meta = {"subject": subject.name, "trial": int(trial), "grasp_type": grasp_type,
            "object": obj, "hand_length_m": round(subject.hand_length_m, 4),
            "generator": "graspsim.glove.synthetic"}
    return Recording(np.arange(n) / rate_hz, raw, CHANNELS, "raw", "cyberglove22", rate_hz,
                     (grasp_type,) * n, phases, meta, f"<synthetic {subject.name} {grasp_type}>")


def synthesize_calibration(subject: Subject, rng: np.random.Generator, rate_hz: float = 50.0,
                           pose_error_deg: float = 3.0, hold_s: float = 1.5,
                           move_s: float = 0.6) -> Recording:
    """A calibration session: the subject moves into and holds each calibration pose.

    ``label`` names the pose, ``phase`` is ``reach`` while moving and ``hold`` while holding.
    ``pose_error_deg`` is how far a person's held pose is from the reference angles.
    """
    current = _vec(REFERENCE_POSES_DEG["relaxed"])
    parts, labels, phases = [], [], []
    for pose in CALIBRATION_POSES:
        target = _vec(REFERENCE_POSES_DEG[pose]) + rng.normal(0.0, pose_error_deg, len(CHANNELS))
        n_move, n_hold = int(round(move_s * rate_hz)), int(round(hold_s * rate_hz))
        parts += [_min_jerk(current, target, n_move), np.repeat(target[None], n_hold, axis=0)]
        labels += [pose] * (n_move + n_hold)
        phases += ["reach"] * n_move + ["hold"] * n_hold
        current = target
    angles = np.vstack(parts)
    n = angles.shape[0]
    angles = angles + _tremor(rng, n, rate_hz) * (0.3 if pose_error_deg < 1 else 1.0)
    raw = subject.sensor.to_raw(angles, rng)
    meta = {"subject": subject.name, "kind": "calibration", "poses": " ".join(CALIBRATION_POSES),
            "generator": "graspsim.glove.synthetic"}
    return Recording(np.arange(n) / rate_hz, raw, CHANNELS, "raw", "cyberglove22", rate_hz,
                     tuple(labels), tuple(phases), meta, f"<synthetic {subject.name} calibration>")


def synthesize_subject_set(subject: Subject, n_trials: int, rng: np.random.Generator,
                           rate_hz: float = 50.0, subject_index: int = 0) -> list[Recording]:
    """All trials of one subject: every grasp type ``n_trials`` times, objects alternating."""
    out = []
    for gtype in GRASP_TYPES:
        objects = OBJECTS_BY_TYPE[gtype]
        for t in range(n_trials):
            obj = objects[(t + subject_index) % len(objects)]
            out.append(synthesize_trial(subject, gtype, obj, t + 1, rng, rate_hz))
    return out


def write_synthetic_set(out_dir: str | Path, n_subjects: int = 8, n_trials: int = 10,
                        seed: int = 2004, rate_hz: float = 50.0, prefix: str = "s") -> dict:
    """Write ``<out>/<prefix>NN/<type>_<nn>.csv``, ``calibration.csv`` and ``calibration.yaml``."""
    out_dir = Path(out_dir)
    root = np.random.default_rng(seed)
    seeds = root.integers(0, 2**63 - 1, n_subjects)
    files = 0
    for s in range(n_subjects):
        rng = np.random.default_rng(int(seeds[s]))
        subject = make_subject(f"{prefix}{s + 1:02d}", rng)
        folder = out_dir / subject.name
        cal_rec = synthesize_calibration(subject, rng, rate_hz)
        write_recording(cal_rec, folder / "calibration.csv")
        Calibration.fit(cal_rec).save(folder / "calibration.yaml")
        for rec in synthesize_subject_set(subject, n_trials, rng, rate_hz, s):
            write_recording(rec, folder / f"{rec.meta['grasp_type']}_{rec.meta['trial']:02d}.csv")
            files += 1
        files += 1
    return {"subjects": n_subjects, "trials_per_type": n_trials, "files": files,
            "seed": seed, "rate_hz": rate_hz}
