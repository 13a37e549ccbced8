"""BackgroundReader: a glove read on its own thread, so no record is lost while a session is busy.

A serial glove streams whether or not anyone reads: while a session runs a physics trial the
line's buffer (a few kilobytes) fills in well under a second and the glove's records are lost,
as on a real line. The reader drains the source continuously into a queue; the session then
takes the frames in order, late but complete, and an error of the source (timeout, port gone)
is raised only after every frame received before it.
"""

from __future__ import annotations

import queue
import threading
from collections.abc import Iterator

from graspsim.glove.source import GloveSource
from graspsim.types import GloveFrame

_END = object()


class BackgroundReader:
    """Iterate a glove source's frames, read ahead on a daemon thread; ``close`` stops both."""

    def __init__(self, source: GloveSource, join_timeout: float = 5.0):
        self.source = source
        self.join_timeout = join_timeout
        self._queue: queue.SimpleQueue = queue.SimpleQueue()
        self._stop = threading.Event()
        self._error: BaseException | None = None
        self._thread = threading.Thread(target=self._drain, name="glove-reader", daemon=True)
        self._finished = False

    def start(self) -> BackgroundReader:
        """Start reading on the thread (frames queue up from now on)."""
        self._thread.start()
        return self

    def _drain(self) -> None:
        try:
            while not self._stop.is_set():
                frame = self.source.read_frame()
                if frame is None:
                    break
                self._queue.put(frame)
        except Exception as exc:  # noqa: BLE001 - handed to the consumer, after the frames
            if not self._stop.is_set():
                self._error = exc
        finally:
            self._queue.put(_END)

    def __iter__(self) -> Iterator[GloveFrame]:
        while not self._finished:
            try:
                item = self._queue.get(timeout=0.1)  # a timeout keeps Ctrl-C responsive
            except queue.Empty:
                continue
            if item is _END:
                self._finished = True
                if self._error is not None:
                    raise self._error
                return
            yield item

    def close(self) -> None:
        """Stop the thread, then release the source (idempotent)."""
        self._stop.set()
        if self._thread.is_alive():
            self._thread.join(self.join_timeout)
        self.source.close()
