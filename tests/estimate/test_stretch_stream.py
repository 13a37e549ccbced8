"""Stretch glove into the product: the synergy mapping and the angle stream (the pipeline run
over a pty is in tests/glove/test_stretch_e2e.py)."""

import numpy as np
import pytest

from graspsim.errors import GraspSimError
from graspsim.estimate.stretch_stream import (
    StretchAngleStream,
    to_human_angles,
)
from graspsim.types import CYBERGLOVE22_CHANNELS, STRETCH9_CHANNELS, STRETCH_JOINTS, GloveFrame


def test_synergy_rule_for_the_unsensed_fingers():
    q = np.zeros(10)
    q[STRETCH_JOINTS.index("middle.mcp_flex")] = 0.9
    q[STRETCH_JOINTS.index("middle.pip")] = 0.6
    q[STRETCH_JOINTS.index("index.mcp_abd")] = 0.1
    q[STRETCH_JOINTS.index("middle.mcp_abd")] = -0.05
    out = dict(zip(CYBERGLOVE22_CHANNELS, to_human_angles(q), strict=True))
    assert out["ring.mcp"] == pytest.approx(0.6) and out["little.mcp"] == pytest.approx(0.36)
    assert out["middle.dip"] == pytest.approx(0.4) and out["ring.dip"] == pytest.approx(0.4 * 2 / 3)
    assert out["middle_index.abduction"] == pytest.approx(0.15)
    assert out["wrist.flexion"] == 0.0


class _Est:
    def __init__(self, filt):
        self.kalman_ = {"large": None}
        self._f = filt

    def joint_filter(self, group):
        return self._f


class _Echo:
    def step(self, y):
        return np.concatenate([y, [0.0]])


def test_stream_removes_the_zero_pose_bias_and_rejects_other_gloves():
    stream = StretchAngleStream(_Est(_Echo()), "large", zero_frames=3)
    frames = [GloveFrame(i / 60, i, np.full(9, 100.0 + (i >= 3) * 0.5), STRETCH9_CHANNELS)
              for i in range(5)]
    out = list(stream(iter(frames)))  # the three zero-pose frames only set the bias
    assert [f.seq for f in out] == [3, 4] and [f.units for f in out] == ["rad"] * 2
    assert out[1].values[CYBERGLOVE22_CHANNELS.index("thumb.rotation")] == pytest.approx(0.5)
    with pytest.raises(GraspSimError, match="stretch9"):
        list(StretchAngleStream(_Est(_Echo()), "large")(
            iter([GloveFrame(0.0, 0, np.zeros(22), CYBERGLOVE22_CHANNELS)])))
