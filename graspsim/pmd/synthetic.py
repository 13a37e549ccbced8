"""Synthetic PMD sessions: a virtual person moves the joints of each Table I group, the rest
of the hand still, through a CyberGlove (raw 8-bit readings), thinned as a live session is.

Motion model (per subject, all draws from one explicit generator): the moving fingers follow
random waypoints reached along minimum-jerk paths (0.4–1.2 s apart). A finger's flexion
joints share a "curl" level (MCP and PIP ± 15 % of the range each, DIP ≈ 2/3 PIP as a
human's); when several fingers move, their curls share a common part with weight ``ρ``
(finger enslaving, drawn per subject in 0.3–0.7); abduction wanders independently within a
range that narrows as the finger curls. The little finger, which the SAH lacks, follows half
the ring finger's curl. Still joints hold the subject's rest posture with tremor and drift.
Joints travel across a subject-specific comfortable part (80–100 %) of the human range of
``glove.postures``.

Two couplings follow what seed 000 reads off its data (§III.B, Tables III–IV, Fig. 7):

- **index–middle**: the two fingers move as one. Their curls share a part ``κ`` (drawn per
  subject in 0.7–0.9), and a moved finger drags its still partner by ``κ`` of its own
  motion (the glove sees the partner move). Their 3-PMD lines are then nearly parallel
  (seed: 5.8°), while ring and thumb keep lines of their own (seed: 86–89°).
- **thumb**: roll (opposition), abduction and flexion follow one "opposition" level with a
  shared part ``τ`` (drawn per subject in 0.6–0.8): the thumb's joint segments point the same
  way (Fig. 7), so its motion is one PMD instead of spreading over several.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from graspsim.errors import GraspSimError
from graspsim.glove.postures import limits_for
from graspsim.glove.recording_io import write_recording
from graspsim.glove.synthetic import Subject, _min_jerk, _tremor, make_subject
from graspsim.pmd.protocol import (
    JOINT_GROUPS,
    SESSION_PARAMS,
    JointGroup,
    ProtocolParams,
    group_sizes,
    thin_mask,
)
from graspsim.types import CYBERGLOVE22_CHANNELS, Recording

CHANNELS = CYBERGLOVE22_CHANNELS
_IDX = {c: i for i, c in enumerate(CHANNELS)}
_LO = np.array([limits_for(c)[0] for c in CHANNELS])
_HI = np.array([limits_for(c)[1] for c in CHANNELS])
_ABDUCTION = {"index": "middle_index.abduction", "ring": "ring_middle.abduction"}
GENERATOR = "graspsim.pmd.synthetic"
#: spread (share of the range, 1 σ) of each flexion joint around its finger's curl level
JOINT_SPREAD = 0.3


class PmdSubject:
    """A synthetic person for PMD sessions: glove subject + motion habits."""

    def __init__(self, subject: Subject, rng: np.random.Generator,
                 enslaving: float | None = None):
        self.subject = subject
        drawn = float(rng.uniform(0.3, 0.7))
        self.enslaving = drawn if enslaving is None else float(enslaving)
        self.index_middle = float(rng.uniform(0.7, 0.9))  # κ: index and middle move as one
        self.thumb_synergy = float(rng.uniform(0.6, 0.8))  # τ: thumb joints share opposition
        span = _HI - _LO
        self.lo = _LO + span * rng.uniform(0.0, 0.1, len(CHANNELS))
        self.hi = _HI - span * rng.uniform(0.0, 0.1, len(CHANNELS))
        self.rest = np.clip(subject.rest_deg, self.lo, self.hi)

    @property
    def name(self) -> str:
        """The subject's name."""
        return self.subject.name

    def _waypoint(self, grp: JointGroup, rng: np.random.Generator) -> np.ndarray:
        q = self.rest.copy()
        moving = set(grp.glove_channels)
        span = self.hi - self.lo
        common = rng.uniform()
        curls = {}
        for f in grp.fingers:
            curls[f] = float(np.clip(self.enslaving * common
                                     + (1 - self.enslaving) * rng.uniform(), 0, 1))
        kappa = self.index_middle
        if "index" in curls and "middle" in curls:  # one shared curl, a little apart
            pair = 0.5 * (curls["index"] + curls["middle"])
            for f in ("index", "middle"):
                curls[f] = kappa * pair + (1 - kappa) * curls[f]

        def put(channel: str, level: float) -> None:
            if channel in moving:
                i = _IDX[channel]
                q[i] = self.lo[i] + span[i] * float(np.clip(level, 0.0, 1.0))

        for f, c in curls.items():
            if f == "thumb":
                tau = self.thumb_synergy
                opp = rng.uniform()
                put("thumb.rotation", opp + rng.normal(0, 0.05))
                put("thumb_index.abduction", tau * opp + (1 - tau) * rng.uniform())
                put("thumb.mcp", tau * opp + (1 - tau) * c + rng.normal(0, JOINT_SPREAD))
                put("thumb.ip", tau * opp + (1 - tau) * c + rng.normal(0, JOINT_SPREAD))
                continue
            put(f"{f}.mcp", c + rng.normal(0, JOINT_SPREAD))
            put(f"{f}.pip", c + rng.normal(0, JOINT_SPREAD))
            if f"{f}.dip" in moving:
                i, p = _IDX[f"{f}.dip"], _IDX[f"{f}.pip"]
                q[i] = 2.0 / 3.0 * q[p] + rng.normal(0.0, 3.0)
            if f in _ABDUCTION:
                put(_ABDUCTION[f], rng.uniform() * (1.0 - 0.5 * c))
        for leader, partner in (("index", "middle"), ("middle", "index")):
            if leader in curls and partner not in curls:  # the still partner is dragged along
                for j in ("mcp", "pip", "dip"):
                    li, pi = _IDX[f"{leader}.{j}"], _IDX[f"{partner}.{j}"]
                    q[pi] = self.rest[pi] + kappa * (q[li] - self.rest[li])
        if "ring" in curls:  # the little finger is dragged along by half the ring's curl
            for j in ("mcp", "pip", "dip"):
                li, ri = _IDX[f"little.{j}"], _IDX[f"ring.{j}"]
                q[li] = self.rest[li] + 0.5 * (q[ri] - self.rest[ri])
        return np.clip(q, _LO, _HI)

    def trajectory(self, grp: JointGroup, n_waypoints: int, rng: np.random.Generator,
                   rate_hz: float) -> np.ndarray:
        """True angles (frames, 22) in degrees for ``n_waypoints`` movements of ``grp``."""
        current = self.rest.copy()
        parts = [current[None]]
        for _ in range(n_waypoints):
            target = self._waypoint(grp, rng)
            n = max(2, int(round(rng.uniform(0.4, 1.2) * rate_hz)))
            parts.append(_min_jerk(current, target, n))
            current = target
        angles = np.vstack(parts)
        return np.clip(angles + _tremor(rng, len(angles), rate_hz), _LO, _HI)


