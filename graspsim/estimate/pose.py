"""Complete a human hand posture over all 22 CyberGlove-22 joints from any glove layout.

Channels the glove measures are copied; the DIP joints an 18-sensor glove lacks follow the
physiological coupling DIP ≈ 2/3 PIP (design.md, glove issue); anything else unmeasured
stays at 0 (the human hand's zero pose).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from graspsim.types import CYBERGLOVE22_CHANNELS

#: DIP flexion as a fraction of PIP flexion when the glove has no DIP sensor.
DIP_PER_PIP = 2.0 / 3.0


class HumanPoseCompleter:
    """Maps angles over a glove's channels to a (…, 22) vector over CYBERGLOVE22_CHANNELS."""

    def __init__(self, channels: Sequence[str]):
        self.channels = tuple(channels)
        target = {n: i for i, n in enumerate(CYBERGLOVE22_CHANNELS)}
        pairs = [(i, target[c]) for i, c in enumerate(self.channels) if c in target]
        self._src = np.array([s for s, _ in pairs], dtype=int)
        self._dst = np.array([d for _, d in pairs], dtype=int)
        measured = set(self.channels)
        self._dip = [
            (target[f"{finger}.pip"], target[f"{finger}.dip"])
            for finger in ("index", "middle", "ring", "little")
            if f"{finger}.dip" not in measured and f"{finger}.pip" in measured
        ]

    def complete(self, angles: np.ndarray) -> np.ndarray:
        """Full 22-joint posture (radians) from angles over this completer's channels."""
        angles = np.asarray(angles, dtype=float)
        out = np.zeros((*angles.shape[:-1], len(CYBERGLOVE22_CHANNELS)))
        out[..., self._dst] = angles[..., self._src]
        for pip, dip in self._dip:
            out[..., dip] = DIP_PER_PIP * out[..., pip]
        return out
