"""Named glove channel layouts: CyberGlove-18, CyberGlove-22 and user layouts from YAML."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from graspsim.errors import SpecError, UnknownNameError
from graspsim.model.fields import read_yaml_mapping
from graspsim.types import CYBERGLOVE18_CHANNELS, CYBERGLOVE22_CHANNELS, STRETCH9_CHANNELS

#: Units a layout or recording may declare.
UNITS = ("raw", "deg", "rad")


@dataclass(frozen=True)
class Layout:
    """An ordered set of glove channels with the units their values come in."""

    name: str
    channels: tuple[str, ...]
    units: str = "raw"

    def __post_init__(self) -> None:
        if len(set(self.channels)) != len(self.channels):
            raise SpecError(self.name, "channels", "channel names must be unique")
        if self.units not in UNITS:
            raise SpecError(self.name, "units", f"expected one of {UNITS}, got {self.units!r}")

    def __len__(self) -> int:
        return len(self.channels)

    def index(self, channel: str) -> int:
        """Position of a channel in this layout."""
        try:
            return self.channels.index(channel)
        except ValueError:
            raise UnknownNameError(f"channel of layout {self.name}", channel,
                                   self.channels) from None


CYBERGLOVE18 = Layout("cyberglove18", CYBERGLOVE18_CHANNELS)
CYBERGLOVE22 = Layout("cyberglove22", CYBERGLOVE22_CHANNELS)
#: The stretch-sensing glove of seed 001: nine 16-bit ADC channels (docs/stretch-glove.md).
STRETCH9 = Layout("stretch9", STRETCH9_CHANNELS)
LAYOUTS: dict[str, Layout] = {CYBERGLOVE18.name: CYBERGLOVE18, CYBERGLOVE22.name: CYBERGLOVE22,
                              STRETCH9.name: STRETCH9}


def get_layout(name_or_path: str | Path) -> Layout:
    """Return a built-in layout by name, or load a user layout from a YAML file."""
    if isinstance(name_or_path, str) and name_or_path in LAYOUTS:
        return LAYOUTS[name_or_path]
    path = Path(name_or_path)
    if path.suffix in (".yaml", ".yml") and path.is_file():
        return load_layout(path)
    raise UnknownNameError("glove layout", str(name_or_path), list(LAYOUTS))


def load_layout(path: str | Path) -> Layout:
    """Load a user layout: YAML with ``name``, ``channels`` (list of names) and ``units``."""
    path = Path(path)
    data = read_yaml_mapping(path, "layout (name, channels, units)")
    channels = data.get("channels")
    if not isinstance(channels, list) or not channels or not all(
        isinstance(c, str) for c in channels
    ):
        raise SpecError(path, "channels", "expected a non-empty list of channel names")
    name = str(data.get("name", path.stem))
    return Layout(name, tuple(channels), str(data.get("units", "raw")))


def layout_for_sensor_count(n: int) -> Layout:
    """The CyberGlove layout with ``n`` sensors (18 or 22)."""
    for layout in (CYBERGLOVE18, CYBERGLOVE22):
        if len(layout) == n:
            return layout
    raise UnknownNameError("CyberGlove sensor count", str(n), ["18", "22"])


def layout_name_for(channels: tuple[str, ...]) -> str:
    """Name of the built-in layout with exactly these channels, else ``custom``."""
    for layout in LAYOUTS.values():
        if layout.channels == tuple(channels):
            return layout.name
    return "custom"