def make_pmd_subject(name: str, rng: np.random.Generator,
                     enslaving: float | None = None) -> PmdSubject:
    """Draw a subject (glove sensor model, rest posture, motion habits; ``enslaving`` fixed)."""
    return PmdSubject(make_subject(name, rng), rng, enslaving)


def group_meta(grp: JointGroup, target: int, params: ProtocolParams) -> dict:
    """Recording metadata that ties a group recording to the protocol."""
    return {"pmd_group": grp.id, "pmd_group_label": grp.label,
            "pmd_joints": " ".join(grp.joints), "pmd_target": int(target),
            "pmd_alpha": params.alpha, "pmd_N": params.n, "pmd_scale": params.scale,
            "pmd_thin_deg": params.thin_deg}


def synthesize_group(subject: PmdSubject, grp: JointGroup, target: int,
                     params: ProtocolParams, rng: np.random.Generator,
                     rate_hz: float = 100.0) -> Recording:
    """Raw frames of one group that count after thinning, exactly ``target`` of them."""
    cal = subject.subject.sensor.true_calibration()
    kept_raw: list[np.ndarray] = []
    kept_t: list[np.ndarray] = []
    last = None
    t0 = 0.0
    total = 0
    while total < target:
        angles = subject.trajectory(grp, 8, rng, rate_hz)
        raw = subject.subject.sensor.to_raw(angles, rng)
        deg = np.rad2deg(cal.apply(raw, CHANNELS))
        keep = thin_mask(deg, params.thin_deg, last)
        if keep.any():
            last = deg[np.flatnonzero(keep)[-1]]
        kept_raw.append(raw[keep])
        kept_t.append(t0 + np.flatnonzero(keep) / rate_hz)
        t0 += len(raw) / rate_hz
        total += int(keep.sum())
    values = np.vstack(kept_raw)[:target]
    times = np.concatenate(kept_t)[:target]
    meta = {"subject": subject.name, **group_meta(grp, target, params), "generator": GENERATOR}
    return Recording(times, values, CHANNELS, "raw", "cyberglove22", rate_hz, None, None, meta,
                     f"<synthetic {subject.name} group {grp.id}>")


