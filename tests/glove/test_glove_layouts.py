"""Layouts: built-in CyberGlove sets and user layouts from YAML."""

import pytest

from graspsim.errors import SpecError, UnknownNameError
from graspsim.glove.layouts import get_layout, layout_for_sensor_count
from graspsim.types import CYBERGLOVE18_CHANNELS, CYBERGLOVE22_CHANNELS


def test_builtin_layouts():
    assert get_layout("cyberglove22").channels == CYBERGLOVE22_CHANNELS
    assert layout_for_sensor_count(18).channels == CYBERGLOVE18_CHANNELS
    with pytest.raises(UnknownNameError, match="cyberglove18"):
        get_layout("dataglove5")


def test_user_layout_yaml(tmp_path):
    (tmp_path / "five.yaml").write_text(
        "name: five\nunits: deg\nchannels: [thumb.mcp, index.mcp, middle.mcp, ring.mcp, "
        "little.mcp]\n")
    layout = get_layout(tmp_path / "five.yaml")
    assert layout.name == "five" and layout.units == "deg" and len(layout) == 5
    assert layout.index("ring.mcp") == 3
    (tmp_path / "bad.yaml").write_text("name: bad\nchannels: [a, a]\n")
    with pytest.raises(SpecError, match="unique"):
        get_layout(tmp_path / "bad.yaml")
