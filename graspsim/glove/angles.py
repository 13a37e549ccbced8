"""Glove values to radians, written once: calibrated raw values, degrees, radians."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from graspsim.errors import RecordingError

UNITS = ("raw", "deg", "rad")


def to_radians(values, units: str, channels: Sequence[str] | None = None, calibration=None,
               strict: bool = True, source: str = "glove values") -> np.ndarray:
    """Values in radians: raw through ``calibration``, degrees converted, radians as they are.

    Raw values without a calibration raise RecordingError when ``strict``; otherwise they pass
    through unchanged (a classifier trained on raw values reads them so).
    """
    v = np.asarray(values, dtype=np.float64)
    if units == "raw":
        if calibration is not None:
            out = np.asarray(calibration.apply(v, tuple(channels or ())), dtype=np.float64)
            if out.shape != v.shape:
                raise RecordingError(f"{source}: calibration does not fit this layout")
            return out
        if strict:
            raise RecordingError(f"{source}: raw values and no calibration (give --calibration)")
        return v
    if units == "deg":
        return np.deg2rad(v)
    if units == "rad":
        return v
    raise RecordingError(f"{source}: unknown units {units!r} (expected one of {UNITS})")


def from_radians(values, units: str) -> np.ndarray:
    """Radians back to ``deg`` or ``rad`` (raw needs a calibration's ``to_raw``)."""
    v = np.asarray(values, dtype=np.float64)
    if units == "deg":
        return np.rad2deg(v)
    if units == "rad":
        return v
    raise RecordingError(f"cannot express radians as {units!r} without a calibration")
