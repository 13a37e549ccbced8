"""GloveSource: an iterator of GloveFrames that is also a context manager."""

from __future__ import annotations

import time
from abc import ABC, abstractmethod
from collections.abc import Iterator

from graspsim.types import GloveFrame, Recording


class GloveSource(ABC):
    """Anything that yields glove frames: a serial glove, a replayed recording, an emulator."""

    channels: tuple[str, ...] = ()

    @abstractmethod
    def read_frame(self) -> GloveFrame | None:
        """The next frame, or None when the source has ended."""

    def close(self) -> None:  # noqa: B027 - optional hook
        """Release the source (idempotent)."""

    def __iter__(self) -> Iterator[GloveFrame]:
        while True:
            frame = self.read_frame()
            if frame is None:
                return
            yield frame

    def __enter__(self) -> GloveSource:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


class RecordingSource(GloveSource):
    """Replay a Recording frame by frame; ``realtime=True`` paces frames at their timestamps."""

    def __init__(self, rec: Recording, realtime: bool = False):
        self.recording = rec
        self.channels = rec.channels
        self.realtime = realtime
        self._i = 0
        self._t0: float | None = None

    def read_frame(self) -> GloveFrame | None:
        """Next frame of the recording (None at the end)."""
        rec, i = self.recording, self._i
        if i >= len(rec):
            return None
        if self.realtime:
            if self._t0 is None:
                self._t0 = time.monotonic() - float(rec.times[0])
            delay = self._t0 + float(rec.times[i]) - time.monotonic()
            if delay > 0:
                time.sleep(delay)
        self._i += 1
        return GloveFrame(float(rec.times[i]), i, rec.values[i], rec.channels, rec.units)
