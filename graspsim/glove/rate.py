"""A recording's sample rate: declared, else inferred from its time column (one rule)."""

from __future__ import annotations

import numpy as np

from graspsim.errors import RecordingError
from graspsim.types import Recording


def rate_from_times(times) -> float | None:
    """Frame rate in Hz from the median positive time step (None without one)."""
    dt = np.diff(np.asarray(times, dtype=np.float64))
    dt = dt[dt > 0]
    return float(1.0 / np.median(dt)) if len(dt) else None


def sample_rate(rec: Recording) -> float:
    """Frame rate in Hz (declared, else from the median positive time step)."""
    if rec.rate_hz:
        return float(rec.rate_hz)
    rate = rate_from_times(rec.times)
    if rate is None:
        raise RecordingError(f"{rec.source}: cannot tell the frame rate (no increasing times)")
    return rate
