"""Stretch-glove frames -> Kalman joint angles -> human-hand joint angles, for the pipeline.

The stream's first ``zero_frames`` frames must be the worn hand held flat (the zero pose):
their median is the sensor bias of Eq. 1, and they are not passed on (a flat hand is not a
rest posture the grasp segmenter should learn). Each later frame runs one Kalman step; the ten
estimated joints become the CyberGlove-22 channel names the human hand and the mappings use.
Unsensed joints follow the seed's synergy rule: ring = 2/3 and little = 2/5 of the middle
finger's joint angles (and of the index-middle spread); DIP = 2/3 PIP; wrist and palm arch 0.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from graspsim.errors import GraspSimError, RecordingError
from graspsim.types import CYBERGLOVE22_CHANNELS, STRETCH9_CHANNELS, STRETCH_JOINTS, GloveFrame

RING_SYNERGY = 2.0 / 3.0
LITTLE_SYNERGY = 2.0 / 5.0
DIP_RATIO = 2.0 / 3.0
_C = {c: i for i, c in enumerate(CYBERGLOVE22_CHANNELS)}
_J = {j: i for i, j in enumerate(STRETCH_JOINTS)}


def to_human_angles(q: np.ndarray) -> np.ndarray:
    """Ten stretch-glove joint angles (rad) -> the 22 human-hand channels (rad)."""
    out = np.zeros(len(CYBERGLOVE22_CHANNELS))
    out[_C["thumb.rotation"]] = q[_J["thumb.cmc_flex"]]
    out[_C["thumb_index.abduction"]] = q[_J["thumb.cmc_abd"]]
    out[_C["thumb.mcp"]] = q[_J["thumb.mcp"]]
    out[_C["thumb.ip"]] = q[_J["thumb.ip"]]
    for f in ("index", "middle"):
        out[_C[f"{f}.mcp"]] = q[_J[f"{f}.mcp_flex"]]
        out[_C[f"{f}.pip"]] = q[_J[f"{f}.pip"]]
        out[_C[f"{f}.dip"]] = DIP_RATIO * q[_J[f"{f}.pip"]]
    spread = q[_J["index.mcp_abd"]] - q[_J["middle.mcp_abd"]]
    out[_C["middle_index.abduction"]] = spread
    for f, k in (("ring", RING_SYNERGY), ("little", LITTLE_SYNERGY)):
        for joint in ("mcp", "pip", "dip"):
            out[_C[f"{f}.{joint}"]] = k * out[_C[f"middle.{joint}"]]
    out[_C["ring_middle.abduction"]] = RING_SYNERGY * spread
    out[_C["little_ring.abduction"]] = LITTLE_SYNERGY * spread
    return out


class StretchAngleStream:
    """Turn raw stretch9 frames into human-hand angle frames with one group's Kalman filter."""

    def __init__(self, estimator, group: str, zero_frames: int = 60):
        if group not in estimator.kalman_:
            raise GraspSimError(f"unknown hand-size group {group!r} (known: small, large)")
        self.filter = estimator.joint_filter(group)
        self.zero_frames = zero_frames
        self.bias: np.ndarray | None = None

    def __call__(self, frames: Iterator[GloveFrame]) -> Iterator[GloveFrame]:
        """Yield one angle frame per raw frame after the zero-pose frames."""
        held: list[np.ndarray] = []
        for frame in frames:
            if tuple(frame.channels) != STRETCH9_CHANNELS:
                raise GraspSimError(f"frame {frame.seq}: expected stretch9 channels, got "
                                    f"{len(frame.channels)} channels")
            if self.bias is None:
                held.append(np.asarray(frame.values, float))
                if len(held) >= self.zero_frames:
                    self.bias = np.median(held, axis=0)
                continue
            q = self.filter.step(np.asarray(frame.values, float) - self.bias)
            angles = to_human_angles(q)
            yield GloveFrame(frame.time, frame.seq, angles, CYBERGLOVE22_CHANNELS, "rad")


