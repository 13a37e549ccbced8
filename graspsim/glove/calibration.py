"""Per-user linear glove calibration raw -> radians, fitted by least squares from poses.

Model (per sensor i): ``angle_i = gain_i * (raw_i - offset_i)``, plus a thumb cross-coupling
term: the thumb-rotation sensor also bends when the thumb abducts, so
``angle_rot += k * (raw_abd - offset_abd)``. Applying it is one small matrix product,
``angles = raw @ M.T + b``, cheap enough to run per frame.
"""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from graspsim.errors import RecordingError, SpecError
from graspsim.model.fields import read_yaml_mapping
from graspsim.types import CYBERGLOVE18_CHANNELS, CYBERGLOVE22_CHANNELS, GloveFrame, Recording

FORMAT_TAG = "graspsim-calibration 1"
#: The cross-coupling term fitted by default: (target, source).
THUMB_COUPLING = ("thumb.rotation", "thumb_index.abduction")

_FINGERS = ("index", "middle", "ring", "little")


def _pose(**deg: float) -> dict[str, float]:
    return {k.replace("__", "."): v for k, v in deg.items()}


def _fingers(mcp: float, pip: float, dip: float) -> dict[str, float]:
    out = {}
    for f in _FINGERS:
        out.update({f"{f}.mcp": mcp, f"{f}.pip": pip, f"{f}.dip": dip})
    return out


#: Calibration poses with their reference angles in degrees (unlisted channels: 0).
#: flat/fist/thumb_in/thumb_out/spread/relaxed follow GraspIt!'s checklist (facts.md 1);
#: wrist_flex and wrist_side give the wrist sensors a second reference value.
REFERENCE_POSES_DEG: dict[str, dict[str, float]] = {
    "flat": {},
    "fist": {**_fingers(85, 100, 65), "thumb.rotation": 45, "thumb.mcp": 35, "thumb.ip": 45,
             "thumb_index.abduction": 15, "palm.arch": 25},
    "thumb_in": {"thumb.rotation": 75, "thumb.mcp": 40, "thumb.ip": 30,
                 "thumb_index.abduction": 10, "palm.arch": 10},
    "thumb_out": {"thumb.rotation": 5, "thumb_index.abduction": 60},
    "spread": {"middle_index.abduction": 15, "ring_middle.abduction": 12,
               "little_ring.abduction": 20, "thumb_index.abduction": 45, "thumb.rotation": 10},
    "relaxed": {**_fingers(25, 35, 22), "thumb.rotation": 30, "thumb.mcp": 15, "thumb.ip": 15,
                "thumb_index.abduction": 30, "middle_index.abduction": 5,
                "ring_middle.abduction": 4, "little_ring.abduction": 6, "palm.arch": 10,
                "wrist.flexion": 15},
    "wrist_flex": {"wrist.flexion": 45},
    "wrist_side": {"wrist.abduction": 20},
}
CALIBRATION_POSES: tuple[str, ...] = tuple(REFERENCE_POSES_DEG)


def reference_angles(pose: str, channels=CYBERGLOVE22_CHANNELS) -> np.ndarray:
    """Reference angles (rad) of a calibration pose over ``channels``."""
    if pose not in REFERENCE_POSES_DEG:
        from graspsim.errors import UnknownNameError

        raise UnknownNameError("calibration pose", pose, CALIBRATION_POSES)
    ref = REFERENCE_POSES_DEG[pose]
    return np.deg2rad([ref.get(c, 0.0) for c in channels])


