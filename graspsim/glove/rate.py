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


def check_monotonic(times, line_numbers, source) -> None:
    """Refuse timestamps that go backwards, naming the file and the line.

    Repeated timestamps are accepted: a fast glove written with 0.1 ms resolution repeats
    them honestly (the frames are still in order).
    """
    t = np.asarray(times, dtype=float)
    if len(t) < 2:
        return
    bad = np.flatnonzero(np.diff(t) < 0)
    if len(bad):
        i = int(bad[0]) + 1
        raise RecordingError(backwards_message(source, line_numbers[i], t[i - 1], t[i], len(bad)))


def backwards_message(source, line, previous: float, time: float, count: int) -> str:
    """The one-line refusal of timestamps going backwards, naming the file and the line."""
    return (f"{source}:{line}: time goes backwards ({previous:g} then {time:g} s; "
            f"{count} such frame(s)); timestamps must not decrease")