def _estimator(seed: int = 1, n: int = 13):
    import warnings

    from graspsim.estimate.personal import StretchEstimator, synthetic_population

    warnings.filterwarnings("ignore", module="sklearn")
    _, pop = synthetic_population(n, np.random.default_rng(seed))
    return StretchEstimator().fit(pop)


def open_stretch_source(spec: str, subject: str | None = None, baud: int = 115200,
                        seed: int = 0, seconds: float | None = None, speed: float = 1.0):
    """A pipeline source for the stretch glove: ``replay:FILE``, ``serial:PORT``, ``emulate``."""
    from graspsim.pipeline_sources import SessionSource, _timed, _until_stall

    kind, _, arg = spec.partition(":")
    if kind not in ("replay", "serial", "emulate"):
        raise GraspSimError(f"--glove stretch --source {spec!r}: expected replay:FILE, "
                            "serial:PORT or emulate")
    estimator = _estimator()
    group = None
    if subject:
        from graspsim.estimate.personal import load_subject

        group = load_subject(subject).get("group")
        if group not in ("small", "large"):
            raise GraspSimError(f"{subject}: group: expected small or large, got {group!r}")
    closers = []
    labels = None
    if kind == "replay":
        from graspsim.glove.recording_io import read_recording
        from graspsim.glove.source import RecordingSource

        rec = read_recording(arg)
        if rec.channels != STRETCH9_CHANNELS or rec.units != "raw":
            raise RecordingError(f"{arg}: expected a raw stretch9 recording")
        frames: Iterator[GloveFrame] = iter(RecordingSource(rec))
        name = str(Path(arg))
    elif kind == "serial":
        from graspsim.glove.stretch_serial import StretchSerialGlove

        if not arg:
            raise GraspSimError("--source serial:PORT needs a port")
        glove = StretchSerialGlove(arg, baud=baud).open()
        frames = _timed(iter(glove), seconds)
        closers.append(glove.close)
        name = f"serial:{arg}"
    else:
        from graspsim.glove import stretch_synthetic as ss
        from graspsim.glove.stretch_emulator import StretchGloveEmulator
        from graspsim.glove.stretch_serial import StretchSerialGlove

        rng = np.random.default_rng(seed)
        wearer = ss.make_stretch_subject("emulated", rng)
        if group is None:
            session, _ = ss.session_with_truth(wearer, rng, cycles=1, free_s=0)
            group = estimator.personalise(session)["group"]
        # the wearer holds the hand flat for 1 s, then performs each grasp type once
        grasps, grasp_labels = ss.grasp_motion(rng)
        jitter = rng.normal(0.0, ss.ANCHOR_STD, 9)
        still = np.deg2rad(0.4) * rng.standard_normal((60, ss.N_JOINTS))
        values = np.vstack([ss.sensor_counts(wearer, still, rng, jitter),
                            ss.sensor_counts(wearer, grasps, rng, jitter)])
        truth = ("rest",) * len(still) + grasp_labels
        emulator = StretchGloveEmulator(values, rate_hz=60.0 * speed, rng=rng).start()
        glove = StretchSerialGlove(emulator.port, baud=baud).open()
        frames = itertools.islice(_until_stall(glove), len(values) - 2)
        if seconds is not None:
            frames = _timed(frames, seconds)
        closers += [glove.close, emulator.stop]
        name = f"emulate:{emulator.port}"
        labels = truth[:len(values) - 2]
    if group is None:
        raise GraspSimError("--glove stretch: name the wearer's --subject file (from "
                            "`graspsim glove personalise`) for its hand-size group")
    stream = StretchAngleStream(estimator, group)
    return SessionSource(name, stream(frames), CYBERGLOVE22_CHANNELS, 60.0, "rad", None, False,
                         closers=closers, labels=labels)