@dataclass(frozen=True)
class Calibration:
    """Gain (rad/count) and offset (counts) per channel plus cross-coupling terms."""

    channels: tuple[str, ...]
    gain: np.ndarray
    offset: np.ndarray
    coupling: tuple[tuple[str, str, float], ...] = ()  # (target, source, k rad/count)
    meta: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        n = len(self.channels)
        if self.gain.shape != (n,) or self.offset.shape != (n,):
            raise SpecError(self.meta.get("source", "<calibration>"), "channels",
                            "gain/offset do not match channels")
        m = np.diag(self.gain.astype(float))
        b = -self.gain * self.offset
        for target, source, k in self.coupling:
            i, j = self.channels.index(target), self.channels.index(source)
            m[i, j] += k
            b[i] -= k * self.offset[j]
        object.__setattr__(self, "_matrix", m)
        object.__setattr__(self, "_bias", b)
        object.__setattr__(self, "_sub", {})

    # -- applying ---------------------------------------------------------------------------
    def _subset(self, channels: tuple[str, ...]) -> tuple[np.ndarray, np.ndarray]:
        cached = self._sub.get(channels)
        if cached is None:
            try:
                idx = [self.channels.index(c) for c in channels]
            except ValueError as exc:
                raise SpecError(self.meta.get("source", "<calibration>"), "channels",
                                f"calibration has no channel for {exc}") from None
            cached = (np.ascontiguousarray(self._matrix[np.ix_(idx, idx)].T), self._bias[idx])
            self._sub[channels] = cached
        return cached

    def apply(self, values_raw, channels: tuple[str, ...] | None = None) -> np.ndarray:
        """Raw values (..., n) -> radians; channels default to this calibration's or CG-18."""
        raw = np.asarray(values_raw, dtype=float)
        if channels is None:
            n = raw.shape[-1]
            channels = self.channels if n == len(self.channels) else (
                CYBERGLOVE18_CHANNELS if n == 18 else None)
            if channels is None:
                raise SpecError(self.meta.get("source", "<calibration>"), "channels",
                                f"cannot tell which {n} channels these values are")
        mt, b = self._subset(tuple(channels))
        return raw @ mt + b

    def apply_frame(self, frame: GloveFrame) -> GloveFrame:
        """Calibrate one frame: same time, seq and status, values in radians."""
        return GloveFrame(frame.time, frame.seq, self.apply(frame.values, frame.channels),
                          frame.channels, "rad", frame.status)

    def apply_recording(self, rec: Recording) -> Recording:
        """Calibrate a raw recording to radians (other fields kept)."""
        if rec.units != "raw":
            raise RecordingError(f"{rec.source}: calibration needs raw values, got {rec.units}")
        return Recording(rec.times, self.apply(rec.values, rec.channels), rec.channels, "rad",
                         rec.layout, rec.rate_hz, rec.labels, rec.phases, dict(rec.meta),
                         rec.source)

    def to_raw(self, angles, channels: tuple[str, ...] | None = None) -> np.ndarray:
        """Inverse of ``apply`` (unquantised raw values from radians)."""
        ang = np.asarray(angles, dtype=float)
        channels = tuple(channels or self.channels)
        mt, b = self._subset(channels)
        return np.linalg.solve(mt.T, (ang - b).T).T if ang.ndim > 1 else np.linalg.solve(
            mt.T, ang - b)

    # -- construction -----------------------------------------------------------------------
    @classmethod
    def nominal(cls, channels=CYBERGLOVE22_CHANNELS) -> Calibration:
        """A typical uncalibrated glove: ~0.6 deg/count, abduction/wrist sensors centred."""
        channels = tuple(channels)
        gain = np.array([np.deg2rad(0.4 if "abduction" in c else 0.6) for c in channels])
        offset = np.array([128.0 if ("abduction" in c and not c.startswith("thumb"))
                           or c.startswith("wrist") else 50.0 for c in channels])
        return cls(channels, gain, offset, (), {"kind": "nominal"})

    @classmethod
    def fit(cls, rec: Recording, coupling: tuple[tuple[str, str], ...] = (THUMB_COUPLING,),
            ) -> Calibration:
        """Least-squares fit from a calibration recording (labels name the pose of each frame).

        Per pose, the median raw vector of its frames (phase ``hold`` only, when phases are
        given) is matched to the pose's reference angles; medians make the fit robust to
        sensor dropouts and to the moves between poses.
        """
        if rec.units != "raw":
            raise RecordingError(f"{rec.source}: calibration recording must be raw, got "
                                 f"{rec.units}")
        tags = rec.labels if rec.labels is not None else rec.phases
        if tags is None:
            raise RecordingError(f"{rec.source}: calibration recording needs a label column "
                                 f"naming the pose ({', '.join(CALIBRATION_POSES)})")
        tags = np.asarray(tags)
        usable = np.ones(len(rec), bool)
        if rec.phases is not None and rec.labels is not None:
            usable = np.asarray(rec.phases) == "hold"
        poses = [p for p in CALIBRATION_POSES if np.any(usable & (tags == p))]
        if len(poses) < 3:
            raise RecordingError(f"{rec.source}: need at least 3 calibration poses, found "
                                 f"{poses} (known: {', '.join(CALIBRATION_POSES)})")
        raw = np.array([np.median(rec.values[usable & (tags == p)], axis=0) for p in poses])
        ref = np.array([reference_angles(p, rec.channels) for p in poses])
        channels = tuple(rec.channels)
        n = len(channels)
        gain, offset = np.zeros(n), np.zeros(n)
        residual = np.zeros(n)
        coupled = {t: s for t, s in coupling if t in channels and s in channels}
        order = sorted(range(n), key=lambda i: channels[i] in coupled)  # sources first
        terms = []
        for i in order:
            name = channels[i]
            if np.ptp(ref[:, i]) < 1e-9:
                raise RecordingError(f"{rec.source}: poses {poses} do not move {name}; "
                                     "add poses that do")
            cols = [raw[:, i]]
            if name in coupled:
                cols.append(raw[:, channels.index(coupled[name])])
            design = np.column_stack([*cols, np.ones(len(poses))])
            coef, *_ = np.linalg.lstsq(design, ref[:, i], rcond=None)
            residual[i] = float(np.sqrt(np.mean((design @ coef - ref[:, i]) ** 2)))
            gain[i] = coef[0]
            if abs(gain[i]) < 1e-9:
                raise RecordingError(f"{rec.source}: sensor {name} does not respond")
            if name in coupled:
                j = channels.index(coupled[name])
                k = float(coef[1])
                offset[i] = -(coef[-1] + k * offset[j]) / gain[i]
                terms.append((name, coupled[name], k))
            else:
                offset[i] = -coef[-1] / gain[i]
        meta = {"poses": poses, "rms_residual_deg": float(np.rad2deg(np.sqrt(np.mean(
            residual ** 2)))), "source_recording": rec.source}
        if "subject" in rec.meta:
            meta["subject"] = rec.meta["subject"]
        return cls(channels, gain, offset, tuple(terms), meta)

    # -- files ------------------------------------------------------------------------------
    def save(self, path: str | os.PathLike) -> Path:
        """Write the calibration as YAML."""
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        data = {
            "format": FORMAT_TAG,
            "model": "angle_rad = gain * (raw - offset) [+ k * (raw_source - offset_source)]",
            "channels": {c: {"gain": float(g), "offset": float(o)}
                         for c, g, o in zip(self.channels, self.gain, self.offset, strict=True)},
            "cross_coupling": [{"target": t, "source": s, "gain": float(k)}
                               for t, s, k in self.coupling],
            "meta": {k: v for k, v in self.meta.items() if k != "source"},
        }
        path.write_text(yaml.safe_dump(data, sort_keys=False))
        return path

    @classmethod
    def load(cls, path: str | os.PathLike) -> Calibration:
        """Read a calibration YAML written by ``save``; errors name the field."""
        path = Path(path)
        data = read_yaml_mapping(path, "calibration")
        if not isinstance(data.get("channels"), dict):
            raise SpecError(path, "channels", "expected a mapping channel -> {gain, offset}")
        channels, gain, offset = [], [], []
        for name, entry in data["channels"].items():
            try:
                g, o = float(entry["gain"]), float(entry["offset"])
            except (TypeError, KeyError, ValueError):
                raise SpecError(path, f"channels.{name}", "expected {gain: number, offset: "
                                "number}") from None
            if not (np.isfinite(g) and np.isfinite(o)) or g == 0:
                raise SpecError(path, f"channels.{name}", "gain must be finite and non-zero")
            channels.append(str(name))
            gain.append(g)
            offset.append(o)
        terms = []
        for n, term in enumerate(data.get("cross_coupling") or []):
            try:
                t, s, k = str(term["target"]), str(term["source"]), float(term["gain"])
            except (TypeError, KeyError, ValueError):
                raise SpecError(path, f"cross_coupling[{n}]", "expected target, source, "
                                "gain") from None
            if t not in channels or s not in channels:
                raise SpecError(path, f"cross_coupling[{n}]", "target/source not a channel")
            terms.append((t, s, k))
        meta = dict(data.get("meta") or {})
        meta["source"] = str(path)
        return cls(tuple(channels), np.array(gain), np.array(offset), tuple(terms), meta)
