import numpy as np

from graspsim.estimate import HumanPoseCompleter
from graspsim.types import CYBERGLOVE18_CHANNELS, CYBERGLOVE22_CHANNELS


def test_22_sensor_glove_is_copied_through():
    values = np.linspace(0.1, 2.2, 22)
    out = HumanPoseCompleter(CYBERGLOVE22_CHANNELS).complete(values)
    np.testing.assert_allclose(out, values)


def test_18_sensor_glove_gets_dip_from_pip():
    rng = np.random.default_rng(0)
    values = rng.uniform(0, 1.5, size=(5, 18))
    out = HumanPoseCompleter(CYBERGLOVE18_CHANNELS).complete(values)
    assert out.shape == (5, 22)
    pip = CYBERGLOVE18_CHANNELS.index("index.pip")
    dip = CYBERGLOVE22_CHANNELS.index("index.dip")
    np.testing.assert_allclose(out[:, dip], values[:, pip] * 2 / 3)
    mcp18, mcp22 = CYBERGLOVE18_CHANNELS.index("ring.mcp"), CYBERGLOVE22_CHANNELS.index("ring.mcp")
    np.testing.assert_allclose(out[:, mcp22], values[:, mcp18])
