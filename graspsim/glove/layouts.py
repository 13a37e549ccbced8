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
    """An ordered set of glove channels with the units their values come in.

    ``raw_range`` is the (low, high) every raw sensor value lies in (None: not known).
    """

    name: str
    channels: tuple[str, ...]
    units: str = "raw"
    raw_range: tuple[float, float] | None = None

    def __post_init__(self) -> None:
        if len(set(self.channels)) != len(self.channels):
            raise SpecError(self.name, "channels", "channel names must be unique")
        if self.units not in UNITS:
            raise SpecError(self.name, "units", f"expected one of {UNITS}, got {self.units!r}")
        if self.raw_range is not None and not (
                len(self.raw_range) == 2 and self.raw_range[0] < self.raw_range[1]):
            raise SpecError(self.name, "raw_range", f"expected [low, high] with low < high, got "
                            f"{self.raw_range!r}")

    def __len__(self) -> int:
        return len(self.channels)

    def index(self, channel: str) -> int:
        """Position of a channel in this layout."""
        try:
            return self.channels.index(channel)
        except ValueError:
            raise UnknownNameError(f"channel of layout {self.name}", channel,
                                   self.channels) from None


#: CyberGlove sensors are one byte each (0 is the record terminator: 1-254 on the wire).
CYBERGLOVE18 = Layout("cyberglove18", CYBERGLOVE18_CHANNELS, raw_range=(0.0, 255.0))
CYBERGLOVE22 = Layout("cyberglove22", CYBERGLOVE22_CHANNELS, raw_range=(0.0, 255.0))
#: The stretch-sensing glove of seed 001: nine 16-bit ADC channels (docs/stretch-glove.md).
STRETCH9 = Layout("stretch9", STRETCH9_CHANNELS, raw_range=(0.0, 65535.0))

#: How a recording declares its own raw range (a header line ``# raw_range: LOW HIGH``).
RAW_RANGE_KEY = "raw_range"
#: The command-line flag that reads raw values outside the range anyway.
OUT_OF_RANGE_FLAG = "--allow-out-of-range"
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
    raw_range = data.get("raw_range")
    if raw_range is not None:
        raw_range = parse_raw_range(raw_range, f"{path}: raw_range")
    return Layout(name, tuple(channels), str(data.get("units", "raw")), raw_range)


def parse_raw_range(value, where: str) -> tuple[float, float]:
    """``[low, high]`` (a list or "low high" text) as two finite floats, low < high."""
    import math

    parts = value.replace(",", " ").strip("[] ").split() if isinstance(value, str) else value
    try:
        lo, hi = (float(x) for x in parts)
    except (TypeError, ValueError):
        raise SpecError(where, None, f"expected two numbers 'LOW HIGH', got {value!r}") from None
    if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
        raise SpecError(where, None, f"expected finite LOW < HIGH, got {value!r}")
    return lo, hi


def raw_range_for(layout_name: str, declared=None, where: str = "") -> tuple[float, float] | None:
    """The range raw values must lie in: the recording's declared one, else its layout's."""
    if declared not in (None, ""):
        return parse_raw_range(declared, where)
    layout = LAYOUTS.get(layout_name)
    return layout.raw_range if layout is not None else None


def out_of_range(values, bounds: tuple[float, float]) -> tuple[int, int] | None:
    """(row, column) of the first value outside ``bounds`` (row-major), else None."""
    import numpy as np

    lo, hi = bounds
    bad = (values < lo) | (values > hi)
    if not bad.any():
        return None
    row = int(np.flatnonzero(bad.any(axis=1))[0])
    return row, int(np.flatnonzero(bad[row])[0])


def out_of_range_message(where: str, channel: str, column: int, value: float,
                         layout: str, bounds: tuple[float, float]) -> str:
    """One line naming the place, the channel and the range, and the two ways to accept it."""
    lo, hi = bounds
    return (f"{where}: column {column} ({channel}): raw value {value:g} outside the {layout} "
            f"range {lo:g}..{hi:g} (wrong layout or units? declare '# {RAW_RANGE_KEY}: LOW "
            f"HIGH' in the header, or pass {OUT_OF_RANGE_FLAG})")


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