def synthesize_session(subject: PmdSubject, params: ProtocolParams, rng: np.random.Generator,
                       rate_hz: float = 100.0,
                       groups: tuple[JointGroup, ...] = JOINT_GROUPS) -> list[Recording]:
    """All groups of one subject, sized by Eq. (1) with ``params``."""
    sizes = group_sizes(params)
    return [synthesize_group(subject, g, sizes[g.id], params, rng, rate_hz) for g in groups]


def group_filename(gid: int) -> str:
    """File name of a group recording inside a session folder."""
    return f"group_{gid:02d}.csv"


def write_pmd_session(out_dir: str | Path, n_subjects: int = 3, seed: int = 13,
                      params: ProtocolParams = SESSION_PARAMS,
                      rate_hz: float = 100.0, prefix: str = "p",
                      enslaving: float | None = None) -> dict:
    """Write ``<out>/<prefix>NN/group_NN.csv`` + ``calibration.yaml`` per synthetic subject.

    ``enslaving`` fixes every subject's finger coupling (drawn in 0.3–0.7 otherwise).
    """
    if enslaving is not None and not 0.0 <= enslaving <= 1.0:
        raise GraspSimError(f"pmd synth: enslaving must be in 0..1, got {enslaving}")
    out_dir = Path(out_dir)
    root = np.random.default_rng(seed)
    seeds = root.integers(0, 2**63 - 1, n_subjects)
    frames = files = 0
    for s in range(n_subjects):
        rng = np.random.default_rng(int(seeds[s]))
        subject = make_pmd_subject(f"{prefix}{s + 1:02d}", rng, enslaving)
        folder = out_dir / subject.name
        folder.mkdir(parents=True, exist_ok=True)
        subject.subject.sensor.true_calibration().save(folder / "calibration.yaml")
        for rec in synthesize_session(subject, params, rng, rate_hz):
            write_recording(rec, folder / group_filename(rec.meta["pmd_group"]))
            frames += len(rec)
            files += 1
    return {"subjects": n_subjects, "files": files, "samples": frames, "seed": seed,
            "rate_hz": rate_hz, "protocol": params.to_dict()}


def group_stream(subject: PmdSubject, grp: JointGroup, target: int, params: ProtocolParams,
                 rng: np.random.Generator, rate_hz: float = 100.0,
                 margin: float = 0.2) -> np.ndarray:
    """Unthinned raw frames of one group holding ``target`` counted frames plus ``margin``.

    What an emulated glove plays while a guided session records the group.
    """
    cal = subject.subject.sensor.true_calibration()
    parts: list[np.ndarray] = []
    counted, last = 0, None
    while counted < target * (1.0 + margin):
        raw = subject.subject.sensor.to_raw(subject.trajectory(grp, 8, rng, rate_hz), rng)
        deg = np.rad2deg(cal.apply(raw, CHANNELS))
        keep = thin_mask(deg, params.thin_deg, last)
        if keep.any():
            last = deg[np.flatnonzero(keep)[-1]]
        counted += int(keep.sum())
        parts.append(raw)
    return np.vstack(parts)
