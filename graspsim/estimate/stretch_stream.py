"""Stretch-glove frames -> Kalman joint angles -> human-hand joint angles, for the pipeline.

The stream's first ``zero_frames`` frames must be the worn hand held flat (the zero pose):
their median is the sensor bias of Eq. 1, and they are not passed on (a flat hand is not a
rest posture the grasp segmenter should learn). Each later frame runs one Kalman step on the
estimator's observation (counts minus the bias, or for ``personal`` the linearised elongation
divided by the wearer's gain, which needs the subject file's gain and glove-off counts); the ten
estimated joints become the CyberGlove-22 channel names the human hand and the mappings use.
Unsensed joints follow the seed's synergy rule: ring = 2/3 and little = 2/5 of the middle
finger's joint angles (and of the index-middle spread); DIP = 2/3 PIP; wrist and palm arch 0.
"""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np

from graspsim.errors import GraspSimError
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
    """Turn raw stretch9 frames into human-hand angle frames with one group's Kalman filter.

    ``personal``: the wearer's ``gain``, ``rest_counts`` and ``hand_length_mm`` (from
    ``personal.subject_observation``), required when the estimator's observation is not counts.
    """

    def __init__(self, estimator, group: str, zero_frames: int = 60,
                 personal: dict | None = None):
        if group not in estimator.kalman_:
            raise GraspSimError(f"unknown hand-size group {group!r} (known: small, large)")
        self.observation = getattr(estimator, "observation", "counts")
        if self.observation != "counts" and personal is None:
            raise GraspSimError(f"the {self.observation} observation needs the wearer's gain "
                                "and glove-off counts (a format-2 subject file)")
        self.estimator = estimator
        self.personal = personal
        self.filter = estimator.joint_filter(group)
        self.zero_frames = zero_frames
        self.bias: np.ndarray | None = None

    def observe(self, values: np.ndarray) -> np.ndarray:
        """The Kalman observation of one raw frame (9,), once the bias is known."""
        if self.observation == "counts":
            return values - self.bias
        p = self.personal
        return self.estimator.observe(values[None], self.bias, p["rest_counts"],
                                      p["hand_length_mm"], p["gain"])[0]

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
            q = self.filter.step(self.observe(np.asarray(frame.values, float)))
            angles = to_human_angles(q)
            yield GloveFrame(frame.time, frame.seq, angles, CYBERGLOVE22_CHANNELS, "rad")
